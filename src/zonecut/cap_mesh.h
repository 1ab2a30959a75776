// Triangulation of a planar cross-section (the cap both zones of a cut share): CGAL's 2D
// constrained Delaunay triangulation of the boundary loops, refined to a size bound.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "deformable_gf/mesh/triangle_mesh.h"

namespace deformable_gf {

struct CapMesh {
  /// The input points first (same order), then the points the refinement added.
  std::vector<Eigen::Vector2d> points;
  /// Triangles inside the cross-section (odd nesting depth of the boundary loops),
  /// counter-clockwise in the plane's (u, v) coordinates.
  std::vector<std::array<int, 3>> triangles;
  /// Per input segment (a, b): the added points on it, in order from a to b. The
  /// refinement splits boundary segments it finds encroached; the surface triangles on
  /// those segments must be split at the same points.
  std::vector<std::vector<int>> segment_points;
};

/// Meshes the region bounded by `segments` (closed loops over `points`; a loop inside
/// another bounds a hole) with triangles of edge length about `spacing` and angles of
/// at least about 20 degrees (Delaunay_mesh_size_criteria_2). Throws
/// std::invalid_argument if the segments cross each other.
CapMesh mesh_cap(const std::vector<Eigen::Vector2d>& points, const std::vector<std::array<int, 2>>& segments,
                 double spacing);

/// Heights of the cap's points off its plane, `height` given where `known`: the rest
/// harmonic on the triangulation (cotangent weights of the planar triangles, which
/// reproduce heights linear in the plane exactly; a lifted cap so stays between its
/// boundary's lowest and highest points).
std::vector<double> harmonic_heights(const CapMesh& cap, const std::vector<char>& known, std::vector<double> height);

/// Whether two faces of the closed surface intersect other than at a shared vertex or
/// edge (CGAL's Polygon_mesh_processing::does_self_intersect).
bool self_intersects(const TriangleMesh& mesh);

}  // namespace deformable_gf
