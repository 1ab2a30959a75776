// The seam checks and incidences of both seam kinds, and the zone frames of elastic
// kinematic chains (thesis 5.1.3): each zone's blocks in the frame of its group's root
// zone, so that the seam system depends only on relative orientations (eq. 5.9-5.10).
#include <cmath>
#include <string>

#include "deformable_gf/multizone/multizone_solver.h"
#include "multizone_checks.h"

namespace deformable_gf {

using namespace multizone_detail;

void MultizoneSolver::check_seam(int s, std::vector<int>& bonded, const std::vector<int>& node_id,
                                 const MultizoneOptions& options) {
  const int nz = static_cast<int>(zones_.size());
  const Seam& sm = seams_[s];
  const std::string who = "seam " + std::to_string(s);
  if (sm.zone_a < 0 || sm.zone_a >= nz || sm.zone_b < 0 || sm.zone_b >= nz)
    refuse(who + ": zone index out of range [0, " + std::to_string(nz) + ")");
  if (sm.zone_a == sm.zone_b) refuse(who + " joins " + zone_label(zones_[sm.zone_a], sm.zone_a) + " to itself");
  if (sm.vertices_a.size() != sm.vertices_b.size())
    refuse(who + ": " + std::to_string(sm.vertices_a.size()) + " vertices on side a but " +
           std::to_string(sm.vertices_b.size()) + " on side b (the interface must conform)");
  if (sm.vertices_a.empty()) refuse(who + " has no vertices");
  const bool held = sm.kind == SeamKind::Held;
  if (!held && sm.kind != SeamKind::Traction) refuse(who + ": unknown seam kind");
  const int zk[2] = {sm.zone_a, sm.zone_b};
  const bool rigid[2] = {is_rigid(zones_[zk[0]]), is_rigid(zones_[zk[1]])};
  std::string side[2];
  for (int i = 0; i < 2; ++i) {
    const Zone& z = zones_[zk[i]];
    side[i] = who + " side " + (i ? "b" : "a") + " (" + zone_label(z, zk[i]) + ")";
    if (rigid[i] && !held)
      refuse(who + ": a traction seam cannot join rigid " + zone_label(z, zk[i]) + "; make it a held seam (SeamKind::Held)");
    if (held && !rigid[i] && !z.model->has_fixed_columns())
      refuse(who + ": " + zone_label(z, zk[i]) + " has no fixed-vertex columns (Xi_pu, Xi_uu), which a held seam needs: "
             "precompute it with gf_precompute --fixed-columns (FemOptions::fixed_columns)");
  }
  if (rigid[0] && rigid[1]) refuse(who + " joins two rigid zones: nothing elastic to bond");
  const bool unknowns = !rigid[0] && !rigid[1];
  const Eigen::Index first = n_seam_;
  seam_unknown_[s] = unknowns ? first : -1;
  std::vector<char> seen[2] = {std::vector<char>(zone_points(zones_[zk[0]]), 0),
                               std::vector<char>(zone_points(zones_[zk[1]]), 0)};
  for (size_t j = 0; j < sm.vertices_a.size(); ++j) {
    const int v[2] = {sm.vertices_a[j], sm.vertices_b[j]};
    for (int i = 0; i < 2; ++i) {
      const Zone& z = zones_[zk[i]];
      if (held && (v[i] < 0 || v[i] >= zone_points(z)))
        refuse(side[i] + ": vertex " + std::to_string(v[i]) + " is out of range [0, " + std::to_string(zone_points(z)) + ")");
      if (held && !rigid[i] && z.model->is_free(v[i]))
        refuse(side[i] + ": vertex " + std::to_string(v[i]) + " is free in the zone's RBVP; a held seam's vertices must "
               "be fixed (precompute the zone with the seam in its support)");
      if (!held) check_loadable(*z.model, v[i], side[i]);
      if (seen[i][v[i]]++) refuse(who + ": vertex " + std::to_string(v[i]) + " of side " + (i ? "b" : "a") + " is listed twice");
      if (held && on_seam_[zk[i]][v[i]]) refuse(side[i] + ": vertex " + std::to_string(v[i]) + " is already on another held seam");
    }
    const Eigen::Vector3d xa = zone_point(zones_[zk[0]], zones_[zk[0]].pose, v[0]);
    const Eigen::Vector3d xb = zone_point(zones_[zk[1]], zones_[zk[1]].pose, v[1]);
    if ((xa - xb).norm() > options.seam_tolerance_m)
      refuse(who + ": pair " + std::to_string(j) + " (vertex " + std::to_string(v[0]) + " at " + vec(xa) + " and vertex " +
             std::to_string(v[1]) + " at " + vec(xb) + ") is " + std::to_string((xa - xb).norm()) +
             " m apart, more than the seam tolerance");
    const Eigen::Index u = first + static_cast<Eigen::Index>(j);
    if (!held) {
      // A pair joining two zone vertices already bonded through other pairs (the same pair
      // twice, or a vertex where three zones meet bonded around the loop) repeats a
      // continuity row: the seam system would be singular.
      const int ra = find_root(bonded, node_id[zk[0]] + v[0]), rb = find_root(bonded, node_id[zk[1]] + v[1]);
      if (ra == rb)
        refuse(who + ": pair " + std::to_string(j) + " (vertex " + std::to_string(v[0]) + " of " +
               zone_label(zones_[zk[0]], zk[0]) + ", vertex " + std::to_string(v[1]) + " of " +
               zone_label(zones_[zk[1]], zk[1]) + ") is already bonded through other seam pairs; leave it out");
      bonded[ra] = rb;
      // Newton's third law (5.7) on nodal forces: -f on zone a, +f on zone b.
      seam_inc_[zk[0]].push_back({v[0], -1.0, u, false});
      seam_inc_[zk[1]].push_back({v[1], +1.0, u, false});
    } else if (unknowns) {
      // Zone a's vertex moves by d, zone b's by d - g (5.15); row: F^a + F^b = 0 (5.14).
      seam_inc_[zk[0]].push_back({v[0], +1.0, u, true});
      seam_inc_[zk[1]].push_back({v[1], +1.0, u, true});
      known_[zk[1]].push_back({v[1], s, static_cast<int>(j), -1.0});
    } else if (rigid[0]) {
      known_[zk[1]].push_back({v[1], s, static_cast<int>(j), -1.0});  // u_b = u_a - g, u_a = 0 (rides on a's pose)
    } else {
      known_[zk[0]].push_back({v[0], s, static_cast<int>(j), +1.0});  // u_a = u_b + g
    }
    on_seam_[zk[0]][v[0]] = on_seam_[zk[1]][v[1]] = 1;
  }
  if (unknowns) n_seam_ += static_cast<Eigen::Index>(sm.vertices_a.size());
}

void MultizoneSolver::set_frames() {
  asm_zones_ = zones_;
  for (size_t k = 0; k < zones_.size(); ++k) {
    if (root_[k] < 0) continue;
    asm_zones_[k].pose = Eigen::Isometry3d::Identity();
    asm_zones_[k].pose.linear() = to_root(static_cast<int>(k)) * zones_[k].pose.linear();
  }
}

Eigen::Matrix3d MultizoneSolver::to_root(int k) const {
  return root_[k] < 0 ? Eigen::Matrix3d::Identity() : Eigen::Matrix3d(zones_[root_[k]].pose.linear().transpose());
}

Eigen::Vector3d MultizoneSolver::gap(int s, int j) const {
  const Seam& sm = seams_[s];
  const Zone &a = zones_[sm.zone_a], &b = zones_[sm.zone_b];
  const int va = sm.vertices_a[j], vb = sm.vertices_b[j];
  // Position of b's vertex minus a's, less the same in the reference configuration (a
  // mismatch within the seam tolerance there is not closed).
  return (zone_point(b, b.pose, vb) - zone_point(a, a.pose, va)) -
         (zone_point(b, reference_[sm.zone_b], vb) - zone_point(a, reference_[sm.zone_a], va));
}

void MultizoneSolver::factor_seams(SeamFactor& lu, double& rcond) const {
  rcond = 1;
  if (n_seam_ == 0) return;
  lu.compute(assemble(seam_inc_, seam_inc_, n_seam_ / 3, n_seam_ / 3), seam_blocks_, chain_);
  rcond = lu.rcond();
  if (!(rcond >= min_rcond_))
    throw std::runtime_error("MultizoneSolver: the seam system is numerically singular (rcond " + std::to_string(rcond) +
                             ")");
}

bool MultizoneSolver::set_zone_poses(const std::vector<Eigen::Isometry3d>& poses) {
  if (poses.size() != zones_.size())
    refuse(std::to_string(poses.size()) + " zone poses for " + std::to_string(zones_.size()) + " zones");
  for (size_t k = 0; k < poses.size(); ++k) check_pose(poses[k], zone_label(zones_[k], static_cast<int>(k)));
  const std::vector<Zone> old_zones = zones_;
  for (size_t k = 0; k < poses.size(); ++k) zones_[k].pose = poses[k];
  bool changed = false;
  for (size_t k = 0; k < zones_.size(); ++k)
    if (root_[k] >= 0)
      changed = changed || (to_root(static_cast<int>(k)) * zones_[k].pose.linear() - asm_zones_[k].pose.linear())
                                   .cwiseAbs().maxCoeff() > 1e-12;
  if (!changed) return false;
  const std::vector<Zone> old_asm = asm_zones_;
  const SeamFactor old_lu = seam_lu_;
  const double old_rcond = seam_rcond_;
  try {
    set_frames();
    factor_seams(seam_lu_, seam_rcond_);
    set_constraints(constrained_);
  } catch (...) {
    zones_ = old_zones;
    asm_zones_ = old_asm;
    seam_lu_ = old_lu;
    seam_rcond_ = old_rcond;
    throw;
  }
  ++refactorisations_;
  return true;
}

}  // namespace deformable_gf
