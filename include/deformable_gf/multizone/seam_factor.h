// The factorisation of a seam system A_ss (thesis 5.1.3): block-tridiagonal LU (the block
// Thomas algorithm, [GL96] 4.5) when the seams form a chain, each seam coupled only to
// its neighbours in seam order (eq. 5.17-5.22); a dense partial-pivoting LU otherwise.
#pragma once

#include <Eigen/LU>
#include <vector>

namespace deformable_gf {

class SeamFactor {
 public:
  /// Factors A (square), whose unknowns come in consecutive blocks of `block_sizes`
  /// (summing to its size): block-tridiagonal LU if `tridiagonal` (blocks (i, j) with
  /// |i - j| > 1 must then be zero; they are not read), dense LU otherwise.
  void compute(const Eigen::MatrixXd& A, const std::vector<Eigen::Index>& block_sizes, bool tridiagonal);

  /// A^-1 B.
  Eigen::MatrixXd solve(const Eigen::MatrixXd& B) const;

  /// Reciprocal condition estimate: the dense LU's, or for the block LU the smallest of
  /// its pivot blocks' (a singular chain has a singular pivot block).
  double rcond() const { return rcond_; }
  bool tridiagonal() const { return tridiagonal_; }

 private:
  bool tridiagonal_ = false;
  double rcond_ = 1;
  Eigen::PartialPivLU<Eigen::MatrixXd> dense_;
  std::vector<Eigen::Index> offset_;                    // first unknown of each block, then the size
  std::vector<Eigen::PartialPivLU<Eigen::MatrixXd>> pivot_;  // LU of D_i - L_i U_{i-1}
  std::vector<Eigen::MatrixXd> lower_, upper_;          // L_i = A_{i,i-1} P_{i-1}^-1, U_i = A_{i,i+1}
};

}  // namespace deformable_gf
