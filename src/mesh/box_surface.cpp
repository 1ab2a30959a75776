#include "deformable_gf/mesh/box_surface.h"

#include <array>
#include <map>
#include <stdexcept>
#include <vector>

namespace deformable_gf {

TriangleMesh box_surface(const Eigen::Vector3d& size, const Eigen::Vector3i& cells) {
  if ((cells.array() < 1).any() || (size.array() <= 0).any())
    throw std::invalid_argument("box_surface: sizes must be positive and cells >= 1");
  std::map<std::array<int, 3>, int> id;  // boundary grid point -> vertex
  std::vector<Eigen::Vector3d> pts;
  std::vector<Eigen::Vector3i> tris;
  auto vertex = [&](std::array<int, 3> g) {
    auto it = id.find(g);
    if (it != id.end()) return it->second;
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) p(k) = size(k) * g[k] / cells(k);
    pts.push_back(p);
    return id[g] = static_cast<int>(pts.size()) - 1;
  };
  for (int d = 0; d < 3; ++d) {
    const int a = (d + 1) % 3, b = (d + 2) % 3;  // e_a x e_b = e_d
    for (int side = 0; side < 2; ++side)
      for (int i = 0; i < cells(a); ++i)
        for (int j = 0; j < cells(b); ++j) {
          auto p = [&](int di, int dj) {
            std::array<int, 3> g{};
            g[d] = side ? cells(d) : 0;
            g[a] = i + di;
            g[b] = j + dj;
            return vertex(g);
          };
          const int p00 = p(0, 0), p10 = p(1, 0), p11 = p(1, 1), p01 = p(0, 1);
          if (side) tris.emplace_back(p00, p10, p11), tris.emplace_back(p00, p11, p01);
          else tris.emplace_back(p00, p11, p10), tris.emplace_back(p00, p01, p11);
        }
  }
  TriangleMesh m;
  m.vertices.resize(3, pts.size());
  for (size_t i = 0; i < pts.size(); ++i) m.vertices.col(i) = pts[i];
  m.faces.resize(3, tris.size());
  for (size_t f = 0; f < tris.size(); ++f) m.faces.col(f) = tris[f];
  return m;
}

}  // namespace deformable_gf
