#include "multizone_checks.h"

#include <cmath>

namespace deformable_gf::multizone_detail {

void check_pose(const Eigen::Isometry3d& pose, const std::string& who) {
  const Eigen::Matrix3d R = pose.linear();
  if (!pose.matrix().allFinite() || (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-9 ||
      R.determinant() < 0)
    refuse(who + ": pose is not a rigid transform (rotation and translation)");
}

void check_zone(const Zone& z, int k) {
  const std::string who = zone_label(z, k);
  check_pose(z.pose, who);
  if (z.model && z.rigid_points.cols() > 0)
    refuse(who + " has both a model and rigid points: a zone is elastic (model) or rigid (points)");
  if (is_rigid(z)) {
    if (!z.rigid_points.allFinite()) refuse(who + ": rigid points are not finite");
    return;
  }
  if (!z.model) refuse(who + " has no model");
  const std::string bad = z.model->validate();
  if (!bad.empty()) refuse(who + ": invalid model: " + bad);
  const GFModel& m = *z.model;
  if (m.xi_pp.rows() != static_cast<Eigen::Index>(3 * m.free.size()) ||
      m.xi_pp.cols() != static_cast<Eigen::Index>(3 * m.free.size()))
    refuse(who + " holds no dense GFs (a wavelet-only model): decompress it");
  if (!m.column_level.empty()) refuse(who + " has hierarchical GF columns; the seam needs point GFs");
  if (!(std::isfinite(z.shear_modulus_pa) && z.shear_modulus_pa > 0))
    refuse(who + ": shear modulus " + std::to_string(z.shear_modulus_pa) + " Pa is not positive and finite");
}

void check_loadable(const GFModel& m, int v, const std::string& who) {
  if (v < 0 || v >= m.num_vertices())
    refuse(who + ": vertex " + std::to_string(v) + " is out of range [0, " + std::to_string(m.num_vertices()) + ")");
  if (!m.is_free(v)) refuse(who + ": vertex " + std::to_string(v) + " is fixed by the zone's support");
  if (!m.has_column(v)) refuse(who + ": vertex " + std::to_string(v) + " has no GF column (outside the contactable subset)");
}

void check_matrix(const Eigen::Matrix3Xd& x, Eigen::Index cols, const std::string& what) {
  if (x.cols() != cols)
    refuse(what + " has " + std::to_string(x.cols()) + " columns, expected " + std::to_string(cols));
  if (!x.allFinite()) refuse(what + " is not finite");
}

}  // namespace deformable_gf::multizone_detail
