// Collision queries against an object's rest surface through Bullet (double precision):
// the triangle mesh as a btBvhTriangleMeshShape in a btCollisionWorld. Ray tests start
// point contacts (thesis 4.2.4, PointProbe); a sphere contact test finds the closest
// surface point. Kept behind this Eigen-only interface (Bullet is private to the library).
//
// Units: GFModel meshes are nondimensional; the caster works in metres,
// positions [m] = length_scale_m * mesh.vertices. Faces are counter-clockwise seen from
// outside (outward normal (v1 - v0) x (v2 - v0)).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>

#include "deformable_gf/haptics/surface_point.h"
#include "deformable_gf/mesh/triangle_mesh.h"

namespace deformable_gf {

/// A crossing of a segment with the surface.
struct SurfaceHit {
  SurfacePoint point;                                     ///< triangle id + barycentric coordinates
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< hit point [m]
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();      ///< outward unit face normal there
  double fraction = 0;   ///< along the segment, position = from + fraction (to - from), in [0, 1]
  bool entering = false; ///< the segment moves against the outward normal (into the object)
};

class SurfaceRayCaster {
 public:
  /// Builds the Bullet BVH of `mesh` scaled by `length_scale_m`. Throws
  /// std::invalid_argument for a non-positive or non-finite length scale, a mesh without
  /// triangles, non-finite vertices or out-of-range face indices.
  SurfaceRayCaster(const TriangleMesh& mesh, double length_scale_m);
  ~SurfaceRayCaster();
  SurfaceRayCaster(SurfaceRayCaster&&) noexcept;
  SurfaceRayCaster& operator=(SurfaceRayCaster&&) noexcept;
  SurfaceRayCaster(const SurfaceRayCaster&) = delete;
  SurfaceRayCaster& operator=(const SurfaceRayCaster&) = delete;

  /// The first surface crossing along the segment from -> to [m] (Bullet ray test,
  /// front and back faces), or nothing (also for from == to). Barycentric coordinates are
  /// those of the hit point on the hit triangle (projected onto it where Bullet's edge
  /// tolerance accepts a hit just outside an edge). Throws std::invalid_argument for
  /// non-finite input.
  /// Allocation: none in this code. Bullet's broadphase ray test reuses a traversal stack
  /// per thread kept in the broadphase; the first ray test on a thread sizes it (the
  /// constructor does so for its own thread), later calls on that thread do not allocate.
  /// Not meant to run concurrently on one instance.
  std::optional<SurfaceHit> first_hit(const Eigen::Vector3d& from_m, const Eigen::Vector3d& to_m) const;
  /// As first_hit, but only crossings that enter the object count (Bullet's
  /// kF_FilterBackfaces): the first entry, even after the segment left the object.
  std::optional<SurfaceHit> first_entry(const Eigen::Vector3d& from_m, const Eigen::Vector3d& to_m) const;

  /// The closest surface point to x [m] within max_distance_m (> 0), or nothing: a
  /// Bullet contact test of a sphere of that radius around x against the mesh gives the
  /// candidate triangles; the closest of them (exact point-triangle distance) is taken.
  /// Bullet allocates its collision algorithms and traversal stacks here. Throws
  /// std::invalid_argument for non-finite x or a non-positive or non-finite distance.
  std::optional<SurfacePoint> closest_point(const Eigen::Vector3d& x_m, double max_distance_m) const;

  /// Whether x [m] is inside the closed surface: Bullet ray tests from x in three fixed
  /// directions to beyond the bounding box; x is inside when most of the first crossings
  /// leave the object (robust to a ray grazing an edge). Throws for non-finite x.
  bool contains(const Eigen::Vector3d& x_m) const;

  /// The surface in metres, as Bullet holds it.
  const TriangleMesh& mesh_m() const;
  /// Length of the diagonal of the surface's bounding box [m].
  double bounding_diagonal_m() const;

  struct Impl;  ///< the Bullet world (opaque)

 private:
  std::optional<SurfaceHit> ray(const Eigen::Vector3d& from_m, const Eigen::Vector3d& to_m, bool entering_only,
                                const char* what) const;
  std::unique_ptr<Impl> impl_;
};

}  // namespace deformable_gf
