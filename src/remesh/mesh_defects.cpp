// Topological checks of a triangle mesh (the CGAL ones are in remesh_cgal.cpp).
#include <algorithm>
#include <map>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

#include "deformable_gf/remesh/mesh_defects.h"

namespace deformable_gf {
namespace {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) { parent[find(a)] = find(b); }
};

}  // namespace

TopologyDefects topology_defects(const TriangleMesh& mesh) {
  const int nv = mesh.num_vertices(), nf = mesh.num_faces();
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k)
      if (mesh.faces(k, f) < 0 || mesh.faces(k, f) >= nv)
        throw std::invalid_argument("face " + std::to_string(f) + " has vertex index " +
                                    std::to_string(mesh.faces(k, f)) + " outside [0, " + std::to_string(nv) + ")");
  TopologyDefects d;
  std::map<std::pair<int, int>, int> directed;    // (a, b) -> uses
  std::map<std::pair<int, int>, int> undirected;  // (min, max) -> faces
  std::vector<std::vector<int>> vertex_faces(nv);
  for (int f = 0; f < nf; ++f) {
    const int a = mesh.faces(0, f), b = mesh.faces(1, f), c = mesh.faces(2, f);
    if (a == b || b == c || a == c) {
      ++d.repeated_index_faces;
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      const int u = mesh.faces(k, f), w = mesh.faces((k + 1) % 3, f);
      ++directed[{u, w}];
      ++undirected[{std::min(u, w), std::max(u, w)}];
      vertex_faces[u].push_back(f);
    }
  }
  UnionFind boundary(nv);
  std::vector<char> on_boundary(nv, 0);
  for (const auto& [e, n] : undirected) {
    if (n == 1) {
      ++d.boundary_edges;
      boundary.unite(e.first, e.second);
      on_boundary[e.first] = on_boundary[e.second] = 1;
    } else if (n > 2) {
      ++d.non_manifold_edges;
    } else if (directed.count(e) && directed.at(e) == 2) {
      ++d.misoriented_edges;
    } else if (directed.count({e.second, e.first}) && directed.at({e.second, e.first}) == 2) {
      ++d.misoriented_edges;
    }
  }
  for (int v = 0; v < nv; ++v)
    if (on_boundary[v] && boundary.find(v) == v) ++d.holes;
  // A vertex is manifold when its faces form one fan: faces sharing an edge at v are joined.
  for (int v = 0; v < nv; ++v) {
    const std::vector<int>& fs = vertex_faces[v];
    if (fs.empty()) {
      ++d.unreferenced_vertices;
      continue;
    }
    UnionFind fan(static_cast<int>(fs.size()));
    std::unordered_map<int, int> seen;  // other vertex of an edge at v -> local face
    for (int i = 0; i < static_cast<int>(fs.size()); ++i)
      for (int k = 0; k < 3; ++k) {
        const int x = mesh.faces(k, fs[i]);
        if (x == v) continue;
        auto [it, inserted] = seen.emplace(x, i);
        if (!inserted) fan.unite(i, it->second);
      }
    int fans = 0;
    for (int i = 0; i < static_cast<int>(fs.size()); ++i) fans += fan.find(i) == i;
    if (fans > 1) ++d.non_manifold_vertices;
  }
  return d;
}

TriangleMesh drop_unreferenced_vertices(const TriangleMesh& mesh) {
  std::vector<int> map(mesh.num_vertices(), -1);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) map[mesh.faces(k, f)] = 0;
  int n = 0;
  for (int& m : map)
    if (m == 0) m = n++;
  TriangleMesh out;
  out.vertices.resize(3, n);
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (map[v] >= 0) out.vertices.col(map[v]) = mesh.vertices.col(v);
  out.faces = mesh.faces;
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) out.faces(k, f) = map[mesh.faces(k, f)];
  return out;
}

}  // namespace deformable_gf
