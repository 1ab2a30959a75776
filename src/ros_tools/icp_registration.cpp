#include "icp_registration.h"

#include <open3d/geometry/PointCloud.h>
#include <open3d/geometry/TriangleMesh.h>
#include <open3d/pipelines/registration/Registration.h>
#include <open3d/pipelines/registration/TransformationEstimation.h>

#include <stdexcept>

namespace deformable_gf {

IcpResult register_on_mesh(const Eigen::Matrix3Xd& cloud_world, const TriangleMesh& mesh_m,
                           const Eigen::Isometry3d& initial, double max_distance_m) {
  namespace reg = open3d::pipelines::registration;
  if (cloud_world.cols() == 0) throw std::invalid_argument("ICP: the cloud is empty");
  if (!(max_distance_m > 0)) throw std::invalid_argument("ICP: the correspondence distance must be positive");
  std::vector<Eigen::Vector3d> v(mesh_m.num_vertices());
  std::vector<Eigen::Vector3i> f(mesh_m.num_faces());
  for (int i = 0; i < mesh_m.num_vertices(); ++i) v[i] = mesh_m.vertices.col(i);
  for (int i = 0; i < mesh_m.num_faces(); ++i) f[i] = mesh_m.faces.col(i);
  open3d::geometry::TriangleMesh mesh(v, f);
  mesh.ComputeTriangleNormals();
  // About 20 samples per face: correspondences land on the faces, not only at vertices.
  const auto target = mesh.SamplePointsUniformly(20 * static_cast<size_t>(mesh_m.num_faces()), true);
  std::vector<Eigen::Vector3d> pts(cloud_world.cols());
  for (Eigen::Index i = 0; i < cloud_world.cols(); ++i) pts[i] = cloud_world.col(i);
  const open3d::geometry::PointCloud source(pts);
  // ICP moves the cloud into the object frame: T = (object in world)^-1.
  const reg::RegistrationResult r =
      reg::RegistrationICP(source, *target, max_distance_m, initial.inverse().matrix(),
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
