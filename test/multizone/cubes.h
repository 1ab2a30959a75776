// Cubes side by side, each precomputed by FEM on its own closed surface, bonded along
// the faces they share; and the stiffness of their union, assembled from the two zones'
// own tetrahedra (the seam nodes merged), for exact comparisons.
#pragma once

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <memory>
#include <vector>

#include "deformable_gf/mesh/box_surface.h"
#include "deformable_gf/multizone/seam_matching.h"
#include "deformable_gf/multizone/zone.h"
#include "deformable_gf/precompute/fem_precompute.h"
#include "deformable_gf/precompute/linear_elasticity.h"

namespace deformable_gf::test {

constexpr double kSide = 0.02;   // cube edge [m]
constexpr double kG = 1e4;       // shear modulus [Pa]
constexpr double kNu = 0.3;

/// Vertices on the plane z = 0 (the support).
inline std::vector<int> bottom_vertices(const TriangleMesh& m) {
  std::vector<int> out;
  for (int v = 0; v < m.num_vertices(); ++v)
    if (std::abs(m.vertices(2, v)) < 1e-12) out.push_back(v);
  return out;
}

/// Surface of the cube [x0, x0 + kSide] x [0, kSide]^2 with `cells` grid cells per edge.
inline TriangleMesh cube_at(double x0, int cells) {
  TriangleMesh m = box_surface(Eigen::Vector3d::Constant(kSide), Eigen::Vector3i::Constant(cells));
  m.vertices.row(0).array() += x0;
  return m;
}

/// `count` cubes in a row along x, zone k at x in [k s, (k + 1) s], all held at z = 0,
/// seam k between zones k and k + 1 (found by find_seam).
struct CubeRow {
  std::vector<Zone> zones;
  std::vector<FemSetup> setup;
  std::vector<Seam> seams;
  // The union: zone k's tet node i is union node node_map[k][i]; nodes in metres.
  TetMesh union_tets;
  std::vector<std::vector<int>> node_map;
  std::vector<int> union_fixed;
  Eigen::SparseMatrix<double> K;  // [N/m], for shear modulus kG
};
using TwoCubes = CubeRow;

/// Builds the union of the zones' tetrahedra in the object frame: every zone's nodes
/// placed by its pose, zone k's surface vertices merged into those of earlier zones they
/// coincide with; its stiffness and support.
inline void merge_union(CubeRow& t) {
  const int count = static_cast<int>(t.zones.size());
  int next = 0;
  t.node_map.resize(count);
  for (int k = 0; k < count; ++k) {
    t.node_map[k].assign(t.setup[k].tets.nodes.cols(), -1);
    for (int j = 0; j < k; ++j) {
      VertexMatch all;
      try {
        all = match_coincident_vertices(zone_surface_m(t.zones[j]), zone_surface_m(t.zones[k]), 1e-9);
      } catch (const std::invalid_argument&) {
        continue;  // zones j and k do not touch
      }
      for (size_t i = 0; i < all.vertices_a.size(); ++i) t.node_map[k][all.vertices_b[i]] = t.node_map[j][all.vertices_a[i]];
    }
    for (int& id : t.node_map[k])
      if (id < 0) id = next++;
  }
  t.union_tets.nodes.resize(3, next);
  Eigen::Index tets = 0;
  for (const FemSetup& s : t.setup) tets += s.tets.tets.cols();
  t.union_tets.tets.resize(4, tets);
  for (int k = 0, col = 0; k < count; ++k) {
    const FemSetup& s = t.setup[k];
    for (int i = 0; i < s.tets.nodes.cols(); ++i)
      t.union_tets.nodes.col(t.node_map[k][i]) = t.zones[k].pose * (s.tets.nodes.col(i) * s.length_scale_m);
    for (int e = 0; e < s.tets.tets.cols(); ++e, ++col)
      for (int a = 0; a < 4; ++a) t.union_tets.tets(a, col) = t.node_map[k][s.tets.tets(a, e)];
    for (int v : t.zones[k].model->fixed) t.union_fixed.push_back(t.node_map[k][v]);
  }
  std::sort(t.union_fixed.begin(), t.union_fixed.end());
  t.union_fixed.erase(std::unique(t.union_fixed.begin(), t.union_fixed.end()), t.union_fixed.end());
  t.K = assemble_stiffness(t.union_tets, kG, kNu);
}

inline const CubeRow& cube_row(int cells, int count) {
  static std::map<std::pair<int, int>, CubeRow> cache;
  const auto key = std::make_pair(cells, count);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  CubeRow t;
  FemOptions opt;
  opt.element = ElementOrder::Linear;  // the references assemble the union of the zones' linear tets
  opt.precision = GFPrecision::Float64;
  t.setup.resize(count);
  for (int k = 0; k < count; ++k) {
    const TriangleMesh surface = cube_at(k * kSide, cells);
    auto model = std::make_shared<GFModel>(
        precompute_fem(surface, bottom_vertices(surface), kNu, opt, nullptr, &t.setup[k]));
    t.zones.push_back(Zone{model, kG, Eigen::Isometry3d::Identity(), "cube " + std::to_string(k)});
  }
  for (int k = 0; k + 1 < count; ++k) t.seams.push_back(find_seam(t.zones, k, k + 1, 1e-9));
  merge_union(t);
  return cache.emplace(key, std::move(t)).first->second;
}

/// Two copies of one cube model: zone 0 in place, zone 1 turned 90 degrees about z and
/// moved beside it (its face y = 0 on the seam), so the two zones' frames differ.
inline const CubeRow& turned_pair(int cells) {
  static std::map<int, CubeRow> cache;
  auto it = cache.find(cells);
  if (it != cache.end()) return it->second;
  CubeRow t;
  FemOptions opt;
  opt.element = ElementOrder::Linear;  // the references assemble the union of the zones' linear tets
  opt.precision = GFPrecision::Float64;
  t.setup.resize(2);
  const TriangleMesh surface = cube_at(0, cells);
  auto model = std::make_shared<GFModel>(precompute_fem(surface, bottom_vertices(surface), kNu, opt, nullptr, &t.setup[0]));
  t.setup[1] = t.setup[0];
  Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
  turn.linear() = Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();  // (x, y) -> (y, -x)
  turn.translation() << kSide, kSide, 0;
  t.zones = {Zone{model, kG, Eigen::Isometry3d::Identity(), "in place"}, Zone{model, kG, turn, "turned"}};
  t.seams.push_back(find_seam(t.zones, 0, 1, 1e-9));
  merge_union(t);
  return cache.emplace(cells, std::move(t)).first->second;
}

inline const CubeRow& two_cubes(int cells) { return cube_row(cells, 2); }

}  // namespace deformable_gf::test
