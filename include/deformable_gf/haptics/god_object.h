// A proxy ("god object", [ZS94]) for sliding point contact with Coulomb friction
// (thesis 4.2.4, Fig. 4.6), on the surface stiffness models of 4.2.2-4.2.3.
//
// The proxy is the static contact location x_C, kept on the rest surface in surface
// coordinates (triangle id + barycentric). The device at x_H is displaced by
// u_H = x_H - x_C, and the force it exerts on the object is f = K^H(x_C) u_H
// (eq. 4.33, 4.35); the device renders -f. The deformation shown is that of f applied
// at x_C through the elastic model (eq. 4.34), so u_H may differ from the elastic
// displacement when the clamp softened the contact.
//
// One update, kept simple on purpose:
//  1. Not in contact: the closest surface point x* to x_H (brute force, O(triangles));
//     contact starts there if x_H is below the surface, (x_H - x*) . n < 0. n is the face
//     normal if x* is inside a face, else the interpolated vertex normal (reliable on
//     smooth meshes; a real collision detector can call begin_contact instead, and with
//     external_collision this search is off: contact starts only through begin_contact,
//     as PointProbe does with Bullet ray tests).
//  2. In contact: with n_C the face normal at x_C, contact ends when u_H . n_C >= 0 (the
//     device left the surface: unilateral contact). Otherwise split f into the normal
//     load N = -f . n_C and the tangential part f_t = f + N n_C. The proxy sticks while
//     |f_t| <= mu N, with mu = mu_s while stuck and mu_k once sliding (Coulomb). If the
//     bound is exceeded, the proxy slides towards the frictionless target, the closest
//     surface point to x_H found by walking from the proxy's triangle, along the chord
//     projected back onto the surface, to the first point (bisection) where
//     |f_t| <= mu_k N holds, or all the way to the target. With mu = 0 the proxy thus sits
//     at the closest point. The proxy is stuck again as soon as it does not move.
// Simplifications: the closest point is the frictionless target, exact for isotropic
// K^H; an anisotropic K^H leaves a tangential force there that is rendered, not slid
// away. n_C jumps at triangle edges. The displayed god object is x_C + u(x_C) from
// deformation(), interpolated with the barycentric coordinates.
// The state is a mutable per-loop object over a shared read-only SurfaceStiffnessModel.
// Units: SI, positions in the model frame [m].
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "deformable_gf/haptics/surface_point.h"
#include "deformable_gf/haptics/surface_stiffness.h"

namespace deformable_gf {

struct GodObjectState {
  bool in_contact = false;
  bool sliding = false;  ///< the proxy moved in the last update (kinetic friction)
  SurfacePoint proxy;    ///< x_C (valid when in_contact)
  Eigen::Vector3d proxy_position = Eigen::Vector3d::Zero();  ///< x_C [m] on the rest surface
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();          ///< n_C, outward unit face normal at x_C
  Eigen::Vector3d contact_force = Eigen::Vector3d::Zero();   ///< f = K^H(x_C) u_H [N], on the object
  Eigen::Vector3d device_force = Eigen::Vector3d::Zero();    ///< -f [N], to render on the device
};

class GodObject {
 public:
  /// Coulomb coefficients: 0 <= kinetic_friction <= static_friction, finite. Throws
  /// std::invalid_argument otherwise or for a null stiffness model. With
  /// `external_collision` the caller starts every contact with begin_contact: update()
  /// out of contact then does nothing (no brute-force closest-point search).
  GodObject(std::shared_ptr<const SurfaceStiffnessModel> stiffness, double static_friction, double kinetic_friction,
            bool external_collision = false);

  /// One haptic step for the device position [m]; returns the new state. Throws
  /// std::invalid_argument for a non-finite position (the state is unchanged then).
  const GodObjectState& update(const Eigen::Vector3d& device_position_m);

  /// Starts (or moves) a contact at x, as a collision detector would; the proxy starts
  /// stuck and the force is computed at the next update. Throws std::invalid_argument for
  /// a bad surface point (check_surface_point).
  void begin_contact(const SurfacePoint& x);
  /// Ends the contact (zero force).
  void release();

  const GodObjectState& state() const { return state_; }
  /// Displacements [m] of every vertex (3 x n) for the current contact force at x_C
  /// (eq. 4.34); zero when not in contact.
  Eigen::Matrix3Xd deformation() const;

  double static_friction() const { return mu_s_; }
  double kinetic_friction() const { return mu_k_; }
  bool external_collision() const { return external_collision_; }

 private:
  bool within_cone(const SurfacePoint& x, const Eigen::Vector3d& x_H, double mu) const;
  void slide(const Eigen::Vector3d& x_H);
  void set_proxy(const SurfacePoint& x);
  void compute_force(const Eigen::Vector3d& x_H);

  std::shared_ptr<const SurfaceStiffnessModel> stiffness_;
  double mu_s_, mu_k_;
  bool external_collision_;
  std::vector<std::vector<int>> incident_;
  Eigen::Matrix3Xd vertex_normals_;
  bool stuck_ = true;
  GodObjectState state_;
};

}  // namespace deformable_gf
