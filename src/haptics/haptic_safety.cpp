#include "deformable_gf/haptics/haptic_safety.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace deformable_gf {

void validate(const HapticSafetyOptions& o) {
  auto positive = [](double v, const char* name, const char* unit) {
    if (!(std::isfinite(v) && v > 0))
      throw std::invalid_argument(std::string("haptic safety: ") + name + " must be a positive finite number " + unit +
                                  ", got " + std::to_string(v));
  };
  positive(o.max_force, "max_force", "[N]");
  positive(o.max_force_rate, "max_force_rate", "[N/s]");
  positive(o.max_damping, "max_damping", "[N s/m]");
}

HapticSafetyFilter::HapticSafetyFilter(const HapticSafetyOptions& o) : opt_(o) { validate(o); }

void HapticSafetyFilter::reset() {
  started_ = false;
  f_prev_.setZero();
  energy_ = 0;
}

Eigen::Vector3d HapticSafetyFilter::step(const Eigen::Vector3d& x, const Eigen::Vector3d& f_in, double dt) {
  Eigen::Vector3d f = f_in.allFinite() ? f_in : Eigen::Vector3d::Zero();
  const double step_dt = dt > 0 && std::isfinite(dt) ? dt : 0.0;
  Eigen::Vector3d dx = Eigen::Vector3d::Zero();
  if (started_ && x.allFinite()) {
    dx = x - x_prev_;
    energy_ -= f_prev_.dot(dx);  // zero-order hold: the last force acted over this motion
  }
  // Free space (no force asked for) stores no energy: a debt left by the last contact
  // steps is forgiven instead of being paid back as drag in free air.
  if (f.squaredNorm() == 0) energy_ = std::max(energy_, 0.0);
  bool limited = !f_in.allFinite();
  if (opt_.passivity && started_) {
    // Predict the next motion by the last one; damp along it if the force would draw
    // more energy than the environment holds. The damping is bounded (a device's
    // safe viscosity); what it cannot remove this step is removed on the next ones.
    const double d2 = dx.squaredNorm();
    const double after = energy_ - f.dot(dx);
    if (after < 0 && d2 > 0) {
      const double beta_max = step_dt > 0 ? opt_.max_damping / step_dt : 0.0;
      const double beta = std::min(-after / d2, beta_max);
      f -= beta * dx;
      dissipated_ += beta * d2;
      limited = true;
    }
  }
  // The force may fall towards zero at once (safe); it may rise, or turn, only at the rate limit.
  const double max_step = opt_.max_force_rate * step_dt;
  const Eigen::Vector3d df = f - f_prev_;
  const bool falls = f.norm() <= f_prev_.norm() && f.dot(f_prev_) >= 0;
  if (!falls && df.norm() > max_step) {
    f = f_prev_ + df * (max_step / df.norm());
    limited = true;
  }
  if (f.norm() > opt_.max_force) {
    f *= opt_.max_force / f.norm();
    limited = true;
  }
  if (limited) ++limited_;
  if (x.allFinite()) {
    x_prev_ = x;
    started_ = true;
  }
  f_prev_ = f;
  return f;
}

}  // namespace deformable_gf
