// One 3x3 block of a measured GF (thesis 6.2): the displacement u of one vertex per
// unit traction p at the pressed vertex, from repeated presses, u_m = B p_m + noise,
// by least squares over the presses (robustly: Huber-weighted IRLS, then rejection).
// Presses in three independent directions identify all of B (three GF columns);
// presses along fewer directions identify B only on the span of their loads, and B is
// zero on the rest (rank < 3).
#pragma once

#include <Eigen/Core>

namespace deformable_gf {

struct BlockFitOptions {
  bool robust = true;        ///< false: plain least squares (every press weight 1)
  double huber = 2.5;        ///< Huber threshold on |r| / sigma (about the 90% point of a 3-D Gaussian's |r|)
  double reject = 4.0;       ///< after IRLS, presses with |r| / sigma beyond this get weight 0
  int max_iterations = 50;   ///< IRLS iterations (stops earlier when the weights settle)
  double rank_tolerance = 1e-3;  ///< load directions with singular value below this fraction of the largest are not identified
};

struct BlockFit {
  Eigen::Matrix3d block = Eigen::Matrix3d::Zero();  ///< B
  int rank = 0;      ///< identified load directions (3: all three columns)
  int used = 0;      ///< presses with weight > 0
  int rejected = 0;  ///< presses given weight 0 by the rejection
  double sigma = -1; ///< residual standard deviation per component (weighted, dof-corrected); -1: no redundant press
  Eigen::Vector3d column_std_error = Eigen::Vector3d::Constant(-1);  ///< RMS standard error of B's column k; -1 unknown
  double residual_rms = 0;  ///< RMS of |u_m - B p_m| over the used presses
};

/// Fits B to loads P (3 x m, one press per column) and responses U (3 x m). Throws
/// std::invalid_argument for mismatched sizes or no press.
BlockFit fit_block(const Eigen::Matrix3Xd& loads, const Eigen::Matrix3Xd& responses, const BlockFitOptions& options);

/// The rank of a set of loads as fit_block counts it.
int load_rank(const Eigen::Matrix3Xd& loads, double rank_tolerance);

}  // namespace deformable_gf
