// The surface being cut (plane_cut.cpp): its vertices, faces and, per cut, the side of
// every vertex. Plane cuts split at the plane; group cuts at the midpoints of the edges
// between two vertex groups. Both split a face the same way (split_face).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "deformable_gf/zonecut/plane_cut.h"

namespace deformable_gf::zonecut_detail {

using Edge = std::pair<int, int>;
inline Edge undirected(int a, int b) { return {std::min(a, b), std::max(a, b)}; }

std::string point_text(const Eigen::Vector3d& x);

/// One cut: a plane, or the boundary between two vertex groups (its cap is meshed on the
/// boundary's best-fit plane, then lifted off it).
struct CutInfo {
  std::string name;  ///< for messages: "plane 0", "the boundary between group 0 and the rest"
  bool planar = true;
  Eigen::Vector3d point = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  ///< group cuts: sum of crossed edges, negative to positive side
  double crossed_length = 0;                            ///< group cuts: their total length
};

struct Cutter {
  std::vector<Eigen::Vector3d> x;
  std::vector<std::array<int, 3>> faces;
  std::vector<std::vector<int>> side;  // side[k][v]: -1, 0 (on cut k), +1
  std::vector<char> interior;          // a cap's interior vertex (not on the surface)
  std::vector<CutInfo> cuts;

  int add_vertex(const Eigen::Vector3d& p, bool cap_interior);
  /// Splits every face that has vertices strictly on both sides of the plane (a new cut).
  void split_plane(const CutPlane& plane, const std::string& name, double snap);
  /// One cut per pair of labels that share an edge (`label` per vertex, names per label);
  /// every edge between two labels is split at its midpoint. Throws for a face whose
  /// three vertices carry three labels (boundaries that meet).
  void split_groups(const std::vector<int>& label, const std::vector<std::string>& label_names);
  int face_side(int k, int f) const;

 private:
  // The face's pieces on the negative and positive side of sign s (one of them a quad,
  // split along its shorter diagonal); point_on(a, b) is the new vertex on edge a-b.
  template <class PointOn>
  void split_face(const std::array<int, 3>& t, const std::vector<int>& s, PointOn&& point_on,
                  std::vector<std::array<int, 3>>& out);
};

/// The cap's frame for a group cut: the ring points' centroid and best-fit plane normal,
/// pointing along `direction`. Throws std::invalid_argument when the crossed edges run
/// mostly along that plane: the group is a patch on the surface, not a part of the solid.
void fit_cap_plane(CutInfo& cut, const std::vector<Eigen::Vector3d>& ring);

}  // namespace deformable_gf::zonecut_detail
