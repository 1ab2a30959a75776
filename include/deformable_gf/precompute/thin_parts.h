// Thin parts a surface mesh does not resolve: where the opposite side of a thin part
// (the other face of an ear, a fin, a blade) is closer to a vertex than an element
// size. The vertex-collocated BEM is close to degenerate there (docs/tools.md, "BEM
// quadrature and thin parts"), so precompute_bem reports them.
#pragma once

#include <limits>

#include "deformable_gf/mesh/triangle_mesh.h"

namespace deformable_gf {

struct ThinPartCheck {
  int vertices = 0;       ///< vertices whose thickness is below one element size
  int worst_vertex = -1;  ///< vertex of the smallest ratio (-1: none below 1)
  double worst_ratio = std::numeric_limits<double>::infinity();  ///< thickness / element size there (< 1, or inf)
};

/// For every vertex x with unit normal n_x: its thickness, the distance to the closest
/// point y of any face not around x that faces the other way (face normal . n_x < -0.5)
/// and lies behind x ((y - x) . n_x < 0, inside the body); its element size, the mean
/// length of its edges. Counts the vertices whose thickness / element size < 1 (thicknesses
/// of a size and more are not searched for). Brute force over faces with a box test.
ThinPartCheck under_resolved_thin_parts(const TriangleMesh& mesh);

}  // namespace deformable_gf
