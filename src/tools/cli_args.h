// Minimal "--key value" command-line parsing shared by the tools.
#pragma once

#include <Eigen/Core>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace deformable_gf::cli {

/// Parses argv into {--key: value}; flags listed in `flags` take no value.
inline std::map<std::string, std::string> parse(int argc, char** argv,
                                                const std::vector<std::string>& flags) {
  std::map<std::string, std::string> out;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a.rfind("--", 0) != 0) {
      out["_positional"] += (out["_positional"].empty() ? "" : " ") + a;
      continue;
    }
    bool is_flag = false;
    for (const auto& f : flags) is_flag |= (f == a);
    if (is_flag) out[a] = "1";
    else if (i + 1 < argc) out[a] = argv[++i];
    else throw std::invalid_argument("option " + a + " needs a value");
  }
  return out;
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

}  // namespace deformable_gf::cli
