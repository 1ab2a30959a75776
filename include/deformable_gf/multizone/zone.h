// Zones and seams of a multizone model (thesis 5.1.1): several GF models ("zones") bonded
// along interfaces ("seams"). A zone is an immutable GF model placed rigidly in the object
// frame; a seam pairs interface vertices of two zones one to one (S12, S21 of 5.1.1).
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "deformable_gf/model/gf_model.h"

namespace deformable_gf {

struct Zone {
  std::shared_ptr<const GFModel> model;
  double shear_modulus_pa = 0;  ///< G of this zone's material (the GFs are for G = 1)
  /// Rigid transform of the zone's model frame (the model's mesh times its length scale,
  /// in metres) into the object frame.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  std::string name;  ///< used in error messages; "zone <index>" when empty
};

/// A traction seam (5.1.2): vertices_a[j] of zone_a and vertices_b[j] of zone_b are the
/// same interface vertex. Every seam vertex is free (traction) in its zone's reference BVP.
struct Seam {
  int zone_a = -1, zone_b = -1;
  std::vector<int> vertices_a, vertices_b;
};

/// The zone's rest surface in the object frame, in metres.
TriangleMesh zone_surface_m(const Zone& zone);

/// The zone's name for messages: its name, or "zone <index>".
std::string zone_label(const Zone& zone, int index);

}  // namespace deformable_gf
