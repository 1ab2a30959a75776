// Choosing surface vertices: the fixed (support) region of a reference BVP, contact
// regions, etc. Each returns sorted, unique vertex ids.
#pragma once

#include <string>
#include <vector>

#include "deformable_gf/mesh/triangle_mesh.h"

namespace deformable_gf {

/// Vertices with n . x <= offset (the half-space below a plane; n need not be unit).
std::vector<int> select_below_plane(const TriangleMesh& mesh, const Eigen::Vector3d& normal,
                                    double offset);

/// Vertices inside the axis-aligned box [lo, hi].
std::vector<int> select_in_box(const TriangleMesh& mesh, const Eigen::Vector3d& lo,
                               const Eigen::Vector3d& hi);

/// Vertices whose coordinate along `axis` (0,1,2) lies in the lowest `fraction` of the
/// mesh's extent along that axis (e.g. the bottom 10% in z).
std::vector<int> select_bottom_fraction(const TriangleMesh& mesh, int axis, double fraction);

/// A selection's region as a volume, in the mesh's units: the half-space n . x <= offset
/// or the box [lo, hi] (the FEM precompute can hold the tetrahedral nodes inside it).
struct RegionVolume {
  bool box = false;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ(), lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  double offset = 0;
  /// The same test the selections above make on the vertices.
  bool contains(const Eigen::Vector3d& x) const;
  /// "n.x <= d, n = (a, b, c), d = ..." or "box (x0, y0, z0)-(x1, y1, z1)", all digits kept.
  std::string describe() const;
};
RegionVolume below_plane_volume(const Eigen::Vector3d& normal, double offset);
RegionVolume box_volume(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);
/// The half-space select_bottom_fraction selects.
RegionVolume bottom_fraction_volume(const TriangleMesh& mesh, int axis, double fraction);

/// Reads whitespace- or comma-separated vertex ids from a text file ('#' starts a comment).
/// Throws std::runtime_error naming the file, the bad token, or an id outside [0, n).
std::vector<int> read_vertex_list(const std::string& path, int num_vertices);

}  // namespace deformable_gf
