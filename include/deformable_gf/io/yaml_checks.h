// Checks shared by the YAML file readers (constraint files, zone files): every failure is
// a std::runtime_error naming the file, the place in it and the problem.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <string>
#include <vector>

namespace deformable_gf {

struct YamlChecks {
  std::string kind;  ///< "constraint file", "zone file": how messages name the file
  std::string path;

  /// Throws "<kind> '<path>': <where>: <what>".
  [[noreturn]] void fail(const std::string& where, const std::string& what) const;
  /// Reads `path` (YAML or JSON); a missing file or a syntax error is refused naming it.
  YAML::Node load() const;
  /// A finite number.
  double number(const YAML::Node& n, const std::string& where) const;
  /// A list of 3 finite numbers.
  Eigen::Vector3d vec3(const YAML::Node& n, const std::string& where) const;
  /// A whole number in [0, count); `what` names it in the message ("vertex").
  int index(const YAML::Node& n, const std::string& where, int count, const char* what) const;
  /// A scalar string.
  std::string text(const YAML::Node& n, const std::string& where) const;
  /// A key given twice is refused anywhere below `n`: YAML readers differ in which one
  /// they keep, so either would be a guess.
  void no_duplicate_keys(const YAML::Node& n, const std::string& where) const;
  /// Only `keys` in the mapping `n`, so that a misspelt or misplaced key is not ignored.
  void only_keys(const YAML::Node& n, const std::string& where, const std::vector<std::string>& keys) const;
};

}  // namespace deformable_gf
