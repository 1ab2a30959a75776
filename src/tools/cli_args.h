// "--key value" command-line parsing and output rules shared by the tools.
#pragma once

#include <unistd.h>

#include <Eigen/Core>
#include <charconv>
#include <filesystem>
#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "deformable_gf/common/atomic_file.h"
#include "deformable_gf/io/model_file.h"

namespace deformable_gf::cli {

/// Options by name ("--key": value, "1" for flags) and the positional arguments in order.
struct Args : std::map<std::string, std::string> {
  std::vector<std::string> positional;
};

/// Parses argv: `flags` take no value, `options` take one. Anything else starting with
/// "--", an option given twice and a missing value are refused with their names, so that
/// a typo never runs with a default instead.
inline Args parse(int argc, char** argv, const std::vector<std::string>& flags,
                  const std::vector<std::string>& options) {
  Args out;
  auto listed = [](const std::vector<std::string>& l, const std::string& a) {
    for (const auto& x : l)
      if (x == a) return true;
    return false;
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--", 0) != 0) {
      out.positional.push_back(a);
      continue;
    }
    const bool is_flag = listed(flags, a);
    if (!is_flag && !listed(options, a)) throw std::invalid_argument("unknown option " + a);
    if (out.count(a)) throw std::invalid_argument("option " + a + " is given twice");
    if (is_flag) out[a] = "1";
    else if (i + 1 < argc) out[a] = argv[++i];
    else throw std::invalid_argument("option " + a + " needs a value");
  }
  return out;
}

/// The values of an option that may be given several times ("--plane A --plane B"), in
/// order, taken out of argv (argc updated) so that parse() sees only the rest. A last
/// occurrence without a value is refused.
inline std::vector<std::string> take_repeated(int& argc, char** argv, const std::string& option) {
  std::vector<std::string> values;
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    if (argv[i] != option) {
      argv[kept++] = argv[i];
      continue;
    }
    if (i + 1 >= argc) throw std::invalid_argument("option " + option + " needs a value");
    values.emplace_back(argv[++i]);
  }
  argc = kept;
  return values;
}

inline double to_double(const std::string& opt, const std::string& s) {
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || s.empty())
    throw std::invalid_argument("option " + opt + ": '" + s + "' is not a number");
  return v;
}

/// A whole decimal integer (optional '-'): "0.5", "1e3", "3x", "" and out-of-range values
/// are refused rather than truncated.
inline int to_int(const std::string& opt, const std::string& s) {
  int v = 0;
  const char* end = s.data() + s.size();
  const auto [p, ec] = std::from_chars(s.data(), end, v);
  if (s.empty() || ec != std::errc() || p != end)
    throw std::invalid_argument("option " + opt + ": '" + s + "' is not an integer");
  return v;
}

/// Comma-separated list of exactly `count` numbers.
inline Eigen::VectorXd to_vector(const std::string& opt, const std::string& s, int count) {
  std::vector<double> vals;
  std::stringstream ss(s);
  std::string tok;
  while (std::getline(ss, tok, ',')) vals.push_back(to_double(opt, tok));
  if (static_cast<int>(vals.size()) != count)
    throw std::invalid_argument("option " + opt + " takes " + std::to_string(count) +
                                " comma-separated numbers, got '" + s + "'");
  return Eigen::Map<Eigen::VectorXd>(vals.data(), count);
}

/// The folder an output goes in exists and is writable: refused before any work.
inline void check_output_folder(const std::string& output) {
  std::filesystem::path dir = std::filesystem::path(output).parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw std::invalid_argument("the folder of the output '" + output + "' (" + dir.string() + ") does not exist");
  if (access(dir.c_str(), W_OK) != 0)
    throw std::invalid_argument("the folder of the output '" + output + "' (" + dir.string() + ") is not writable");
}

/// Output rules of every tool: never one of its inputs; a tool that writes models
/// replaces a complete model but not a checkpoint or another kind of file; a tool that
/// writes anything else never writes over a GF model or checkpoint.
inline void check_output(const std::string& output, const std::vector<std::string>& inputs, bool writes_model) {
  refuse_overwriting_inputs(output, inputs);
  check_output_folder(output);
  const ModelFileState st = model_file_state(output);
  if (writes_model && st == ModelFileState::Other)
    throw std::invalid_argument("'" + output + "' exists and is not a model file; remove it or choose another output");
  if (st == ModelFileState::Partial)
    throw std::invalid_argument("'" + output + "' is a partial model (a gf_precompute checkpoint or shard); "
                                "remove it or choose another output");
  if (!writes_model && st == ModelFileState::Complete)
    throw std::invalid_argument("'" + output + "' is a GF model file; refusing to write over it (choose another output)");
}

/// After an error: flushes the output and exits 1 without exit handlers, since after a
/// failed write HDF5's own shutdown can crash on the file it could not close.
[[noreturn]] inline void exit_after_error() {
  std::fflush(nullptr);
  _exit(1);
}

}  // namespace deformable_gf::cli
