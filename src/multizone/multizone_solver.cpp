#include "deformable_gf/multizone/multizone_solver.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "deformable_gf/capacitance/principal_inverse.h"
#include "deformable_gf/multizone/zone_response.h"
#include "multizone_checks.h"

namespace deformable_gf {

using namespace multizone_detail;

MultizoneSolver::MultizoneSolver(std::vector<Zone> zones, std::vector<Seam> seams, const MultizoneOptions& options)
    : zones_(std::move(zones)), seams_(std::move(seams)) {
  if (zones_.empty()) refuse("no zones");
  if (!(std::isfinite(options.seam_tolerance_m) && options.seam_tolerance_m >= 0))
    refuse("seam tolerance must be finite and non-negative");
  const int nz = static_cast<int>(zones_.size());
  bool single = false;
  double sigma_sum = 0;
  int elastic = 0;
  for (int k = 0; k < nz; ++k) {
    check_zone(zones_[k], k);
    reference_.push_back(zones_[k].pose);
    if (is_rigid(zones_[k])) continue;
    const GFModel& m = *zones_[k].model;
    single = single || m.xi_pp.precision() == GFPrecision::Float32 ||
             (m.has_fixed_columns() && m.xi_uu.precision() == GFPrecision::Float32);
    // A nodal stiffness ~ G h, h = L sqrt(mean nodal area): scales held-seam unknowns.
    sigma_sum += zones_[k].shear_modulus_pa * m.length_scale_m * std::sqrt(m.areas.mean());
    ++elastic;
  }
  if (elastic == 0) refuse("every zone is rigid: nothing elastic to solve");
  sigma_ = sigma_sum / elastic;
  // Singularity threshold of the stored GFs' precision, as for the capacitance inverse.
  min_rcond_ = PrincipalInverse::min_rcond_for(single ? std::ldexp(1.0, -24) : std::ldexp(1.0, -53));

  seam_inc_.assign(nz, {});
  known_.assign(nz, {});
  on_seam_.resize(nz);
  for (int k = 0; k < nz; ++k) on_seam_[k].assign(zone_points(zones_[k]), 0);
  // Every zone vertex as one node of a union-find over the traction seam pairs; every
  // zone as one node of a union-find over the seams between elastic zones (its group).
  std::vector<int> node_id(nz + 1, 0);
  for (int k = 0; k < nz; ++k) node_id[k + 1] = node_id[k] + zone_points(zones_[k]);
  std::vector<int> bonded(node_id[nz]), group(nz);
  for (int i = 0; i < node_id[nz]; ++i) bonded[i] = i;
  for (int k = 0; k < nz; ++k) group[k] = k;
  seam_unknown_.assign(seams_.size(), -1);
  for (size_t s = 0; s < seams_.size(); ++s) {
    check_seam(static_cast<int>(s), bonded, node_id, options);
    if (seam_unknown_[s] < 0) continue;
    const int ga = find_root(group, seams_[s].zone_a), gb = find_root(group, seams_[s].zone_b);
    group[std::max(ga, gb)] = std::min(ga, gb);  // the root is the group's lowest zone index
  }
  n_seam_ *= 3;
  // A chain: seams sharing a zone are neighbours in seam order (eq. 5.17-5.22).
  std::vector<size_t> with_unknowns;
  for (size_t s = 0; s < seams_.size(); ++s)
    if (seam_unknown_[s] >= 0) with_unknowns.push_back(s), seam_blocks_.push_back(3 * seams_[s].vertices_a.size());
  chain_ = true;
  for (size_t i = 0; i < with_unknowns.size(); ++i)
    for (size_t j = i + 2; j < with_unknowns.size(); ++j) {
      const Seam &p = seams_[with_unknowns[i]], &q = seams_[with_unknowns[j]];
      chain_ = chain_ && p.zone_a != q.zone_a && p.zone_a != q.zone_b && p.zone_b != q.zone_a && p.zone_b != q.zone_b;
    }
  chain_ = chain_ && with_unknowns.size() > 1;
  root_.resize(nz);
  for (int k = 0; k < nz; ++k) root_[k] = is_rigid(zones_[k]) ? -1 : find_root(group, k);
  set_frames();
  // The condensed interface system (5.8, 5.17-5.22): one row per seam unknown.
  factor_seams(seam_lu_, seam_rcond_);
  set_constraints(std::vector<std::vector<int>>(nz));
}

// A(3 r + i, 3 c + j) = sum_k sign_r sign_c M^k(vertex_r, vertex_c) over the zones both act on,
// M^k the zone's response block in its group's root frame (zone_block).
Eigen::MatrixXd MultizoneSolver::assemble(const std::vector<std::vector<Incidence>>& rows,
                                          const std::vector<std::vector<Incidence>>& cols, Eigen::Index nr,
                                          Eigen::Index nc) const {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3 * nr, 3 * nc);
  for (size_t k = 0; k < zones_.size(); ++k) {
    if (rows[k].empty() || cols[k].empty()) continue;
    std::vector<ZoneInput> rv, cv;
    for (const Incidence& r : rows[k]) rv.push_back({r.vertex, r.displacement});
    for (const Incidence& c : cols[k]) cv.push_back({c.vertex, c.displacement});
    const Eigen::MatrixXd C = zone_block(asm_zones_[k], rv, cv, sigma_);
    for (size_t i = 0; i < rows[k].size(); ++i)
      for (size_t j = 0; j < cols[k].size(); ++j)
        A.block<3, 3>(3 * rows[k][i].unknown, 3 * cols[k][j].unknown) +=
            rows[k][i].sign * cols[k][j].sign * C.block<3, 3>(3 * i, 3 * j);
  }
  return A;
}

void MultizoneSolver::set_constraints(const std::vector<std::vector<int>>& constrained) {
  if (constrained.size() != zones_.size())
    refuse(std::to_string(constrained.size()) + " constraint lists for " + std::to_string(zones_.size()) + " zones");
  std::vector<std::vector<Incidence>> inc(zones_.size());
  Eigen::Index n = 0;
  for (size_t k = 0; k < zones_.size(); ++k) {
    const std::string who = zone_label(zones_[k], static_cast<int>(k)) + " constraints";
    if (is_rigid(zones_[k])) {
      if (!constrained[k].empty()) refuse(who + ": a rigid zone takes no constraints (it moves with its pose)");
      continue;
    }
    const GFModel& m = *zones_[k].model;
    std::vector<char> seen(m.num_vertices(), 0);
    for (int v : constrained[k]) {
      check_loadable(m, v, who);
      if (seen[v]++) refuse(who + ": vertex " + std::to_string(v) + " is listed twice");
      if (on_seam_[k][v]) refuse(who + ": vertex " + std::to_string(v) + " is a seam vertex");
      inc[k].push_back({v, +1.0, n++});
    }
  }
  // Rows of the constrained vertices; the seam rows are condensed out by A_ss^-1.
  const Eigen::MatrixXd A_cc = assemble(inc, inc, n, n);
  Eigen::MatrixXd A_cs = assemble(inc, seam_inc_, n, n_seam_ / 3);
  Eigen::MatrixXd Y = Eigen::MatrixXd::Zero(n_seam_, 3 * n);
  // A_sc = A_cs^T only for reciprocal zones; assemble it for the general (BEM) case.
  if (n_seam_ > 0 && n > 0) Y = seam_lu_.solve(assemble(seam_inc_, inc, n_seam_ / 3, n));
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  if (n > 0) {
    lu.compute(A_cc - A_cs * Y);
    const double rc = lu.rcond();
    if (!(rc >= min_rcond_))
      throw std::runtime_error("MultizoneSolver: the constrained system is numerically singular (rcond " +
                               std::to_string(rc) + ")");
  }
  constrained_ = constrained;
  contact_inc_ = std::move(inc);
  n_contact_ = 3 * n;
  A_cs_ = std::move(A_cs);
  Y_ = std::move(Y);
  schur_lu_ = std::move(lu);
}

MultizoneSolution MultizoneSolver::solve(const std::vector<ZoneLoad>& loads_in) const {
  const size_t nz = zones_.size();
  std::vector<ZoneLoad> loads = loads_in;
  if (loads.empty()) loads.resize(nz);
  if (loads.size() != nz) refuse(std::to_string(loads.size()) + " zone loads for " + std::to_string(nz) + " zones");
  // External nodal forces f = a p L^2 (eq. 2.5), the known support motions of held seams
  // (the gaps of eq. 5.15, 5.21-5.22), and what both cause at every vertex an unknown
  // acts on (eq. 5.5), in the assembly frame: force rows times sigma, motions times sigma.
  std::vector<Eigen::Matrix3Xd> ext(nz);
  Eigen::VectorXd r_c = Eigen::VectorXd::Zero(n_contact_), r_s = Eigen::VectorXd::Zero(n_seam_);
  for (size_t k = 0; k < nz; ++k) {
    const Zone& z = zones_[k];
    const ZoneLoad& ld = loads[k];
    const std::string who = zone_label(z, static_cast<int>(k));
    if (is_rigid(z)) {
      if (ld.prescribed.cols() || ld.tractions.cols() || !ld.traction_ids.empty())
        refuse(who + " is rigid: it takes no loads (it moves with its pose)");
      continue;
    }
    const GFModel& m = *z.model;
    if (ld.prescribed.cols() != 0 || !constrained_[k].empty())
      check_matrix(ld.prescribed, static_cast<Eigen::Index>(constrained_[k].size()), who + " prescribed displacements");
    if (ld.tractions.cols() != 0 || !ld.traction_ids.empty())
      check_matrix(ld.tractions, static_cast<Eigen::Index>(ld.traction_ids.size()), who + " tractions");
    std::vector<char> seen(m.num_vertices(), 0);
    for (int v : constrained_[k]) seen[v] = 2;
    ext[k].resize(3, ld.traction_ids.size());
    for (size_t i = 0; i < ld.traction_ids.size(); ++i) {
      const int v = ld.traction_ids[i];
      check_loadable(m, v, who + " tractions");
      if (seen[v] == 2) refuse(who + " tractions: vertex " + std::to_string(v) + " is constrained");
      if (seen[v]++) refuse(who + " tractions: vertex " + std::to_string(v) + " is listed twice");
      const double L = m.length_scale_m;
      ext[k].col(i) = m.areas(v) * L * L * ld.tractions.col(i);
    }
    const Eigen::Matrix3d Q = to_root(static_cast<int>(k));
    for (size_t i = 0; i < contact_inc_[k].size(); ++i)
      r_c.segment<3>(3 * contact_inc_[k][i].unknown) = sigma_ * Q * ld.prescribed.col(i);
    std::vector<ZoneInput> in, rows;
    std::vector<Eigen::Vector3d> val;
    for (size_t i = 0; i < ld.traction_ids.size(); ++i) in.push_back({ld.traction_ids[i], false}), val.push_back(Q * ext[k].col(i));
    for (const KnownMotion& km : known_[k])
      in.push_back({km.vertex, true}), val.push_back(sigma_ * km.gap_sign * (Q * gap(km.seam, km.pair)));
    if (in.empty()) continue;
    for (const auto* inc : {&contact_inc_[k], &seam_inc_[k]})
      for (const Incidence& e : *inc) rows.push_back({e.vertex, e.displacement});
    if (rows.empty()) continue;
    Eigen::VectorXd x(3 * val.size());
    for (size_t i = 0; i < val.size(); ++i) x.segment<3>(3 * i) = val[i];
    const Eigen::VectorXd resp = zone_block(asm_zones_[k], rows, in, sigma_) * x;
    size_t row = 0;
    for (const Incidence& e : contact_inc_[k]) r_c.segment<3>(3 * e.unknown) -= e.sign * resp.segment<3>(3 * row++);
    for (const Incidence& e : seam_inc_[k]) r_s.segment<3>(3 * e.unknown) -= e.sign * resp.segment<3>(3 * row++);
  }
  // Continuity of positions at a traction pair: u_b - u_a = -g (eq. 5.13 in force form).
  for (size_t s = 0; s < seams_.size(); ++s)
    if (seams_[s].kind == SeamKind::Traction)
      for (size_t j = 0; j < seams_[s].vertices_a.size(); ++j)
        r_s.segment<3>(3 * (seam_unknown_[s] + j)) -= sigma_ * to_root(seams_[s].zone_a) * gap(s, j);
  // Block elimination with the seam factor: S f_c = r_c - A_cs A_ss^-1 r_s, then
  // A_ss f_s = r_s - A_sc f_c (A_sc f_c recovered as A_ss Y f_c).
  Eigen::VectorXd z_s = n_seam_ > 0 ? Eigen::VectorXd(seam_lu_.solve(r_s)) : Eigen::VectorXd();
  Eigen::VectorXd f_c = Eigen::VectorXd::Zero(n_contact_);
  if (n_contact_ > 0) f_c = schur_lu_.solve(n_seam_ > 0 ? Eigen::VectorXd(r_c - A_cs_ * z_s) : r_c);
  const Eigen::VectorXd x_s = n_seam_ > 0 ? Eigen::VectorXd(z_s - Y_ * f_c) : Eigen::VectorXd();
  return respond(loads, ext, f_c, x_s);
}

}  // namespace deformable_gf
