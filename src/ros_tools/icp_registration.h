// Registering an object's rest pose once from a depth cloud: point-to-plane ICP of the
// cloud (world frame) on the rest mesh, through Open3D.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "deformable_gf/mesh/triangle_mesh.h"

namespace deformable_gf {

struct IcpResult {
  Eigen::Isometry3d object_in_world = Eigen::Isometry3d::Identity();
  double fitness = 0;       ///< fraction of the cloud's points with a correspondence
  double inlier_rms_m = 0;  ///< RMS distance of those to their nearest mesh sample (Open3D's inlier_rmse)
};

/// Aligns `cloud_world` to `mesh_m` (object frame, metres), starting from `initial`
/// (object in world), with correspondences within `max_distance_m`. The target is the
/// mesh sampled on a fixed barycentric grid of each face, with the face normals.
/// Throws std::invalid_argument for an empty cloud, a non-positive distance, or when no
/// point finds a correspondence.
IcpResult register_on_mesh(const Eigen::Matrix3Xd& cloud_world, const TriangleMesh& mesh_m,
                           const Eigen::Isometry3d& initial, double max_distance_m);

}  // namespace deformable_gf
