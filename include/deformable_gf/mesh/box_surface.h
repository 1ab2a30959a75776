// Triangulated surface of an axis-aligned box (verification problems: uniaxial bars,
// Boussinesq blocks).
#pragma once

#include "deformable_gf/mesh/triangle_mesh.h"

namespace deformable_gf {

/// Box [0, size_x] x [0, size_y] x [0, size_z] with a regular grid of cells(d) cells
/// along axis d on its faces (each grid square split into two triangles), outward
/// oriented, vertices shared along edges and corners.
TriangleMesh box_surface(const Eigen::Vector3d& size, const Eigen::Vector3i& cells);

}  // namespace deformable_gf
