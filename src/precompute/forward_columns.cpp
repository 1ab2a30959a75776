// The Forward method of free_dof_solver.h: with K_ff = P^T L L^T P, a read of a load is
// G^T K_ff^-1 F = (L^-1 P G)^T (L^-1 P F), so only forward solves are needed, and a
// forward solve of a sparse column touches only the supernodes on the elimination-tree
// path above its nonzeros (its reach). The reads' forward solutions Y_G are formed once,
// stored per supernode for the columns reaching it; a block of loads is solved forward
// on its own reach (or, as combinations of reads, combined from theirs) and multiplied
// into the reads supernode by supernode. For float32 models the reads' solutions are
// kept in float (half the memory), formed in double in chunks of reads; every product
// is still accumulated in double, so an entry y_a . y_b errs by at most 2^-23 |y_a||y_b|
// = 2^-23 sqrt(R_aa R_bb) (R = G^T K_ff^-1 G), the order of its float32 storage.
#include <Eigen/CholmodSupport>

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <string>

#include "deformable_gf/precompute/free_dof_solver.h"
#include "cholmod_factor.h"

extern "C" {  // BLAS (OpenBLAS)
void dtrsm_(const char* side, const char* uplo, const char* transa, const char* diag, const int* m, const int* n,
            const double* alpha, const double* a, const int* lda, double* b, const int* ldb);
void dgemm_(const char* transa, const char* transb, const int* m, const int* n, const int* k, const double* alpha,
            const double* a, const int* lda, const double* b, const int* ldb, const double* beta, double* c,
            const int* ldc);
}

namespace deformable_gf {
namespace {

using Index = SuiteSparse_long;

// L^-1 P B for sparse B, as the rows of each supernode for the columns whose reach
// contains it: cols[k] (sorted), values[k] (nscol_k x cols[k].size(), column-major).
struct ForwardSolution {
  std::vector<std::vector<Index>> cols;
  std::vector<std::vector<double>> values;
  std::vector<std::vector<float>> single;  // the reads of a float32 model: `values` empty
};

// Float reads enter the products as doubles, this many columns of a supernode at a time.
constexpr size_t kPanelColumns = 256;
// Reads formed together (in double) before they are stored in float: enough columns for
// BLAS-3 speed, few enough that the chunk's doubles stay a small part of the store.
constexpr Eigen::Index kMinChunkReads = 512, kMinChunks = 4, kMaxChunks = 16;

class ForwardColumns : public FreeDofSolver {
 public:
  ForwardColumns(const CholmodSparse& Kff, const std::vector<Eigen::Index>& kept, const Eigen::SparseMatrix<double>& G,
                 int tet_nodes, double memory_limit, GFPrecision reads_precision)
      : FreeDofSolver(kept, G, Kff.rows()), nf_(Kff.rows()), single_(reads_precision == GFPrecision::Float32) {
    c_.supernodal = CHOLMOD_SUPERNODAL;
    cholmod_sparse A = Eigen::viewAsCholmod(Kff.selfadjointView<Eigen::Lower>());
    L_ = cholmod_l_analyze(&A, &c_);
    if (!L_ || !L_->is_super) throw_factor_failure(c_.status, nf_, tet_nodes);
    symbolic();
    reads_y_.cols = reach(G);
    // float storage is formed in chunks of reads, each in double first
    const Eigen::Index m = G.cols();
    Eigen::Index chunks = 1;
    if (single_) chunks = std::clamp(m / kMinChunkReads, kMinChunks, kMaxChunks);
    chunks = std::max<Eigen::Index>(1, std::min(chunks, m));  // no empty chunk
    for (Eigen::Index c = 0; c <= chunks; ++c) chunk_.push_back(m * c / chunks);
    double stored = 0, chunk_max = 0;
    for (size_t c = 0; c + 1 < chunk_.size(); ++c) {
      double chunk = 0;
      for (Index k = 0; k < nsuper_; ++k) {
        const auto& rk = reads_y_.cols[k];
        const auto n = std::lower_bound(rk.begin(), rk.end(), chunk_[c + 1]) - std::lower_bound(rk.begin(), rk.end(), chunk_[c]);
        chunk += 8.0 * static_cast<double>(super_[k + 1] - super_[k]) * static_cast<double>(n);
      }
      stored += chunk * (single_ ? 0.5 : 1.0);
      chunk_max = std::max(chunk_max, chunk);
    }
    dense_bytes_ = stored + (single_ ? chunk_max : 0.0);
    // the default: half of what the numeric factor (allocated next) leaves available
    const double factor_bytes = 8.0 * static_cast<double>(L_->xsize);
    const double limit = memory_limit > 0 ? memory_limit : 0.5 * (2 * default_dense_memory_limit() - factor_bytes);
    if (!(dense_bytes_ <= limit))
      throw ForwardReadsTooLarge("the forward column method needs " + mib(dense_bytes_) + " for the " +
                                 (single_ ? "float32 " : "") + "forward solutions of its " +
                                 std::to_string(G.cols()) + " reads, above " +
                                 (memory_limit > 0 ? "the given limit of " + mib(limit)
                                                   : "half of the memory the " + mib(factor_bytes) +
                                                         " sparse factor leaves available, " + mib(limit)));
    cholmod_l_factorize(&A, L_, &c_);
    if (c_.status != CHOLMOD_OK || L_->minor < L_->n || !L_->is_super || !L_->is_ll)
      throw_factor_failure(c_.status, nf_, tet_nodes);
    symbolic();
    x_ = static_cast<const double*>(L_->x);
    const auto t0 = std::chrono::steady_clock::now();
    if (single_) store_single(G);
    else forward(G, reads_y_);
    dense_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  ForwardColumns(const ForwardColumns&) = delete;
  ForwardColumns& operator=(const ForwardColumns&) = delete;

  Eigen::MatrixXd read(const Eigen::SparseMatrix<double>& F) const override {
    if (F.rows() != nf_) throw std::invalid_argument("forward columns: loads of the wrong size");
    ForwardSolution Y;
    Y.cols = reach(F);
    forward(F, Y);
    return reads_times(Y, F.cols());
  }

  // L^-1 P (G W) = (L^-1 P G) W: combinations of the reads' forward solutions, on the
  // reach of G W, with no forward solve.
  Eigen::MatrixXd read_combination(const Eigen::SparseMatrix<double>& W) const override {
    return read_combination_from(W, 0);
  }

  Eigen::MatrixXd read_combination_from(const Eigen::SparseMatrix<double>& W, Eigen::Index first_read) const override {
    if (W.rows() != reads().cols()) throw std::invalid_argument("forward columns: a combination of the wrong size");
    ForwardSolution Y;
    Y.cols = reach(reads() * W);
    Y.values.assign(nsuper_, {});
    for (Index k = 0; k < nsuper_; ++k) {
      const std::vector<Index>& rf = Y.cols[k];
      if (rf.empty()) continue;
      const std::vector<Index>& rg = reads_y_.cols[k];
      const Index nscol = super_[k + 1] - super_[k];
      Y.values[k].assign(static_cast<size_t>(nscol) * rf.size(), 0.0);
      for (size_t b = 0; b < rf.size(); ++b)
        for (Eigen::SparseMatrix<double>::InnerIterator it(W, rf[b]); it; ++it) {
          const auto at = std::lower_bound(rg.begin(), rg.end(), static_cast<Index>(it.row()));
          if (at == rg.end() || *at != it.row()) continue;  // that read does not reach k
          const size_t y0 = static_cast<size_t>(at - rg.begin()) * nscol;
          double* z = Y.values[k].data() + b * nscol;
          const auto add = [&](const auto* y) {  // float or double reads
            for (Index r = 0; r < nscol; ++r) z[r] += it.value() * y[r];
          };
          if (single_) add(reads_y_.single[k].data() + y0);
          else add(reads_y_.values[k].data() + y0);
        }
    }
    return reads_times(Y, W.cols(), first_read);
  }

  Eigen::MatrixXd solve_kept(const Eigen::SparseMatrix<double>& F) const override {
    return solve(Eigen::MatrixXd(F));
  }

  Eigen::MatrixXd solve(const Eigen::MatrixXd& F) const override {
    return cholmod_solve_rows(L_, &c_, F, kept(), "forward columns");
  }

  std::string description() const override { return column_method_description(FemColumnMethod::Forward); }
  double dense_seconds() const override { return dense_seconds_; }
  double dense_bytes() const override { return dense_bytes_; }

 private:
  // G^T K_ff^-1 F = Y_G^T Y, supernode by supernode, for Y = L^-1 P F of `cols` loads
  // (float reads: in double panels of their columns); rows before `first_read` zero.
  Eigen::MatrixXd reads_times(const ForwardSolution& Y, Eigen::Index cols, Eigen::Index first_read = 0) const {
    Eigen::MatrixXd out = Eigen::MatrixXd::Zero(reads().cols(), cols);
    std::vector<double> C, panel;
    for (Index k = 0; k < nsuper_; ++k) {
      const std::vector<Index>& rg = reads_y_.cols[k];
      const std::vector<Index>& rf = Y.cols[k];
      if (rg.empty() || rf.empty()) continue;
      const int n = static_cast<int>(rf.size());
      const int nscol = static_cast<int>(super_[k + 1] - super_[k]);
      const size_t width = single_ ? kPanelColumns : rg.size();
      const size_t first = static_cast<size_t>(std::lower_bound(rg.begin(), rg.end(), first_read) - rg.begin());
      for (size_t a0 = first; a0 < rg.size(); a0 += width) {
        const int m = static_cast<int>(std::min(width, rg.size() - a0));
        const double* A = nullptr;
        if (single_) {
          const float* y = reads_y_.single[k].data() + a0 * nscol;
          panel.assign(y, y + static_cast<size_t>(m) * nscol);
          A = panel.data();
        } else {
          A = reads_y_.values[k].data() + a0 * nscol;
        }
        C.assign(static_cast<size_t>(m) * n, 0.0);
        const double one = 1, zero = 0;
        dgemm_("T", "N", &m, &n, &nscol, &one, A, &nscol, Y.values[k].data(), &nscol, &zero, C.data(), &m);
        for (int b = 0; b < n; ++b) {
          double* o = out.col(rf[b]).data();
          const double* c = C.data() + static_cast<size_t>(b) * m;
          for (int a = 0; a < m; ++a) o[rg[a0 + a]] += c[a];
        }
      }
    }
    return out;
  }

  // The reads' forward solutions in float: each chunk of reads solved forward in double
  // on its reach (the full reach restricted to the chunk) and rounded into the store.
  void store_single(const Eigen::SparseMatrix<double>& G) {
    reads_y_.single.assign(nsuper_, {});
    for (Index k = 0; k < nsuper_; ++k)
      reads_y_.single[k].resize(static_cast<size_t>(super_[k + 1] - super_[k]) * reads_y_.cols[k].size());
    for (size_t c = 0; c + 1 < chunk_.size(); ++c) {
      const Eigen::SparseMatrix<double> Gc = G.middleCols(chunk_[c], chunk_[c + 1] - chunk_[c]);
      ForwardSolution Y;
      Y.cols = reach(Gc);
      forward(Gc, Y);
      for (Index k = 0; k < nsuper_; ++k) {
        if (Y.cols[k].empty()) continue;
        const auto& rk = reads_y_.cols[k];
        const size_t at = static_cast<size_t>(std::lower_bound(rk.begin(), rk.end(), chunk_[c]) - rk.begin());
        if (at + Y.cols[k].size() > rk.size() || rk[at] != chunk_[c] + Y.cols[k].front() ||
            rk[at + Y.cols[k].size() - 1] != chunk_[c] + Y.cols[k].back())
          throw std::logic_error("forward columns: a chunk's reach differs from the reads' reach");
        std::copy(Y.values[k].begin(), Y.values[k].end(),
                  reads_y_.single[k].begin() + static_cast<std::ptrdiff_t>(at * (super_[k + 1] - super_[k])));
        std::vector<double>().swap(Y.values[k]);
      }
    }
  }

  // The supernodes and their tree (parent: the supernode of the first off-diagonal row),
  // from the symbolic factor (again after the numeric one, which may reallocate).
  void symbolic() {
    super_ = static_cast<const Index*>(L_->super);
    pi_ = static_cast<const Index*>(L_->pi);
    px_ = static_cast<const Index*>(L_->px);
    s_ = static_cast<const Index*>(L_->s);
    if (nsuper_ == static_cast<Index>(L_->nsuper)) return;
    nsuper_ = static_cast<Index>(L_->nsuper);
    const auto* P = static_cast<const Index*>(L_->Perm);
    position_.resize(nf_);
    for (Index k = 0; k < nf_; ++k) position_[P[k]] = k;
    super_of_.resize(nf_);
    for (Index k = 0; k < nsuper_; ++k)
      for (Index j = super_[k]; j < super_[k + 1]; ++j) super_of_[j] = k;
    parent_.assign(nsuper_, -1);
    for (Index k = 0; k < nsuper_; ++k) {
      const Index nscol = super_[k + 1] - super_[k];
      if (pi_[k + 1] - pi_[k] > nscol) parent_[k] = super_of_[s_[pi_[k] + nscol]];
    }
  }

  // For each supernode, the columns of B whose reach (the tree paths above the
  // supernodes of their nonzeros) contains it, ascending.
  std::vector<std::vector<Index>> reach(const Eigen::SparseMatrix<double>& B) const {
    std::vector<std::vector<Index>> cols(nsuper_);
    std::vector<Index> mark(nsuper_, -1);
    for (Eigen::Index j = 0; j < B.outerSize(); ++j)
      for (Eigen::SparseMatrix<double>::InnerIterator it(B, j); it; ++it)
        for (Index k = super_of_[position_[it.row()]]; k >= 0 && mark[k] != j; k = parent_[k]) {
          mark[k] = j;
          cols[k].push_back(j);
        }
    return cols;
  }

  // Y = L^-1 P B on the reach Y.cols, supernode by supernode in order (children before
  // parents): solve the diagonal block, subtract its off-diagonal rows' product from the
  // ancestors' rows.
  void forward(const Eigen::SparseMatrix<double>& B, ForwardSolution& Y) const {
    Y.values.assign(nsuper_, {});
    for (Index k = 0; k < nsuper_; ++k)
      Y.values[k].assign(static_cast<size_t>(super_[k + 1] - super_[k]) * Y.cols[k].size(), 0.0);
    const auto column_in = [&](Index k, Index j) {
      const auto& c = Y.cols[k];
      return static_cast<size_t>(std::lower_bound(c.begin(), c.end(), j) - c.begin());
    };
    for (Eigen::Index j = 0; j < B.outerSize(); ++j)
      for (Eigen::SparseMatrix<double>::InnerIterator it(B, j); it; ++it) {
        const Index p = position_[it.row()], k = super_of_[p];
        Y.values[k][column_in(k, j) * (super_[k + 1] - super_[k]) + (p - super_[k])] += it.value();
      }
    std::vector<double> T;
    std::vector<size_t> at;
    for (Index k = 0; k < nsuper_; ++k) {
      const int n = static_cast<int>(Y.cols[k].size());
      if (n == 0) continue;
      const int nscol = static_cast<int>(super_[k + 1] - super_[k]);
      const int nsrow = static_cast<int>(pi_[k + 1] - pi_[k]), noff = nsrow - nscol;
      const double one = 1, zero = 0;
      double* Yk = Y.values[k].data();
      dtrsm_("L", "L", "N", "N", &nscol, &n, &one, x_ + px_[k], &nsrow, Yk, &nscol);
      if (noff == 0) continue;
      T.resize(static_cast<size_t>(noff) * n);
      dgemm_("N", "N", &noff, &n, &nscol, &one, x_ + px_[k] + nscol, &nsrow, Yk, &nscol, &zero, T.data(), &noff);
      // each off-diagonal row belongs to an ancestor a, whose column list contains k's
      Index a_prev = -1;
      for (int r = 0; r < noff; ++r) {
        const Index row = s_[pi_[k] + nscol + r], a = super_of_[row];
        if (a != a_prev) {
          at.resize(n);
          for (int b = 0; b < n; ++b) {
            at[b] = column_in(a, Y.cols[k][b]);
            if (at[b] >= Y.cols[a].size() || Y.cols[a][at[b]] != Y.cols[k][b])
              throw std::logic_error("forward columns: a factor row outside its column's reach");
          }
          a_prev = a;
        }
        const Index ncol_a = super_[a + 1] - super_[a];
        double* Ya = Y.values[a].data() + (row - super_[a]);
        for (int b = 0; b < n; ++b) Ya[at[b] * ncol_a] -= T[static_cast<size_t>(b) * noff + r];
      }
    }
  }

  Eigen::Index nf_;
  mutable CholmodCommon common_;
  cholmod_common& c_ = common_.c;
  CholmodFactor factor_{&common_.c};
  cholmod_factor*& L_ = factor_.L;
  const Index *super_ = nullptr, *pi_ = nullptr, *px_ = nullptr, *s_ = nullptr;
  const double* x_ = nullptr;
  Index nsuper_ = 0;
  std::vector<Index> position_, super_of_, parent_;  // DOF -> row of L; row -> supernode; supernode tree
  bool single_ = false;      // reads_y_ in float (a float32 model)
  ForwardSolution reads_y_;  // L^-1 P G
  std::vector<Eigen::Index> chunk_;  // reads formed together: [chunk_[c], chunk_[c+1])
  double dense_seconds_ = 0, dense_bytes_ = 0;
};

}  // namespace

std::unique_ptr<FreeDofSolver> factor_for_forward(const CholmodSparse& Kff, const std::vector<Eigen::Index>& kept,
                                                  const Eigen::SparseMatrix<double>& G, int tet_nodes,
                                                  double memory_limit, GFPrecision reads_precision) {
  return std::make_unique<ForwardColumns>(Kff, kept, G, tet_nodes, memory_limit, reads_precision);
}

}  // namespace deformable_gf
