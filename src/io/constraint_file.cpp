#include "deformable_gf/io/constraint_file.h"

#include "deformable_gf/io/yaml_checks.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace deformable_gf {

ConstraintFile read_constraint_file(const std::string& path, const GFModel& model) {
  const YamlChecks ctx{"constraint file", path};
  const YAML::Node root = ctx.load();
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
