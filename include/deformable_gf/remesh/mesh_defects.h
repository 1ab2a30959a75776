// Checks of a triangle mesh before remeshing: topology (own code, edge and vertex fans) and
// geometry (CGAL: degenerate faces, self-intersections), and the CGAL operations gf_remesh
// needs (hole filling, decimation, Hausdorff distance), behind an Eigen-only interface so
// that CGAL stays in one translation unit (src/remesh/remesh_cgal.cpp).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "deformable_gf/mesh/triangle_mesh.h"

namespace deformable_gf {

struct TopologyDefects {
  int boundary_edges = 0;          ///< edges with one incident face
  int holes = 0;                   ///< closed loops of boundary edges
  int non_manifold_edges = 0;      ///< edges with more than two incident faces
  int non_manifold_vertices = 0;   ///< vertices whose incident faces form more than one fan
  int misoriented_edges = 0;       ///< interior edges used twice in the same direction
  int unreferenced_vertices = 0;   ///< vertices in no face
  int repeated_index_faces = 0;    ///< faces naming one vertex twice
};

/// Counts the topological defects (indices must be valid; throws std::invalid_argument
/// naming the first face with an out-of-range index otherwise).
TopologyDefects topology_defects(const TriangleMesh& mesh);

/// Removes vertices no face references (keeping the order of the others).
TriangleMesh drop_unreferenced_vertices(const TriangleMesh& mesh);

/// Faces with zero area (collinear corners; CGAL exact predicate).
int count_degenerate_faces(const TriangleMesh& mesh);
/// Pairs of faces that intersect other than at shared vertices/edges (CGAL exact predicates).
std::vector<std::pair<int, int>> self_intersecting_faces(const TriangleMesh& mesh);
inline int count_self_intersections(const TriangleMesh& mesh) {
  return static_cast<int>(self_intersecting_faces(mesh).size());
}

/// Fills every hole of an edge-manifold, consistently oriented mesh with
/// CGAL::Polygon_mesh_processing::triangulate_refine_and_fair_hole (new vertices appended).
/// Returns the number of faces added; `holes` gets the number of holes filled. Throws
/// std::runtime_error naming the hole (boundary edge count) that could not be filled.
TriangleMesh fill_holes(const TriangleMesh& mesh, int& holes, int& faces_added);

/// Decimates a closed manifold mesh to at most `target_faces` faces by edge collapse
/// (CGAL Surface_mesh_simplification, Garland-Heckbert plane quadrics, bounded normal change).
TriangleMesh decimate(const TriangleMesh& mesh, int target_faces);

/// One-sided Hausdorff distance max_{x in a} d(x, b), within `error_bound` (absolute), by
/// CGAL's bounded-error Hausdorff distance.
double hausdorff_one_sided(const TriangleMesh& a, const TriangleMesh& b, double error_bound);

}  // namespace deformable_gf
