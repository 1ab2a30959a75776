#include "deformable_gf/haptics/pressure_mask.h"

#include <stdexcept>
#include <string>

#include "deformable_gf/haptics/input_checks.h"

namespace deformable_gf {

PressureMask spherical_pressure_mask(const GFModel& m, const Eigen::Vector3d& center_m, double radius_m) {
  const char* what = "spherical_pressure_mask";
  if (!center_m.allFinite()) throw std::invalid_argument("spherical_pressure_mask: center is not finite");
  haptics_checks::positive(radius_m, what, "radius [m]");
  const double L = m.length_scale_m;
  const Eigen::Vector3d c = center_m / L;
  const double r = radius_m / L;
  PressureMask mask;
  std::vector<double> phi;
  double a_phi = 0;  // a^T phi in m^2
  for (int v : m.free) {  // the support gets no traction (eq. 4.22)
    const double dist = (m.mesh.vertices.col(v) - c).norm();
    if (dist >= r) continue;
    mask.vertices.push_back(v);
    phi.push_back(1.0 - dist / r);
    a_phi += m.areas(v) * L * L * phi.back();
  }
  if (mask.vertices.empty())
    throw std::invalid_argument("spherical_pressure_mask: no free vertex within radius " + std::to_string(radius_m) +
                                " m of the center");
  mask.density = Eigen::Map<const Eigen::VectorXd>(phi.data(), phi.size()) / a_phi;  // eq. 4.23
  return mask;
}

PressureMask vertex_pressure_mask(const GFModel& m, int vertex, double radius_m) {
  haptics_checks::free_vertex(m, vertex, "vertex_pressure_mask");
  haptics_checks::positive(radius_m, "vertex_pressure_mask", "radius [m]");
  return spherical_pressure_mask(m, m.mesh.vertices.col(vertex) * m.length_scale_m, radius_m);
}

PressureMask single_vertex_mask(const GFModel& m, int vertex) {
  haptics_checks::free_vertex(m, vertex, "single_vertex_mask");
  PressureMask mask;
  mask.vertices = {vertex};
  mask.density = Eigen::VectorXd::Constant(1, 1.0 / (m.areas(vertex) * m.length_scale_m * m.length_scale_m));
  return mask;
}

}  // namespace deformable_gf
