// Surface stiffness from vertex stiffnesses, and the deformation of a point load on a
// triangle (thesis 4.2.3).
//
// K(x) = sum_i phi_i(x) K_i (eq. 4.33): at a point with barycentric coordinates b on
// a triangle (i1, i2, i3), K(x) = b1 K_i1 + b2 K_i2 + b3 K_i3, continuous over the
// surface. The matching global solution for the force f at x is
//   v = sum_i Lambda^i b_i f   (eq. 4.34),
// the barycentric shares b_i f spread by the masks of the three vertices (App. C,
// eq. C.8). A share at a vertex held by the support goes into the support directly.
//
// Units: SI (stiffness N/m, force N, displacement m, radius m, G Pa).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "deformable_gf/haptics/pressure_mask.h"
#include "deformable_gf/haptics/surface_point.h"
#include "deformable_gf/model/gf_model.h"

namespace deformable_gf {

/// K(x) = sum_k b_k K_{face(k)} (eq. 4.33). `K` has one entry per mesh vertex. Throws
/// std::invalid_argument for a size mismatch or a bad surface point (check_surface_point).
Eigen::Matrix3d interpolate_stiffness(const TriangleMesh& mesh, const std::vector<Eigen::Matrix3d>& K,
                                      const SurfacePoint& x);

/// Displacements [m] of every vertex (3 x n) for the force [N] at x (eq. 4.34). `masks`
/// has one entry per vertex (empty at fixed vertices, as vertex_pressure_masks gives; an
/// empty mask at a free vertex: its share goes to the support, as at a fixed vertex).
/// Throws std::invalid_argument for a bad G, surface point, mask list or force.
Eigen::Matrix3Xd point_load_displacements(const GFModel& model, double shear_modulus_pa,
                                          const std::vector<PressureMask>& masks, const SurfacePoint& x,
                                          const Eigen::Vector3d& force);

/// Everything a point-contact haptic loop needs, precomputed once per model and material
/// (O(n |M|) GF lookups); read-only afterwards, so one instance can serve several loops.
class SurfaceStiffnessModel {
 public:
  /// `mask_radius_m`: pressure-mask radius r (eq. 4.24, think of it as the probe tip size);
  /// `rigid_stiffness`: k_rigid [N/m], used at support vertices (4.31-4.32) and as the
  /// haptic clamp's |K^R| (4.35), i.e. the stiffest the device renders. Throws
  /// std::invalid_argument for a null or invalid model, or a non-positive G, radius or k_rigid.
  SurfaceStiffnessModel(std::shared_ptr<const GFModel> model, double shear_modulus_pa, double mask_radius_m,
                        double rigid_stiffness);
  /// The same with the vertices' masks given, one per vertex: e.g. the coarse masks of a
  /// constraint level (multires/coarse_point_mask.h, thesis 5.3) over that level's GF
  /// model. An empty mask at a free vertex means its whole coarse patch is held: it
  /// renders as the support does (K^R) and its share of a point load deforms nothing.
  /// Throws as above, and for masks of the wrong count.
  SurfaceStiffnessModel(std::shared_ptr<const GFModel> model, double shear_modulus_pa, std::vector<PressureMask> masks,
                        double mask_radius_m, double rigid_stiffness);

  const GFModel& model() const { return *model_; }
  double shear_modulus() const { return G_; }
  double mask_radius() const { return radius_; }
  double rigid_stiffness() const { return k_rigid_; }

  const std::vector<PressureMask>& masks() const { return masks_; }
  /// K_i: K^E_i at free vertices (4.29), K^R at support vertices (4.32).
  const std::vector<Eigen::Matrix3d>& vertex_stiffness() const { return K_; }
  /// K^H_i = alpha_i K_i (4.35), spectral norm <= rigid_stiffness().
  const std::vector<Eigen::Matrix3d>& haptic_vertex_stiffness() const { return KH_; }

  /// K(x) (4.33) and K^H(x) at a surface point; throw like interpolate_stiffness.
  Eigen::Matrix3d stiffness(const SurfacePoint& x) const { return interpolate_stiffness(model_->mesh, K_, x); }
  Eigen::Matrix3d haptic_stiffness(const SurfacePoint& x) const { return interpolate_stiffness(model_->mesh, KH_, x); }

  /// Global displacements [m] for the force [N] at x (4.34).
  Eigen::Matrix3Xd displacements(const SurfacePoint& x, const Eigen::Vector3d& force) const {
    return point_load_displacements(*model_, G_, masks_, x, force);
  }

 private:
  std::shared_ptr<const GFModel> model_;
  double G_, radius_, k_rigid_;
  std::vector<PressureMask> masks_;
  std::vector<Eigen::Matrix3d> K_, KH_;
};

}  // namespace deformable_gf
