// Many loads' responses at once (MultizoneSolver::responses): the seam right-hand sides of
// every load from each loaded zone's blocks, one seam solve for all of them, then each
// zone's response to its own loads and its seam unknowns by dense products.
#include <map>
#include <string>

#include "deformable_gf/multizone/multizone_solver.h"
#include "deformable_gf/multizone/zone_response.h"
#include "multizone_checks.h"

namespace deformable_gf {

using namespace multizone_detail;

Eigen::MatrixXd MultizoneSolver::responses(const std::vector<int>& load_zone, const std::vector<int>& load_vertex,
                                           const Eigen::Matrix3Xd& forces, const std::vector<ResponsePoint>& at) const {
  const int nz = static_cast<int>(zones_.size());
  const Eigen::Index nl = forces.cols();
  if (static_cast<Eigen::Index>(load_zone.size()) != nl || static_cast<Eigen::Index>(load_vertex.size()) != nl)
    refuse("responses: " + std::to_string(load_zone.size()) + " load zones and " + std::to_string(load_vertex.size()) +
           " load vertices for " + std::to_string(nl) + " forces");
  check_matrix(forces, nl, "responses: forces");
  std::vector<std::vector<Eigen::Index>> loads_of(nz);  // per zone: its loads
  for (Eigen::Index c = 0; c < nl; ++c) {
    const int k = load_zone[c];
    if (k < 0 || k >= nz || is_rigid(zones_[k])) refuse("responses: load " + std::to_string(c) + " is not on an elastic zone");
    check_loadable(*zones_[k].model, load_vertex[c], "responses: " + zone_label(zones_[k], k));
    loads_of[k].push_back(c);
  }
  // Seam right-hand sides, as solve() forms them: r_s = -sum_k P_k^T M^k(seam rows, loads) f.
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(n_seam_, nl);
  for (int k = 0; k < nz; ++k) {
    if (loads_of[k].empty() || seam_inc_[k].empty()) continue;
    std::vector<ZoneInput> rows, in;
    for (const Incidence& e : seam_inc_[k]) rows.push_back({e.vertex, e.displacement});
    for (Eigen::Index c : loads_of[k]) in.push_back({load_vertex[c], false});
    const Eigen::MatrixXd B = zone_block(asm_zones_[k], rows, in, sigma_);
    const Eigen::Matrix3d Q = to_root(k);
    for (size_t i = 0; i < loads_of[k].size(); ++i) {
      const Eigen::Index c = loads_of[k][i];
      const Eigen::VectorXd r = B.middleCols<3>(3 * i) * (Q * forces.col(c));
      for (size_t j = 0; j < seam_inc_[k].size(); ++j)
        R.block<3, 1>(3 * seam_inc_[k][j].unknown, c) -= seam_inc_[k][j].sign * r.segment<3>(3 * j);
    }
  }
  const Eigen::MatrixXd X = n_seam_ > 0 ? seam_lu_.solve(R) : Eigen::MatrixXd(0, nl);

  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(3 * at.size(), nl);
  std::vector<std::vector<size_t>> at_of(nz);
  for (size_t i = 0; i < at.size(); ++i) {
    const ResponsePoint& p = at[i];
    if (p.zone < 0 || p.zone >= nz || is_rigid(zones_[p.zone]))
      refuse("responses: point " + std::to_string(i) + " is not on an elastic zone");
    const GFModel& m = *zones_[p.zone].model;
    if (p.vertex < 0 || p.vertex >= m.num_vertices())
      refuse("responses: " + zone_label(zones_[p.zone], p.zone) + " has no vertex " + std::to_string(p.vertex));
    if (p.force && m.is_free(p.vertex))
      refuse("responses: a force is asked at free vertex " + std::to_string(p.vertex) + " of " + zone_label(zones_[p.zone], p.zone));
    at_of[p.zone].push_back(i);
  }
  for (int m = 0; m < nz; ++m) {
    if (at_of[m].empty()) continue;
    const Zone& z = zones_[m];
    const GFModel& g = *z.model;
    const Eigen::Matrix3d back = to_root(m).transpose();
    // Inputs on zone m: its own loads (each one column's), and its seam unknowns (forces
    // [N], motions [m]) for every load.
    std::vector<ZoneInput> direct, seam;
    std::map<int, size_t> slot;  // a loaded vertex's block in `direct` (loads may share a vertex)
    for (Eigen::Index c : loads_of[m])
      if (slot.emplace(load_vertex[c], direct.size()).second) direct.push_back({load_vertex[c], false});
    for (const Incidence& e : seam_inc_[m]) seam.push_back({e.vertex, e.displacement});
    Eigen::MatrixXd V(3 * seam.size(), nl);
    for (size_t j = 0; j < seam_inc_[m].size(); ++j) {
      const Incidence& e = seam_inc_[m][j];
      V.middleRows<3>(3 * j) = (e.sign / (e.displacement ? sigma_ : 1.0)) * back * X.middleRows<3>(3 * e.unknown);
    }
    // Rows: displacements at free vertices and forces at fixed ones through the zone's
    // blocks; the motion of a fixed vertex is its held seam's unknown.
    std::vector<ZoneInput> rows;
    std::vector<size_t> row_of;
    for (size_t i : at_of[m]) {
      const ResponsePoint& p = at[i];
      if (!g.is_free(p.vertex) && !p.force) {
        for (size_t j = 0; j < seam_inc_[m].size(); ++j)
          if (seam_inc_[m][j].displacement && seam_inc_[m][j].vertex == p.vertex)
            out.middleRows<3>(3 * i) += V.middleRows<3>(3 * j);
        continue;
      }
      rows.push_back({p.vertex, p.force});
      row_of.push_back(i);
    }
    if (rows.empty()) continue;
    Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(3 * rows.size(), nl);
    if (!seam.empty()) Z.noalias() = zone_block(z, rows, seam, 1.0) * V;
    if (!direct.empty()) {
      const Eigen::MatrixXd D = zone_block(z, rows, direct, 1.0);
      for (size_t i = 0; i < loads_of[m].size(); ++i)
        Z.col(loads_of[m][i]) += D.middleCols<3>(3 * slot.at(load_vertex[loads_of[m][i]])) * forces.col(loads_of[m][i]);
    }
    for (size_t r = 0; r < rows.size(); ++r) out.middleRows<3>(3 * row_of[r]) += Z.middleRows<3>(3 * r);
  }
  return out;
}

}  // namespace deformable_gf
