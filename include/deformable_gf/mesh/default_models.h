// The embedded default object: the thesis's "nodule" (Fig. A.1), the Loop
// subdivision surface of an octahedron, held on its bottom cap.
#pragma once

#include <vector>

#include "deformable_gf/mesh/loop_subdivision.h"

namespace deformable_gf {

/// Unit octahedron (vertices at +-e_x, +-e_y, +-e_z), outward oriented.
TriangleMesh octahedron();

/// Unit icosahedron (circumradius 1), outward oriented.
TriangleMesh icosahedron();

/// The nodule: `levels` Loop steps of an octahedron scaled to `radius` metres
/// (3 levels = 258 vertices, 4 levels = 1026).
SubdivisionHierarchy nodule(int levels = 3, double radius = 0.05);

/// The nodule's support: vertices in the bottom 15% of its height (z extent).
std::vector<int> nodule_fixed_vertices(const TriangleMesh& nodule_mesh);

}  // namespace deformable_gf
