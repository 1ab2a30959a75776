// A bar [0, 2s] x [0, s] x [0, s] cut by the plane x = 0.9 s (off the surface grid, so
// that the cut splits faces) into two zones by the gf_zones library: with a traction seam
// held on its bottom z = 0 (each zone on its own support), with a held seam only at its
// end x = 0 (a cantilever: the far zone hangs on the seam).
#pragma once

#include <map>
#include <memory>
#include <tuple>

#include "cubes.h"
#include "deformable_gf/zonecut/zone_precompute.h"

namespace deformable_gf::test {

constexpr double kCutX = 0.9 * kSide;

inline TriangleMesh bar_surface(int cells) {
  return box_surface(Eigen::Vector3d(2 * kSide, kSide, kSide), Eigen::Vector3i(2 * cells, cells, cells));
}

/// Vertices of `m` on the plane x = x0.
inline std::vector<int> vertices_at_x(const TriangleMesh& m, double x0) {
  std::vector<int> out;
  for (int v = 0; v < m.num_vertices(); ++v)
    if (std::abs(m.vertices(0, v) - x0) < 1e-12) out.push_back(v);
  return out;
}

inline CutPlane cut_plane_at(double x) { return CutPlane{Eigen::Vector3d(x, 0, 0), Eigen::Vector3d::UnitX()}; }

struct CutBar {
  ZoneCut cut;
  std::vector<int> support;  // cut.surface ids
  ZoneProblems problems;
  std::vector<Zone> zones;   // shear modulus kG
  CubeRow as_union;          // traction seam: the zones' tetrahedra merged, the union's stiffness
};

inline const CutBar& cut_bar(int cells, SeamKind kind) {
  static std::map<std::pair<int, SeamKind>, CutBar> cache;
  const auto key = std::make_pair(cells, kind);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  CutBar b;
  b.cut = cut_by_planes(bar_surface(cells), {cut_plane_at(kCutX)});
  b.support = kind == SeamKind::Traction ? bottom_vertices(b.cut.surface) : vertices_at_x(b.cut.surface, 0);
  b.problems = zone_problems(b.cut, b.support, kind);
  FemOptions opt;
  opt.element = ElementOrder::Linear;  // the union references assemble the zones' linear tets (merge_union)
  opt.precision = GFPrecision::Float64;
  b.zones = precompute_zones(b.cut, b.problems, kind, kNu, opt, {}, &b.as_union.setup);
  for (Zone& z : b.zones) z.shear_modulus_pa = kG;
  b.as_union.zones = b.zones;
  b.as_union.seams = b.problems.seams;
  if (kind == SeamKind::Traction) merge_union(b.as_union);
  return cache.emplace(key, std::move(b)).first->second;
}

}  // namespace deformable_gf::test
