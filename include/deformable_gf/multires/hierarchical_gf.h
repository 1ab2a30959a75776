// Hierarchical Green's functions (thesis 3.5) and models whose GF columns are
// hierarchical, for the hierarchical CMA (3.6.1).
//
// The hierarchical GF of vertex k on constraint level l is the RBVP response to the
// boundary values phi[l,k](x_j) I3 at the free vertices j of its support (3.83-3.84):
// the traction field shaped like the level-l hat of k. By the refinement relation
//   Xi_l = Xi_{l+1} H_l^T = Xi phi_l                                  (3.78-3.79)
// it is a sparse combination of the point GFs. Values of phi at fixed vertices are
// dropped: there the RBVP prescribes zero displacement, not a traction (the domain
// restriction of 3.1.5 with Lambda_u and Lambda_p as the two domains).
//
// A constraint [l,k] (3.88) prescribes the displacement of the node x_k itself and takes
// the traction lambda_k phi[l,k]: its capacitance entries are C_ij = -Xi_{k_i,[l_j,k_j]}
// (3.89), so a model whose column of k is Xi_[l_k,k] (hierarchical_model) runs through the
// ordinary CapacitanceSolver: the same updating, caching, mixed (normal-only) conditions
// and contact stiffness, with LU since these capacitances are not symmetric.
#pragma once

#include <Eigen/Sparse>
#include <vector>

#include "deformable_gf/model/gf_model.h"
#include "deformable_gf/multires/hierarchical_basis.h"

namespace deformable_gf {

/// phi_l restricted to the RBVP: rows are positions in model.free, column c belongs to the
/// free vertex `vertices[c]` of level <= l (ascending ids).
struct FreeLevelBasis {
  int level = 0;
  std::vector<int> vertices;
  Eigen::SparseMatrix<double> phi;  ///< |free| x |vertices|
  Eigen::VectorXd areas;            ///< hierarchical areas sum_j a_j phi[l,k](x_j), one per vertex
};

/// Throws std::invalid_argument if the basis does not have one vertex per model vertex or
/// `level` is outside 0..L ("above the model's finest level").
FreeLevelBasis free_level_basis(const GFModel& model, const HierarchicalBasis& basis, int level);

/// Hierarchical GFs by the refinement relation (3.79): G * (phi (x) I3), i.e. column
/// 3c + d = sum_j phi(j, c) G(:, 3j + d), for a block GF matrix G with one 3-column block
/// per free vertex (Xi_pp or Xi_up). Result: G.rows() x 3|vertices|, in double.
/// A hierarchical GF that needs a fine column the model lacks (contactable subset) is
/// refused with std::invalid_argument.
Eigen::MatrixXd hierarchical_gf(const GFMatrix& G, const GFModel& model, const FreeLevelBasis& b);

/// The model whose GF column of vertex v is Xi_[column_level[v], v] (hierarchical, 3.75),
/// or none for -1; column_level[v] == L gives the point GF. Needs a dense fine model (every
/// column present in its support). Areas become hierarchical areas (see GFModel::column_level).
/// Throws std::invalid_argument for a wrong size, a level above the finest or below the
/// vertex's own level, a fixed vertex with a level, or a fine model that is itself hierarchical.
GFModel hierarchical_model(const GFModel& fine, const HierarchicalBasis& basis, const std::vector<int>& column_level);

/// Every free vertex of level <= `level` constrained on `level` (uniform constraint level).
GFModel level_model(const GFModel& fine, const HierarchicalBasis& basis, int level);

/// The uniform column_level vector of level_model.
std::vector<int> uniform_column_level(const GFModel& fine, const HierarchicalBasis& basis, int level);

}  // namespace deformable_gf
