#include "deformable_gf/multizone/multizone_solver.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "deformable_gf/capacitance/principal_inverse.h"
#include "deformable_gf/multizone/zone_response.h"

namespace deformable_gf {

namespace {

[[noreturn]] void refuse(const std::string& what) { throw std::invalid_argument("MultizoneSolver: " + what); }

std::string vec(const Eigen::Vector3d& x) {
  return "(" + std::to_string(x.x()) + ", " + std::to_string(x.y()) + ", " + std::to_string(x.z()) + ")";
}

void check_zone(const Zone& z, int k) {
  const std::string who = zone_label(z, k);
  if (!z.model) refuse(who + " has no model");
  const std::string bad = z.model->validate();
  if (!bad.empty()) refuse(who + ": invalid model: " + bad);
  const GFModel& m = *z.model;
  if (m.xi_pp.rows() != static_cast<Eigen::Index>(3 * m.free.size()) ||
      m.xi_pp.cols() != static_cast<Eigen::Index>(3 * m.free.size()))
    refuse(who + " holds no dense GFs (a wavelet-only model): decompress it");
  if (!m.column_level.empty()) refuse(who + " has hierarchical GF columns; the seam needs point GFs");
  if (!(std::isfinite(z.shear_modulus_pa) && z.shear_modulus_pa > 0))
    refuse(who + ": shear modulus " + std::to_string(z.shear_modulus_pa) + " Pa is not positive and finite");
  const Eigen::Matrix3d R = z.pose.linear();
  if (!z.pose.matrix().allFinite() || (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-9 ||
      R.determinant() < 0)
    refuse(who + ": pose is not a rigid transform (rotation and translation)");
}

// A vertex a load or an unknown may act on: in range, free, with a GF column.
void check_loadable(const GFModel& m, int v, const std::string& who) {
  if (v < 0 || v >= m.num_vertices())
    refuse(who + ": vertex " + std::to_string(v) + " is out of range [0, " + std::to_string(m.num_vertices()) + ")");
  if (!m.is_free(v)) refuse(who + ": vertex " + std::to_string(v) + " is fixed by the zone's support");
  if (!m.has_column(v)) refuse(who + ": vertex " + std::to_string(v) + " has no GF column (outside the contactable subset)");
}

void check_matrix(const Eigen::Matrix3Xd& x, Eigen::Index cols, const std::string& what) {
  if (x.cols() != cols)
    refuse(what + " has " + std::to_string(x.cols()) + " columns, expected " + std::to_string(cols));
  if (!x.allFinite()) refuse(what + " is not finite");
}

struct DisjointSets {
  std::vector<int> parent;
  explicit DisjointSets(int n) : parent(n) {
    for (int i = 0; i < n; ++i) parent[i] = i;
  }
  int find(int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
};

}  // namespace

MultizoneSolver::MultizoneSolver(std::vector<Zone> zones, std::vector<Seam> seams, const MultizoneOptions& options)
    : zones_(std::move(zones)), seams_(std::move(seams)) {
  if (zones_.empty()) refuse("no zones");
  if (!(std::isfinite(options.seam_tolerance_m) && options.seam_tolerance_m >= 0))
    refuse("seam tolerance must be finite and non-negative");
  const int nz = static_cast<int>(zones_.size());
  bool single = false;
  for (int k = 0; k < nz; ++k) {
    check_zone(zones_[k], k);
    single = single || zones_[k].model->xi_pp.precision() == GFPrecision::Float32;
  }
  // Singularity threshold of the stored GFs' precision, as for the capacitance inverse.
  min_rcond_ = PrincipalInverse::min_rcond_for(single ? std::ldexp(1.0, -24) : std::ldexp(1.0, -53));

  seam_inc_.assign(nz, {});
  on_seam_.resize(nz);
  for (int k = 0; k < nz; ++k) on_seam_[k].assign(zones_[k].model->num_vertices(), 0);
  // Every zone vertex as one node of a union-find over the seam pairs.
  std::vector<int> node_id(nz + 1, 0);
  for (int k = 0; k < nz; ++k) node_id[k + 1] = node_id[k] + zones_[k].model->num_vertices();
  DisjointSets bonded(node_id[nz]);
  for (size_t s = 0; s < seams_.size(); ++s) {
    const Seam& sm = seams_[s];
    const std::string who = "seam " + std::to_string(s);
    if (sm.zone_a < 0 || sm.zone_a >= nz || sm.zone_b < 0 || sm.zone_b >= nz)
      refuse(who + ": zone index out of range [0, " + std::to_string(nz) + ")");
    if (sm.zone_a == sm.zone_b) refuse(who + " joins " + zone_label(zones_[sm.zone_a], sm.zone_a) + " to itself");
    if (sm.vertices_a.size() != sm.vertices_b.size())
      refuse(who + ": " + std::to_string(sm.vertices_a.size()) + " vertices on side a but " +
             std::to_string(sm.vertices_b.size()) + " on side b (the interface must conform)");
    if (sm.vertices_a.empty()) refuse(who + " has no vertices");
    const Zone& za = zones_[sm.zone_a];
    const Zone& zb = zones_[sm.zone_b];
    std::vector<char> seen_a(za.model->num_vertices(), 0), seen_b(zb.model->num_vertices(), 0);
    for (size_t j = 0; j < sm.vertices_a.size(); ++j) {
      const int va = sm.vertices_a[j], vb = sm.vertices_b[j];
      check_loadable(*za.model, va, who + " side a (" + zone_label(za, sm.zone_a) + ")");
      check_loadable(*zb.model, vb, who + " side b (" + zone_label(zb, sm.zone_b) + ")");
      if (seen_a[va]++) refuse(who + ": vertex " + std::to_string(va) + " of side a is listed twice");
      if (seen_b[vb]++) refuse(who + ": vertex " + std::to_string(vb) + " of side b is listed twice");
      const Eigen::Vector3d xa = za.pose * (za.model->length_scale_m * za.model->mesh.vertices.col(va));
      const Eigen::Vector3d xb = zb.pose * (zb.model->length_scale_m * zb.model->mesh.vertices.col(vb));
      if ((xa - xb).norm() > options.seam_tolerance_m)
        refuse(who + ": pair " + std::to_string(j) + " (vertex " + std::to_string(va) + " at " + vec(xa) +
               " and vertex " + std::to_string(vb) + " at " + vec(xb) + ") is " + std::to_string((xa - xb).norm()) +
               " m apart, more than the seam tolerance");
      // A pair joining two zone vertices already bonded through other pairs (the same pair
      // twice, or a vertex where three zones meet bonded around the loop) repeats a
      // continuity row: the seam system would be singular.
      const int ra = bonded.find(node_id[sm.zone_a] + va), rb = bonded.find(node_id[sm.zone_b] + vb);
      if (ra == rb)
        refuse(who + ": pair " + std::to_string(j) + " (vertex " + std::to_string(va) + " of " +
               zone_label(za, sm.zone_a) + ", vertex " + std::to_string(vb) + " of " + zone_label(zb, sm.zone_b) +
               ") is already bonded through other seam pairs; leave it out");
      bonded.parent[ra] = rb;
      // Newton's third law (5.7) on nodal forces: -f on zone a, +f on zone b.
      seam_inc_[sm.zone_a].push_back({va, -1.0, n_seam_ + static_cast<Eigen::Index>(j)});
      seam_inc_[sm.zone_b].push_back({vb, +1.0, n_seam_ + static_cast<Eigen::Index>(j)});
      on_seam_[sm.zone_a][va] = on_seam_[sm.zone_b][vb] = 1;
    }
    n_seam_ += static_cast<Eigen::Index>(sm.vertices_a.size());
  }
  // The condensed interface system (5.8): continuity rows over Newton-third-law unknowns.
  const Eigen::MatrixXd A_ss = assemble(seam_inc_, seam_inc_, n_seam_, n_seam_);
  if (n_seam_ > 0) {
    seam_lu_.compute(A_ss);
    seam_rcond_ = seam_lu_.rcond();
    if (!(seam_rcond_ >= min_rcond_))
      throw std::runtime_error("MultizoneSolver: the seam system is numerically singular (rcond " +
                               std::to_string(seam_rcond_) + ")");
  }
  n_seam_ *= 3;
  set_constraints(std::vector<std::vector<int>>(nz));
}

// A(3 r + i, 3 c + j) = sum_k sign_r sign_c C^k(vertex_r, vertex_c) over the zones both act on.
Eigen::MatrixXd MultizoneSolver::assemble(const std::vector<std::vector<Incidence>>& rows,
                                          const std::vector<std::vector<Incidence>>& cols, Eigen::Index nr,
                                          Eigen::Index nc) const {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3 * nr, 3 * nc);
  for (size_t k = 0; k < zones_.size(); ++k) {
    if (rows[k].empty() || cols[k].empty()) continue;
    std::vector<int> rv, cv;
    for (const Incidence& r : rows[k]) rv.push_back(r.vertex);
    for (const Incidence& c : cols[k]) cv.push_back(c.vertex);
    const Eigen::MatrixXd C = zone_compliance(zones_[k], rv, cv);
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
    const GFModel& m = *zones_[k].model;
    const std::string who = zone_label(zones_[k], static_cast<int>(k)) + " constraints";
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
  // External nodal forces f = a p L^2 (eq. 2.5) and the displacements û they cause at every
  // vertex an unknown acts on (eq. 5.5).
  std::vector<Eigen::Matrix3Xd> ext(nz);
  Eigen::VectorXd r_c = Eigen::VectorXd::Zero(n_contact_), r_s = Eigen::VectorXd::Zero(n_seam_);
  for (size_t k = 0; k < nz; ++k) {
    const Zone& z = zones_[k];
    const GFModel& m = *z.model;
    const ZoneLoad& ld = loads[k];
    const std::string who = zone_label(z, static_cast<int>(k));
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
      if (on_seam_[k][v]) refuse(who + " tractions: vertex " + std::to_string(v) + " is a seam vertex");
      const double L = m.length_scale_m;
      ext[k].col(i) = m.areas(v) * L * L * ld.tractions.col(i);
    }
    for (size_t i = 0; i < contact_inc_[k].size(); ++i)
      r_c.segment<3>(3 * contact_inc_[k][i].unknown) = ld.prescribed.col(i);
    if (ld.traction_ids.empty()) continue;
    auto subtract = [&](const std::vector<Incidence>& inc, Eigen::VectorXd& r) {
      if (inc.empty()) return;
      std::vector<int> rv;
      for (const Incidence& e : inc) rv.push_back(e.vertex);
      const Eigen::VectorXd u_hat =
          zone_compliance(z, rv, ld.traction_ids) * Eigen::Map<const Eigen::VectorXd>(ext[k].data(), ext[k].size());
      for (size_t i = 0; i < inc.size(); ++i) r.segment<3>(3 * inc[i].unknown) -= inc[i].sign * u_hat.segment<3>(3 * i);
    };
    subtract(contact_inc_[k], r_c);
    subtract(seam_inc_[k], r_s);
  }
  // Block elimination with the seam factor: S f_c = r_c - A_cs A_ss^-1 r_s, then
  // A_ss f_s = r_s - A_sc f_c (A_sc f_c recovered as A_ss Y f_c).
  Eigen::VectorXd z_s = n_seam_ > 0 ? Eigen::VectorXd(seam_lu_.solve(r_s)) : Eigen::VectorXd();
  Eigen::VectorXd f_c = Eigen::VectorXd::Zero(n_contact_);
  if (n_contact_ > 0) f_c = schur_lu_.solve(n_seam_ > 0 ? Eigen::VectorXd(r_c - A_cs_ * z_s) : r_c);
  Eigen::VectorXd f_s = n_seam_ > 0 ? Eigen::VectorXd(z_s - Y_ * f_c) : Eigen::VectorXd();

  MultizoneSolution sol;
  sol.zones.resize(nz);
  for (size_t s = 0, off = 0; s < seams_.size(); off += seams_[s].vertices_a.size(), ++s)
    sol.seam_forces.push_back(Eigen::Map<const Eigen::Matrix3Xd>(f_s.data() + 3 * off, 3, seams_[s].vertices_a.size()));
  for (size_t k = 0; k < nz; ++k) {
    ZoneSolution& zs = sol.zones[k];
    zs.constrained = constrained_[k];
    zs.nodal_forces.resize(3, contact_inc_[k].size());
    for (size_t i = 0; i < contact_inc_[k].size(); ++i) zs.nodal_forces.col(i) = f_c.segment<3>(3 * contact_inc_[k][i].unknown);
    zs.seam_forces.resize(3, seam_inc_[k].size());
    for (size_t i = 0; i < seam_inc_[k].size(); ++i) {
      zs.seam_vertices.push_back(seam_inc_[k][i].vertex);
      zs.seam_forces.col(i) = seam_inc_[k][i].sign * f_s.segment<3>(3 * seam_inc_[k][i].unknown);
    }
    // Every load on the zone: tractions, constraint forces and seam forces.
    std::vector<int> vertices = loads[k].traction_ids;
    vertices.insert(vertices.end(), zs.constrained.begin(), zs.constrained.end());
    vertices.insert(vertices.end(), zs.seam_vertices.begin(), zs.seam_vertices.end());
    Eigen::Matrix3Xd forces(3, vertices.size());
    const Eigen::Index nt = ext[k].cols(), nc = zs.nodal_forces.cols();
    forces.leftCols(nt) = ext[k];
    forces.middleCols(nt, nc) = zs.nodal_forces;
    forces.rightCols(zs.seam_forces.cols()) = zs.seam_forces;
    zone_response(zones_[k], vertices, forces, zs.displacements, zs.support_forces);
  }
  return sol;
}

}  // namespace deformable_gf
