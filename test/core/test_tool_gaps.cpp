// RigidTool::gap_along (the gap of node-based contact, Bullet GJK/EPA + Newton) against
// analytic ray-sphere and ray-box (slab) intersections: outside, the distance to touch the
// tool along the direction, if within max_gap; inside, minus the distance to leave it
// against the direction.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <optional>
#include <random>

#include "deformable_gf/contact/rigid_tool.h"

using namespace deformable_gf;

namespace {

// Entry and exit parameters of the line x + t d through the shape, if it meets it.
struct Span {
  bool hit = false;
  double in = 0, out = 0;
};

Span sphere_span(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& x, const Eigen::Vector3d& d) {
  const double b = d.dot(x - c), cc = (x - c).squaredNorm() - r * r, disc = b * b - cc;
  if (disc < 0) return {};
  return {true, -b - std::sqrt(disc), -b + std::sqrt(disc)};
}

Span box_span(const Eigen::Isometry3d& T, const Eigen::Vector3d& h, const Eigen::Vector3d& x, const Eigen::Vector3d& d) {
  const Eigen::Vector3d o = T.inverse() * x, u = T.linear().transpose() * d;
  double in = -1e300, out = 1e300;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(u(k)) < 1e-15) {
      if (std::abs(o(k)) > h(k)) return {};
      continue;
    }
    double a = (-h(k) - o(k)) / u(k), b = (h(k) - o(k)) / u(k);
    if (a > b) std::swap(a, b);
    in = std::max(in, a);
    out = std::min(out, b);
  }
  if (in > out) return {};
  return {true, in, out};
}

// The gap gap_along should report, from the line's span.
std::optional<double> expected_gap(const Span& s, double max_gap) {
  if (!s.hit || s.out < 0) return std::nullopt;  // misses, or the shape is behind
  if (s.in >= 0) return s.in <= max_gap ? std::optional<double>(s.in) : std::nullopt;
  return s.in;  // inside: in < 0 is minus the distance back to the entry, i.e. to leave against d
}

void check(const RigidTool& tool, const std::function<Span(const Eigen::Vector3d&, const Eigen::Vector3d&)>& span,
           const char* name) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-0.08, 0.08);
  int hits = 0, far = 0, inside = 0;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d x(U(rng), U(rng), U(rng));
    const Eigen::Vector3d d = Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized();
    const double max_gap = 0.02 + std::abs(U(rng));
    const Span s = span(x, d);
    // points within rounding of the surface (grazing) are not a fair comparison
    if (s.hit && (std::abs(s.in) < 1e-6 || std::abs(s.out) < 1e-6 || s.out - s.in < 1e-6)) continue;
    const std::optional<double> want = expected_gap(s, max_gap);
    const std::optional<double> got = tool.gap_along(x, d, max_gap);
    ASSERT_EQ(got.has_value(), want.has_value())
        << name << " point " << x.transpose() << " dir " << d.transpose() << " max " << max_gap
        << (want ? " expected " + std::to_string(*want) : " expected none");
    if (!want) {
      far += s.hit && s.in > max_gap;
      continue;
    }
    EXPECT_NEAR(*got, *want, 1e-9) << name << " point " << x.transpose() << " dir " << d.transpose();
    ++hits;
    inside += *want < 0;
  }
  // the sample covers every case: hits from outside, points inside, entries beyond max_gap
  EXPECT_GT(hits - inside, 50) << name;
  EXPECT_GT(inside, 50) << name;
  EXPECT_GT(far, 50) << name;
}

}  // namespace

TEST(RigidToolGap, SphereMatchesTheAnalyticRayIntersection) {
  RigidTool s = RigidTool::sphere(0.03);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << 0.01, -0.02, 0.005;
  s.set_pose(T);
  check(s, [&](const Eigen::Vector3d& x, const Eigen::Vector3d& d) { return sphere_span(T.translation(), 0.03, x, d); },
        "sphere");
}

TEST(RigidToolGap, RotatedBoxMatchesTheSlabIntersection) {
  const Eigen::Vector3d h(0.01, 0.02, 0.03);
  RigidTool b = RigidTool::box(h);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.translation() << -0.01, 0.015, 0.0;
  b.set_pose(T);
  check(b, [&](const Eigen::Vector3d& x, const Eigen::Vector3d& d) { return box_span(T, h, x, d); }, "box");
}
