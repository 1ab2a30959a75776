#include "deformable_gf/measured/point_mapping.h"

#include <stdexcept>

namespace deformable_gf {

std::vector<ObservedDisplacement> map_points_to_vertices(const SurfaceRayCaster& caster,
                                                         const Eigen::Matrix3Xd& points_m,
                                                         const PointMappingOptions& options) {
  if (!(options.max_distance_m > 0) || !(options.min_weight > 0))
    throw std::invalid_argument("point mapping: max distance and min weight must be positive");
  const TriangleMesh& mesh = caster.mesh_m();
  const int n = mesh.num_vertices();
  Eigen::VectorXd weight = Eigen::VectorXd::Zero(n);
  Eigen::Matrix3Xd sum = Eigen::Matrix3Xd::Zero(3, n);
  for (Eigen::Index k = 0; k < points_m.cols(); ++k) {
    const Eigen::Vector3d q = points_m.col(k);
    const auto sp = caster.closest_point(q, options.max_distance_m);
    if (!sp) continue;
    Eigen::Vector3d rest = Eigen::Vector3d::Zero();
    for (int c = 0; c < 3; ++c) rest += sp->bary(c) * mesh.vertices.col(mesh.faces(c, sp->triangle));
    const Eigen::Vector3d d = q - rest;
    for (int c = 0; c < 3; ++c) {
      const int v = mesh.faces(c, sp->triangle);
      weight(v) += sp->bary(c);
      sum.col(v) += sp->bary(c) * d;
    }
  }
  std::vector<ObservedDisplacement> out;
  for (int v = 0; v < n; ++v)
    if (weight(v) >= options.min_weight) out.push_back({v, sum.col(v) / weight(v)});
  return out;
}

}  // namespace deformable_gf
