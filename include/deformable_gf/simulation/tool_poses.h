// The tools' poses on their way into a Simulation and its haptic loop, ROS-free: what a
// pose source (a topic, or a transform tree such as tf2 that the caller looks up) hands
// in, which transform is fresh enough, when a re-read transform only keeps its tool fresh,
// and which tool frames the caller broadcasts itself.
// Stamps are seconds on the transform tree's clock, 0 for a static transform (which never
// goes stale); times are on the clock Simulation::step is given.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "deformable_gf/realtime/haptic_loop.h"
#include "deformable_gf/simulation/simulation.h"
#include "deformable_gf/simulation/tool_specs.h"

namespace deformable_gf {

/// A pose given in `frame` is already in the object frame: no frame named, or that one.
bool in_object_frame(const std::string& frame, const std::string& object_frame);

/// A pose from a translation [m] and a quaternion as a message carries them: none for
/// NaN/Inf entries or a quaternion whose norm is not 1 within 1e-3 (a driver's rounding
/// is fine: a near-unit q is normalised).
std::optional<Eigen::Isometry3d> pose_from_quaternion(const Eigen::Vector3d& t, Eigen::Quaterniond q);

class ToolPoses {
 public:
  /// `tools` as configured (Simulation order); transforms older than `tf_timeout` [s]
  /// are refused. Poses go to `sim` and, once given (set_haptic), to the haptic loop.
  ToolPoses(Simulation& sim, std::vector<ToolSpec> tools, std::string object_frame, double tf_timeout);
  void set_haptic(HapticLoop* haptic) { haptic_ = haptic; }

  /// Tool `tool`'s pose (tool to object) at `time`: to the simulation, then the haptic
  /// loop. Throws std::invalid_argument as Simulation::set_tool_pose (counted there); the
  /// haptic loop then keeps the last good pose too. Callable from one pose thread.
  void set(int tool, const Eigen::Isometry3d& pose, double time);

  /// Why a pose stamped `pose_stamp` in `frame` may not take the newest transform, of
  /// `transform_stamp` (the caller has none at the pose's own stamp: the pose arrived
  /// ahead of it): more than tf_timeout between them; "" if it may (either stamp 0).
  std::string newest_transform_refusal(const std::string& frame, double pose_stamp, double transform_stamp) const;

  /// The newest transform of a tf-driven tool's frame, `pose` stamped `stamp`, read at
  /// `now` (tree clock), applied at `time`: "" if used, else why not (older than
  /// tf_timeout: the tool keeps its last pose and goes stale in time). A transform with
  /// the stamp already applied, at the pose in force, only keeps the tool fresh (no new
  /// solve). Throws std::invalid_argument as set().
  std::string apply_transform(int tool, const Eigen::Isometry3d& pose, double stamp, double now, double time);

  /// Tools whose frames the caller broadcasts: driven by a topic (a tf-driven tool's
  /// frame is someone else's), with a pose that is not stale, in a frame that is not the
  /// object frame.
  std::vector<int> frames_to_broadcast() const;

  const std::vector<ToolSpec>& tools() const { return tools_; }

 private:
  Simulation& sim_;
  std::vector<ToolSpec> tools_;
  std::string object_frame_;
  double tf_timeout_;
  HapticLoop* haptic_ = nullptr;
  std::vector<double> applied_stamp_;  // of each tf-driven tool's last transform (-1: none)
};

}  // namespace deformable_gf
