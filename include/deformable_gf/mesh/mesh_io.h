// Mesh file input/output through assimp (no hand-written parsers).
#pragma once

#include <string>

#include "deformable_gf/mesh/triangle_mesh.h"

namespace deformable_gf {

/// Reads a triangle mesh (OBJ, PLY, STL, OFF and every other format assimp imports).
/// OFF files are read by read_off (off_file.h): triangles only, double precision, vertex
/// order kept, no merging.
/// Polygons are triangulated and coincident vertices merged, so STL soups become
/// indexed meshes; all meshes in the file are concatenated. `scale` multiplies
/// coordinates (e.g. 0.001 for a file in millimetres).
/// Throws std::runtime_error naming the file and assimp's reason on failure.
TriangleMesh read_mesh(const std::string& path, double scale = 1.0);

/// Writes a mesh; the format follows the extension: .obj, .ply, .stl.
/// (assimp has no OFF exporter, so .off is refused with a clear message.)
void write_mesh(const std::string& path, const TriangleMesh& mesh);

}  // namespace deformable_gf
