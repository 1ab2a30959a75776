// A sphere's geometry without Bullet, for checking the Bullet-backed queries.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>

namespace deformable_gf::test {

/// Signed distance of x to the sphere (c, r).
inline double sphere_distance(const Eigen::Vector3d& x, const Eigen::Vector3d& c, double r) { return (x - c).norm() - r; }

/// The gap of x along the unit direction n (the move along n that touches the sphere from
/// outside, or minus the move along -n that leaves it from inside); NaN when the ray along
/// n misses the sphere.
inline double sphere_gap(const Eigen::Vector3d& x, const Eigen::Vector3d& n, const Eigen::Vector3d& c, double r) {
  const Eigen::Vector3d d = x - c;
  const double b = d.dot(n), disc = b * b - (d.squaredNorm() - r * r);
  if (disc < 0) return std::numeric_limits<double>::quiet_NaN();
  if (d.norm() < r) return -(b + std::sqrt(disc));
  const double t = -b - std::sqrt(disc);
  return t >= 0 ? t : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace deformable_gf::test
