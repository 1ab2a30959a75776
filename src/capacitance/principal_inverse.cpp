#include "deformable_gf/capacitance/principal_inverse.h"

#include <Eigen/LU>
#include <algorithm>
#include <iterator>
#include <sstream>
#include <unordered_map>

extern "C" {  // LAPACK
void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info);
void dpotri_(const char* uplo, const int* n, double* a, const int* lda, int* info);
void dgetrf_(const int* m, const int* n, double* a, const int* lda, int* ipiv, int* info);
void dgecon_(const char* norm, const int* n, const double* a, const int* lda, const double* anorm, double* rcond,
             double* work, int* iwork, int* info);
void dgetri_(const int* n, double* a, const int* lda, const int* ipiv, double* work, const int* lwork, int* info);
}

namespace deformable_gf {
namespace {

std::string list(const std::vector<Eigen::Index>& idx) {
  std::ostringstream s;
  for (size_t i = 0; i < idx.size() && i < 12; ++i) s << (i ? ", " : "") << idx[i];
  if (idx.size() > 12) s << ", ... (" << idx.size() << " in all)";
  return s.str();
}

}  // namespace

PrincipalInverse::PrincipalInverse(BlockFn block, Options options) : block_(std::move(block)), opt_(options) {}

// On the SPD path every formula sees the symmetric part of M: GFs stored in float32 are
// reciprocal only to about 1e-7 (rounding), and a fresh Cholesky (lower triangle), the
// bordering (M_KA only) and the drift residual (symmetrised) would otherwise invert three
// slightly different matrices, so that the residual of every update exceeded the 1e-9
// drift tolerance and the guard refactored after almost every update.
Eigen::MatrixXd PrincipalInverse::block(const std::vector<Eigen::Index>& r, const std::vector<Eigen::Index>& c) const {
  if (!opt_.symmetric_positive_definite) return block_(r, c);
  return 0.5 * (block_(r, c) + block_(c, r).transpose());
}

Eigen::MatrixXd PrincipalInverse::invert(const Eigen::MatrixXd& m, const std::vector<Eigen::Index>& idx,
                                         const char* what) const {
  // Explicit inverses through LAPACK (OpenBLAS on these machines): potrf/potri for SPD,
  // getrf/gecon/getri otherwise.
  int n = static_cast<int>(m.rows()), info = 0;
  if (n == 0) return Eigen::MatrixXd(0, 0);
  Eigen::MatrixXd a = m;
  const char uplo = 'L';
  if (opt_.symmetric_positive_definite) {
    dpotrf_(&uplo, &n, a.data(), &n, &info);
    if (info != 0)
      throw SingularCapacitanceError(std::string("capacitance matrix is not positive definite (") + what +
                                     "; scalar indices " + list(idx) + ")");
    // Positive but tiny pivots: relative to the largest, below double precision.
    const Eigen::VectorXd d = a.diagonal();
    if (d.minCoeff() * d.minCoeff() < 1e-14 * d.maxCoeff() * d.maxCoeff())
      throw SingularCapacitanceError(std::string("capacitance matrix is numerically singular (") + what +
                                     "; scalar indices " + list(idx) + ")");
    dpotri_(&uplo, &n, a.data(), &n, &info);
    if (info != 0) throw SingularCapacitanceError(std::string("LAPACK potri failed (") + what + ")");
    a.triangularView<Eigen::StrictlyUpper>() = a.transpose();
    return a;
  }
  std::vector<int> piv(n);
  const char norm = '1';
  const double anorm = m.cwiseAbs().colwise().sum().maxCoeff();
  dgetrf_(&n, &n, a.data(), &n, piv.data(), &info);
  double rcond = 0;
  if (info == 0) {
    std::vector<double> work(4 * n);
    std::vector<int> iwork(n);
    dgecon_(&norm, &n, a.data(), &n, &anorm, &rcond, work.data(), iwork.data(), &info);
  }
  if (!(rcond > opt_.min_rcond))
    throw SingularCapacitanceError(std::string("capacitance matrix is numerically singular (") + what +
                                   ", rcond " + std::to_string(rcond) + "; scalar indices " + list(idx) + ")");
  const int lwork = 64 * n;
  std::vector<double> work(lwork);
  dgetri_(&n, a.data(), &n, piv.data(), work.data(), &lwork, &info);
  if (info != 0) throw SingularCapacitanceError(std::string("LAPACK getri failed (") + what + ")");
  return a;
}

void PrincipalInverse::reset(const std::vector<Eigen::Index>& indices) {
  Eigen::MatrixXd m = block(indices, indices);
  if (opt_.symmetric_positive_definite) m = 0.5 * (m + m.transpose()).eval();
  Q_ = invert(m, indices, "fresh inversion");
  I_ = indices;
  ++counters_.refactorizations;
  last_residual_ = 0;
}

double PrincipalInverse::predicted_update_seconds(const std::vector<Eigen::Index>& from,
                                                  const std::vector<Eigen::Index>& to) const {
  std::vector<Eigen::Index> a = from, b = to;
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  std::vector<Eigen::Index> common;
  std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(common));
  const double k = static_cast<double>(common.size());
  return opt_.cost.update_seconds(k, static_cast<double>(b.size()) - k, static_cast<double>(a.size()) - k);
}

void PrincipalInverse::assign(std::vector<Eigen::Index> indices, Eigen::MatrixXd inverse) {
  if (inverse.rows() != static_cast<Eigen::Index>(indices.size()) || inverse.cols() != inverse.rows())
    throw std::invalid_argument("PrincipalInverse::assign: inverse size does not match the index set");
  I_ = std::move(indices);
  Q_ = std::move(inverse);
}

void PrincipalInverse::update(const std::vector<Eigen::Index>& add, const std::vector<Eigen::Index>& remove) {
  if (add.empty() && remove.empty()) return;
  std::unordered_map<Eigen::Index, Eigen::Index> pos;
  for (size_t i = 0; i < I_.size(); ++i) pos[I_[i]] = static_cast<Eigen::Index>(i);
  std::vector<char> drop(I_.size(), 0);
  for (Eigen::Index r : remove) {
    auto it = pos.find(r);
    if (it == pos.end() || drop[it->second]) throw std::invalid_argument("index " + std::to_string(r) + " to remove is not in the set");
    drop[it->second] = 1;
  }
  for (Eigen::Index a : add)
    if (pos.count(a)) throw std::invalid_argument("index " + std::to_string(a) + " to add is already in the set");
  std::vector<Eigen::Index> keep_pos, rem_pos, kept;
  for (size_t i = 0; i < I_.size(); ++i) {
    if (drop[i]) rem_pos.push_back(i);
    else {
      keep_pos.push_back(i);
      kept.push_back(I_[i]);
    }
  }
  std::vector<Eigen::Index> next = kept;
  next.insert(next.end(), add.begin(), add.end());
  const double k = static_cast<double>(kept.size());
  if (opt_.cost.update_seconds(k, add.size(), rem_pos.size()) >= opt_.cost.refactor_seconds(next.size())) {
    reset(next);
    return;
  }
  // Deletion: Q_KK - Q_KR Q_RR^-1 Q_RK.
  Eigen::MatrixXd Qk = rem_pos.empty() ? Q_ : Eigen::MatrixXd(Q_(keep_pos, keep_pos));
  if (!rem_pos.empty()) {
    const Eigen::MatrixXd Qkr = Q_(keep_pos, rem_pos);
    const Eigen::MatrixXd Qrr = Q_(rem_pos, rem_pos);
    const Eigen::MatrixXd Qrk = Q_(rem_pos, keep_pos);
    if (opt_.symmetric_positive_definite) {
      Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (Qrr + Qrr.transpose()));
      if (llt.info() != Eigen::Success) throw SingularCapacitanceError("deletion: Q_RR is not positive definite");
      Qk.noalias() -= Qkr * llt.solve(Qrk);
      Qk = 0.5 * (Qk + Qk.transpose()).eval();
    } else {
      Qk.noalias() -= Qkr * Qrr.partialPivLu().solve(Qrk);
    }
  }
  // Addition by bordering.
  if (!add.empty()) {
    const Eigen::MatrixXd Mka = block(kept, add);
    const Eigen::MatrixXd Maa0 = block(add, add);
    const Eigen::MatrixXd X = Qk * Mka;
    Eigen::MatrixXd Y, S;
    if (opt_.symmetric_positive_definite) {
      Y = X.transpose();
      S = 0.5 * (Maa0 + Maa0.transpose()) - Mka.transpose() * X;
      S = 0.5 * (S + S.transpose()).eval();
    } else {
      const Eigen::MatrixXd Mak = block(add, kept);
      Y = Mak * Qk;
      S = Maa0 - Mak * X;
    }
    const Eigen::MatrixXd Sinv = invert(S, add, "adding vertices");
    const Eigen::Index n0 = Qk.rows(), na = static_cast<Eigen::Index>(add.size());
    Eigen::MatrixXd Qn(n0 + na, n0 + na);
    const Eigen::MatrixXd XS = X * Sinv;
    Qn.topLeftCorner(n0, n0) = Qk + XS * Y;
    Qn.topRightCorner(n0, na) = -XS;
    Qn.bottomLeftCorner(na, n0) = -Sinv * Y;
    Qn.bottomRightCorner(na, na) = Sinv;
    Qk = std::move(Qn);
    ++counters_.additions;
  }
  if (!rem_pos.empty()) ++counters_.deletions;
  // Drift guard on the candidate before committing, so that a failed refactorisation
  // leaves the previous state intact.
  const double res = residual_of(next, Qk, opt_.drift_columns);
  if (res > opt_.drift_tolerance) {
    reset(next);
    ++counters_.drift_refactorizations;
    last_residual_ = residual(opt_.drift_columns);
    return;
  }
  Q_ = std::move(Qk);
  I_ = std::move(next);
  last_residual_ = res;
}

double PrincipalInverse::residual(int columns) const { return residual_of(I_, Q_, columns); }

double PrincipalInverse::residual_of(const std::vector<Eigen::Index>& I, const Eigen::MatrixXd& Q, int columns) const {
  const Eigen::Index n = static_cast<Eigen::Index>(I.size());
  if (n == 0) return 0;
  std::vector<Eigen::Index> cols;
  if (columns <= 0 || columns >= n) {
    for (Eigen::Index j = 0; j < n; ++j) cols.push_back(j);
  } else {
    std::uniform_int_distribution<Eigen::Index> pick(0, n - 1);
    for (int c = 0; c < columns; ++c) cols.push_back(pick(rng_));
  }
  // Sampled rows of M_II Q - I: each needs one row of M (O(n) lookups) and a
  // vector-matrix product, O(n^2) in all, below the cost of the update it checks.
  std::vector<Eigen::Index> rows;
  for (Eigen::Index j : cols) rows.push_back(I[j]);
  const Eigen::MatrixXd R = block(rows, I);
  Eigen::MatrixXd E = R * Q;  // one matrix product for all sampled rows
  for (size_t i = 0; i < cols.size(); ++i) E(i, cols[i]) -= 1.0;
  const double worst = E.cwiseAbs().maxCoeff();
  return worst;
}
}  // namespace deformable_gf
