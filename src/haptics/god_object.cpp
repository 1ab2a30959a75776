#include "deformable_gf/haptics/god_object.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace deformable_gf {

GodObject::GodObject(std::shared_ptr<const SurfaceStiffnessModel> stiffness, double static_friction,
                     double kinetic_friction, bool external_collision)
    : stiffness_(std::move(stiffness)),
      mu_s_(static_friction),
      mu_k_(kinetic_friction),
      external_collision_(external_collision) {
  if (!stiffness_) throw std::invalid_argument("GodObject: null surface stiffness model");
  if (!(std::isfinite(mu_s_) && mu_s_ >= 0))
    throw std::invalid_argument("GodObject: static friction coefficient must be finite and >= 0, got " +
                                std::to_string(mu_s_));
  if (!(std::isfinite(mu_k_) && mu_k_ >= 0 && mu_k_ <= mu_s_))
    throw std::invalid_argument("GodObject: kinetic friction coefficient must be finite, >= 0 and <= the static one (" +
                                std::to_string(mu_s_) + "), got " + std::to_string(mu_k_));
  const TriangleMesh& mesh = stiffness_->model().mesh;
  incident_ = vertex_triangles(mesh);
  vertex_normals_ = vertex_normals(mesh);
}

void GodObject::begin_contact(const SurfacePoint& x) {
  check_surface_point(stiffness_->model().mesh, x, "GodObject::begin_contact");
  set_proxy(x);
  stuck_ = true;
  state_.in_contact = true;
  state_.sliding = false;
  state_.contact_force.setZero();
  state_.device_force.setZero();
}

void GodObject::release() {
  state_ = GodObjectState();
  stuck_ = true;
}

void GodObject::set_proxy(const SurfacePoint& x) {
  const TriangleMesh& mesh = stiffness_->model().mesh;
  state_.proxy = x;
  state_.proxy_position = surface_position(mesh, x) * stiffness_->model().length_scale_m;
  state_.normal = face_normal(mesh, x.triangle);
}

// Coulomb test at surface point x for the device at x_H (model units).
bool GodObject::within_cone(const SurfacePoint& x, const Eigen::Vector3d& x_H, double mu) const {
  const GFModel& m = stiffness_->model();
  const Eigen::Vector3d n = face_normal(m.mesh, x.triangle);
  const Eigen::Vector3d u = (x_H - surface_position(m.mesh, x)) * m.length_scale_m;
  const Eigen::Vector3d f = stiffness_->haptic_stiffness(x) * u;
  const double N = -f.dot(n);
  const double ft = (f + N * n).norm();
  return ft <= mu * std::max(N, 0.0) + 1e-12 * f.norm();
}

void GodObject::slide(const Eigen::Vector3d& x_H) {
  const TriangleMesh& mesh = stiffness_->model().mesh;
  const int start = state_.proxy.triangle;
  const SurfacePoint target = walk_closest_point(mesh, incident_, start, x_H);
  if (!within_cone(target, x_H, mu_k_)) {
    set_proxy(target);  // frictionless target (mu_k = 0, or anisotropic K^H)
    return;
  }
  const Eigen::Vector3d a = surface_position(mesh, state_.proxy), b = surface_position(mesh, target);
  SurfacePoint best = target;
  double lo = 0, hi = 1;  // not within the cone at lo, within at hi
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    const SurfacePoint p = walk_closest_point(mesh, incident_, start, a + mid * (b - a));
    if (within_cone(p, x_H, mu_k_)) hi = mid, best = p;
    else lo = mid;
  }
  set_proxy(best);
}

void GodObject::compute_force(const Eigen::Vector3d& x_H) {
  const GFModel& m = stiffness_->model();
  const Eigen::Vector3d u = x_H * m.length_scale_m - state_.proxy_position;  // u_H [m]
  if (u.dot(state_.normal) >= 0) {
    release();  // unilateral: the device is above the surface at the proxy
    return;
  }
  state_.contact_force = stiffness_->haptic_stiffness(state_.proxy) * u;  // f = K^H(x_C) u_H
  state_.device_force = -state_.contact_force;
}

const GodObjectState& GodObject::update(const Eigen::Vector3d& device_position_m) {
  if (!device_position_m.allFinite()) throw std::invalid_argument("GodObject::update: device position is not finite");
  const GFModel& m = stiffness_->model();
  const Eigen::Vector3d x_H = device_position_m / m.length_scale_m;
  if (!state_.in_contact) {
    if (external_collision_) return state_;  // the caller's collision detector starts contact
    const SurfacePoint p = closest_surface_point(m.mesh, x_H);
    const auto f = m.mesh.faces.col(p.triangle);
    const Eigen::Vector3d n =
        p.bary.minCoeff() > 1e-9
            ? face_normal(m.mesh, p.triangle)
            : Eigen::Vector3d(p.bary(0) * vertex_normals_.col(f(0)) + p.bary(1) * vertex_normals_.col(f(1)) +
                              p.bary(2) * vertex_normals_.col(f(2)));
    if ((x_H - surface_position(m.mesh, p)).dot(n) >= 0) return state_;  // outside: no contact
    begin_contact(p);
  }
  if ((x_H - surface_position(m.mesh, state_.proxy)).dot(state_.normal) >= 0) {
    release();
    return state_;
  }
  if (within_cone(state_.proxy, x_H, stuck_ ? mu_s_ : mu_k_)) {
    stuck_ = true;
    state_.sliding = false;
  } else {
    const Eigen::Vector3d before = state_.proxy_position;
    slide(x_H);
    // Kinetic only while the proxy actually moves: at the frictionless target an
    // anisotropic K^H can leave |f_t| > mu N with nowhere better to go.
    state_.sliding = (state_.proxy_position - before).norm() > 1e-12 * m.length_scale_m;
    stuck_ = !state_.sliding;
  }
  compute_force(x_H);
  return state_;
}

Eigen::Matrix3Xd GodObject::deformation() const {
  if (!state_.in_contact) return Eigen::Matrix3Xd::Zero(3, stiffness_->model().num_vertices());
  return stiffness_->displacements(state_.proxy, state_.contact_force);  // eq. 4.34
}

}  // namespace deformable_gf
