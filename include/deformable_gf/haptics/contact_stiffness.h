// The capacitance matrix as a local buffer model of contact (thesis 4.1).
//
// With only displacement constraints u_S on the free vertices S, the contact
// tractions are p_S = -C^-1 u_S (eq. 4.10) with C = -Xi_SS, and the force the
// contact exerts on the object is
//   f = a_S^T p_S = (-a_S^T C^-1) u_S = K_S u_S,   a_S = (a_S1, ..., a_Ss)^T (x) I_3
// (eq. 4.11-4.12). K_S (3 x 3s) is the effective stiffness of the contact zone, so a
// haptic loop can render f from u_S without touching the global deformation.
// For d disjoint patches S_1..S_d, the blocks P_SiSj of P = C^-1 (eq. 4.14-4.16)
// give the force on patch i due to the displacement of patch j:
//   K_ij = -a_Si^T P_SiSj   (3 x 3|S_j|),  f_i = sum_j K_ij u_Sj.
//
// Units: SI at this interface. Inputs: a model (nondimensional, length scale L) and
// the shear modulus G [Pa]; stiffnesses in N/m (K = G L K^, since f = G L^2 f^ and
// u = L u^). Columns of u_S are stacked (x, y, z) per vertex in the order given.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "deformable_gf/model/gf_model.h"

namespace deformable_gf {

/// K_S = -a_S^T C^-1 [N/m], 3 x 3|S| (eq. 4.11). Throws std::invalid_argument for a
/// non-positive or non-finite G, an empty S, or a vertex of S out of range, fixed by the
/// support or repeated; SingularCapacitanceError if Xi_SS is numerically singular.
Eigen::MatrixXd contact_stiffness(const GFModel& model, double shear_modulus_pa, const std::vector<int>& S);

/// Blocks K_ij = -a_Si^T P_SiSj [N/m], blocks[i][j] is 3 x 3|S_j| (eq. 4.14-4.16), from
/// one inverse of the capacitance matrix of the union of the patches. Throws as
/// contact_stiffness, and for an empty patch or a vertex in two patches.
std::vector<std::vector<Eigen::MatrixXd>> patch_stiffness_blocks(const GFModel& model, double shear_modulus_pa,
                                                                 const std::vector<std::vector<int>>& patches);

/// The 3d x 3d matrix whose 3x3 block (i, j) is the force on patch i per unit rigid
/// translation of every vertex of patch j [N/m]: K_ij (1_{|S_j|} (x) I_3). This is what
/// d haptic devices, each driving one patch, feel in each other (4.1.3).
Eigen::MatrixXd patch_translation_stiffness(const GFModel& model, double shear_modulus_pa,
                                            const std::vector<std::vector<int>>& patches);

}  // namespace deformable_gf
