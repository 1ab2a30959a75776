// OFF files with exact coordinates and the file's vertex order (semi-regular meshes rely on
// nested vertex ids). read_mesh reads .off with read_off: assimp keeps the order of an OFF
// file's vertices too (checked with Debian's assimp 5.2), but rounds coordinates to float32.
#pragma once

#include <string>
#include <vector>

#include "deformable_gf/mesh/triangle_mesh.h"

namespace deformable_gf {

/// Writes `mesh` as OFF text, vertices and faces in their order, with each line of
/// `comments` as a "# " line after the header. Full double precision (%.17g). Atomic
/// (common/atomic_file.h). Throws std::runtime_error naming the file when it cannot be written.
void write_off(const std::string& path, const TriangleMesh& mesh, const std::vector<std::string>& comments = {});

/// Reads an OFF file with CGAL's OFF reader, keeping the file's vertex and face order (no
/// merging). Throws std::runtime_error naming the file for unreadable input or a face that is
/// not a triangle or names a vertex outside the file's vertex list.
TriangleMesh read_off(const std::string& path);

}  // namespace deformable_gf
