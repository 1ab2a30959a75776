// Points on a triangle mesh in surface coordinates (triangle id + barycentric
// coordinates), as a point-like contact is tracked at haptic rates (thesis 4.2.4,
// Fig. 4.6), and the closest-point queries that move such a point.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "deformable_gf/mesh/triangle_mesh.h"

namespace deformable_gf {

/// x = sum_k bary(k) * vertex(faces(k, triangle)).
struct SurfacePoint {
  int triangle = -1;
  Eigen::Vector3d bary = Eigen::Vector3d::Constant(1.0 / 3.0);
};

/// Throws std::invalid_argument (message starts with `what`) unless the triangle id is
/// in range and the barycentric coordinates are finite, >= -1e-9 and sum to 1 +- 1e-9.
void check_surface_point(const TriangleMesh& mesh, const SurfacePoint& p, const char* what);

/// Position of p in mesh units (no checks; call check_surface_point first).
Eigen::Vector3d surface_position(const TriangleMesh& mesh, const SurfacePoint& p);

/// Unit outward normal of triangle t (counter-clockwise faces).
Eigen::Vector3d face_normal(const TriangleMesh& mesh, int t);

/// Closest point of triangle t to x: barycentric coordinates (>= 0, sum 1).
Eigen::Vector3d closest_point_barycentric(const TriangleMesh& mesh, int t, const Eigen::Vector3d& x);

/// Closest point to x over all triangles, O(m). For starting a contact.
SurfacePoint closest_surface_point(const TriangleMesh& mesh, const Eigen::Vector3d& x);

/// Triangles incident to each vertex, for local searches.
std::vector<std::vector<int>> vertex_triangles(const TriangleMesh& mesh);

/// Local closest point to x by walking from triangle `start`: repeatedly take the closest
/// point over the triangles sharing a vertex with the current one until it stops
/// improving. Finds a local minimum of the distance near `start`, so a contact tracked
/// this way cannot jump to a far side of a thin object. `incident` = vertex_triangles(mesh).
SurfacePoint walk_closest_point(const TriangleMesh& mesh, const std::vector<std::vector<int>>& incident,
                                int start, const Eigen::Vector3d& x);

}  // namespace deformable_gf
