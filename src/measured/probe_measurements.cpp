// The probe measurement text format (docs/file_format.md, "Probe measurements").
#include "deformable_gf/measured/probe_measurements.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "deformable_gf/common/atomic_file.h"

namespace deformable_gf {

namespace {

constexpr const char* kFormatName = "deformable_gf probe measurements";
constexpr int kFormatVersion = 1;

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return {};
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

// One line being parsed: every error names the file, the line and the field.
struct Line {
  const std::string& path;
  int number;
  std::vector<std::string> fields;

  [[noreturn]] void fail(const std::string& what) const {
    throw ProbeFileError(path + ":" + std::to_string(number) + ": " + what);
  }
  void expect_fields(size_t n, const char* form) const {
    if (fields.size() != n)
      fail("'" + fields[0] + "' record has " + std::to_string(fields.size()) + " fields, expected " +
           std::to_string(n) + " (" + form + ")");
  }
  double number_at(size_t i, const char* name) const {
    const std::string& s = fields[i];
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size()) fail(std::string(name) + " '" + s + "' is not a number");
    if (!std::isfinite(v) || errno == ERANGE) fail(std::string(name) + " '" + s + "' is not a finite number");
    return v;
  }
  int integer_at(size_t i, const char* name) const {
    const std::string& s = fields[i];
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(s.c_str(), &end, 10);
    if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || v < 0 || v > 2147483647L)
      fail(std::string(name) + " '" + s + "' is not a non-negative integer");
    return static_cast<int>(v);
  }
  int vertex_at(size_t i, int num_vertices) const {
    const int v = integer_at(i, "vertex");
    if (v >= num_vertices)
      fail("vertex " + std::to_string(v) + " is not in the rest mesh (" + std::to_string(num_vertices) +
           " vertices)");
    return v;
  }
  Eigen::Vector3d vector_at(size_t i, const char* name) const {
    return {number_at(i, name), number_at(i + 1, name), number_at(i + 2, name)};
  }
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string f;
  while (std::getline(ss, f, ',')) out.push_back(trim(f));
  if (!s.empty() && s.back() == ',') out.push_back("");
  return out;
}

}  // namespace

ProbeMeasurements read_probe_measurements(const std::string& path, int num_vertices) {
  std::ifstream in(path);
  if (!in) throw ProbeFileError(path + ": cannot be opened for reading");
  ProbeMeasurements out;
  std::map<int, size_t> by_id;                  // press id -> index in out.presses
  std::vector<std::vector<Eigen::Vector3d>> points;  // per press, gathered before packing
  std::vector<std::set<int>> seen;              // per press: vertices with a disp record
  bool have_format = false;
  std::string raw;
  for (int number = 1; std::getline(in, raw); ++number) {
    const std::string text = trim(raw);
    if (text.empty() || text[0] == '#') continue;
    Line line{path, number, split(text)};
    const std::string& kind = line.fields[0];
    if (!have_format) {
      if (kind != "format" || line.fields.size() != 3 || line.fields[1] != kFormatName)
        line.fail("the first record must be 'format," + std::string(kFormatName) + "," +
                  std::to_string(kFormatVersion) + "'");
      if (line.fields[2] != std::to_string(kFormatVersion))
        line.fail("format version '" + line.fields[2] + "' is not supported (this build reads version " +
                  std::to_string(kFormatVersion) + ")");
      have_format = true;
      continue;
    }
    if (kind == "press") {
      line.expect_fields(6, "press,ID,VERTEX,FX,FY,FZ");
      ProbePress p;
      p.id = line.integer_at(1, "press id");
      p.vertex = line.vertex_at(2, num_vertices);
      p.force_n = line.vector_at(3, "force");
      p.line = number;
      if (p.force_n.squaredNorm() == 0) line.fail("press " + std::to_string(p.id) + " has a zero force");
      const auto it = by_id.find(p.id);
      if (it != by_id.end())
        line.fail("press id " + std::to_string(p.id) + " is already used on line " +
                  std::to_string(out.presses[it->second].line));
      by_id[p.id] = out.presses.size();
      out.presses.push_back(p);
      points.emplace_back();
      seen.emplace_back();
    } else if (kind == "disp" || kind == "point") {
      const bool disp = kind == "disp";
      line.expect_fields(disp ? 6 : 5, disp ? "disp,ID,VERTEX,UX,UY,UZ" : "point,ID,X,Y,Z");
      const int id = line.integer_at(1, "press id");
      const auto it = by_id.find(id);
      if (it == by_id.end()) line.fail("press " + std::to_string(id) + " is not declared on an earlier line");
      ProbePress& p = out.presses[it->second];
      if (disp ? !points[it->second].empty() : !p.displacements.empty())
        line.fail("press " + std::to_string(id) + " mixes 'disp' and 'point' records");
      if (disp) {
        const int v = line.vertex_at(2, num_vertices);
        if (!seen[it->second].insert(v).second)
          line.fail("vertex " + std::to_string(v) + " is observed twice in press " + std::to_string(id));
        p.displacements.push_back({v, line.vector_at(3, "displacement")});
      } else {
        points[it->second].push_back(line.vector_at(2, "point"));
      }
    } else if (kind == "tip") {
      line.expect_fields(5, "tip,ID,X,Y,Z");
      const int id = line.integer_at(1, "press id");
      const auto it = by_id.find(id);
      if (it == by_id.end()) line.fail("press " + std::to_string(id) + " is not declared on an earlier line");
      ProbePress& p = out.presses[it->second];
      if (p.has_tip) line.fail("a second 'tip' record for press " + std::to_string(id));
      p.has_tip = true;
      p.tip_m = line.vector_at(2, "tip");
    } else if (kind == "format") {
      line.fail("a second 'format' record");
    } else {
      line.fail("unknown record '" + kind + "' (format, press, tip, disp or point)");
    }
  }
  if (in.bad()) throw ProbeFileError(path + ": read error");
  if (!have_format) throw ProbeFileError(path + ": empty file (no 'format' record)");
  if (out.presses.empty()) throw ProbeFileError(path + ": no 'press' record");
  for (size_t i = 0; i < out.presses.size(); ++i) {
    out.presses[i].points_m.resize(3, points[i].size());
    for (size_t k = 0; k < points[i].size(); ++k) out.presses[i].points_m.col(k) = points[i][k];
  }
  return out;
}

void write_probe_measurements(const ProbeMeasurements& m, const std::string& path) {
  for (const ProbePress& p : m.presses)
    if (!p.displacements.empty() && p.points_m.cols() > 0)
      throw std::invalid_argument("press " + std::to_string(p.id) + " has both displacements and points");
  write_atomically(path, [&](const std::string& tmp) {
    std::FILE* f = std::fopen(tmp.c_str(), "w");
    if (!f) throw std::runtime_error("cannot create '" + tmp + "'");
    std::fprintf(f, "format,%s,%d\n", kFormatName, kFormatVersion);
    for (const ProbePress& p : m.presses) {
      std::fprintf(f, "press,%d,%d,%.17g,%.17g,%.17g\n", p.id, p.vertex, p.force_n.x(), p.force_n.y(), p.force_n.z());
      if (p.has_tip) std::fprintf(f, "tip,%d,%.17g,%.17g,%.17g\n", p.id, p.tip_m.x(), p.tip_m.y(), p.tip_m.z());
      for (const ObservedDisplacement& d : p.displacements)
        std::fprintf(f, "disp,%d,%d,%.17g,%.17g,%.17g\n", p.id, d.vertex, d.u_m.x(), d.u_m.y(), d.u_m.z());
      for (Eigen::Index k = 0; k < p.points_m.cols(); ++k)
        std::fprintf(f, "point,%d,%.17g,%.17g,%.17g\n", p.id, p.points_m(0, k), p.points_m(1, k), p.points_m(2, k));
    }
    const bool ok = std::fflush(f) == 0 && !std::ferror(f);
    if (std::fclose(f) != 0 || !ok) throw std::runtime_error("cannot write '" + tmp + "'");
  });
}

}  // namespace deformable_gf
