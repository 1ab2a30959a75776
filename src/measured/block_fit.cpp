#include "deformable_gf/measured/block_fit.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace deformable_gf {

namespace {

// Pseudo-inverse of the symmetric 3x3 normal matrix N = P W P^T on its identified
// span (eigenvalues above tol^2 of the largest, tol on the singular values of P).
Eigen::Matrix3d span_inverse(const Eigen::Matrix3d& N, double tol, int* rank) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(N);
  const Eigen::Vector3d ev = es.eigenvalues();
  const double cut = tol * tol * std::max(ev.maxCoeff(), 0.0);
  Eigen::Matrix3d inv = Eigen::Matrix3d::Zero();
  *rank = 0;
  for (int k = 0; k < 3; ++k)
    if (ev(k) > cut && ev(k) > 0) {
      inv += es.eigenvectors().col(k) * es.eigenvectors().col(k).transpose() / ev(k);
      ++*rank;
    }
  return inv;
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

int load_rank(const Eigen::Matrix3Xd& loads, double rank_tolerance) {
  int rank = 0;
  span_inverse(loads * loads.transpose(), rank_tolerance, &rank);
  return rank;
}

BlockFit fit_block(const Eigen::Matrix3Xd& P, const Eigen::Matrix3Xd& U, const BlockFitOptions& o) {
  const Eigen::Index m = P.cols();
  if (m == 0 || U.cols() != m) throw std::invalid_argument("fit_block: loads and responses need the same, nonzero count");
  Eigen::VectorXd w = Eigen::VectorXd::Ones(m);
  BlockFit fit;
  auto solve = [&](const Eigen::VectorXd& weights) {
    const Eigen::Matrix3Xd Pw = P * weights.asDiagonal();
    Eigen::Matrix3d Ninv = span_inverse(Pw * P.transpose(), o.rank_tolerance, &fit.rank);
    fit.block = U * Pw.transpose() * Ninv;
    return Ninv;
  };
  Eigen::Matrix3d Ninv = solve(w);
  const int full_rank = fit.rank;
  auto residual_norms = [&] { return (U - fit.block * P).colwise().norm().transpose().eval(); };
  // robust scale of the residual per component: median |r| of a 3-D Gaussian is 1.538 sigma;
  // floored at rounding level so that exact data are not all "outliers"
  const double floor = 1e-12 * std::max(U.cwiseAbs().maxCoeff(), 1e-300);
  auto robust_sigma = [&](const Eigen::VectorXd& r) {
    return std::max(median(std::vector<double>(r.data(), r.data() + r.size())) / 1.538, floor);
  };
  if (o.robust && m > full_rank) {
    for (int it = 0; it < o.max_iterations; ++it) {
      const Eigen::VectorXd r = residual_norms();
      const double s = robust_sigma(r);
      Eigen::VectorXd nw(m);
      for (Eigen::Index p = 0; p < m; ++p) nw(p) = r(p) <= o.huber * s ? 1.0 : o.huber * s / r(p);
      const bool settled = (nw - w).cwiseAbs().maxCoeff() < 1e-6;
      w = nw;
      Ninv = solve(w);
      if (settled) break;
    }
    const Eigen::VectorXd r = residual_norms();
    const double s = robust_sigma(r);
    Eigen::VectorXd kept = w;
    for (Eigen::Index p = 0; p < m; ++p)
      if (r(p) > o.reject * s) kept(p) = 0;
    if ((kept.array() == 0).any()) {
      const Eigen::VectorXd before = w;
      w = kept;
      Ninv = solve(w);
      if (fit.rank < full_rank) {  // rejection would lose a direction: keep the Huber fit
        w = before;
        Ninv = solve(w);
      }
    }
  }
  fit.used = static_cast<int>((w.array() > 0).count());
  fit.rejected = static_cast<int>(m - fit.used);
  const Eigen::VectorXd r = residual_norms();
  double ss = 0, wss = 0;
  for (Eigen::Index p = 0; p < m; ++p)
    if (w(p) > 0) {
      ss += r(p) * r(p);
      wss += w(p) * r(p) * r(p);
    }
  fit.residual_rms = std::sqrt(ss / fit.used);
  const int dof = 3 * (fit.used - fit.rank);  // three components, rank unknowns each
  if (dof > 0) {
    fit.sigma = std::sqrt(wss / dof);
    // weighted least squares: Cov(row of B) = sigma^2 N^-1 (P W^2 P^T) N^-1 (sandwich)
    const Eigen::Matrix3Xd Pw = P * w.asDiagonal();
    const Eigen::Matrix3d cov = Ninv * (Pw * Pw.transpose()) * Ninv;
    for (int k = 0; k < 3; ++k) fit.column_std_error(k) = fit.sigma * std::sqrt(std::max(cov(k, k), 0.0));
  }
  return fit;
}

}  // namespace deformable_gf
