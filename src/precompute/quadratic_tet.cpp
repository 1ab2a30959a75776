#include "deformable_gf/precompute/quadratic_tet.h"

#include <Eigen/LU>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "deformable_gf/precompute/linear_elasticity.h"

namespace deformable_gf {
namespace {

// Gradients of the barycentric coordinates (3 x 4, constant on the tet) and its volume.
void barycentric_gradients(const TetMesh& mesh, Eigen::Index t, Eigen::Matrix<double, 3, 4>& grad, double& volume) {
  const Eigen::Vector3d x0 = mesh.nodes.col(mesh.tets(0, t));
  Eigen::Matrix3d Dm;
  for (int k = 0; k < 3; ++k) Dm.col(k) = mesh.nodes.col(mesh.tets(k + 1, t)) - x0;
  volume = std::abs(Dm.determinant()) / 6.0;
  if (!(volume > 0)) throw std::runtime_error("degenerate tetrahedron " + std::to_string(t) + " (zero volume)");
  grad.rightCols<3>() = Dm.inverse().transpose();
  grad.col(0) = -grad.rightCols<3>().rowwise().sum();
}

}  // namespace

Eigen::SparseMatrix<double> assemble_quadratic_stiffness(const TetMesh& mesh, double G, double nu) {
  if (!mesh.quadratic()) throw std::invalid_argument("assemble_quadratic_stiffness: the mesh has no midside nodes");
  const Eigen::Matrix<double, 6, 6> D = isotropic_elasticity(G, nu);
  // 4-point Gauss rule on the tetrahedron (degree 2): barycentric (a, b, b, b) and
  // permutations, equal weights V/4.
  const double a = 0.5854101966249685, b = 0.1381966011250105;
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(900 * static_cast<size_t>(mesh.tets.cols()));
  Eigen::Matrix<double, 3, 4> gL;
  Eigen::Matrix<double, 3, 10> gN;
  Eigen::Matrix<double, 6, 30> B;
  int node[10];
  for (Eigen::Index t = 0; t < mesh.tets.cols(); ++t) {
    double V = 0;
    barycentric_gradients(mesh, t, gL, V);
    for (int k = 0; k < 4; ++k) node[k] = mesh.tets(k, t);
    for (int e = 0; e < 6; ++e) node[4 + e] = mesh.midsides(e, t);
    Eigen::Matrix<double, 30, 30> Ke = Eigen::Matrix<double, 30, 30>::Zero();
    for (int q = 0; q < 4; ++q) {
      double L[4] = {b, b, b, b};
      L[q] = a;
      // N_i = L_i (2 L_i - 1) at the corners, N_ij = 4 L_i L_j at the midside nodes
      for (int i = 0; i < 4; ++i) gN.col(i) = (4 * L[i] - 1) * gL.col(i);
      for (int e = 0; e < 6; ++e) {
        const int i = kTetEdges[e][0], j = kTetEdges[e][1];
        gN.col(4 + e) = 4 * (L[i] * gL.col(j) + L[j] * gL.col(i));
      }
      strain_matrix_from_gradients<10>(gN, B);
      Ke.noalias() += (V / 4) * B.transpose() * D * B;
    }
    for (int m = 0; m < 10; ++m)
      for (int n = 0; n < 10; ++n)
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) trip.emplace_back(3 * node[m] + i, 3 * node[n] + j, Ke(3 * m + i, 3 * n + j));
  }
  const Eigen::Index n = 3 * mesh.nodes.cols();
  Eigen::SparseMatrix<double> K(n, n);
  K.setFromTriplets(trip.begin(), trip.end());
  return K;
}

Eigen::VectorXd nodal_volume_loads(const TetMesh& mesh) {
  Eigen::VectorXd load = Eigen::VectorXd::Zero(mesh.nodes.cols());
  Eigen::Matrix<double, 3, 4> gL;
  for (Eigen::Index t = 0; t < mesh.tets.cols(); ++t) {
    double V = 0;
    barycentric_gradients(mesh, t, gL, V);
    if (!mesh.quadratic()) {
      for (int k = 0; k < 4; ++k) load(mesh.tets(k, t)) += V / 4.0;
      continue;
    }
    for (int k = 0; k < 4; ++k) load(mesh.tets(k, t)) -= V / 20.0;
    for (int e = 0; e < 6; ++e) load(mesh.midsides(e, t)) += V / 5.0;
  }
  return load;
}

}  // namespace deformable_gf
