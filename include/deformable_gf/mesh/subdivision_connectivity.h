// Recovering the subdivision hierarchy (thesis 3.1.1) from a mesh file: meshes made
// by Loop subdivision or by gf_remesh keep nested vertex ids (level-l vertices are
// ids [0, n_l)), so the coarser levels follow from the connectivity alone. Wavelet
// and hierarchical-constraint code needs them for models loaded from disk.
#pragma once

#include "deformable_gf/mesh/loop_subdivision.h"

namespace deformable_gf {

/// Undoes 1-to-4 triangle splits as long as the connectivity allows: at each step the
/// last 3F/8 vertex ids must be edge midpoints (exactly two neighbours with smaller
/// ids, their parent edge), every face must be a corner or a centre face of a split,
/// and the coarse faces must re-split into exactly the given faces and form a closed,
/// manifold surface. Positions are not used (displaced subdivision moves them).
/// Returns the hierarchy with `mesh` = the input (levels() = 0 when no split is found).
/// Throws std::invalid_argument when fewer than `min_levels` levels are found, with a
/// message naming what failed and telling the user to run gf_remesh first.
SubdivisionHierarchy recover_subdivision_hierarchy(const TriangleMesh& mesh, int min_levels = 0);

}  // namespace deformable_gf
