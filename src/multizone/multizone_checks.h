// Input checks shared by the multizone solver's files: every refusal names what was wrong.
#pragma once

#include <Eigen/Core>
#include <stdexcept>
#include <string>
#include <vector>

#include "deformable_gf/multizone/zone.h"

namespace deformable_gf::multizone_detail {

[[noreturn]] inline void refuse(const std::string& what) { throw std::invalid_argument("MultizoneSolver: " + what); }

inline std::string vec(const Eigen::Vector3d& x) {
  return "(" + std::to_string(x.x()) + ", " + std::to_string(x.y()) + ", " + std::to_string(x.z()) + ")";
}

/// A rigid transform: finite, orthonormal, right-handed.
void check_pose(const Eigen::Isometry3d& pose, const std::string& who);
/// An elastic zone's model, modulus and pose, or a rigid zone's points and pose.
void check_zone(const Zone& z, int k);
/// A vertex a load or a force unknown may act on: in range, free, with a GF column.
void check_loadable(const GFModel& m, int v, const std::string& who);
/// 3 x cols and finite.
void check_matrix(const Eigen::Matrix3Xd& x, Eigen::Index cols, const std::string& what);

/// Vertex v of zone z at its rest position [m] under `pose`.
inline Eigen::Vector3d zone_point(const Zone& z, const Eigen::Isometry3d& pose, int v) {
  return z.model ? Eigen::Vector3d(pose * (z.model->length_scale_m * z.model->mesh.vertices.col(v)))
                 : Eigen::Vector3d(pose * z.rigid_points.col(v));
}
inline int zone_points(const Zone& z) {
  return z.model ? z.model->num_vertices() : static_cast<int>(z.rigid_points.cols());
}

/// Union-find root with path halving.
inline int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace deformable_gf::multizone_detail
