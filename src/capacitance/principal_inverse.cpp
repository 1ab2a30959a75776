#include "deformable_gf/capacitance/principal_inverse.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <iterator>
#include <sstream>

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

// The top-left r x c of a workspace, grown (never shrunk) when too small: after warm-up
// the update allocates nothing.
Eigen::Block<Eigen::MatrixXd> ws(Eigen::MatrixXd& m, Eigen::Index r, Eigen::Index c) {
  if (m.rows() < r || m.cols() < c)
    m.resize(std::max(r, m.rows() + m.rows() / 2), std::max(c, m.cols() + m.cols() / 2));
  return m.topLeftCorner(r, c);
}

// Lower triangle copied onto the upper: exact symmetry for the SPD path.
void mirror_lower(Eigen::Ref<Eigen::MatrixXd> a) {
  for (Eigen::Index j = 1; j < a.cols(); ++j)
    for (Eigen::Index i = 0; i < j; ++i) a(i, j) = a(j, i);
}

}  // namespace

double PrincipalInverse::min_rcond_for(double unit_roundoff) { return std::max(1e-13, 16.0 * unit_roundoff); }

PrincipalInverse::PrincipalInverse(BlockFn block, Options options)
    : PrincipalInverse(BlockIntoFn([block = std::move(block)](const std::vector<Eigen::Index>& r,
                                                             const std::vector<Eigen::Index>& c,
                                                             Eigen::Ref<Eigen::MatrixXd> out) { out = block(r, c); }),
                       std::move(options)) {}

PrincipalInverse::PrincipalInverse(BlockIntoFn block, Options options) : block_(std::move(block)), opt_(options) {
  where_.assign(static_cast<size_t>(std::max<Eigen::Index>(opt_.index_domain, 0)), -1);
}

// On the SPD path every formula sees the symmetric part of M: GFs stored in float32 are
// reciprocal only to about 1e-7 (rounding), and a fresh Cholesky (lower triangle), the
// bordering (M_KA only) and the drift residual would otherwise invert three slightly
// different matrices, so that the residual of every update exceeded the drift tolerance.
void PrincipalInverse::gather(const std::vector<Eigen::Index>& r, const std::vector<Eigen::Index>& c,
                              Eigen::Ref<Eigen::MatrixXd> out) const {
  block_(r, c, out);
  if (!opt_.symmetric_positive_definite) return;
  if (&r == &c || r == c) {
    for (Eigen::Index j = 0; j < out.cols(); ++j)
      for (Eigen::Index i = j + 1; i < out.rows(); ++i) out(i, j) = out(j, i) = 0.5 * (out(i, j) + out(j, i));
    return;
  }
  auto t = ws(sym_, static_cast<Eigen::Index>(c.size()), static_cast<Eigen::Index>(r.size()));
  block_(c, r, t);
  out = 0.5 * (out + t.transpose());
}

// LAPACK on `a`, which may be a block of a larger buffer (lda): OpenBLAS on these
// machines. Cholesky (potrf) with its smallest and largest diagonal (false if not PD);
// LU (getrf) with its reciprocal condition (gecon; 0 if singular) and 1-norm.
bool PrincipalInverse::cholesky(Eigen::Ref<Eigen::MatrixXd> a, double* dmin, double* dmax) const {
  int n = static_cast<int>(a.rows()), lda = static_cast<int>(a.outerStride()), info = 0;
  const char uplo = 'L';
  dpotrf_(&uplo, &n, a.data(), &lda, &info);
  if (info != 0) return false;
  *dmin = a.diagonal().minCoeff();
  *dmax = a.diagonal().maxCoeff();
  return true;
}

void PrincipalInverse::inverse_from_cholesky(Eigen::Ref<Eigen::MatrixXd> a, const char* what) const {
  int n = static_cast<int>(a.rows()), lda = static_cast<int>(a.outerStride()), info = 0;
  const char uplo = 'L';
  dpotri_(&uplo, &n, a.data(), &lda, &info);
  if (info != 0) throw SingularCapacitanceError(std::string("LAPACK potri failed (") + what + ")");
  mirror_lower(a);
}

double PrincipalInverse::lu_rcond(Eigen::Ref<Eigen::MatrixXd> a, double* norm) const {
  int n = static_cast<int>(a.rows()), lda = static_cast<int>(a.outerStride()), info = 0;
  lapack_ipiv_.resize(std::max<size_t>(lapack_ipiv_.size(), 2 * static_cast<size_t>(n)));
  lapack_work_.resize(std::max<size_t>(lapack_work_.size(), 64 * static_cast<size_t>(n)));
  const char one = '1';
  *norm = a.cwiseAbs().colwise().sum().maxCoeff();
  dgetrf_(&n, &n, a.data(), &lda, lapack_ipiv_.data(), &info);
  double rcond = 0;
  if (info == 0) dgecon_(&one, &n, a.data(), &lda, norm, &rcond, lapack_work_.data(), lapack_ipiv_.data() + n, &info);
  return info == 0 ? rcond : 0.0;
}

void PrincipalInverse::inverse_from_lu(Eigen::Ref<Eigen::MatrixXd> a, const char* what) const {
  int n = static_cast<int>(a.rows()), lda = static_cast<int>(a.outerStride()), info = 0;
  const int lwork = static_cast<int>(lapack_work_.size());
  dgetri_(&n, a.data(), &lda, lapack_ipiv_.data(), lapack_work_.data(), &lwork, &info);
  if (info != 0) throw SingularCapacitanceError(std::string("LAPACK getri failed (") + what + ")");
}

void PrincipalInverse::invert_in_place(Eigen::Ref<Eigen::MatrixXd> a, const std::vector<Eigen::Index>& idx,
                                       const char* what) const {
  if (a.rows() == 0) return;
  if (opt_.symmetric_positive_definite) {
    double dmin = 0, dmax = 0;
    if (!cholesky(a, &dmin, &dmax))
      throw SingularCapacitanceError(std::string("capacitance matrix is not positive definite (") + what +
                                     "; scalar indices " + list(idx) + ")");
    // Positive but tiny pivots relative to the largest: rounding noise of the entries.
    if (dmin * dmin < opt_.min_rcond * dmax * dmax)
      throw SingularCapacitanceError(std::string("capacitance matrix is numerically singular (") + what +
                                     ", pivot ratio " + std::to_string(dmin * dmin / (dmax * dmax)) + " below " +
                                     std::to_string(opt_.min_rcond) + "; scalar indices " + list(idx) + ")");
    inverse_from_cholesky(a, what);
    return;
  }
  double norm = 0;
  const double rcond = lu_rcond(a, &norm);
  if (!(rcond > opt_.min_rcond))
    throw SingularCapacitanceError(std::string("capacitance matrix is numerically singular (") + what +
                                   ", rcond " + std::to_string(rcond) + "; scalar indices " + list(idx) + ")");
  inverse_from_lu(a, what);
}

// S^-1 in place for the Schur complement S of an added block, refused when S is
// rounding noise relative to M_AA: the added constraints are then (numerically)
// dependent on the kept ones, whatever S's own condition.
void PrincipalInverse::schur_inverse(Eigen::Ref<Eigen::MatrixXd> s, Eigen::Ref<const Eigen::MatrixXd> m_aa,
                                     const std::vector<Eigen::Index>& add) const {
  const char* what = "adding vertices";
  if (opt_.symmetric_positive_definite) {
    const double scale = m_aa.diagonal().cwiseAbs().maxCoeff();
    double dmin = 0, dmax = 0;
    const bool pd = cholesky(s, &dmin, &dmax);
    if (!pd)
      throw SingularCapacitanceError(
          "capacitance matrix is not positive definite (adding vertices: a non-positive pivot of the added block's "
          "Schur complement; scalar indices " + list(add) + ")");
    if (!(dmin * dmin > opt_.min_rcond * scale))
      throw SingularCapacitanceError("capacitance matrix is numerically singular (adding vertices: Schur pivot " +
                                     std::to_string(dmin * dmin / scale) +
                                     " of the added block's scale, below " + std::to_string(opt_.min_rcond) +
                                     "; scalar indices " + list(add) + ")");
    inverse_from_cholesky(s, what);
    return;
  }
  const double mnorm = m_aa.cwiseAbs().colwise().sum().maxCoeff();
  double snorm = 0;
  const double rcond = lu_rcond(s, &snorm);
  const double relative = mnorm > 0 ? rcond * snorm / mnorm : 0.0;
  if (!(relative > opt_.min_rcond))
    throw SingularCapacitanceError("capacitance matrix is numerically singular (adding vertices, relative rcond " +
                                   std::to_string(relative) + "; scalar indices " + list(add) + ")");
  inverse_from_lu(s, what);
}

void PrincipalInverse::set_indices(const std::vector<Eigen::Index>& indices) {
  for (Eigen::Index id : I_) where_[id] = -1;
  if (&indices != &I_) I_ = indices;
  Eigen::Index top = -1;
  for (Eigen::Index id : I_) top = std::max(top, id);
  if (top >= static_cast<Eigen::Index>(where_.size())) where_.resize(static_cast<size_t>(top + 1), -1);
  for (size_t i = 0; i < I_.size(); ++i) where_[I_[i]] = static_cast<Eigen::Index>(i);
  n_ = static_cast<Eigen::Index>(I_.size());
}

void PrincipalInverse::reserve(Eigen::Index n) {
  // Q_ and spare_ swap on every fresh inversion, so they share one capacity.
  if (Q_.rows() >= n && spare_.rows() >= n) return;
  const Eigen::Index cap = std::max(n, Q_.rows() + Q_.rows() / 2);
  Eigen::MatrixXd grown(cap, cap);
  grown.topLeftCorner(n_, n_) = Q_.topLeftCorner(n_, n_);
  Q_.swap(grown);
  spare_.resize(cap, cap);
  // and every index list a change within this capacity fills
  for (auto* v : {&I_, &next_, &rem_pos_, &add_, &remove_, &rows_}) v->reserve(static_cast<size_t>(cap));
  pos_mark_.resize(std::max(pos_mark_.size(), static_cast<size_t>(cap)), 0);
}

void PrincipalInverse::reset(const std::vector<Eigen::Index>& indices) {
  const Eigen::Index n = static_cast<Eigen::Index>(indices.size());
  reserve(n);
  auto a = spare_.topLeftCorner(n, n);
  gather(indices, indices, a);
  invert_in_place(a, indices, "fresh inversion");
  Q_.swap(spare_);  // commit: the previous inverse becomes the spare buffer
  set_indices(indices);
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

double PrincipalInverse::predicted_update_seconds_from_current(const std::vector<Eigen::Index>& to) const {
  double k = 0;
  for (Eigen::Index id : to) k += position(id) >= 0 ? 1 : 0;
  return opt_.cost.update_seconds(k, static_cast<double>(to.size()) - k, static_cast<double>(n_) - k);
}

void PrincipalInverse::assign(const std::vector<Eigen::Index>& indices, const Eigen::Ref<const Eigen::MatrixXd>& inverse) {
  const Eigen::Index n = static_cast<Eigen::Index>(indices.size());
  if (inverse.rows() != n || inverse.cols() != n)
    throw std::invalid_argument("PrincipalInverse::assign: inverse size does not match the index set");
  reserve(n);
  Q_.topLeftCorner(n, n) = inverse;
  set_indices(indices);
}

void PrincipalInverse::swap_positions(Eigen::Index p, Eigen::Index q, Eigen::Ref<Eigen::MatrixXd> x_rows,
                                      Eigen::Ref<Eigen::MatrixXd> y_cols) {
  auto Q = Q_.topLeftCorner(n_, n_);
  Q.row(p).swap(Q.row(q));
  Q.col(p).swap(Q.col(q));
  if (x_rows.cols() > 0) x_rows.row(p).swap(x_rows.row(q));
  if (y_cols.rows() > 0) y_cols.col(p).swap(y_cols.col(q));
  std::swap(I_[p], I_[q]);
  where_[I_[p]] = p;
  where_[I_[q]] = q;
}

void PrincipalInverse::change_to(const std::vector<Eigen::Index>& indices) {
  reserve(static_cast<Eigen::Index>(indices.size()));
  id_marks_.clear();
  add_.clear();
  remove_.clear();
  for (Eigen::Index c : indices) {
    if (c < 0) throw std::invalid_argument("negative index " + std::to_string(c));
    id_marks_.grow(static_cast<size_t>(c) + 1);
    if (id_marks_.test_and_set(static_cast<size_t>(c)))
      throw std::invalid_argument("index " + std::to_string(c) + " appears more than once");
    if (position(c) < 0) add_.push_back(c);
  }
  for (Eigen::Index c : I_)
    if (static_cast<size_t>(c) >= id_marks_.size() || !id_marks_.test(static_cast<size_t>(c))) remove_.push_back(c);
  if (I_.empty() || indices.empty() || add_.size() + remove_.size() >= indices.size() + I_.size())
    reset(indices);  // nothing to keep
  else
    update(add_, remove_);  // refactors instead when that is predicted cheaper
}

void PrincipalInverse::update(const std::vector<Eigen::Index>& add, const std::vector<Eigen::Index>& remove) {
  if (add.empty() && remove.empty()) return;
  const Eigen::Index n = n_, r = static_cast<Eigen::Index>(remove.size()), a = static_cast<Eigen::Index>(add.size());
  // Validate through the index map, O(|add| + |remove|).
  if (static_cast<Eigen::Index>(pos_mark_.size()) < n) pos_mark_.resize(static_cast<size_t>(n + n / 2), 0);
  rem_pos_.clear();
  auto unmark = [&] { for (Eigen::Index p : rem_pos_) pos_mark_[p] = 0; };
  for (Eigen::Index id : remove) {
    const Eigen::Index p = position(id);
    if (p < 0 || pos_mark_[p]) {
      unmark();
      throw std::invalid_argument("index " + std::to_string(id) + " to remove is not in the set");
    }
    pos_mark_[p] = 1;
    rem_pos_.push_back(p);
  }
  for (size_t i = 0; i < add.size(); ++i) {
    const bool repeated = std::find(add.begin() + static_cast<long>(i) + 1, add.end(), add[i]) != add.end();
    if (add[i] < 0 || position(add[i]) >= 0 || repeated) {
      unmark();
      throw std::invalid_argument("index " + std::to_string(add[i]) + " to add is already in the set");
    }
  }
  const Eigen::Index k = n - r;
  if (opt_.cost.update_seconds(static_cast<double>(k), static_cast<double>(a), static_cast<double>(r)) >=
      opt_.cost.refactor_seconds(static_cast<double>(k + a))) {
    next_.clear();
    for (Eigen::Index p = 0; p < n; ++p) if (!pos_mark_[p]) next_.push_back(I_[p]);
    next_.insert(next_.end(), add.begin(), add.end());
    unmark();
    reset(next_);
    return;
  }

  // ---- Everything that can fail, before the inverse is touched. ----
  try {
    prepare_update(add, remove);
  } catch (...) {
    unmark();
    throw;
  }
  commit_update(add);
}

void PrincipalInverse::prepare_update(const std::vector<Eigen::Index>& add, const std::vector<Eigen::Index>& remove) {
  const bool spd = opt_.symmetric_positive_definite;
  const Eigen::Index n = n_, r = static_cast<Eigen::Index>(remove.size()), a = static_cast<Eigen::Index>(add.size());
  const Eigen::Index k = n - r;
  auto Q = Q_.topLeftCorner(n, n);
  auto QR = ws(qr_, n, r);  // Q(:, R)
  for (Eigen::Index j = 0; j < r; ++j) QR.col(j) = Q.col(rem_pos_[j]);
  // Deletion Q -= Q(:,R) Q_RR^-1 Q(R,:) = Z Z^T (SPD, Z = Q(:,R) L^-T) or Q(:,R) W (W = Q_RR^-1 Q(R,:)).
  auto Z = ws(z_, spd ? n : r, spd ? r : n);
  if (r > 0) {
    auto QRR = ws(qrr_, r, r);
    for (Eigen::Index j = 0; j < r; ++j) QRR.row(j) = QR.row(rem_pos_[j]);
    if (spd) {
      Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(QRR);
      if (llt.info() != Eigen::Success)
        throw SingularCapacitanceError("deletion: Q_RR is not positive definite; scalar indices " + list(remove));
      Z = QR;
      llt.matrixU().solveInPlace<Eigen::OnTheRight>(Z);
    } else {
      for (Eigen::Index j = 0; j < r; ++j) Z.row(j) = Q.row(rem_pos_[j]);
      double norm = 0;
      if (!(lu_rcond(QRR, &norm) > 0))
        throw SingularCapacitanceError("deletion: Q_RR is singular; scalar indices " + list(remove));
      // W = Q_RR^-1 Q(R,:) with the LU factors (Eigen's triangular solves on the packed factors)
      for (Eigen::Index i = 0; i < r; ++i) {
        const int piv = lapack_ipiv_[i] - 1;
        if (piv != i) Z.row(i).swap(Z.row(piv));
      }
      QRR.triangularView<Eigen::UnitLower>().solveInPlace(Z);
      QRR.triangularView<Eigen::Upper>().solveInPlace(Z);
    }
  }
  // Addition: X = Q' M_KA over all current rows (rows of removed positions of M_KA zero),
  // with Q' the inverse after deletion, so that the Schur complement is known up front.
  auto X = ws(x_, n, a);
  auto Yrow = ws(y_, spd ? 0 : a, spd ? 0 : n);  // general path: Y = M_AK Q'
  auto Sinv = ws(s_, a, a);
  if (a > 0) {
    auto Mk = ws(m_full_, n, a);
    gather(I_, add, Mk);
    for (Eigen::Index p : rem_pos_) Mk.row(p).setZero();
    auto Maa = ws(m_aa_, a, a);
    gather(add, add, Maa);
    X.noalias() = Q * Mk;
    if (r > 0) {
      auto T = ws(small_, r, a);
      if (spd) {
        T.noalias() = Z.transpose() * Mk;
        X.noalias() -= Z * T;
      } else {
        T.noalias() = Z * Mk;
        X.noalias() -= QR * T;
      }
    }
    if (spd) {
      Sinv = Maa;
      Sinv.noalias() -= Mk.transpose() * X;
      for (Eigen::Index j = 0; j < a; ++j)
        for (Eigen::Index i = j + 1; i < a; ++i) Sinv(i, j) = Sinv(j, i) = 0.5 * (Sinv(i, j) + Sinv(j, i));
    } else {
      auto Mrow = ws(m_row_, a, n);
      gather(add, I_, Mrow);
      for (Eigen::Index p : rem_pos_) Mrow.col(p).setZero();
      Yrow.noalias() = Mrow * Q;
      if (r > 0) {
        auto T = ws(small_, a, r);
        T.noalias() = Mrow * QR;
        Yrow.noalias() -= T * Z;
      }
      Sinv = Maa;
      Sinv.noalias() -= Mrow * X;
    }
    schur_inverse(Sinv, Maa, add);
  }
  reserve(k + a);  // grows the buffers (keeping the inverse) only beyond the largest set so far

}

// Applies the update prepare_update computed; nothing here throws.
void PrincipalInverse::commit_update(const std::vector<Eigen::Index>& add) {
  const bool spd = opt_.symmetric_positive_definite;
  const Eigen::Index n = n_, r = static_cast<Eigen::Index>(rem_pos_.size()), a = static_cast<Eigen::Index>(add.size());
  const Eigen::Index k = n - r;
  auto QR = qr_.topLeftCorner(n, r);
  auto Z = z_.topLeftCorner(spd ? n : r, spd ? r : n);
  auto X = x_.topLeftCorner(n, a);
  auto Yrow = y_.topLeftCorner(spd ? 0 : a, spd ? 0 : n);
  auto Sinv = s_.topLeftCorner(a, a);
  auto Qn = Q_.topLeftCorner(n, n);
  if (r > 0) {
    if (spd) Qn.noalias() -= Z * Z.transpose();
    else Qn.noalias() -= QR * Z;
    // Move the removed positions to the end, then drop them.
    Eigen::Index q = k;
    for (Eigen::Index p : rem_pos_) {
      if (p >= k) continue;
      while (pos_mark_[q]) ++q;
      swap_positions(p, q, X, Yrow);
      std::swap(pos_mark_[p], pos_mark_[q]);
      ++q;
    }
    for (Eigen::Index p = k; p < n; ++p) {
      where_[I_[p]] = -1;
      pos_mark_[p] = 0;
    }
    I_.resize(static_cast<size_t>(k));
    n_ = k;
    ++counters_.deletions;
  }
  if (a > 0) {
    auto Xk = X.topRows(k);
    auto XS = ws(m_full_, k, a);
    XS.noalias() = Xk * Sinv;
    auto Qk = Q_.topLeftCorner(k, k);
    if (spd) Qk.noalias() += XS * Xk.transpose();
    else Qk.noalias() += XS * Yrow.leftCols(k);
    Q_.block(0, k, k, a) = -XS;
    if (spd) Q_.block(k, 0, a, k) = -XS.transpose();
    else Q_.block(k, 0, a, k).noalias() = -Sinv * Yrow.leftCols(k);
    Q_.block(k, k, a, a) = Sinv;
    const Eigen::Index top = *std::max_element(add.begin(), add.end());
    if (top >= static_cast<Eigen::Index>(where_.size())) where_.resize(static_cast<size_t>(top + 1), -1);
    for (Eigen::Index i = 0; i < a; ++i) {
      I_.push_back(add[i]);
      where_[add[i]] = k + i;
    }
    n_ = k + a;
    ++counters_.additions;
  }
  if (spd) mirror_lower(Q_.topLeftCorner(n_, n_));
  check_drift();
}

void PrincipalInverse::check_drift() {
  if (opt_.drift_columns == 0 || n_ == 0) return;
  const double res = residual_rows(opt_.drift_columns);
  last_residual_ = res;
  if (!(res > opt_.drift_tolerance)) return;
  next_ = I_;
  try {
    reset(next_);
    ++counters_.drift_refactorizations;
    last_residual_ = residual_rows(opt_.drift_columns);
  } catch (const SingularCapacitanceError&) {
    ++counters_.failed_drift_refactorizations;
  }
}

double PrincipalInverse::residual(int columns) const { return residual_rows(columns); }

double PrincipalInverse::residual_rows(int columns) const {
  const Eigen::Index n = n_;
  if (n == 0) return 0;
  // Sampled rows of M_II Q - I: each needs one row of M (O(n) lookups) and a
  // vector-matrix product, O(n^2) in all, below the cost of the update it checks.
  const Eigen::Index c = (columns <= 0 || columns >= n) ? n : columns;
  rows_.clear();
  std::uniform_int_distribution<Eigen::Index> pick(0, n - 1);
  for (Eigen::Index j = 0; j < c; ++j) rows_.push_back(c == n ? j : pick(rng_));
  // rows_ holds positions; gather needs the indices, so swap them in and back
  for (Eigen::Index& p : rows_) p = I_[p];
  auto R = ws(res_rows_, c, n);
  gather(rows_, I_, R);
  auto E = ws(res_e_, c, n);
  E.noalias() = R * Q_.topLeftCorner(n, n);
  for (Eigen::Index i = 0; i < c; ++i) E(i, where_[rows_[i]]) -= 1.0;
  return E.cwiseAbs().maxCoeff();
}

}  // namespace deformable_gf
