#include "deformable_gf/mesh/subdivision_connectivity.h"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>

namespace deformable_gf {
namespace {

// Canonical rotation of a face (smallest id first), keeping its orientation.
std::array<int, 3> canonical(int a, int b, int c) {
  if (b < a && b < c) return {b, c, a};
  if (c < a && c < b) return {c, a, b};
  return {a, b, c};
}

// One step down from `faces` (on vertices [0, n)); on success fills the coarse faces,
// coarse vertex count and parent edges of the odd vertices [n_c, n). Returns "" or why
// the step is impossible.
std::string coarsen(const Eigen::Matrix3Xd& vertices, const Eigen::Matrix3Xi& faces, int n, Eigen::Matrix3Xi& coarse, int& n_c,
                    std::vector<std::array<int, 2>>& parent) {
  const int F = static_cast<int>(faces.cols());
  if (F % 8 != 0) return "face count " + std::to_string(F) + " is not 4 x an even coarse face count";
  n_c = n - 3 * F / 8;  // V_l = V_{l-1} + E_{l-1}, E_{l-1} = 3 F_{l-1} / 2, F_{l-1} = F_l / 4
  if (n_c < 4) return "too few coarse vertices (" + std::to_string(n_c) + ")";
  // Parent edge of each odd vertex: its two neighbours with even (coarse) ids.
  std::vector<std::vector<int>> even_nb(n - n_c);
  for (int f = 0; f < F; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = faces(k, f), b = faces((k + 1) % 3, f);
      if (a < n_c && b < n_c)
        return "vertices " + std::to_string(a) + " and " + std::to_string(b) + " are both coarse but adjacent";
      if (a >= n_c && b < n_c) even_nb[a - n_c].push_back(b);
      if (b >= n_c && a < n_c) even_nb[b - n_c].push_back(a);
    }
  parent.assign(n - n_c, {-1, -1});
  std::map<std::pair<int, int>, int> midpoint;
  for (int m = 0; m < n - n_c; ++m) {
    auto& nb = even_nb[m];
    std::sort(nb.begin(), nb.end());
    nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
    if (nb.size() != 2)
      return "vertex " + std::to_string(m + n_c) + " has " + std::to_string(nb.size()) + " coarse neighbours, not 2";
    parent[m] = {nb[0], nb[1]};
    if (!midpoint.emplace(std::make_pair(nb[0], nb[1]), m + n_c).second)
      return "edge (" + std::to_string(nb[0]) + "," + std::to_string(nb[1]) + ") has two midpoints";
  }
  auto common = [&](int x, int y, int& out) {
    const auto& p = parent[x - n_c];
    const auto& q = parent[y - n_c];
    int c = 0;
    for (int i : p)
      for (int j : q)
        if (i == j) out = i, ++c;
    return c == 1;
  };
  // Centre faces (m_PQ, m_QR, m_RP) give the coarse face (P, Q, R) with its orientation.
  std::vector<std::array<int, 3>> cf;
  for (int f = 0; f < F; ++f) {
    const int a = faces(0, f), b = faces(1, f), c = faces(2, f);
    if (a < n_c || b < n_c || c < n_c) continue;
    int P, Q, R;
    if (!common(a, c, P) || !common(a, b, Q) || !common(b, c, R) || P == Q || Q == R || R == P)
      return "face " + std::to_string(f) + " is not the centre face of a 1-to-4 split";
    cf.push_back({P, Q, R});
  }
  if (static_cast<int>(cf.size()) * 4 != F) return "the centre faces are not one quarter of the faces";
  // The coarse faces must re-split into exactly the given faces.
  std::vector<std::array<int, 3>> given, resplit;
  for (int f = 0; f < F; ++f) given.push_back(canonical(faces(0, f), faces(1, f), faces(2, f)));
  for (const auto& t : cf) {
    int m[3];
    for (int k = 0; k < 3; ++k) {
      const auto it = midpoint.find(std::minmax(t[k], t[(k + 1) % 3]));
      if (it == midpoint.end()) return "a coarse edge has no midpoint vertex";
      m[k] = it->second;  // m[0] = m_PQ, m[1] = m_QR, m[2] = m_RP
    }
    resplit.push_back(canonical(t[0], m[0], m[2]));
    resplit.push_back(canonical(t[1], m[1], m[0]));
    resplit.push_back(canonical(t[2], m[2], m[1]));
    resplit.push_back(canonical(m[0], m[1], m[2]));
  }
  std::sort(given.begin(), given.end());
  std::sort(resplit.begin(), resplit.end());
  if (given != resplit) return "the faces are not the 1-to-4 split of the coarse faces";
  coarse.resize(3, static_cast<Eigen::Index>(cf.size()));
  for (size_t f = 0; f < cf.size(); ++f) coarse.col(f) << cf[f][0], cf[f][1], cf[f][2];
  TriangleMesh cm;
  cm.vertices = vertices.leftCols(n_c);  // for its orientation check
  cm.faces = coarse;
  const std::string closed = check_closed_manifold(cm);
  if (!closed.empty()) return "the coarse level is not a closed manifold: " + closed;
  return "";
}

}  // namespace

SubdivisionHierarchy recover_subdivision_hierarchy(const TriangleMesh& mesh, int min_levels) {
  SubdivisionHierarchy h;
  h.mesh = mesh;
  std::vector<Eigen::Matrix3Xi> faces{mesh.faces};  // finest first while coarsening
  std::vector<int> counts{mesh.num_vertices()};
  h.parent_edge.assign(mesh.num_vertices(), {-1, -1});
  std::string why;
  while (true) {
    Eigen::Matrix3Xi coarse;
    int n_c = 0;
    std::vector<std::array<int, 2>> parent;
    why = coarsen(mesh.vertices, faces.back(), counts.back(), coarse, n_c, parent);
    if (!why.empty()) break;
    std::copy(parent.begin(), parent.end(), h.parent_edge.begin() + n_c);
    faces.push_back(coarse);
    counts.push_back(n_c);
  }
  const int L = static_cast<int>(faces.size()) - 1;
  if (L < min_levels)
    throw std::invalid_argument("mesh has " + std::to_string(L) + " level(s) of subdivision connectivity, " +
                                std::to_string(min_levels) + " needed (" + why +
                                "): run gf_remesh first to make a semi-regular mesh");
  h.level_faces.assign(faces.rbegin(), faces.rend());
  h.level_vertex_count.assign(counts.rbegin(), counts.rend());
  h.vertex_level.assign(mesh.num_vertices(), 0);
  for (int l = 1; l <= L; ++l)
    for (int v = h.level_vertex_count[l - 1]; v < h.level_vertex_count[l]; ++v) h.vertex_level[v] = l;
  return h;
}

}  // namespace deformable_gf
