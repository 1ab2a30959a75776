#include "deformable_gf/measured/laplace_fill.h"

#include <Eigen/SparseCholesky>
#include <stdexcept>

namespace deformable_gf {

Eigen::SparseMatrix<double> uniform_laplacian(const TriangleMesh& mesh) {
  const int n = mesh.num_vertices();
  std::vector<Eigen::Triplet<double>> t;
  Eigen::SparseMatrix<double> A(n, n);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = mesh.faces(c, f), b = mesh.faces((c + 1) % 3, f);
      t.emplace_back(a, b, 1.0);
      t.emplace_back(b, a, 1.0);
    }
  A.setFromTriplets(t.begin(), t.end());
  for (int k = 0; k < A.outerSize(); ++k)  // an edge is in two faces: weight 1, not 2
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, k); it; ++it) it.valueRef() = 1.0;
  Eigen::SparseMatrix<double> L(n, n);
  std::vector<Eigen::Triplet<double>> l;
  for (int k = 0; k < A.outerSize(); ++k) {
    double deg = 0;
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, k); it; ++it) {
      l.emplace_back(it.row(), it.col(), -1.0);
      deg += 1;
    }
    l.emplace_back(k, k, deg);
  }
  L.setFromTriplets(l.begin(), l.end());
  return L;
}

int laplace_fill(const Eigen::SparseMatrix<double>& L, const std::vector<char>& known,
                 Eigen::Ref<Eigen::MatrixXd> values) {
  const int n = static_cast<int>(L.rows());
  if (static_cast<int>(known.size()) != n || values.rows() != n)
    throw std::invalid_argument("laplace_fill: one known flag and one value row per vertex are needed");
  std::vector<int> pos(n, -1), unknown;
  for (int v = 0; v < n; ++v)
    if (!known[v]) {
      pos[v] = static_cast<int>(unknown.size());
      unknown.push_back(v);
    }
  if (unknown.empty()) return 0;
  // Components of the unknown vertices that touch no known vertex make L_UU singular:
  // found by a flood fill from the unknown vertices next to known ones, set to zero.
  std::vector<char> reached(n, 0);
  std::vector<int> stack;
  for (int v : unknown)
    for (Eigen::SparseMatrix<double>::InnerIterator it(L, v); it; ++it)
      if (it.row() != v && known[it.row()] && !reached[v]) {
        reached[v] = 1;
        stack.push_back(v);
      }
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    for (Eigen::SparseMatrix<double>::InnerIterator it(L, v); it; ++it)
      if (!known[it.row()] && !reached[it.row()]) {
        reached[it.row()] = 1;
        stack.push_back(static_cast<int>(it.row()));
      }
  }
  int isolated = 0;
  std::vector<int> solve_pos(n, -1), solved;
  for (int v : unknown) {
    if (reached[v]) {
      solve_pos[v] = static_cast<int>(solved.size());
      solved.push_back(v);
    } else {
      values.row(v).setZero();
      ++isolated;
    }
  }
  if (solved.empty()) return isolated;
  const int m = static_cast<int>(solved.size());
  std::vector<Eigen::Triplet<double>> t;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(m, values.cols());
  for (int i = 0; i < m; ++i) {
    const int v = solved[i];
    for (Eigen::SparseMatrix<double>::InnerIterator it(L, v); it; ++it) {
      const int u = static_cast<int>(it.row());
      if (solve_pos[u] >= 0) t.emplace_back(i, solve_pos[u], it.value());
      else if (known[u]) rhs.row(i) -= it.value() * values.row(u);
    }
  }
  Eigen::SparseMatrix<double> Luu(m, m);
  Luu.setFromTriplets(t.begin(), t.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(Luu);
  if (ldlt.info() != Eigen::Success) throw std::runtime_error("laplace_fill: the Laplacian block is not factorizable");
  const Eigen::MatrixXd x = ldlt.solve(rhs);
  for (int i = 0; i < m; ++i) values.row(solved[i]) = x.row(i);
  return isolated;
}

}  // namespace deformable_gf
