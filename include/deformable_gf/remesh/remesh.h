// Remeshing an arbitrary closed triangle mesh (e.g. a scan) into a semi-regular mesh with
// subdivision connectivity (thesis 3.1.1, 3.2.6): validate, fill holes, decimate to a
// coarse base mesh, Loop-subdivide L times, and move the new vertices of every level onto
// the original surface along the subdivision-surface normal (displaced subdivision / normal
// meshes, [LMH00, GVSS00]; the ray tests are Bullet's, through SurfaceRayCaster).
// Library deformable_gf_remesh (links deformable_gf_contact and CGAL).
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

#include "deformable_gf/mesh/loop_subdivision.h"
#include "deformable_gf/mesh/triangle_mesh.h"

namespace deformable_gf {

struct RemeshOptions {
  int base_faces = 640;       ///< target face count of the decimated base mesh (>= 4); the result has at most this many
  int levels = 3;             ///< Loop subdivision levels L (0..8)
  bool fill_holes = true;     ///< fill open boundaries (CGAL triangulate_refine_and_fair_hole); false: refuse them
  bool project_base = true;   ///< also move the base vertices onto the input surface along their normals
  double max_displacement = 0.05;  ///< bound on a vertex's move along its normal, relative to the bounding-box diagonal
                                   ///< (also never more than the vertex's parent edge length)
  double hausdorff_error = 1e-4;   ///< error bound of the Hausdorff distance, relative to the diagonal
  double max_hausdorff = 0.05;     ///< quality gate: largest two-sided Hausdorff distance output <-> input,
                                   ///< relative to the diagonal, in (0, 1]
  long long max_output_faces = 1000000;  ///< refused before any work when base_faces * 4^levels exceeds it
  bool allow_self_intersections = false;  ///< return an output that self-intersects instead of refusing it
};

struct RemeshReport {
  int input_vertices = 0, input_faces = 0;
  int unreferenced_vertices_dropped = 0;
  int holes_filled = 0, hole_boundary_edges = 0, hole_faces_added = 0;
  bool orientation_flipped = false;  ///< the input was inward-oriented and was reversed
  int base_vertices = 0, base_faces = 0;
  int output_vertices = 0, output_faces = 0;
  int displaced_vertices = 0;  ///< vertices moved onto the input surface by a ray hit
  int misses = 0;              ///< vertices with no hit within the bound (kept at the subdivision position)
  int closest_point_moves = 0; ///< of the displaced, moved to the closest surface point instead of along the normal
  int reverted = 0;            ///< moves taken back by the fold guard (vertex at the Loop prediction, the parent
                               ///< edge's midpoint, or for the base its decimated position)
  double max_move = 0;         ///< largest move along a normal (mesh units)
  int output_self_intersections = 0;  ///< intersecting face pairs of the output (CGAL), 0 when sound
  double bbox_diagonal = 0;
  double hausdorff = 0;                ///< two-sided Hausdorff distance output <-> (hole-filled) input
  double hausdorff_output_to_input = 0, hausdorff_input_to_output = 0;  ///< the one-sided parts
  double hausdorff_relative() const { return bbox_diagonal > 0 ? hausdorff / bbox_diagonal : 0; }
  double seconds = 0;  ///< wall time of remesh()

  /// Human-readable multi-line summary (one "key: value" per line, YAML-compatible).
  std::string to_yaml() const;
};

struct RemeshResult {
  SubdivisionHierarchy hierarchy;  ///< the output: nested vertex ids, levels 0..L, positions on the input surface
  TriangleMesh base;               ///< the base mesh (level 0, positions after projection)
  TriangleMesh surface;            ///< the input as fitted: hole-filled, unreferenced vertices dropped, outward
  RemeshReport report;
};

/// An output remesh() refuses: self-intersecting (unless allowed) or farther from the input
/// than max_hausdorff. The message names the measured value; `result` is the refused output.
struct RemeshRefused : std::runtime_error {
  RemeshRefused(const std::string& what, RemeshResult r) : std::runtime_error(what), result(std::move(r)) {}
  RemeshResult result;
};

/// Remeshes `input`. Throws std::invalid_argument with a message naming the problem for:
/// options out of range; an empty mesh, out-of-range indices or non-finite coordinates;
/// non-manifold input (edges with more than two faces, vertices whose faces do not form one
/// fan), inconsistently oriented faces; degenerate (zero-area) faces; self-intersections;
/// open boundaries when fill_holes is false (naming how many holes and boundary edges) or
/// when a hole cannot be filled; and a base mesh that is not closed, manifold and free of
/// self-intersections (suggesting a larger base_faces); an output of more than
/// max_output_faces faces (before any work). Throws RemeshRefused for an output that
/// self-intersects (CGAL exact test; allow_self_intersections overrides) or whose Hausdorff
/// distance from the input exceeds max_hausdorff of the bounding-box diagonal.
RemeshResult remesh(const TriangleMesh& input, const RemeshOptions& options);

/// What to suggest for a fitted mesh that self-intersects (CGAL's or TetGen's check):
/// "; try ..." with the options that change the fit.
std::string self_intersection_remedies(const RemeshOptions& options);

/// Vertex count after L Loop steps of a closed base mesh: V_L = V_0 + E_0 (4^L - 1) / 3.
long long loop_vertex_count(long long v0, long long e0, int levels);

}  // namespace deformable_gf
