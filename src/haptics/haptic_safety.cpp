#include "deformable_gf/haptics/haptic_safety.h"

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
}

HapticSafetyFilter::HapticSafetyFilter(const HapticSafetyOptions& o) : opt_(o) { validate(o); }

void HapticSafetyFilter::reset() {
  started_ = false;
  dx_prev_.setZero();
  f_prev_.setZero();
  energy_ = 0;
}

Eigen::Vector3d HapticSafetyFilter::step(const Eigen::Vector3d& x, const Eigen::Vector3d& f_in, double dt) {
  Eigen::Vector3d f = f_in.allFinite() ? f_in : Eigen::Vector3d::Zero();
  Eigen::Vector3d dx = Eigen::Vector3d::Zero();
  if (started_ && x.allFinite()) {
    dx = x - x_prev_;
    energy_ -= f_prev_.dot(dx);  // zero-order hold: the last force acted over this motion
  }
  bool limited = !f_in.allFinite();
  if (opt_.passivity && started_) {
    // Predict the next motion by the last one; damp along it if the force would draw
    // more energy than the environment holds.
    const double d2 = dx.squaredNorm();
    const double after = energy_ - f.dot(dx);
    if (after < 0 && d2 > 0) {
      const double beta = -after / d2;
      f -= beta * dx;
      dissipated_ += -after;
      limited = true;
    }
  }
  const double max_step = opt_.max_force_rate * (dt > 0 && std::isfinite(dt) ? dt : 0.0);
  const Eigen::Vector3d df = f - f_prev_;
  if (df.norm() > max_step) {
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
    dx_prev_ = dx;
    started_ = true;
  }
  f_prev_ = f;
  return f;
}

}  // namespace deformable_gf
