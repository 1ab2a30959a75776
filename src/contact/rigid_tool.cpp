#include "deformable_gf/contact/rigid_tool.h"

#include <btBulletCollisionCommon.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpa2.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace deformable_gf {

struct RigidTool::Shape {
  std::unique_ptr<btConvexShape> shape;
};

namespace {

void positive(double v, const char* what) {
  if (!(std::isfinite(v) && v > 0)) throw std::invalid_argument(std::string("tool ") + what + " must be a positive length [m]");
}

btTransform to_bt(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d R = T.linear();
  btTransform t;
  t.setBasis(btMatrix3x3(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)));
  t.setOrigin(btVector3(T.translation().x(), T.translation().y(), T.translation().z()));
  return t;
}

Eigen::Vector3d to_eigen(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

template <class S, class... A>
std::shared_ptr<const RigidTool::Shape> make(A&&... args) {
  auto s = std::make_shared<RigidTool::Shape>();
  s->shape = std::make_unique<S>(std::forward<A>(args)...);
  s->shape->setMargin(0);  // exact surfaces: no rounded collision margin
  return s;
}

}  // namespace

RigidTool RigidTool::sphere(double r) {
  positive(r, "sphere radius");
  return RigidTool(make<btSphereShape>(r));
}

RigidTool RigidTool::box(const Eigen::Vector3d& h) {
  for (int k = 0; k < 3; ++k) positive(h(k), "box half extent");
  return RigidTool(make<btBoxShape>(btVector3(h.x(), h.y(), h.z())));
}

RigidTool RigidTool::cylinder(double r, double half_height) {
  positive(r, "cylinder radius");
  positive(half_height, "cylinder half height");
  return RigidTool(make<btCylinderShapeZ>(btVector3(r, r, half_height)));
}

RigidTool RigidTool::convex_hull(const Eigen::Matrix3Xd& points) {
  if (points.cols() < 4 || !points.allFinite())
    throw std::invalid_argument("convex tool needs at least 4 finite points");
  auto s = std::make_shared<RigidTool::Shape>();
  auto hull = std::make_unique<btConvexHullShape>();
  for (Eigen::Index i = 0; i < points.cols(); ++i) hull->addPoint(btVector3(points(0, i), points(1, i), points(2, i)), false);
  hull->recalcLocalAabb();
  hull->setMargin(0);
  s->shape = std::move(hull);
  return RigidTool(s);
}

ToolQuery RigidTool::query(const Eigen::Vector3d& p) const {
  btGjkEpaSolver2::sResults r;
  ToolQuery q;
  q.signed_distance = btGjkEpaSolver2::SignedDistance(btVector3(p.x(), p.y(), p.z()), 0, shape_->shape.get(), to_bt(pose_), r);
  q.surface_point = to_eigen(r.witnesses[0]);
  q.normal = to_eigen(r.normal).normalized();
  return q;
}

std::optional<double> RigidTool::ray_entry(const Eigen::Vector3d& o, const Eigen::Vector3d& dir, double max_t) const {
  return ray_entry_from(o, dir, max_t, query(o));
}

// Newton's method on the signed distance from the query q0 at t = 0 (which gap_along has
// already made: one GJK call less per vertex near a tool).
std::optional<double> RigidTool::ray_entry_from(const Eigen::Vector3d& o, const Eigen::Vector3d& dir, double max_t,
                                                ToolQuery q) const {
  // Tolerance relative to the tool's size: GJK/EPA distances are exact to rounding here.
  Eigen::Vector3d lo, hi;
  bounds(lo, hi);
  const double tol = 1e-10 * std::max((hi - lo).norm(), 1e-6);
  double t = 0;
  for (int it = 0; it < 100; ++it) {
    if (it) q = query(o + t * dir);
    if (q.signed_distance <= tol) return t;
    // The distance changes by at most |dt| along the ray, so a point farther than max_t
    // cannot be reached within it.
    if (q.signed_distance > max_t - t) return std::nullopt;
    // d/dt of the distance is n . dir (n: outward normal at the closest point); convex
    // along the line, so a non-negative slope while outside means the ray misses.
    const double slope = q.normal.dot(dir);
    if (!(slope < -1e-12)) return std::nullopt;
    const double step = q.signed_distance / -slope;
    t += step;
    if (t > max_t) return std::nullopt;
    if (step <= tol) return t;
  }
  return t;  // converged from below to within the last step
}

std::optional<double> RigidTool::gap_along(const Eigen::Vector3d& x, const Eigen::Vector3d& dir, double max_gap) const {
  const ToolQuery q = query(x);
  if (q.signed_distance >= 0) return ray_entry_from(x, dir, max_gap, q);
  // Inside: come back from beyond the tool along -dir; the entry of that ray is the exit.
  Eigen::Vector3d lo, hi;
  bounds(lo, hi);
  const double D = 1.01 * (hi - lo).norm() + 1e-9;
  const std::optional<double> t = ray_entry(x - D * dir, dir, D);
  if (!t) return 0.0;  // rounding at a grazing exit: the point sits on the surface
  return -(D - *t);
}

void RigidTool::bounds(Eigen::Vector3d& lo, Eigen::Vector3d& hi) const {
  btVector3 a, b;
  shape_->shape->getAabb(to_bt(pose_), a, b);
  lo = to_eigen(a);
  hi = to_eigen(b);
}

}  // namespace deformable_gf
