// What stands between a computed contact force and a person's hand: per tool and per
// haptic step, a passivity observer/controller, a force-rate limit and a force limit.
//
// Passivity (Hannaford and Ryu, "Time-domain passivity control of haptic interfaces",
// 2002): the energy the virtual environment has absorbed, E = -sum F.dx, is observed
// exactly for a zero-order hold (the force of step k acts over the motion to step k+1).
// A force that would make E negative over the predicted next motion gets a damping term
// -beta dx opposing the motion, with the beta that brings E back to zero (at most the
// viscosity max_damping); so a contact solve that lags the device, a blended model
// switch or a rate limit cannot feed energy into the device for long. In free space (no
// force asked for) the environment stores nothing, so a remaining debt is forgiven
// rather than paid back as drag. Then the force's rise (or turn) is limited to
// max_force_rate dt per step — it may always fall towards zero at once — and
// |F| <= max_force.
#pragma once

#include <Eigen/Core>

namespace deformable_gf {

struct HapticSafetyOptions {
  double max_force = 3.0;          ///< [N]: Geomagic Touch class desktop devices peak near 3.3 N
  double max_force_rate = 200.0;   ///< [N/s]: 0.2 N per 1 kHz step
  double max_damping = 50.0;       ///< [N s/m]: largest viscosity the passivity controller adds
  bool passivity = true;           ///< passivity observer/controller on
};

/// Throws std::invalid_argument naming the field that is not a positive finite number.
void validate(const HapticSafetyOptions& o);

class HapticSafetyFilter {
 public:
  explicit HapticSafetyFilter(const HapticSafetyOptions& o = {});

  /// The force to render [N] (on the tool, object frame) for the desired force `f` with
  /// the tool at `x` [m], `dt` [s] after the previous step. No allocation; realtime-safe.
  Eigen::Vector3d step(const Eigen::Vector3d& x, const Eigen::Vector3d& f, double dt);

  /// Forgets the motion history and the energy (a tool that lost its pose source).
  void reset();

  double energy() const { return energy_; }           ///< observed absorbed energy [J]
  double dissipated() const { return dissipated_; }   ///< energy the controller removed [J]
  long limited() const { return limited_; }           ///< steps where a limit changed the force
  const HapticSafetyOptions& options() const { return opt_; }

 private:
  HapticSafetyOptions opt_;
  bool started_ = false;
  Eigen::Vector3d x_prev_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d f_prev_ = Eigen::Vector3d::Zero();
  double energy_ = 0, dissipated_ = 0;
  long limited_ = 0;
};

}  // namespace deformable_gf
