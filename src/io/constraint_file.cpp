#include "deformable_gf/io/constraint_file.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

namespace deformable_gf {
namespace {

struct Ctx {
  std::string path;
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw std::runtime_error("constraint file '" + path + "': " + where + ": " + what);
  }
  double number(const YAML::Node& n, const std::string& where) const {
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
  Eigen::Vector3d vec3(const YAML::Node& n, const std::string& where) const {
    if (!n || !n.IsSequence() || n.size() != 3) fail(where, "must be a list of 3 numbers");
    return {number(n[0], where + "[0]"), number(n[1], where + "[1]"), number(n[2], where + "[2]")};
  }
  int index(const YAML::Node& n, const std::string& where, int count, const char* what) const {
    const double v = number(n, where);
    if (v != std::floor(v) || v < 0 || v >= count)
      fail(where, std::string(what) + " id " + n.Scalar() + " is outside [0, " + std::to_string(count) + ")");
    return static_cast<int>(v);
  }
  // A key given twice is refused anywhere in the file: YAML readers differ in which one
  // they keep, so either would be a guess.
  void no_duplicate_keys(const YAML::Node& n, const std::string& where) const {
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
  // Only `keys` in the mapping `n`, so that a misspelt or misplaced key is not ignored.
  void only_keys(const YAML::Node& n, const std::string& where, const std::vector<std::string>& keys) const {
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
};

}  // namespace

ConstraintFile read_constraint_file(const std::string& path, const GFModel& model) {
  Ctx ctx{path};
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error("cannot read constraint file '" + path + "'");
  } catch (const YAML::Exception& e) {
    throw std::runtime_error("constraint file '" + path + "' is not valid YAML/JSON: " + e.what());
  }
  if (!root.IsMap()) ctx.fail("top level", "must be a mapping");
  ctx.no_duplicate_keys(root, "top level");
  ctx.only_keys(root, "top level", {"shear_modulus", "density", "gravity", "displacements", "tractions", "point_loads"});
  ConstraintFile c;
  c.shear_modulus = ctx.number(root["shear_modulus"], "shear_modulus");
  if (c.shear_modulus <= 0) ctx.fail("shear_modulus", "must be positive");
  if (root["density"]) c.density = ctx.number(root["density"], "density");
  if (c.density < 0) ctx.fail("density", "must be >= 0");
  if (root["gravity"]) c.gravity = ctx.vec3(root["gravity"], "gravity");
  auto list = [&](const char* key) {
    const YAML::Node n = root[key];
    if (n && !n.IsSequence()) ctx.fail(key, "must be a list");
    return n;
  };
  const YAML::Node d = list("displacements"), t = list("tractions"), pl = list("point_loads");
  // {vertex: id, <value_key>: [x, y, z]} entries of the list `n` named `key`
  auto vertex_vectors = [&](const YAML::Node& n, const std::string& key, const char* value_key,
                            std::vector<int>& ids, Eigen::Matrix3Xd& values) {
    values.resize(3, n ? n.size() : 0);
    for (size_t i = 0; n && i < n.size(); ++i) {
      const std::string w = key + "[" + std::to_string(i) + "]";
      ctx.only_keys(n[i], w, {"vertex", value_key});
      ids.push_back(ctx.index(n[i]["vertex"], w + ".vertex", model.num_vertices(), "vertex"));
      values.col(i) = ctx.vec3(n[i][value_key], w + "." + value_key);
    }
  };
  vertex_vectors(d, "displacements", "u", c.displacement_ids, c.displacements);
  vertex_vectors(t, "tractions", "p", c.traction_ids, c.tractions);
  if (pl) {
    for (size_t i = 0; i < pl.size(); ++i) {
      const std::string w = "point_loads[" + std::to_string(i) + "]";
      ctx.only_keys(pl[i], w, {"triangle", "barycentric", "force"});
      PointLoad p;
      p.triangle = ctx.index(pl[i]["triangle"], w + ".triangle", model.mesh.num_faces(), "triangle");
      p.barycentric = ctx.vec3(pl[i]["barycentric"], w + ".barycentric");
      if ((p.barycentric.array() < 0).any() || std::abs(p.barycentric.sum() - 1) > 1e-9)
        ctx.fail(w + ".barycentric", "must be non-negative and sum to 1");
      p.force = ctx.vec3(pl[i]["force"], w + ".force");
      c.point_loads.push_back(p);
    }
  }
  return c;
}

void applied_tractions(const ConstraintFile& c, const GFModel& m, std::vector<int>& ids, Eigen::Matrix3Xd& tractions) {
  std::map<int, Eigen::Vector3d> p;
  for (size_t i = 0; i < c.traction_ids.size(); ++i) {
    auto it = p.emplace(c.traction_ids[i], Eigen::Vector3d::Zero()).first;
    it->second += c.tractions.col(i);
  }
  const double L2 = m.length_scale_m * m.length_scale_m;
  for (const PointLoad& pl : c.point_loads)
    for (int k = 0; k < 3; ++k) {
      const int v = m.mesh.faces(k, pl.triangle);
      if (pl.barycentric(k) == 0) continue;
      auto it = p.emplace(v, Eigen::Vector3d::Zero()).first;
      it->second += pl.barycentric(k) * pl.force / (m.areas(v) * L2);
    }
  ids.clear();
  tractions.resize(3, p.size());
  for (const auto& [v, val] : p) {
    tractions.col(ids.size()) = val;
    ids.push_back(v);
  }
}

}  // namespace deformable_gf
