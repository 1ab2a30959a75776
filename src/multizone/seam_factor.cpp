#include "deformable_gf/multizone/seam_factor.h"

#include <algorithm>

namespace deformable_gf {

void SeamFactor::compute(const Eigen::MatrixXd& A, const std::vector<Eigen::Index>& block_sizes, bool tridiagonal) {
  tridiagonal_ = tridiagonal && block_sizes.size() > 1;
  pivot_.clear();
  lower_.clear();
  upper_.clear();
  if (!tridiagonal_) {
    dense_.compute(A);
    rcond_ = dense_.rcond();
    return;
  }
  const size_t n = block_sizes.size();
  offset_.assign(1, 0);
  for (Eigen::Index b : block_sizes) offset_.push_back(offset_.back() + b);
  auto block = [&](size_t i, size_t j) {
    return A.block(offset_[i], offset_[j], block_sizes[i], block_sizes[j]);
  };
  // P_0 = D_0; L_i = A_{i,i-1} P_{i-1}^-1; P_i = D_i - L_i A_{i-1,i}.
  pivot_.resize(n);
  lower_.resize(n);
  upper_.resize(n);
  rcond_ = 1;
  Eigen::MatrixXd previous;
  for (size_t i = 0; i < n; ++i) {
    Eigen::MatrixXd P = block(i, i);
    if (i > 0) {
      // L_i P_{i-1} = A_{i,i-1}  <=>  P_{i-1}^T L_i^T = A_{i,i-1}^T
      lower_[i] = Eigen::PartialPivLU<Eigen::MatrixXd>(previous.transpose()).solve(
                      Eigen::MatrixXd(block(i, i - 1).transpose())).transpose();
      P -= lower_[i] * upper_[i - 1];
    }
    previous = P;
    if (i + 1 < n) upper_[i] = block(i, i + 1);
    pivot_[i].compute(P);
    rcond_ = std::min(rcond_, pivot_[i].rcond());
  }
}

Eigen::MatrixXd SeamFactor::solve(const Eigen::MatrixXd& B) const {
  if (!tridiagonal_) return dense_.solve(B);
  const size_t n = pivot_.size();
  Eigen::MatrixXd X = B;
  auto rows = [&](Eigen::MatrixXd& M, size_t i) { return M.middleRows(offset_[i], offset_[i + 1] - offset_[i]); };
  for (size_t i = 1; i < n; ++i) rows(X, i) -= lower_[i] * rows(X, i - 1);  // forward: y_i = b_i - L_i y_{i-1}
  for (size_t i = n; i-- > 0;) {                                              // back: P_i x_i = y_i - U_i x_{i+1}
    if (i + 1 < n) rows(X, i) -= upper_[i] * rows(X, i + 1);
    rows(X, i) = pivot_[i].solve(Eigen::MatrixXd(rows(X, i)));
  }
  return X;
}

}  // namespace deformable_gf
