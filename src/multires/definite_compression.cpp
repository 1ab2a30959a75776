#include "deformable_gf/multires/definite_compression.h"

#include <Eigen/Eigenvalues>
#include <Spectra/SymEigsSolver.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "deformable_gf/model/model_health.h"

namespace deformable_gf {
namespace {

// D^-1/2 sym(A) D^-1/2 in place (both triangles), s = D^-1/2.
void scale_symmetrise(Eigen::MatrixXd& A, const Eigen::VectorXd& s) {
  for (Eigen::Index j = 0; j < A.cols(); ++j) {
    for (Eigen::Index i = j + 1; i < A.rows(); ++i) A(i, j) = A(j, i) = 0.5 * (A(i, j) + A(j, i)) * s(i) * s(j);
    A(j, j) *= s(j) * s(j);
  }
}

// The compliance M = Xi_SS D_a^-1 that the wavelet columns `pp` stand for, on the free
// positions `pos`, into A (3|pos| square): decompressed 64 column vertices at a time, so
// A is the only dense copy.
void compressed_compliance(const GFModel& m, const WaveletRowSpace& rows, const SparseBlockColumns& pp,
                           const std::vector<int>& pos, Eigen::MatrixXd& A) {
  const Eigen::Index n = 3 * static_cast<Eigen::Index>(pos.size());
  A.resize(n, n);
  constexpr size_t kChunk = 64;
  for (size_t b = 0; b < pos.size(); b += kChunk) {
    const std::vector<int> chunk(pos.begin() + b, pos.begin() + std::min(pos.size(), b + kChunk));
    const Eigen::MatrixXd cols = decompress(pp, rows, chunk);  // rows in free order
    for (size_t c = 0; c < chunk.size(); ++c) {
      const double a = m.areas(m.free[chunk[c]]);
      for (size_t r = 0; r < pos.size(); ++r)
        A.block<3, 3>(3 * r, 3 * (b + c)) = cols.block<3, 3>(3 * pos[r], 3 * c) / a;
    }
  }
}

// Spectra's solver, with its extreme Ritz values readable when it did not converge.
template <class Op>
class RitzValues : public Spectra::SymEigsSolver<Op> {
 public:
  using Spectra::SymEigsSolver<Op>::SymEigsSolver;
  double smallest() const { return this->m_ritz_val.head(this->m_nev).minCoeff(); }
  double largest() const { return this->m_ritz_val.head(this->m_nev).maxCoeff(); }
};

// x -> A^-1 x for A = L L^T, L in the lower triangle of `factor` (dpotrf's output).
class InverseProduct {
 public:
  using Scalar = double;
  explicit InverseProduct(const Eigen::MatrixXd& factor) : l_(factor) {}
  Eigen::Index rows() const { return l_.rows(); }
  Eigen::Index cols() const { return l_.rows(); }
  void perform_op(const double* x, double* y) const {
    Eigen::Map<Eigen::VectorXd> v(y, l_.rows());
    v = Eigen::Map<const Eigen::VectorXd>(x, l_.rows());
    l_.triangularView<Eigen::Lower>().solveInPlace(v);
    l_.triangularView<Eigen::Lower>().adjoint().solveInPlace(v);
  }

 private:
  const Eigen::MatrixXd& l_;
};

// Smallest eigenvalue of a positive definite A from its Cholesky factor: 1 / the largest
// eigenvalue of A^-1, by Lanczos (shift-invert at 0). The small end of a compliance is
// where its eigenvalues cluster (the stiffness' high modes), so plain Lanczos would
// crawl there; inverted, they are the well-separated top. Relative accuracy 1e-4.
double smallest_from_factor(const Eigen::MatrixXd& factor, DefiniteCompression& out) {
  InverseProduct op(factor);
  RitzValues<InverseProduct> eigs(op, 1, std::min<Eigen::Index>(factor.rows(), 20));
  eigs.init();  // Spectra's fixed-seed start vector: reproducible
  eigs.compute(Spectra::SortRule::LargestAlge, 100, 1e-4);
  out.products += eigs.num_operations();
  out.converged = out.converged && eigs.info() == Spectra::CompInfo::Successful;
  return 1.0 / eigs.largest();
}

// Lanczos estimate of the smallest eigenvalue of the symmetric A (lower triangle read),
// indefinite or not: a Ritz value, so never below the true one. At most ~kRestarts
// restarts of a 100-vector basis (a few hundred products): where the small end is
// clustered it may not converge, and the last Ritz value is used; the Cholesky
// certificate, not the estimate, decides.
double lanczos_min(const Eigen::MatrixXd& A, DefiniteCompression& out) {
  constexpr int kRestarts = 8;
  Spectra::DenseSymMatProd<double> op(A);
  RitzValues<Spectra::DenseSymMatProd<double>> eigs(op, 2, std::min<Eigen::Index>(A.rows(), 100));
  eigs.init();
  eigs.compute(Spectra::SortRule::SmallestAlge, kRestarts, 1e-3, Spectra::SortRule::SmallestAlge);
  out.products += eigs.num_operations();
  out.converged = out.converged && eigs.info() == Spectra::CompInfo::Successful;
  return eigs.smallest();
}

// w.pp with `add` (3 x 3|free|: per free position f the 3x3 block added at its own
// vertex) merged in: the forward transform of that point load, per stored column.
SparseBlockColumns with_own_blocks(const WaveletRowSpace& rows, const SparseBlockColumns& pp,
                                   const std::vector<Eigen::Matrix3d>& add) {
  SparseBlockColumns out;
  out.block_rows = pp.block_rows;
  for (int f = 0; f < pp.cols(); ++f) {
    const int64_t b = pp.col_ptr[f], e = pp.col_ptr[f + 1];
    if (b < e) {  // a stored column
      Eigen::MatrixXd load = Eigen::MatrixXd::Zero(3 * rows.size(), 3);
      load.middleRows<3>(3 * f) = add[f];
      Eigen::MatrixXd col = rows.forward(load);
      std::vector<char> nonzero(rows.size(), 0);
      for (int r = 0; r < rows.size(); ++r) nonzero[r] = col.middleRows<3>(3 * r).squaredNorm() > 0;
      for (int64_t k = b; k < e; ++k) {
        col.middleRows<3>(3 * pp.row[k]) += pp.block(k).cast<double>();
        nonzero[pp.row[k]] = 1;
      }
      for (int r = 0; r < rows.size(); ++r)
        if (nonzero[r]) {
          out.row.push_back(r);
          const Eigen::Matrix3f blk = col.middleRows<3>(3 * r).cast<float>();
          out.blocks.insert(out.blocks.end(), blk.data(), blk.data() + 9);
        }
    }
    out.col_ptr.push_back(static_cast<int64_t>(out.row.size()));
  }
  return out;
}

// The thresholded columns `pp` with every contactable vertex softened by `shift` of its
// own compliance d: Xi = M D_a, so the own block's diagonal gains shift d a_j.
SparseBlockColumns softened(const GFModel& m, const WaveletRowSpace& rows, const SparseBlockColumns& pp,
                            const std::vector<int>& pos, const Eigen::VectorXd& d, const Eigen::VectorXd& shift) {
  std::vector<Eigen::Matrix3d> add(m.free.size(), Eigen::Matrix3d::Zero());
  for (size_t c = 0; c < pos.size(); ++c)
    add[pos[c]] = (m.areas(m.free[pos[c]]) * d.segment<3>(3 * c).cwiseProduct(shift.segment<3>(3 * c))).asDiagonal();
  return with_own_blocks(rows, pp, add);
}
SparseBlockColumns softened(const GFModel& m, const WaveletRowSpace& rows, const SparseBlockColumns& pp,
                            const std::vector<int>& pos, const Eigen::VectorXd& d, double shift) {
  return softened(m, rows, pp, pos, d, Eigen::VectorXd::Constant(d.size(), shift));
}

// The lowest eigenpairs of the symmetric A (lower triangle read): exact (all pairs) up to
// the eigenvalue limit; above it the converged ones of a few Lanczos restarts to a loose
// tolerance (the repair needs only a direction and roughly how low it is).
struct RitzPairs {
  Eigen::VectorXd values;
  Eigen::MatrixXd vectors;
};
RitzPairs lowest_pairs(const Eigen::MatrixXd& A, bool exact, DefiniteCompression& out) {
  if (exact) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A.selfadjointView<Eigen::Lower>());
    return {es.eigenvalues(), es.eigenvectors()};
  }
  constexpr int kPairs = 24, kBasis = 96, kRestarts = 10;
  Spectra::DenseSymMatProd<double> op(A);
  Spectra::SymEigsSolver<Spectra::DenseSymMatProd<double>> eigs(op, std::min<Eigen::Index>(kPairs, A.rows() - 1),
                                                                std::min<Eigen::Index>(kBasis, A.rows()));
  eigs.init();
  eigs.compute(Spectra::SortRule::SmallestAlge, kRestarts, 1e-2, Spectra::SortRule::SmallestAlge);
  out.products += eigs.num_operations();
  return {eigs.eigenvalues(), eigs.eigenvectors()};
}

// For every pair (lambda, v) below the target, the smallest diagonal change (least
// squares) that lifts v's Rayleigh quotient by 1.05 (target - lambda): e += 1.05 (target -
// lambda) v.^2 / |v.^2|^2. A vector confined to a few scalars softens those; one spread
// over all gets the uniform shift. Returns how many pairs were below.
int lift_low_pairs(const RitzPairs& p, double target, Eigen::VectorXd& de) {
  de.setZero();
  int low = 0;
  for (Eigen::Index i = 0; i < p.values.size(); ++i) {
    if (!(p.values(i) < target)) continue;
    const Eigen::VectorXd v2 = p.vectors.col(i).cwiseAbs2();
    de += 1.05 * (target - p.values(i)) / v2.squaredNorm() * v2;
    ++low;
  }
  return low;
}

// Each contactable vertex's patch: itself and the contactable vertices within two edge
// rings, as column positions (indices into pos).
std::vector<std::vector<int>> vertex_patches(const GFModel& m, const std::vector<int>& pos) {
  std::vector<int> column(m.num_vertices(), -1);
  for (size_t c = 0; c < pos.size(); ++c) column[m.free[pos[c]]] = static_cast<int>(c);
  std::vector<std::vector<int>> ring(m.num_vertices());
  for (int f = 0; f < m.mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) ring[m.mesh.faces(k, f)].push_back(m.mesh.faces((k + 1) % 3, f));
  std::vector<std::vector<int>> patches(pos.size());
  for (size_t c = 0; c < pos.size(); ++c) {
    std::vector<int> vs{m.free[pos[c]]};
    for (int hop = 0; hop < 2; ++hop)
      for (size_t i = 0, n = vs.size(); i < n; ++i)
        for (const int v : ring[vs[i]]) vs.push_back(v);
    std::sort(vs.begin(), vs.end());
    vs.erase(std::unique(vs.begin(), vs.end()), vs.end());
    for (const int v : vs)
      if (column[v] >= 0) patches[c].push_back(column[v]);
  }
  return patches;
}

// Sweeps over the patches (Gauss-Seidel: each sees the lifts before it): every
// eigenpair of the patch's principal block of A below the target is lifted as above, on
// A's diagonal at once. A patch vector's Rayleigh quotient in A is its patch eigenvalue
// (a principal block), and by interlacing a low patch eigenvalue means A is that low, so
// these are modes the whole-set search would find, for the cost of small eigenproblems.
// Until a sweep lifts nothing (at most kSweeps); returns the pairs lifted.
int lift_patches(Eigen::MatrixXd& A, const std::vector<std::vector<int>>& patches, double target,
                 Eigen::VectorXd& softening, double& lowest) {
  constexpr int kSweeps = 10;
  int lifted = 0;
  for (int sweep = 0; sweep < kSweeps; ++sweep) {
    int this_sweep = 0;
    for (const std::vector<int>& p : patches) {
      const Eigen::Index n = 3 * static_cast<Eigen::Index>(p.size());
      Eigen::MatrixXd B(n, n);
      for (Eigen::Index j = 0; j < n; ++j)
        for (Eigen::Index i = j; i < n; ++i) {
          const Eigen::Index r = 3 * p[i / 3] + i % 3, c = 3 * p[j / 3] + j % 3;
          B(i, j) = r >= c ? A(r, c) : A(c, r);
        }
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(B.selfadjointView<Eigen::Lower>());
      if (sweep == 0) lowest = std::min(lowest, es.eigenvalues()(0));
      if (!(es.eigenvalues()(0) < target)) continue;
      Eigen::VectorXd de(n);
      this_sweep += lift_low_pairs({es.eigenvalues(), es.eigenvectors()}, target, de);
      for (Eigen::Index i = 0; i < n; ++i) {
        const Eigen::Index r = 3 * p[i / 3] + i % 3;
        A(r, r) += de(i);
        softening(r) += de(i);
      }
    }
    lifted += this_sweep;
    if (this_sweep == 0) break;
  }
  return lifted;
}

// The local repair (DefiniteRepair::Local) of the scaled compressed block A (filled): rounds
// of lifting the lowest pairs on A itself, then the softening stored and what is stored
// certified (exact eigenvalues, or a Cholesky factorisation and Lanczos on its inverse).
// A certificate that fails (Lanczos missed a low mode) starts the rounds again on what is
// stored, with a uniform 2^k target added if they find nothing.
template <class Fill>
void repair_locally(const GFModel& dense, const WaveletRowSpace& rows, const std::vector<int>& pos,
                    const Eigen::VectorXd& d, double target, bool exact, int max_attempts, WaveletGF& w,
                    Eigen::MatrixXd& A, const Fill& fill, DefiniteCompression& out) {
  constexpr int kRounds = 20;
  const SparseBlockColumns thresholded = w.pp;
  out.softening = Eigen::VectorXd::Zero(A.rows());
  Eigen::VectorXd de(A.rows());
  // above the eigenvalue limit a whole-set search costs hundreds of products with A: the
  // local modes first, from small patch problems, then the whole set only if the
  // certificate fails
  if (!exact) {
    out.compressed_min = out.after_min = std::numeric_limits<double>::infinity();
    out.patch_lifts = lift_patches(A, vertex_patches(dense, pos), target, out.softening, out.compressed_min);
  }
  for (int attempt = 1;; ++attempt) {
    if (!exact) out.cholesky_attempts = attempt;  // (exact: eigenvalues certify)
    for (int round = 0; exact || attempt > 1; ++round) {
      if (round == kRounds) {
        w.pp = thresholded;  // as on every failure: the thresholded coefficients, not a partial repair
        throw std::runtime_error("keep_compression_definite: the compressed compliance (" + std::to_string(out.size) +
                                 " scalars) still has eigenvalues below the target after " + std::to_string(kRounds) +
                                 " rounds of local softening");
      }
      ++out.rounds;
      const int low = lift_low_pairs(lowest_pairs(A, exact, out), target, de);
      if (low == 0 && round == 0 && attempt > 1)
        de.setConstant(std::ldexp(target, attempt - 1));
      else if (low == 0)
        break;
      out.softening += de;
      A.diagonal() += de;
    }
    if (out.softening.maxCoeff() > 0) {
      w.pp = softened(dense, rows, thresholded, pos, d, out.softening);
      fill(w.pp);
    }
    out.shift = out.softening.maxCoeff();
    out.softened_scalars = (out.softening.array() > 0).count();
    if (exact) {
      out.after_min = symmetric_part_eigenvalues(A)(0);
      if (out.after_min >= 0.5 * target) return;
    } else {
      const auto t0 = std::chrono::steady_clock::now();
      const bool definite = cholesky_certifies(A);
      out.certificate_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (definite) {
        out.after_min = smallest_from_factor(A, out);
        return;
      }
      fill(w.pp);
    }
    if (attempt == max_attempts) {
      w.pp = thresholded;
      throw std::runtime_error("keep_compression_definite: the locally softened compressed compliance (" +
                               std::to_string(out.size) + " scalars) is still not positive definite after " +
                               std::to_string(max_attempts) + " certificates");
    }
  }
}

}  // namespace

const char* method_name(DefiniteCompression::Method m) {
  return m == DefiniteCompression::Method::Exact ? "exact eigenvalues" : "Lanczos estimate";
}

DefiniteCompression keep_compression_definite(const GFModel& dense, const SubdivisionHierarchy& h, WaveletGF& w,
                                              double relative_target, Eigen::Index eigen_limit,
                                              Eigen::Index certificate_limit, int max_attempts, DefiniteRepair repair) {
  if (!(relative_target > 0 && relative_target < 1))
    throw std::invalid_argument("keep_compression_definite: the relative target must be in (0, 1)");
  if (max_attempts < 1) throw std::invalid_argument("keep_compression_definite: max_attempts must be at least 1");
  if (w.pp.cols() != static_cast<int>(dense.free.size()))
    throw std::invalid_argument("keep_compression_definite: the wavelet GFs are not of this model");
  DefiniteCompression out;
  const std::vector<int> pos = dense.column_positions();
  out.size = 3 * static_cast<Eigen::Index>(pos.size());
  if (out.size > certificate_limit) {
    out.why = "the contactable set (" + std::to_string(out.size) + " scalars) is above the certificate limit " +
              std::to_string(certificate_limit);
    return out;
  }
  const bool exact = out.size <= eigen_limit;
  out.method = exact ? DefiniteCompression::Method::Exact : DefiniteCompression::Method::Lanczos;
  Eigen::MatrixXd A = compliance_block(dense);  // the one dense buffer, reused below
  const Eigen::VectorXd d = A.diagonal();
  if (!(d.minCoeff() > 0)) {
    out.why = "the uncompressed model is itself indefinite (a non-positive own compliance)";
    return out;
  }
  const Eigen::VectorXd s = d.cwiseSqrt().cwiseInverse();
  scale_symmetrise(A, s);
  auto cholesky = [&](double& seconds) {  // of A, timed
    const auto t0 = std::chrono::steady_clock::now();
    const bool definite = cholesky_certifies(A);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return definite;
  };
  // the input: exact eigenvalues, or (larger) a Cholesky factorisation proving it definite
  // and the inverse Lanczos iteration on that factor
  if (exact) {
    out.input_min = symmetric_part_eigenvalues(A)(0);
  } else if (cholesky(out.input_seconds)) {
    out.input_min = smallest_from_factor(A, out);
  }
  if (!(out.input_min > 0)) {
    out.why = "the uncompressed model is itself indefinite";
    return out;
  }
  // the row space's natural order is free_index, so column f's own block row is f
  const WaveletRowSpace rows(h, w.domains_pp, dense.free_index(), dense.areas, w.options.wavelet);
  auto fill = [&](const SparseBlockColumns& pp) {
    compressed_compliance(dense, rows, pp, pos, A);
    scale_symmetrise(A, s);
  };
  out.checked = true;
  fill(w.pp);
  // (the local repair above the limit bounds it from its patches instead, see there)
  if (exact || repair == DefiniteRepair::Uniform)
    out.compressed_min = out.after_min = exact ? symmetric_part_eigenvalues(A)(0) : lanczos_min(A, out);
  const double target = std::min(out.input_min, relative_target);
  if (repair == DefiniteRepair::Local) {
    if (exact && out.compressed_min >= target) return out;
    repair_locally(dense, rows, pos, d, target, exact, max_attempts, w, A, fill, out);
    return out;
  }
  out.shift = out.compressed_min >= target ? 0 : target - out.compressed_min;
  if (exact) {
    if (out.shift == 0) return out;
    w.pp = softened(dense, rows, w.pp, pos, d, out.shift);
    fill(w.pp);
    out.after_min = symmetric_part_eigenvalues(A)(0);
    return out;
  }
  // Lanczos: the estimate chooses delta, a Cholesky factorisation of what is stored
  // certifies it, and the inverse iteration on that factor measures the result
  const SparseBlockColumns thresholded = w.pp;
  for (out.cholesky_attempts = 1;; ++out.cholesky_attempts) {
    if (out.shift > 0) {  // (always from the second attempt on)
      w.pp = softened(dense, rows, thresholded, pos, d, out.shift);
      fill(w.pp);
    }
    if (cholesky(out.certificate_seconds)) {
      out.after_min = smallest_from_factor(A, out);
      // a retry overshoots (the estimate was not low enough): aim at the target from the
      // measured eigenvalue, which the shift raises one for one, if that certifies too
      const double tight = out.shift - (out.after_min - target);
      if (out.after_min > 2 * target && tight > 0 && out.cholesky_attempts < max_attempts) {
        const SparseBlockColumns certified = w.pp;
        w.pp = softened(dense, rows, thresholded, pos, d, tight);
        fill(w.pp);
        ++out.cholesky_attempts;
        if (cholesky(out.certificate_seconds)) {
          out.shift = tight;
          out.after_min = smallest_from_factor(A, out);
        } else {
          w.pp = certified;
        }
      }
      return out;
    }
    if (out.cholesky_attempts == max_attempts) {
      w.pp = thresholded;
      throw std::runtime_error(
          "keep_compression_definite: the compressed compliance (" + std::to_string(out.size) +
          " scalars) is still not positive definite (Cholesky fails) after softening every contactable vertex by " +
          std::to_string(out.shift) + " of its own compliance (" + std::to_string(max_attempts) +
          " attempts; Lanczos estimate of the smallest scaled eigenvalue " + std::to_string(out.compressed_min) + ")");
    }
    out.shift = 2 * out.shift + target;
  }
}

}  // namespace deformable_gf
