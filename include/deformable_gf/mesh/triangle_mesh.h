// Triangle surface mesh: vertices, faces, per-vertex areas (thesis eq. 2.5) and normals.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace deformable_gf {

/// A triangle mesh. Columns of `vertices` are positions; columns of `faces` are
/// counter-clockwise (outward-facing) vertex triples.
struct TriangleMesh {
  Eigen::Matrix3Xd vertices;
  Eigen::Matrix3Xi faces;

  int num_vertices() const { return static_cast<int>(vertices.cols()); }
  int num_faces() const { return static_cast<int>(faces.cols()); }
};

/// Nodal areas a_j = integral of the hat function phi_j over the surface (eq. 2.5):
/// one third of the area of every incident triangle. Returns one entry per vertex.
Eigen::VectorXd vertex_areas(const TriangleMesh& mesh);

/// Area-weighted unit vertex normals (zero vector for an isolated vertex).
Eigen::Matrix3Xd vertex_normals(const TriangleMesh& mesh);

/// Checks that the mesh is a closed, edge-manifold, consistently oriented surface
/// with valid indices and finite coordinates, as the FEM/BEM precompute needs.
/// Returns an empty string when it is, otherwise a message naming the first problem
/// (e.g. "open mesh: edge (3,7) has 1 incident face"). A negative enclosed volume (summed over
/// the connected components, each about one of its vertices) is reported as an outlier vertex
/// (farthest_outlier_vertex) when there is one, as the inward components when some are
/// outward, and otherwise as "mesh is oriented inward".
std::string check_closed_manifold(const TriangleMesh& mesh);

/// A vertex farther from the bounding box of all other vertices than that box's diagonal
/// (vertex -1 when there is none): a stray point, not a feature of the surface.
struct OutlierVertex {
  int vertex = -1;
  double distance = 0;       ///< from the other vertices' bounding box
  double rest_diagonal = 0;  ///< of that box
};
/// The farthest outlier vertex of the mesh, if any (O(V)).
OutlierVertex farthest_outlier_vertex(const TriangleMesh& mesh);

/// Signed enclosed volume (positive for outward-oriented closed meshes).
double enclosed_volume(const TriangleMesh& mesh);

/// Mean length of the faces' edges (an edge shared by two faces counts twice), in the
/// mesh's units; 0 for a mesh without faces.
double mean_edge_length(const TriangleMesh& mesh);

/// Axis-aligned bounding box.
void bounding_box(const TriangleMesh& mesh, Eigen::Vector3d& lo, Eigen::Vector3d& hi);

}  // namespace deformable_gf
