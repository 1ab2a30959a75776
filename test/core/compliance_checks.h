// Compliance quantities the definiteness tests compare against, computed with Eigen on
// dense GFs, and a model made ill-conditioned on purpose. No precompute: the simulation
// tests use them on the embedded model.
#pragma once

#include <Eigen/Eigenvalues>

#include "deformable_gf/multires/wavelet_gf.h"

namespace deformable_gf {
namespace test {

inline Eigen::MatrixXd compliance_of(const Eigen::MatrixXd& xi, const GFModel& m) {
  Eigen::MatrixXd M = xi;
  for (Eigen::Index j = 0; j < M.cols(); ++j) M.col(j) /= m.areas(m.free[j / 3]);
  return M;
}

inline Eigen::VectorXd sym_eigenvalues(const Eigen::MatrixXd& M) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (M + M.transpose()), Eigen::EigenvaluesOnly).eigenvalues();
}

inline Eigen::MatrixXd decompressed(const GFModel& m, const SubdivisionHierarchy& h, const WaveletGF& w) {
  return with_wavelet_gf(m, h, std::make_shared<const WaveletGF>(w)).xi_pp.to_double();
}

// `m` made ill-conditioned but definite: M - c D_a, its smallest eigenvalue 1e-5 of the
// largest (Xi_pp becomes float64).
inline GFModel made_ill_conditioned(GFModel m) {
  Eigen::MatrixXd xi = m.xi_pp.to_double();
  const Eigen::VectorXd ev = sym_eigenvalues(compliance_of(xi, m));
  const double c = ev(0) - 1e-5 * ev(ev.size() - 1);
  for (Eigen::Index j = 0; j < xi.cols(); ++j) xi(j, j) -= c * m.areas(m.free[j / 3]);
  m.xi_pp = GFMatrix(xi, GFPrecision::Float64);
  return m;
}

// Smallest eigenvalue of D^-1/2 sym(M) D^-1/2 (D the diagonal of M0), by Eigen.
inline double scaled_min(const Eigen::MatrixXd& M, const Eigen::MatrixXd& M0) {
  const Eigen::VectorXd s = M0.diagonal().cwiseSqrt().cwiseInverse();
  return sym_eigenvalues(s.asDiagonal() * M * s.asDiagonal())(0);
}

}  // namespace test
}  // namespace deformable_gf
