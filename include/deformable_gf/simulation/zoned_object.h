// A multizone object (thesis 5.1) for the Simulation: the zone file's zones posed by the
// frames they ride on (URDF links through tf2 in the node), bonded by the multizone
// solver, presented to the Simulation as one GF model (multizone/union_model.h), and the
// seam wrenches a contact solve puts through the seams (what a joint torque or a wrist
// force/torque sensor between two zones reads) and what each zone's carrier reads.
//
// The seams close in the configuration of the first frame poses given (the reference
// poses of MultizoneSolver): start with the chain in its unloaded, unbent configuration.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/multizone/union_model.h"
#include "deformable_gf/multizone/zone_file.h"
#include "deformable_gf/simulation/simulation.h"

namespace deformable_gf {

/// The force zone_a exerts on zone_b through one seam [N, object frame] and its torque
/// about `point`, the centroid of the seam's vertices at their posed rest positions [m].
struct SeamWrench {
  int zone_a = -1, zone_b = -1;
  Wrench wrench;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

class ZonedObject {
 public:
  /// Reads the zone file (read_zone_file; zones without a shear modulus take
  /// `default_shear_modulus_pa`). Throws std::runtime_error as read_zone_file does.
  ZonedObject(const std::string& zone_file, double default_shear_modulus_pa);

  const ZoneFile& file() const { return file_; }
  /// The frame each zone rides on ("" : the object frame), one per zone.
  std::vector<std::string> frames() const;

  /// The pose of each zone's frame in the object frame, one per zone (identity for the
  /// object frame); a zone's pose is its frame's pose times its offset. The first call
  /// bonds the zones (MultizoneSolver, which checks them: std::invalid_argument or
  /// std::runtime_error naming the zone or seam) with these as the reference poses.
  /// Later calls move the zones. Returns whether the union must be made again: the first
  /// call, or a zone moved by more than `tolerance_m` (at its vertices) in the object
  /// frame. On a throw nothing changes.
  bool set_frame_poses(const std::vector<Eigen::Isometry3d>& frame_poses, double tolerance_m = 1e-9);
  bool bonded() const { return solver_ != nullptr; }
  const MultizoneSolver& solver() const;
  /// Unions made (make_union) and seam-system refactorisations (relative orientation
  /// changes, MultizoneSolver::refactorisations).
  int unions_made() const { return unions_; }
  int refactorisations() const { return solver_ ? solver_->refactorisations() : 0; }

  /// The union at the current poses, its GFs in units of `shear_modulus_pa` (the
  /// Simulation's). Throws std::logic_error before set_frame_poses.
  std::shared_ptr<const UnionModel> make_union(double shear_modulus_pa);

  /// set_frame_poses, then, when the union must be made again (or the last load failed),
  /// the union in `sim`'s shear modulus loaded into `sim` (Simulation::load_model: the
  /// contact restarts from rest). Returns whether it loaded one. Throws as those do; then
  /// `sim` keeps its model and the next call tries again.
  bool update(Simulation& sim, const std::vector<Eigen::Isometry3d>& frame_poses, const std::string& name);
  /// The pose of a frame in the object frame, or none (yet): how update() reads the
  /// zones' frames from a transform tree (the caller reports why it has none).
  using FrameLookup = std::function<std::optional<Eigen::Isometry3d>(const std::string& frame)>;
  /// update() with the frame poses from `lookup`, asked for each frame not in
  /// `object_frame` (in_object_frame; those are the identity). A frame without a pose is
  /// counted (diagnostics) and ends the call: nothing changes, the last union stays.
  bool update(Simulation& sim, const std::string& object_frame, const FrameLookup& lookup, const std::string& name);
  /// The zones' frames a transform tree must provide: those not in `object_frame`.
  std::vector<std::string> frames_to_look_up(const std::string& object_frame) const;
  /// The union `sim` runs on (after update), or null.
  std::shared_ptr<const UnionModel> current() const { return current_; }

  /// "<zone a>_<zone b>": the seam's name in the node's topics.
  std::string seam_name(int seam) const;
  /// Zones, seams, unions made and the last one's time, seam refactorisations and the
  /// frame poses update() could not have, as diagnostics values; not bonded yet is a problem.
  void diagnostics(Diagnostics& d) const;

  /// What a contact solution on `u`'s model puts through the object's parts (its nodal
  /// forces as loads on the zones, with the poses' own bend): per seam in file order its
  /// SeamWrench; per zone in file order the wrench its carrier reads, object frame, torque
  /// about the zone's origin (its pose's translation): for an elastic zone the force it
  /// exerts on its own support (the link holding it; zero without one), for a rigid zone
  /// the force its elastic neighbours exert on it. One multizone solve. Throws
  /// std::invalid_argument for a solution of another model.
  struct Wrenches {
    std::vector<SeamWrench> seams;
    std::vector<Wrench> zones;
  };
  Wrenches wrenches(const UnionModel& u, const ContactSolution& sol) const;
  /// What each seam and each zone's carrier reads, flattened in the order of
  /// carrier_names: wrenches() of `sol` on the current union, the seams' then the zones'.
  /// Throws std::logic_error before a union is loaded (update).
  std::vector<Wrench> carrier_wrenches(const ContactSolution& sol) const;
  /// "seam/<zone a>_<zone b>" per seam, then "zone/<name>" per zone (the node's topics
  /// ~<name>/wrench); a seam or zone name `valid` refuses is replaced by its index.
  std::vector<std::string> carrier_names(const std::function<bool(const std::string&)>& valid) const;

 private:
  ZoneFile file_;
  std::unique_ptr<MultizoneSolver> solver_;
  std::vector<Eigen::Isometry3d> poses_;  // of the zones, object frame, at the last union
  int unions_ = 0;
  double union_seconds_ = 0;  // wall time of the last make_union
  std::shared_ptr<const UnionModel> current_;
  bool pending_ = true;  // a union to load
  long frame_failures_ = 0;
};

}  // namespace deformable_gf
