// Two cubes side by side, each precomputed by FEM on its own closed surface, bonded along
// the face they share; and the stiffness of their union, assembled from the two zones'
// own tetrahedra (the seam nodes merged), for exact comparisons.
#pragma once

#include <algorithm>
#include <cmath>
#include <map>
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

struct TwoCubes {
  std::vector<Zone> zones;  // 0: x in [0, s], 1: x in [s, 2s]; both held at z = 0
  FemSetup setup[2];
  Seam seam;                // found by find_seam
  // The union: zone k's tet node i is union node node_map[k][i]; nodes in metres.
  TetMesh union_tets;
  std::vector<int> node_map[2];
  std::vector<int> union_fixed;
  Eigen::SparseMatrix<double> K;  // [N/m], for shear modulus kG
};

inline const TwoCubes& two_cubes(int cells) {
  static std::map<int, TwoCubes> cache;
  auto it = cache.find(cells);
  if (it != cache.end()) return it->second;
  TwoCubes t;
  FemOptions opt;
  opt.precision = GFPrecision::Float64;
  for (int k = 0; k < 2; ++k) {
    const TriangleMesh surface = cube_at(k * kSide, cells);
    auto model = std::make_shared<GFModel>(
        precompute_fem(surface, bottom_vertices(surface), kNu, opt, nullptr, &t.setup[k]));
    t.zones.push_back(Zone{model, kG, Eigen::Isometry3d::Identity(), k ? "right" : "left"});
  }
  t.seam = find_seam(t.zones, 0, 1, 1e-9);
  // Merge zone 1's tet nodes into zone 0's at every coincident surface vertex (the seam,
  // including its held bottom edge).
  const VertexMatch all =
      match_coincident_vertices(zone_surface_m(t.zones[0]), zone_surface_m(t.zones[1]), 1e-9);
  const int n0 = static_cast<int>(t.setup[0].tets.nodes.cols()), n1 = static_cast<int>(t.setup[1].tets.nodes.cols());
  t.node_map[0].resize(n0);
  for (int i = 0; i < n0; ++i) t.node_map[0][i] = i;
  t.node_map[1].assign(n1, -1);
  for (size_t j = 0; j < all.vertices_a.size(); ++j) t.node_map[1][all.vertices_b[j]] = all.vertices_a[j];
  int next = n0;
  for (int i = 0; i < n1; ++i)
    if (t.node_map[1][i] < 0) t.node_map[1][i] = next++;
  t.union_tets.nodes.resize(3, next);
  t.union_tets.tets.resize(4, t.setup[0].tets.tets.cols() + t.setup[1].tets.tets.cols());
  for (int k = 0, col = 0; k < 2; ++k) {
    const FemSetup& s = t.setup[k];
    for (int i = 0; i < s.tets.nodes.cols(); ++i) t.union_tets.nodes.col(t.node_map[k][i]) = s.tets.nodes.col(i) * s.length_scale_m;
    for (int e = 0; e < s.tets.tets.cols(); ++e, ++col)
      for (int a = 0; a < 4; ++a) t.union_tets.tets(a, col) = t.node_map[k][s.tets.tets(a, e)];
    for (int v : t.zones[k].model->fixed) t.union_fixed.push_back(t.node_map[k][v]);
  }
  std::sort(t.union_fixed.begin(), t.union_fixed.end());
  t.union_fixed.erase(std::unique(t.union_fixed.begin(), t.union_fixed.end()), t.union_fixed.end());
  t.K = assemble_stiffness(t.union_tets, kG, kNu);
  return cache.emplace(cells, std::move(t)).first->second;
}

}  // namespace deformable_gf::test
