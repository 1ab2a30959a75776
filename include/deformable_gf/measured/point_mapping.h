// Observed deformed-surface points -> vertex displacements (thesis 6.2: the measured
// displacement fields are registered to the vertices of the rest mesh). Each point is
// projected to the closest point of the rest surface (Bullet, contact/surface_ray_caster.h);
// the offset is a displacement sample at that point of its triangle. The vertex
// displacements are those whose linear interpolant over the triangles fits the samples
// in the least-squares sense (Eigen's sparse LDL^T). Without point correspondences this
// sees only the motion along the surface normal.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "deformable_gf/contact/surface_ray_caster.h"
#include "deformable_gf/measured/probe_measurements.h"

namespace deformable_gf {

struct PointMappingOptions {
  double max_distance_m = 0.01;  ///< points farther from the rest surface are ignored (outliers, background)
  double min_weight = 0.5;       ///< a vertex is observed when its samples' barycentric weights sum to at least this
};

/// The displacements of the vertices observed through `points_m` [m]. A vertex is
/// observed when the barycentric weights of the samples on its triangles sum to at least
/// min_weight; the others are left out. `caster` holds the rest surface in metres.
std::vector<ObservedDisplacement> map_points_to_vertices(const SurfaceRayCaster& caster,
                                                         const Eigen::Matrix3Xd& points_m,
                                                         const PointMappingOptions& options);

}  // namespace deformable_gf
