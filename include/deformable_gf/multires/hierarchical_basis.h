// Hierarchical (unlifted linear interpolating) basis functions on a mesh with
// subdivision connectivity (thesis 3.1.3, 3.4).
//
// The level-l hierarchical basis function phi[l,k] of vertex k (k < n_l) is the
// piecewise-linear hat of level l, refined to the finer levels by the interpolating
// filter h of (3.25): even vertices keep their value, an odd vertex of level j + 1
// takes the mean of its two parent-edge ends ("aunts", K_m = {v1, v2}, weights 1/2).
// The refinement relation (3.71) is then, in matrix form,
//   phi_l = H_l^T phi_{l+1},  H_l^T = refinement(l): n_{l+1} x n_l  (3.73-3.74)
// and basis(l) = H_{L-1}^T ... H_l^T (n_L x n_l) holds phi[l,k](x_j) for every finest
// vertex j: column k is unit at x_k (3.72) and the columns sum to one at every vertex.
#pragma once

#include <Eigen/Sparse>
#include <array>
#include <vector>

#include "deformable_gf/mesh/loop_subdivision.h"

namespace deformable_gf {

class HierarchicalBasis {
 public:
  /// From nested vertex ids: level l has the vertices [0, level_vertex_count[l]) and an
  /// odd vertex v of level l > 0 was inserted on parent_edge[v] (two vertices of level
  /// l - 1). Throws std::invalid_argument naming the problem (counts not increasing,
  /// wrong parent_edge size, a parent outside the coarser level).
  HierarchicalBasis(std::vector<int> level_vertex_count, std::vector<std::array<int, 2>> parent_edge);
  explicit HierarchicalBasis(const SubdivisionHierarchy& h);

  int levels() const { return static_cast<int>(counts_.size()) - 1; }  ///< L
  int vertex_count(int level) const;                                  ///< n_l
  const std::vector<int>& level_vertex_count() const { return counts_; }
  /// Level at which vertex v first appears.
  int vertex_level(int v) const;

  /// H_l^T (n_{l+1} x n_l), l in [0, L): the interpolation filter (3.25) of one level.
  const Eigen::SparseMatrix<double>& refinement(int level) const;
  /// phi_l (n_L x n_l), l in [0, L]: column k = phi[l,k] at the finest vertices (3.71);
  /// basis(L) is the identity. Throws std::invalid_argument for a level outside 0..L.
  const Eigen::SparseMatrix<double>& basis(int level) const;

 private:
  void check_level(int level, int max, const char* what) const;
  std::vector<int> counts_;
  std::vector<std::array<int, 2>> parent_;
  std::vector<Eigen::SparseMatrix<double>> refine_, basis_;
};

}  // namespace deformable_gf
