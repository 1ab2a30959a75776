// Zones and seams of a multizone model (thesis 5.1.1): several GF models ("zones") bonded
// along interfaces ("seams"). A zone is an immutable GF model placed rigidly in the object
// frame, or a rigid body (hybrid models, 5.1.5); a seam pairs interface vertices of two
// zones one to one (S12, S21 of 5.1.1).
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "deformable_gf/model/gf_model.h"

namespace deformable_gf {

struct Zone {
  /// An elastic zone: Zone{model, shear modulus, pose, name}; a rigid zone: no model and
  /// rigid_points set.
  Zone(std::shared_ptr<const GFModel> model_ = nullptr, double shear_modulus_pa_ = 0,
       const Eigen::Isometry3d& pose_ = Eigen::Isometry3d::Identity(), std::string name_ = "")
      : model(std::move(model_)), shear_modulus_pa(shear_modulus_pa_), pose(pose_), name(std::move(name_)) {}

  std::shared_ptr<const GFModel> model;
  double shear_modulus_pa = 0;  ///< G of this zone's material (the GFs are for G = 1)
  /// Rigid transform of the zone's model frame (the model's mesh times its length scale,
  /// in metres) into the object frame.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  std::string name;  ///< used in error messages; "zone <index>" when empty
  /// A rigid zone (5.1.5: a bone, a jaw, a robot link) has no model: these are its seam
  /// points [m] in its own frame, moved only by `pose`. Empty for an elastic zone.
  Eigen::Matrix3Xd rigid_points;
};

/// True for a rigid zone (no model, rigid_points given).
inline bool is_rigid(const Zone& zone) { return !zone.model && zone.rigid_points.cols() > 0; }

/// How the seam vertices enter each zone's reference BVP.
enum class SeamKind {
  Traction,  ///< free (traction) in each zone's RBVP: bonded by seam forces (5.1.2, eq. 5.6-5.8)
  Held,      ///< fixed (displacement) in each zone's RBVP: bonded by seam displacements (5.1.3, eq. 5.11-5.22)
};

/// A seam: vertices_a[j] of zone_a and vertices_b[j] of zone_b are the same interface
/// vertex. A traction seam's vertices are free in both zones' RBVPs; a held seam's are
/// fixed in both (or, on a rigid zone, its rigid_points).
struct Seam {
  int zone_a = -1, zone_b = -1;
  std::vector<int> vertices_a, vertices_b;
  SeamKind kind = SeamKind::Traction;
};

/// The zone's rest surface in the object frame, in metres (a rigid zone: its points, no
/// faces).
TriangleMesh zone_surface_m(const Zone& zone);

/// One vertex (a rigid zone: one point) of zone_surface_m, without copying the surface.
Eigen::Vector3d zone_point_m(const Zone& zone, int vertex);

/// The zone's name for messages: its name, or "zone <index>".
std::string zone_label(const Zone& zone, int index);

}  // namespace deformable_gf
