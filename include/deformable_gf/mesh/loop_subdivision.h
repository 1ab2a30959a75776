// Loop subdivision [Loo87] of a closed control mesh, keeping the subdivision
// hierarchy (thesis 2.1.2, 3.1.1): later wavelet and hierarchical-constraint code
// builds on the level of each vertex and the parent edge of each odd vertex.
#pragma once

#include <array>
#include <vector>

#include "deformable_gf/mesh/triangle_mesh.h"

namespace deformable_gf {

/// A mesh with subdivision connectivity. Vertex ids are nested: the vertices of
/// level l are ids [0, level_vertex_count[l]); a vertex created at level l > 0 is
/// "odd" at that level and was inserted on the edge parent_edge[v] of level l-1.
struct SubdivisionHierarchy {
  TriangleMesh mesh;                          ///< finest level (positions moved by Loop rules)
  std::vector<Eigen::Matrix3Xi> level_faces;  ///< faces of levels 0..L
  std::vector<int> level_vertex_count;        ///< vertices in levels 0..L (nested prefix)
  std::vector<int> vertex_level;              ///< level at which each vertex appears
  std::vector<std::array<int, 2>> parent_edge;  ///< {-1,-1} for level-0 vertices

  int levels() const { return static_cast<int>(level_faces.size()) - 1; }  ///< L
};

/// Applies `levels` steps of Loop subdivision (Loop's original even-vertex weights
/// beta = (5/8 - (3/8 + cos(2 pi / k) / 4)^2) / k). The control mesh must be closed
/// and manifold; throws std::invalid_argument naming the problem otherwise.
SubdivisionHierarchy loop_subdivide(const TriangleMesh& control, int levels);

/// The same mesh with its `drop` coarsest levels merged into the base: level `drop`
/// becomes level 0, so the wavelets see L - drop levels over a finer base (the base-size
/// trade-off of thesis 3.2.6). Throws std::invalid_argument unless 0 <= drop <= L.
SubdivisionHierarchy drop_coarse_levels(const SubdivisionHierarchy& h, int drop);

}  // namespace deformable_gf
