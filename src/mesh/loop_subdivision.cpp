#include "deformable_gf/mesh/loop_subdivision.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace deformable_gf {
namespace {

struct EdgeInfo {
  int new_vertex = -1;
  std::array<int, 2> opposite{-1, -1};
};

std::pair<int, int> key(int a, int b) { return a < b ? std::make_pair(a, b) : std::make_pair(b, a); }

// One Loop step: returns the refined mesh; appends hierarchy data for the odd vertices.
TriangleMesh loop_step(const TriangleMesh& m, std::vector<std::array<int, 2>>& parent_edge) {
  const int n = m.num_vertices();
  std::map<std::pair<int, int>, EdgeInfo> edges;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      auto& e = edges[key(m.faces(k, f), m.faces((k + 1) % 3, f))];
      (e.opposite[0] < 0 ? e.opposite[0] : e.opposite[1]) = m.faces((k + 2) % 3, f);
    }
  std::vector<std::vector<int>> nbrs(n);
  int next = n;
  for (auto& [ab, e] : edges) {
    e.new_vertex = next++;
    parent_edge.push_back({ab.first, ab.second});
    nbrs[ab.first].push_back(ab.second);
    nbrs[ab.second].push_back(ab.first);
  }
  TriangleMesh out;
  out.vertices.resize(3, next);
  for (int v = 0; v < n; ++v) {
    const double k = static_cast<double>(nbrs[v].size());
    const double c = 3.0 / 8.0 + 0.25 * std::cos(2.0 * M_PI / k);
    const double beta = (5.0 / 8.0 - c * c) / k;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int w : nbrs[v]) sum += m.vertices.col(w);
    out.vertices.col(v) = (1.0 - k * beta) * m.vertices.col(v) + beta * sum;
  }
  for (const auto& [ab, e] : edges)
    out.vertices.col(e.new_vertex) =
        0.375 * (m.vertices.col(ab.first) + m.vertices.col(ab.second)) +
        0.125 * (m.vertices.col(e.opposite[0]) + m.vertices.col(e.opposite[1]));
  out.faces.resize(3, 4 * m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f) {
    const int a = m.faces(0, f), b = m.faces(1, f), c = m.faces(2, f);
    const int ab = edges[key(a, b)].new_vertex, bc = edges[key(b, c)].new_vertex,
              ca = edges[key(c, a)].new_vertex;
    out.faces.col(4 * f + 0) << a, ab, ca;
    out.faces.col(4 * f + 1) << ab, b, bc;
    out.faces.col(4 * f + 2) << ca, bc, c;
    out.faces.col(4 * f + 3) << ab, bc, ca;
  }
  return out;
}

}  // namespace

SubdivisionHierarchy loop_subdivide(const TriangleMesh& control, int levels) {
  if (levels < 0) throw std::invalid_argument("loop_subdivide: levels must be >= 0, got " +
                                              std::to_string(levels));
  const std::string problem = check_closed_manifold(control);
  if (!problem.empty())
    throw std::invalid_argument("loop_subdivide: control mesh is not closed and manifold: " +
                                problem);
  SubdivisionHierarchy h;
  h.mesh = control;
  h.level_faces.push_back(control.faces);
  h.level_vertex_count.push_back(control.num_vertices());
  h.vertex_level.assign(control.num_vertices(), 0);
  h.parent_edge.assign(control.num_vertices(), {-1, -1});
  for (int l = 1; l <= levels; ++l) {
    h.mesh = loop_step(h.mesh, h.parent_edge);
    h.level_faces.push_back(h.mesh.faces);
    h.level_vertex_count.push_back(h.mesh.num_vertices());
    h.vertex_level.resize(h.mesh.num_vertices(), l);
  }
  return h;
}

SubdivisionHierarchy drop_coarse_levels(const SubdivisionHierarchy& h, int drop) {
  if (drop < 0 || drop > h.levels())
    throw std::invalid_argument("drop_coarse_levels: cannot drop " + std::to_string(drop) + " of the " +
                                std::to_string(h.levels()) + " levels");
  SubdivisionHierarchy out;
  out.mesh = h.mesh;
  out.level_faces.assign(h.level_faces.begin() + drop, h.level_faces.end());
  out.level_vertex_count.assign(h.level_vertex_count.begin() + drop, h.level_vertex_count.end());
  out.vertex_level = h.vertex_level;
  out.parent_edge = h.parent_edge;
  for (size_t v = 0; v < out.vertex_level.size(); ++v) {
    out.vertex_level[v] = std::max(0, h.vertex_level[v] - drop);
    if (out.vertex_level[v] == 0) out.parent_edge[v] = {-1, -1};  // now a base vertex
  }
  return out;
}

}  // namespace deformable_gf
