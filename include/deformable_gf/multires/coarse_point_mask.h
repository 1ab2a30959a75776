// Point-contact masks on a coarse constraint level (thesis 5.3): with hierarchical
// constraints the contact force of a point-like contact is distributed not by its
// barycentric coordinates in the fine triangle it lies on, but by its parametric
// barycentric coordinates within the triangular constraint patch of level l.
//
// The level-l hierarchical basis functions are linear over every finer triangle
// (3.71), so for a point with barycentric coordinates b in the fine triangle (v0, v1,
// v2) the parametric coordinate of level-l vertex k is
//   w_k = sum_i b_i phi[l,k](x_{v_i}),
// nonzero for the (at most) three corners of the level-l triangle containing the
// point, and summing to 1.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "deformable_gf/haptics/pressure_mask.h"
#include "deformable_gf/mesh/triangle_mesh.h"
#include "deformable_gf/multires/hierarchical_basis.h"

namespace deformable_gf {

struct CoarseBarycentric {
  std::vector<int> vertices;  ///< level-l vertices with a nonzero weight, ascending (1 to 3)
  Eigen::VectorXd weights;    ///< parametric barycentric coordinates; sum to 1
};

/// Throws std::invalid_argument for a triangle out of range, barycentric coordinates
/// that are negative, non-finite or do not sum to 1, a level above the finest, or a
/// basis that does not match the mesh.
CoarseBarycentric coarse_barycentric(const HierarchicalBasis& basis, const TriangleMesh& mesh, int triangle,
                                     const Eigen::Vector3d& barycentric, int level);

/// The pressure mask of the point force on the level-l hierarchical model `level_model`
/// (multires/hierarchical_gf.h): hierarchical tractions lambda_k = rho_k f with
/// rho_k = w_k / a~_k (a~_k the hierarchical area [m^2]), so that sum_k a~_k rho_k = 1 and
/// the force is exactly f (4.21). Weights at fixed vertices are dropped and the rest
/// renormalised; a point whose whole patch is fixed is refused.
PressureMask coarse_point_mask(const GFModel& level_model, const HierarchicalBasis& basis, int triangle,
                               const Eigen::Vector3d& barycentric, int level);

/// The coarse mask of a point force at each vertex of the mesh (one per vertex, for
/// SurfaceStiffnessModel): coarse_point_mask at the vertex as a corner of one of its
/// triangles, so that point contact renders on constraint level `level` as the thesis's
/// hierarchical point masks do (5.3). Empty at fixed vertices and at free vertices whose
/// whole level-l patch is held.
std::vector<PressureMask> coarse_vertex_masks(const GFModel& level_model, const HierarchicalBasis& basis, int level);

}  // namespace deformable_gf
