#include <Eigen/SparseCholesky>
#include <stdexcept>

#include "cap_mesh.h"

namespace deformable_gf {

std::vector<double> harmonic_heights(const CapMesh& cap, const std::vector<char>& known, std::vector<double> height) {
  const int n = static_cast<int>(cap.points.size());
  std::vector<int> unknown(n, -1);
  int nu = 0;
  for (int p = 0; p < n; ++p)
    if (!known[p]) unknown[p] = nu++;
  if (nu == 0) return height;
  std::vector<Eigen::Triplet<double>> entries;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nu);
  for (const auto& t : cap.triangles)
    for (int i = 0; i < 3; ++i) {  // the angle at t[i] weighs the opposite edge
      const int a = t[(i + 1) % 3], b = t[(i + 2) % 3];
      const Eigen::Vector2d u = cap.points[a] - cap.points[t[i]], v = cap.points[b] - cap.points[t[i]];
      const double w = 0.5 * u.dot(v) / std::abs(u.x() * v.y() - u.y() * v.x());
      for (const auto& [p, q] : {std::pair{a, b}, std::pair{b, a}}) {
        if (unknown[p] < 0) continue;
        entries.emplace_back(unknown[p], unknown[p], w);
        if (unknown[q] >= 0) entries.emplace_back(unknown[p], unknown[q], -w);
        else rhs(unknown[p]) += w * height[q];
      }
    }
  Eigen::SparseMatrix<double> L(nu, nu);
  L.setFromTriplets(entries.begin(), entries.end());
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(L);
  if (ldlt.info() != Eigen::Success) throw std::logic_error("cap heights: the cap's Laplacian is singular");
  const Eigen::VectorXd h = ldlt.solve(rhs);
  for (int p = 0; p < n; ++p)
    if (unknown[p] >= 0) height[p] = h(unknown[p]);
  return height;
}

}  // namespace deformable_gf
