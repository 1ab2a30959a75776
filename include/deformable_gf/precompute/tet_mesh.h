// Tetrahedral meshing of a closed surface with TetGen.
#pragma once

#include <string>
#include <vector>

#include "deformable_gf/mesh/triangle_mesh.h"

namespace deformable_gf {

/// Volume mesh whose first `num_surface_nodes` nodes are the surface vertices, in order.
struct TetMesh {
  Eigen::Matrix3Xd nodes;
  Eigen::Matrix4Xi tets;  ///< corner nodes
  int num_surface_nodes = 0;
  /// Quadratic (10-node) tetrahedra only: the midside node of each tet's edges, in the
  /// order (0,1), (1,2), (2,0), (0,3), (1,3), (2,3) of its corners (CalculiX C3D10's);
  /// empty (0 columns) for linear tetrahedra.
  Eigen::Matrix<int, 6, Eigen::Dynamic> midsides;
  bool quadratic() const { return midsides.cols() > 0; }
};

/// The corner pairs of TetMesh::midsides' rows.
constexpr int kTetEdges[6][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};

struct TetOptions {
  double max_radius_edge_ratio = 1.5;  ///< TetGen -q quality bound
  double max_volume = 0;               ///< TetGen -a bound in mesh units^3; <= 0: none
  bool second_order = false;           ///< TetGen -o2: a midside node on every edge (TetMesh::midsides)
  /// Target edge length at each surface vertex (mesh units; TetGen -m, a sizing function
  /// interpolated into the interior), e.g. graded_interior_sizes. Empty: none.
  std::vector<double> surface_sizes;
};

/// Sizes for TetOptions::surface_sizes that grade the volume mesh away from `region`
/// (surface vertex ids, e.g. the contactable ones): h0 = 0.6 of the region's mean edge
/// length at its vertices, growing as h0 + grading * (distance to the nearest region vertex),
/// capped at a quarter of the surface's largest extent. Throws std::invalid_argument for
/// an empty region, an id out of range or a grading that is not positive.
std::vector<double> graded_interior_sizes(const TriangleMesh& surface, const std::vector<int>& region,
                                          double grading = 0.2);

/// What TetGen's error code (the int it throws) means.
std::string tetgen_reason(int code);

/// TetGen's self-intersection detection (-d) on a closed surface: empty if no two faces
/// intersect, otherwise how many do and one of them.
std::string find_self_intersections(const TriangleMesh& surface);

/// Tetrahedralises the interior of `surface` with TetGen ("pYQq..."): -Y keeps the
/// surface triangulation exactly, so every surface vertex is a node and the surface
/// gets no Steiner points. Throws std::runtime_error naming the problem if the
/// surface is not closed and manifold, self-intersects, or TetGen fails.
TetMesh tetrahedralize_surface(const TriangleMesh& surface, const TetOptions& options = {});

}  // namespace deformable_gf
