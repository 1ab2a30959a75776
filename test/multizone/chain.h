// Elastic kinematic chains of cubes stacked along z (thesis 5.1.3, Figure 5.2): zone k is
// the cube [0, s]^2 x [k s, (k + 1) s], precomputed by FEM with its seam faces held (the
// fixed-vertex columns computed), zone 0 also held at z = 0 (the base link) and, with
// `tip_held`, the last zone at its top (the next link). Held seam k joins zones k, k + 1.
// With SeamKind::Traction the seam faces are free instead (5.1.2) and only the links hold.
// The union: the zones' own tetrahedra with the seam nodes merged, held at the base (and tip).
#pragma once

#include <tuple>

#include "cubes.h"

namespace deformable_gf::test {

/// Vertices of `m` on the plane z = c.
inline std::vector<int> plane_z(const TriangleMesh& m, double c) {
  std::vector<int> out;
  for (int v = 0; v < m.num_vertices(); ++v)
    if (std::abs(m.vertices(2, v) - c) < 1e-12) out.push_back(v);
  return out;
}

struct Chain : CubeRow {
  std::vector<std::vector<int>> own_support;  // per zone: fixed vertices held by its own link
};

inline const Chain& cube_chain(int cells, int count, bool tip_held, SeamKind kind = SeamKind::Held) {
  static std::map<std::tuple<int, int, bool, SeamKind>, Chain> cache;
  const auto key = std::make_tuple(cells, count, tip_held, kind);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  Chain t;
  FemOptions opt;
  opt.element = ElementOrder::Linear;  // the references assemble the union of the zones' linear tets
  opt.precision = GFPrecision::Float64;
  opt.fixed_columns = kind == SeamKind::Held;
  t.setup.resize(count);
  t.own_support.resize(count);
  for (int k = 0; k < count; ++k) {
    TriangleMesh surface = box_surface(Eigen::Vector3d::Constant(kSide), Eigen::Vector3i::Constant(cells));
    surface.vertices.row(2).array() += k * kSide;
    std::vector<int> fixed;
    for (double z : {k * kSide, (k + 1) * kSide}) {
      const std::vector<int> face = plane_z(surface, z);
      const bool own = (z == 0) || (tip_held && k + 1 == count && z == (k + 1) * kSide);
      const bool seam = kind == SeamKind::Held && ((k > 0 && z == k * kSide) || (k + 1 < count && z == (k + 1) * kSide));
      if (own) t.own_support[k] = face;
      if (own || seam) fixed.insert(fixed.end(), face.begin(), face.end());
    }
    std::sort(fixed.begin(), fixed.end());
    auto model = std::make_shared<GFModel>(precompute_fem(surface, fixed, kNu, opt, nullptr, &t.setup[k]));
    t.zones.push_back(Zone{model, kG, Eigen::Isometry3d::Identity(), "segment " + std::to_string(k)});
  }
  for (int k = 0; k + 1 < count; ++k)
    t.seams.push_back(kind == SeamKind::Held ? find_held_seam(t.zones, k, k + 1, 1e-9) : find_seam(t.zones, k, k + 1, 1e-9));
  merge_union(t);
  // In the union the seams are interior: only the links hold it.
  t.union_fixed.clear();
  for (int k = 0; k < count; ++k)
    for (int v : t.own_support[k]) t.union_fixed.push_back(t.node_map[k][v]);
  std::sort(t.union_fixed.begin(), t.union_fixed.end());
  return cache.emplace(key, std::move(t)).first->second;
}

/// The middle zone of a three-cube chain (held at z = s and z = 2 s, nothing else) between
/// two rigid links holding those faces (5.1.5): zones {lower link, pad, upper link} and the
/// two held seams.
inline std::pair<std::vector<Zone>, std::vector<Seam>> pad_between_links(const Chain& c) {
  const Zone pad = c.zones[1];
  const Eigen::Matrix3Xd xs = zone_surface_m(pad).vertices;
  std::vector<Zone> zones(3);
  zones[1] = pad;
  for (int i : {0, 2}) {
    const std::vector<int> face = plane_z(zone_surface_m(pad), (i == 0 ? 1 : 2) * kSide);
    zones[i].name = i == 0 ? "lower link" : "upper link";
    zones[i].rigid_points.resize(3, face.size());
    for (size_t j = 0; j < face.size(); ++j) zones[i].rigid_points.col(j) = xs.col(face[j]);
  }
  std::vector<Seam> seams = {find_held_seam(zones, 0, 1, 1e-9), find_held_seam(zones, 1, 2, 1e-9)};
  return {zones, seams};
}

}  // namespace deformable_gf::test
