#include "deformable_gf/io/yaml_checks.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

namespace deformable_gf {

void YamlChecks::fail(const std::string& where, const std::string& what) const {
  throw std::runtime_error(kind + " '" + path + "': " + where + ": " + what);
}

YAML::Node YamlChecks::load() const {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error("cannot read " + kind + " '" + path + "'");
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(kind + " '" + path + "' is not valid YAML/JSON: " + e.what());
  }
}

double YamlChecks::number(const YAML::Node& n, const std::string& where) const {
  if (!n || !n.IsScalar()) fail(where, "missing or not a number");
  double v = 0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(where, "'" + n.Scalar() + "' is not a number");
  }
  if (!std::isfinite(v)) fail(where, "is not finite");
  return v;
}

Eigen::Vector3d YamlChecks::vec3(const YAML::Node& n, const std::string& where) const {
  if (!n || !n.IsSequence() || n.size() != 3) fail(where, "must be a list of 3 numbers");
  return {number(n[0], where + "[0]"), number(n[1], where + "[1]"), number(n[2], where + "[2]")};
}

int YamlChecks::index(const YAML::Node& n, const std::string& where, int count, const char* what) const {
  const double v = number(n, where);
  if (v != std::floor(v) || v < 0 || v >= count)
    fail(where, std::string(what) + " id " + n.Scalar() + " is outside [0, " + std::to_string(count) + ")");
  return static_cast<int>(v);
}

std::string YamlChecks::text(const YAML::Node& n, const std::string& where) const {
  if (!n || !n.IsScalar()) fail(where, "missing or not a string");
  return n.Scalar();
}

void YamlChecks::no_duplicate_keys(const YAML::Node& n, const std::string& where) const {
  if (n.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : n) {
      const std::string k = kv.first.Scalar();
      if (!seen.insert(k).second) fail(where, "key '" + k + "' is given twice");
      no_duplicate_keys(kv.second, where == "top level" ? k : where + "." + k);
    }
  } else if (n.IsSequence()) {
    for (size_t i = 0; i < n.size(); ++i) no_duplicate_keys(n[i], where + "[" + std::to_string(i) + "]");
  }
}

void YamlChecks::only_keys(const YAML::Node& n, const std::string& where, const std::vector<std::string>& keys) const {
  if (!n.IsMap()) fail(where, "must be a mapping");
  for (const auto& kv : n) {
    const std::string k = kv.first.Scalar();
    if (std::find(keys.begin(), keys.end(), k) == keys.end()) {
      std::string allowed;
      for (const auto& a : keys) allowed += (allowed.empty() ? "" : ", ") + a;
      fail(where, "unknown key '" + k + "' (allowed: " + allowed + ")");
    }
  }
}

}  // namespace deformable_gf
