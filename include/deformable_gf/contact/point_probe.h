// A 3-DOF point probe (thesis 4.2): point contact rendered with pressure masks and the
// surface stiffness K^H(x) (4.2.2-4.2.3, SurfaceStiffnessModel), a god-object proxy with
// Coulomb friction (4.2.4, GodObject), and contact detection by Bullet queries on the
// rest surface (SurfaceRayCaster) instead of the god object's brute-force search.
//
// One update for the device position x_H [m]:
//  - in contact: GodObject::update (friction, sliding, and the release test u_H . n_C >= 0).
//    If that releases the contact while x_H is still inside the object (possible on a
//    non-convex surface), contact restarts at the closest surface point.
//  - not in contact: the segment from the previous device position to x_H is ray-tested
//    (first crossing that enters the object); contact begins at that hit point and the
//    god object is updated for x_H.
//  - the first update (or the first after reset()) has no previous position: if x_H is
//    inside the object (SurfaceRayCaster::contains), contact begins at the closest surface
//    point.
// Units: SI, positions in the model frame [m].
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>

#include "deformable_gf/contact/surface_ray_caster.h"
#include "deformable_gf/haptics/god_object.h"

namespace deformable_gf {

class PointProbe {
 public:
  /// Coulomb coefficients as for GodObject (0 <= kinetic <= static). Throws
  /// std::invalid_argument for a null stiffness model or bad coefficients.
  PointProbe(std::shared_ptr<const SurfaceStiffnessModel> stiffness, double static_friction,
             double kinetic_friction);

  /// One haptic step; returns the new state. Throws std::invalid_argument for a
  /// non-finite position (state and previous position unchanged then).
  const GodObjectState& update(const Eigen::Vector3d& device_position_m);
  /// Releases the contact and forgets the previous device position.
  void reset();

  const GodObjectState& state() const { return god_.state(); }
  /// Displacements [m] of every vertex (3 x n) for the current contact force at the
  /// proxy (eq. 4.34 through the god object); zero when not in contact.
  Eigen::Matrix3Xd deformation() const { return god_.deformation(); }

  const GodObject& god_object() const { return god_; }
  const SurfaceRayCaster& ray_caster() const { return caster_; }
  /// The device position of the last accepted update, if any since construction or reset().
  const std::optional<Eigen::Vector3d>& previous_position() const { return previous_; }

 private:
  void begin_at_closest_point(const Eigen::Vector3d& x_m);

  std::shared_ptr<const SurfaceStiffnessModel> stiffness_;
  GodObject god_;
  SurfaceRayCaster caster_;
  std::optional<Eigen::Vector3d> previous_;
};

}  // namespace deformable_gf
