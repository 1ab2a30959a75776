#include "deformable_gf/multizone/zone.h"

namespace deformable_gf {

TriangleMesh zone_surface_m(const Zone& zone) {
  if (!zone.model) {
    TriangleMesh m;
    m.vertices = zone.pose * zone.rigid_points;
    return m;
  }
  TriangleMesh m = zone.model->mesh;
  m.vertices = zone.pose * (m.vertices * zone.model->length_scale_m);
  return m;
}

Eigen::Vector3d zone_point_m(const Zone& zone, int vertex) {
  if (!zone.model) return zone.pose * zone.rigid_points.col(vertex);
  return zone.pose * (zone.model->length_scale_m * zone.model->mesh.vertices.col(vertex));
}

std::string zone_label(const Zone& zone, int index) {
  return zone.name.empty() ? "zone " + std::to_string(index) : "zone '" + zone.name + "'";
}

}  // namespace deformable_gf
