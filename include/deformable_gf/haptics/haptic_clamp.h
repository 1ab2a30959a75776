// Rendering with finite-stiffness haptic devices (thesis 4.2.4, eq. 4.35).
//
// A device can only render stiffnesses up to some k_max; stiffer spots are shown
// softer by scaling each vertex stiffness on its own,
//   K^H_j = alpha_j K^E_j,   alpha_j = min(1, |K^R| / |K^E_j|),   K^R = k_max I_3,
// rather than scaling the whole surface uniformly (which would make soft regions
// mushy). The thesis leaves the norm open; we use the spectral norm (largest singular
// value), so |K^H_j u| <= k_max |u| in every direction, hence every eigenvalue of the
// symmetric part is in [-k_max, k_max]. (With the Frobenius norm a nearly rank-one
// stiffness could still reach sqrt(3) k_max in one direction.) Barycentric
// interpolation (eq. 4.33) keeps the bound: |sum b_i K^H_i| <= sum b_i |K^H_i| <= k_max.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace deformable_gf {

/// Spectral norm |K|_2 [N/m].
double stiffness_norm(const Eigen::Matrix3d& K);

/// alpha = min(1, k_max / |K|_2) (eq. 4.35). Throws std::invalid_argument for
/// k_max <= 0 or non-finite, or a non-finite K.
double haptic_stiffness_scale(const Eigen::Matrix3d& K, double k_max);

/// K^H = alpha K (eq. 4.35); throws as haptic_stiffness_scale.
Eigen::Matrix3d clamp_stiffness(const Eigen::Matrix3d& K, double k_max);

/// clamp_stiffness for every entry; the message names the offending index.
std::vector<Eigen::Matrix3d> clamp_stiffnesses(const std::vector<Eigen::Matrix3d>& K, double k_max);

}  // namespace deformable_gf
