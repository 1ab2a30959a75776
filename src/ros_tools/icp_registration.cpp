#include "icp_registration.h"

#include <open3d/geometry/PointCloud.h>
#include <open3d/pipelines/registration/Registration.h>
#include <open3d/pipelines/registration/TransformationEstimation.h>

#include <stdexcept>

namespace deformable_gf {

IcpResult register_on_mesh(const Eigen::Matrix3Xd& cloud_world, const TriangleMesh& mesh_m,
                           const Eigen::Isometry3d& initial, double max_distance_m) {
  namespace reg = open3d::pipelines::registration;
  if (cloud_world.cols() == 0) throw std::invalid_argument("ICP: the cloud is empty");
  if (!(max_distance_m > 0)) throw std::invalid_argument("ICP: the correspondence distance must be positive");
  // The target: points on every face at fixed barycentric coordinates (a triangular
  // grid of 15 per face, corners included), each with its face normal; deterministic,
  // unlike Open3D's random sampling, and dense enough that correspondences land on the
  // faces rather than only at vertices.
  open3d::geometry::PointCloud target;
  const int n = 4;
  for (int f = 0; f < mesh_m.num_faces(); ++f) {
    const Eigen::Vector3d a = mesh_m.vertices.col(mesh_m.faces(0, f)), b = mesh_m.vertices.col(mesh_m.faces(1, f)),
                          c = mesh_m.vertices.col(mesh_m.faces(2, f));
    const Eigen::Vector3d normal = (b - a).cross(c - a).normalized();
    if (!normal.allFinite()) continue;  // degenerate face
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        target.points_.push_back(a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n));
        target.normals_.push_back(normal);
      }
  }
  std::vector<Eigen::Vector3d> pts(cloud_world.cols());
  for (Eigen::Index i = 0; i < cloud_world.cols(); ++i) pts[i] = cloud_world.col(i);
  const open3d::geometry::PointCloud source(pts);
  // ICP moves the cloud into the object frame: T = (object in world)^-1.
  const reg::RegistrationResult r =
      reg::RegistrationICP(source, target, max_distance_m, initial.inverse().matrix(),
                           reg::TransformationEstimationPointToPlane(), reg::ICPConvergenceCriteria(1e-9, 1e-9, 100));
  if (r.fitness_ <= 0) throw std::invalid_argument("ICP: no cloud point lies within the correspondence distance of the mesh");
  IcpResult out;
  Eigen::Isometry3d T;
  T.matrix() = r.transformation_;
  out.object_in_world = T.inverse();
  out.fitness = r.fitness_;
  out.inlier_rms_m = r.inlier_rmse_;
  return out;
}

}  // namespace deformable_gf
