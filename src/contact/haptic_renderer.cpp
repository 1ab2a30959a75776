#include "deformable_gf/contact/haptic_renderer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace deformable_gf {

void validate(const HapticRenderOptions& o) {
  validate(o.safety);
  auto check = [](double v, bool allow_zero, const char* name) {
    if (!(std::isfinite(v) && (v > 0 || (allow_zero && v == 0))))
      throw std::invalid_argument(std::string("haptic rendering: ") + name + " must be a finite number of " +
                                  (allow_zero ? ">= 0" : "> 0") + ", got " + std::to_string(v));
  };
  check(o.max_extrapolation, false, "max_extrapolation [m]");
  check(o.blend_time, true, "blend_time [s]");
  check(o.pose_timeout, false, "pose_timeout [s]");
  check(o.stale_fade_time, true, "stale_fade_time [s]");
}

HapticRenderer::HapticRenderer(const HapticRenderOptions& o) : opt_(o) {
  validate(o);
  safety_.fill(HapticSafetyFilter(o.safety));
}

void HapticRenderer::set_max_extrapolation(double m) {
  HapticRenderOptions o = opt_;
  o.max_extrapolation = m;
  validate(o);
  opt_.max_extrapolation = m;
}

void render_haptic_buffer_clamped(const HapticBuffer& b, const Eigen::Vector3d* p, double r,
                                  Eigen::Vector3d* force, Eigen::Vector3d* torque) {
  std::array<Eigen::Vector3d, kMaxHapticTools> q;
  for (int t = 0; t < b.num_tools; ++t) {
    const Eigen::Vector3d d = p[t] - b.tool[t].p0;
    const double n = d.norm();
    q[t] = n > r ? Eigen::Vector3d(b.tool[t].p0 + d * (r / n)) : p[t];
  }
  render_haptic_buffer(b, q.data(), force, torque);
  // torque about the actual origin, not the clamped one
  for (int t = 0; t < b.num_tools; ++t) torque[t] -= (p[t] - q[t]).cross(force[t]);
}

void HapticRenderer::step(const HapticBuffer& b, const Eigen::Vector3d* p, const double* age, double dt,
                          Eigen::Vector3d* force, Eigen::Vector3d* torque) {
  const int nt = std::min(b.num_tools, kMaxHapticTools);
  std::array<Eigen::Vector3d, kMaxHapticTools> f, tau;
  render_haptic_buffer_clamped(b, p, opt_.max_extrapolation, f.data(), tau.data());
  std::array<double, kMaxHapticTools> fade;
  bool revived = false;
  for (int t = 0; t < nt; ++t) {
    const double over = age[t] - opt_.pose_timeout;
    const bool stale = !(over <= 0);  // NaN and infinite ages are stale too
    fade[t] = !stale ? 1.0 : opt_.stale_fade_time > 0 ? std::clamp(1.0 - over / opt_.stale_fade_time, 0.0, 1.0) : 0.0;
    if (std::isnan(fade[t])) fade[t] = 0;
    revived |= stale_[t] && !stale;
    stale_[t] = stale;
  }
  const double w_old = opt_.blend_time > 0 ? std::max(0.0, blend_left_) / opt_.blend_time : 0.0;
  const bool switched = started_ && b.solve_id != solve_id_ && prev_.num_tools == b.num_tools;
  if (opt_.blend_time > 0 && (switched || (started_ && revived))) {
    if (switched) {
      // Old and new model at the same pose: the difference is the model switch, blended
      // out; motion of the tool in this very step passes through at once.
      std::array<Eigen::Vector3d, kMaxHapticTools> f_old, tau_old;
      render_haptic_buffer_clamped(prev_, p, opt_.max_extrapolation, f_old.data(), tau_old.data());
      for (int t = 0; t < nt; ++t) {
        offset_f_[t] = w_old * offset_f_[t] + fade[t] * (f_old[t] - f[t]);
        offset_tau_[t] = w_old * offset_tau_[t] + fade[t] * (tau_old[t] - tau[t]);
      }
    } else {  // back from stale: from what was rendered
      for (int t = 0; t < nt; ++t) {
        offset_f_[t] = last_f_[t] - fade[t] * f[t];
        offset_tau_[t] = last_tau_[t] - fade[t] * tau[t];
      }
    }
    blend_left_ = opt_.blend_time;
  }
  if (b.solve_id != solve_id_ || !started_) prev_ = b;
  solve_id_ = b.solve_id;
  started_ = true;
  const double w = opt_.blend_time > 0 ? std::max(0.0, blend_left_) / opt_.blend_time : 0.0;
  blend_left_ -= dt;
  for (int t = 0; t < nt; ++t) {
    const Eigen::Vector3d fd = fade[t] * f[t] + w * offset_f_[t];
    const Eigen::Vector3d taud = fade[t] * tau[t] + w * offset_tau_[t];
    last_f_[t] = fd;
    last_tau_[t] = taud;
    force[t] = safety_[t].step(p[t], fd, dt);
    // torque follows the force's limiting (no separate torque model to bound it by)
    const double nd = fd.norm();
    const double s = nd > 0 ? std::min(1.0, force[t].norm() / nd) : 0.0;
    torque[t] = s * taud;
  }
}

}  // namespace deformable_gf
