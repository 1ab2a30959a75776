// Vertex stiffnesses for point-like contact (thesis 4.2.2).
//
// A force f at free vertex i, spread by its pressure mask (p_j = rho^i_j f, eq. 4.27),
// displaces vertex i by u_i = (sum_{j in M_i} rho^i_j Xi_ij) f (eq. 4.28), so the
// masked vertex has the elastic stiffness K^E_i = (sum_j rho^i_j Xi_ij)^-1 (eq. 4.29),
// f = K_i u_i (4.25). Vertices held by the support get the rigid stiffness
// K^R = k_rigid I_3 (eq. 4.31-4.32), so that triangles touching the support still
// have a defined stiffness (4.2.3).
//
// Units: SI. Stiffness [N/m], compliance [m/N], force [N], displacement [m]; inputs a
// model and the shear modulus G [Pa].
#pragma once

#include <Eigen/Core>
#include <vector>

#include "deformable_gf/haptics/pressure_mask.h"
#include "deformable_gf/model/gf_model.h"

namespace deformable_gf {

/// sum_{j in M} rho_j Xi_ij [m/N]: displacement of free vertex i (a row: it needs no column of
/// its own) per unit force spread
/// by `mask` (eq. 4.28). Throws std::invalid_argument for a bad G, i out of range or
/// fixed, or a mask that is empty, has mismatched sizes, non-finite values or a fixed
/// or out-of-range vertex.
Eigen::Matrix3d mask_compliance(const GFModel& model, double shear_modulus_pa, int vertex, const PressureMask& mask);

/// K^E_i = (mask_compliance)^-1 [N/m] (eq. 4.29). Throws as mask_compliance, and
/// std::invalid_argument if the compliance is singular.
Eigen::Matrix3d elastic_vertex_stiffness(const GFModel& model, double shear_modulus_pa, int vertex,
                                         const PressureMask& mask);

/// K^R = k_rigid I_3 [N/m] (eq. 4.31). Throws std::invalid_argument unless k_rigid > 0 and finite.
Eigen::Matrix3d rigid_vertex_stiffness(double k_rigid);

/// vertex_pressure_mask(model, i, radius_m) for every free vertex i; empty masks at fixed vertices.
std::vector<PressureMask> vertex_pressure_masks(const GFModel& model, double radius_m);

/// K_i for every vertex (eq. 4.32): K^E_i with masks[i] at free vertices, K^R at fixed
/// ones and at free vertices with an empty mask (held through a coarse patch). `masks`
/// has one entry per vertex (as vertex_pressure_masks returns).
std::vector<Eigen::Matrix3d> vertex_stiffnesses(const GFModel& model, double shear_modulus_pa,
                                                const std::vector<PressureMask>& masks, double k_rigid);

/// Global displacements [m] (3 x n, fixed vertices zero) for the force f [N] spread by
/// `mask`: v = Lambda f = sum_j rho_j Xi_:j f (eq. 4.30). Throws as mask_compliance
/// (without the vertex) and for a non-finite force.
Eigen::Matrix3Xd mask_load_displacements(const GFModel& model, double shear_modulus_pa, const PressureMask& mask,
                                         const Eigen::Vector3d& force);

}  // namespace deformable_gf
