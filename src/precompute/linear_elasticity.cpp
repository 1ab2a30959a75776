#include "deformable_gf/precompute/linear_elasticity.h"

#include <Eigen/CholmodSupport>
#include <Eigen/LU>
#include <stdexcept>
#include <string>

namespace deformable_gf {

Eigen::Matrix<double, 6, 6> isotropic_elasticity(double G, double nu) {
  const double lambda = 2.0 * G * nu / (1.0 - 2.0 * nu);
  Eigen::Matrix<double, 6, 6> D = Eigen::Matrix<double, 6, 6>::Zero();
  D.topLeftCorner<3, 3>().setConstant(lambda);
  D.topLeftCorner<3, 3>().diagonal().array() += 2.0 * G;
  D.bottomRightCorner<3, 3>().diagonal().setConstant(G);
  return D;
}

void tet_strain_matrix(const TetMesh& mesh, int t, Eigen::Matrix<double, 6, 12>& B, double& volume) {
  const Eigen::Vector3d x0 = mesh.nodes.col(mesh.tets(0, t));
  Eigen::Matrix3d Dm;
  for (int k = 0; k < 3; ++k) Dm.col(k) = mesh.nodes.col(mesh.tets(k + 1, t)) - x0;
  const double det = Dm.determinant();
  volume = std::abs(det) / 6.0;
  if (!(volume > 0))
    throw std::runtime_error("degenerate tetrahedron " + std::to_string(t) + " (zero volume)");
  // Barycentric xi = Dm^-1 (x - x0), so grad N_{k+1} is row k of Dm^-1.
  const Eigen::Matrix3d inv = Dm.inverse();
  Eigen::Matrix<double, 3, 4> grad;
  grad.rightCols<3>() = inv.transpose();
  grad.col(0) = -grad.rightCols<3>().rowwise().sum();
  strain_matrix_from_gradients<4>(grad, B);
}

Eigen::SparseMatrix<double> assemble_stiffness(const TetMesh& mesh, double G, double nu) {
  const Eigen::Matrix<double, 6, 6> D = isotropic_elasticity(G, nu);
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(144 * mesh.tets.cols());
  Eigen::Matrix<double, 6, 12> B;
  for (int t = 0; t < mesh.tets.cols(); ++t) {
    double V = 0;
    tet_strain_matrix(mesh, t, B, V);
    const Eigen::Matrix<double, 12, 12> Ke = V * B.transpose() * D * B;
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b)
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j)
            trip.emplace_back(3 * mesh.tets(a, t) + i, 3 * mesh.tets(b, t) + j, Ke(3 * a + i, 3 * b + j));
  }
  const Eigen::Index n = 3 * mesh.nodes.cols();
  Eigen::SparseMatrix<double> K(n, n);
  K.setFromTriplets(trip.begin(), trip.end());
  return K;
}

Eigen::Matrix<double, 6, Eigen::Dynamic> tet_stresses(const TetMesh& mesh, double G, double nu,
                                                      const Eigen::Matrix3Xd& u) {
  const Eigen::Matrix<double, 6, 6> D = isotropic_elasticity(G, nu);
  Eigen::Matrix<double, 6, Eigen::Dynamic> s(6, mesh.tets.cols());
  Eigen::Matrix<double, 6, 12> B;
  for (int t = 0; t < mesh.tets.cols(); ++t) {
    double V = 0;
    tet_strain_matrix(mesh, t, B, V);
    Eigen::Matrix<double, 12, 1> ue;
    for (int a = 0; a < 4; ++a) ue.segment<3>(3 * a) = u.col(mesh.tets(a, t));
    s.col(t) = D * B * ue;
  }
  return s;
}

void partition_dofs(int num_nodes, const std::vector<int>& dirichlet, std::vector<int>& free_dofs,
                    std::vector<int>& fixed_dofs, std::vector<int>& dof_to_free) {
  std::vector<char> is_fixed(num_nodes, 0);
  for (int v : dirichlet) is_fixed.at(v) = 1;
  free_dofs.clear();
  fixed_dofs.clear();
  dof_to_free.assign(3 * num_nodes, -1);
  for (int v = 0; v < num_nodes; ++v)
    for (int k = 0; k < 3; ++k) {
      if (is_fixed[v]) continue;
      dof_to_free[3 * v + k] = static_cast<int>(free_dofs.size());
      free_dofs.push_back(3 * v + k);
    }
  for (int v : dirichlet)
    for (int k = 0; k < 3; ++k) fixed_dofs.push_back(3 * v + k);
}

Eigen::Matrix3Xd solve_dirichlet(const Eigen::SparseMatrix<double>& K, const std::vector<int>& dirichlet,
                                 const Eigen::Matrix3Xd& values, const Eigen::Matrix3Xd& forces,
                                 Eigen::Matrix3Xd* reactions) {
  const int N = static_cast<int>(K.rows() / 3);
  std::vector<int> free_dofs, fixed_dofs, dof_to_free;
  partition_dofs(N, dirichlet, free_dofs, fixed_dofs, dof_to_free);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(3 * N);
  for (size_t i = 0; i < dirichlet.size(); ++i) u.segment<3>(3 * dirichlet[i]) = values.col(i);
  const Eigen::VectorXd f = Eigen::Map<const Eigen::VectorXd>(forces.data(), 3 * N);
  // K_ff u_f = f_f - K_fd u_d
  std::vector<Eigen::Triplet<double>> tf;
  Eigen::VectorXd rhs(free_dofs.size());
  for (size_t i = 0; i < free_dofs.size(); ++i) rhs(i) = f(free_dofs[i]);
  for (int c = 0; c < K.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(K, c); it; ++it) {
      const int r = dof_to_free[it.row()], cf = dof_to_free[it.col()];
      if (r < 0) continue;
      if (cf >= 0) tf.emplace_back(r, cf, it.value());
      else rhs(r) -= it.value() * u(it.col());
    }
  // 64-bit indices, as in precompute_fem: CHOLMOD's int32 interface refuses large factors
  Eigen::SparseMatrix<double, Eigen::ColMajor, SuiteSparse_long> Kff(free_dofs.size(), free_dofs.size());
  Kff.setFromTriplets(tf.begin(), tf.end());
  Eigen::CholmodSupernodalLLT<decltype(Kff)> chol(Kff);
  if (chol.info() != Eigen::Success)
    throw std::runtime_error("stiffness matrix is not positive definite: the Dirichlet set "
                             "does not prevent rigid motion");
  const Eigen::VectorXd uf = chol.solve(rhs);
  for (size_t i = 0; i < free_dofs.size(); ++i) u(free_dofs[i]) = uf(i);
  if (reactions) {
    const Eigen::VectorXd Ku = K * u;
    reactions->resize(3, dirichlet.size());
    for (size_t i = 0; i < dirichlet.size(); ++i) reactions->col(i) = Ku.segment<3>(3 * dirichlet[i]);
  }
  return Eigen::Map<const Eigen::Matrix3Xd>(u.data(), 3, N);
}

}  // namespace deformable_gf
