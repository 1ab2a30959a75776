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

Eigen::MatrixXd zone_block(const Zone& zone, const std::vector<ZoneInput>& rows, const std::vector<ZoneInput>& cols,
                           double sigma) {
  const GFModel& m = *zone.model;
  const double G = zone.shear_modulus_pa, L = m.length_scale_m;
  const Eigen::Matrix3d R = zone.pose.linear();
  Eigen::MatrixXd out(3 * rows.size(), 3 * cols.size());
  // One gather per (row kind, column kind): free rows/cols index `free`, fixed ones `fixed`.
  for (int rk = 0; rk < 2; ++rk)
    for (int ck = 0; ck < 2; ++ck) {
      std::vector<int> ri, ci, rpos, cpos;
      for (size_t i = 0; i < rows.size(); ++i)
        if (rows[i].displacement == (rk == 1))
          ri.push_back(static_cast<int>(i)), rpos.push_back((rk ? m.fixed_index() : m.free_index())[rows[i].vertex]);
      for (size_t j = 0; j < cols.size(); ++j)
        if (cols[j].displacement == (ck == 1))
          ci.push_back(static_cast<int>(j)), cpos.push_back((ck ? m.fixed_index() : m.free_index())[cols[j].vertex]);
      if (ri.empty() || ci.empty()) continue;
      const GFMatrix& X = rk ? (ck ? m.xi_uu : m.xi_up) : (ck ? m.xi_pu : m.xi_pp);
      const Eigen::MatrixXd B = X.gather(scalar_indices(rpos), scalar_indices(cpos));
      for (size_t j = 0; j < ci.size(); ++j) {
        const double aj = m.areas(cols[ci[j]].vertex);
        for (size_t i = 0; i < ri.size(); ++i) {
          const double ai = m.areas(rows[ri[i]].vertex);
          // (force, force): sigma / (a_j G L); (force, disp): 1; (disp, force): a_i / a_j;
          // (disp, disp): G L a_i / sigma.
          const double s = rk ? (ck ? G * L * ai / sigma : ai / aj) : (ck ? 1.0 : sigma / (aj * G * L));
          out.block<3, 3>(3 * ri[i], 3 * ci[j]) = s * (R * B.block<3, 3>(3 * i, 3 * j) * R.transpose());
        }
      }
    }
  return out;
}

void zone_response(const Zone& zone, const std::vector<int>& vertices, const Eigen::Matrix3Xd& forces,
                   Eigen::Matrix3Xd& displacements, Eigen::Matrix3Xd& support_forces,
                   const Eigen::Matrix3Xd* support_displacements) {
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
  // Support displacements in the zone frame, nondimensional (u / L), on the moved DOFs.
  std::vector<Eigen::Index> dcols;
  Eigen::VectorXd dl;
  if (support_displacements && !support_displacements->isZero(0)) {
    const Eigen::Matrix3Xd d = R.transpose() * *support_displacements / L;
    for (size_t u_i = 0; u_i < m.fixed.size(); ++u_i) displacements.col(m.fixed[u_i]) = support_displacements->col(u_i);
    for (Eigen::Index c = 0; c < d.size(); ++c)
      if (d.data()[c] != 0) dcols.push_back(c);
    dl.resize(dcols.size());
    for (size_t c = 0; c < dcols.size(); ++c) dl(c) = d.data()[dcols[c]];
  }
  if (cols.empty() && dcols.empty()) return;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(3 * m.free.size());
  if (!cols.empty()) u += m.xi_pp.multiply_columns(cols, pl);
  if (!dcols.empty()) u += m.xi_pu.multiply_columns(dcols, dl);
  for (size_t f = 0; f < m.free.size(); ++f) displacements.col(m.free[f]) = L * (R * u.segment<3>(3 * f));
  if (m.fixed.empty() || (m.xi_up.rows() == 0 && dcols.empty())) return;
  Eigen::VectorXd up = Eigen::VectorXd::Zero(3 * m.fixed.size());
  if (!cols.empty() && m.xi_up.rows() > 0) up += m.xi_up.multiply_columns(cols, pl);
  if (!dcols.empty()) up += m.xi_uu.multiply_columns(dcols, dl);
  for (size_t u_i = 0; u_i < m.fixed.size(); ++u_i)
    support_forces.col(u_i) = G * L * L * m.areas(m.fixed[u_i]) * (R * up.segment<3>(3 * u_i));
}

}  // namespace deformable_gf
