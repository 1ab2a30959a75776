#include "deformable_gf/multizone/zone_response.h"

namespace deformable_gf {

namespace {

std::vector<int> free_positions(const GFModel& m, const std::vector<int>& vertices) {
  std::vector<int> pos(vertices.size());
  for (size_t i = 0; i < vertices.size(); ++i) pos[i] = m.free_index()[vertices[i]];
  return pos;
}

}  // namespace

Eigen::MatrixXd zone_compliance(const Zone& zone, const std::vector<int>& rows, const std::vector<int>& cols) {
  const GFModel& m = *zone.model;
  Eigen::MatrixXd C = m.xi_pp.gather(scalar_indices(free_positions(m, rows)), scalar_indices(free_positions(m, cols)));
  const Eigen::Matrix3d R = zone.pose.linear();
  const double scale = 1.0 / (zone.shear_modulus_pa * m.length_scale_m);
  for (size_t j = 0; j < cols.size(); ++j) {
    // traction = force / (G L^2 a_j); u = L Xi p  ->  Xi / (a_j G L)
    const double s = scale / m.areas(cols[j]);
    for (size_t i = 0; i < rows.size(); ++i)
      C.block<3, 3>(3 * i, 3 * j) = s * (R * C.block<3, 3>(3 * i, 3 * j) * R.transpose());
  }
  return C;
}

void zone_response(const Zone& zone, const std::vector<int>& vertices, const Eigen::Matrix3Xd& forces,
                   Eigen::Matrix3Xd& displacements, Eigen::Matrix3Xd& support_forces) {
  const GFModel& m = *zone.model;
  const double G = zone.shear_modulus_pa, L = m.length_scale_m;
  const Eigen::Matrix3d R = zone.pose.linear();
  // Nondimensional tractions in the zone frame on the loaded free columns (repeats add).
  Eigen::VectorXd p = Eigen::VectorXd::Zero(3 * m.free.size());
  for (size_t i = 0; i < vertices.size(); ++i)
    p.segment<3>(3 * m.free_index()[vertices[i]]) += R.transpose() * forces.col(i) / (G * L * L * m.areas(vertices[i]));
  std::vector<int> loaded;
  for (size_t f = 0; f < m.free.size(); ++f)
    if (!p.segment<3>(3 * f).isZero(0)) loaded.push_back(static_cast<int>(f));
  const std::vector<Eigen::Index> cols = scalar_indices(loaded);
  Eigen::VectorXd pl(cols.size());
  for (size_t c = 0; c < cols.size(); ++c) pl(c) = p(cols[c]);

  displacements = Eigen::Matrix3Xd::Zero(3, m.num_vertices());
  support_forces = Eigen::Matrix3Xd::Zero(3, m.fixed.size());
  if (cols.empty()) return;
  const Eigen::VectorXd u = m.xi_pp.multiply_columns(cols, pl);
  for (size_t f = 0; f < m.free.size(); ++f) displacements.col(m.free[f]) = L * (R * u.segment<3>(3 * f));
  if (m.fixed.empty() || m.xi_up.rows() == 0) return;
  const Eigen::VectorXd up = m.xi_up.multiply_columns(cols, pl);
  for (size_t u_i = 0; u_i < m.fixed.size(); ++u_i)
    support_forces.col(u_i) = G * L * L * m.areas(m.fixed[u_i]) * (R * up.segment<3>(3 * u_i));
}

}  // namespace deformable_gf
