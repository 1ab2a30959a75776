// One haptic step for every tool, from the local buffer model of the last contact solve
// (thesis 4.1) to the force a device may render:
//  - the buffer is evaluated only near its linearisation point: the tool's offset from
//    p0 is clamped to max_extrapolation, so a pose far from the last solve cannot
//    extrapolate the linear model into large forces;
//  - a new buffer (a new solve: changed active set, constraint level, tool refused and
//    held) is blended in over blend_time: the difference between the old and the new
//    model's force at the tool's pose at the switch decays linearly to zero, so model
//    switches cause no steps while the tool's own motion is rendered at once;
//  - a tool whose pose is older than pose_timeout is stale: its force fades linearly to
//    zero over stale_fade_time (a dead driver does not leave the force on);
//  - HapticSafetyFilter: passivity, force rate and force limits.
// Fixed-size storage, no allocation: runs in the realtime thread.
#pragma once

#include <array>

#include "deformable_gf/contact/haptic_buffer.h"
#include "deformable_gf/haptics/haptic_safety.h"

namespace deformable_gf {

struct HapticRenderOptions {
  HapticSafetyOptions safety;
  double max_extrapolation = 0.002;  ///< [m] largest |p - p0| the buffer model is evaluated at
  double blend_time = 0.005;         ///< [s] model switches are blended over this time
  double pose_timeout = 0.1;         ///< [s] a pose older than this is stale
  double stale_fade_time = 0.05;     ///< [s] a stale tool's force reaches zero after this
};

/// Throws std::invalid_argument naming the first field out of range.
void validate(const HapticRenderOptions& o);

class HapticRenderer {
 public:
  explicit HapticRenderer(const HapticRenderOptions& o = {});

  /// Forces and torques (on the tools, object frame, torque about each tool's origin) for
  /// the tools at `p` [m] whose poses are `pose_age` [s] old (infinite: never seen), `dt`
  /// [s] after the previous step, from `buffer` (the latest solve's).
  void step(const HapticBuffer& buffer, const Eigen::Vector3d* p, const double* pose_age, double dt,
            Eigen::Vector3d* force, Eigen::Vector3d* torque);

  bool stale(int tool) const { return stale_[tool]; }
  const HapticSafetyFilter& safety(int tool) const { return safety_[tool]; }
  const HapticRenderOptions& options() const { return opt_; }
  /// A new extrapolation clamp [m] (a model of another size was loaded); throws
  /// std::invalid_argument unless positive and finite.
  void set_max_extrapolation(double m);

 private:
  HapticRenderOptions opt_;
  uint64_t solve_id_ = 0;
  bool started_ = false;
  double blend_left_ = 0;  // [s]
  HapticBuffer prev_;  // the model before the last switch
  std::array<HapticSafetyFilter, kMaxHapticTools> safety_;
  std::array<Eigen::Vector3d, kMaxHapticTools> offset_f_{}, offset_tau_{}, last_f_{}, last_tau_{};
  std::array<bool, kMaxHapticTools> stale_{};
};

/// render_haptic_buffer with each tool's offset from its linearisation point clamped to
/// `max_extrapolation` [m].
void render_haptic_buffer_clamped(const HapticBuffer& buffer, const Eigen::Vector3d* p, double max_extrapolation,
                                  Eigen::Vector3d* force, Eigen::Vector3d* torque);

}  // namespace deformable_gf
