// The Schur method of free_dof_solver.h: K_ff factored with the kept DOFs last, the
// inverse of their Schur complement formed densely from the factor's trailing block.
#include <Eigen/CholmodSupport>

#include <chrono>
#include <climits>
#include <stdexcept>
#include <string>

#include "deformable_gf/precompute/free_dof_solver.h"
#include "cholmod_factor.h"

extern "C" {  // LAPACK (OpenBLAS)
void dpotri_(const char* uplo, const int* n, double* a, const int* lda, int* info);
}

namespace deformable_gf {
namespace {

class SchurColumns : public FreeDofSolver {
 public:
  SchurColumns(const CholmodSparse& Kff, const std::vector<Eigen::Index>& kept, const Eigen::SparseMatrix<double>& G,
               int tet_nodes)
      : FreeDofSolver(kept, G, Kff.rows()), nf_(Kff.rows()) {
    if (kept.size() > INT_MAX / 2) throw std::invalid_argument("Schur columns: too many kept DOFs for LAPACK");
    factor(Kff, tet_nodes);
    const auto t0 = std::chrono::steady_clock::now();
    invert_trailing_block();
    dense_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  SchurColumns(const SchurColumns&) = delete;
  SchurColumns& operator=(const SchurColumns&) = delete;

  Eigen::MatrixXd solve_kept(const Eigen::SparseMatrix<double>& F) const override {
    // F's nonzeros are on kept DOFs: (K_ff^-1 F)_k = (K_ff^-1)_kk F_k, a sum of columns of inv_
    Eigen::MatrixXd Y = Eigen::MatrixXd::Zero(kept().size(), F.cols());
    for (Eigen::Index c = 0; c < F.outerSize(); ++c)
      for (Eigen::SparseMatrix<double>::InnerIterator it(F, c); it; ++it) {
        const Eigen::Index a = kept_of()[it.row()];
        if (a < 0)
          throw std::logic_error("Schur columns: a load on free DOF " + std::to_string(it.row()) +
                                 ", which is not a kept (surface or support-coupled) DOF");
        Y.col(c) += it.value() * inv_.col(a);
      }
    return Y;
  }

  Eigen::MatrixXd solve(const Eigen::MatrixXd& F) const override {
    return cholmod_solve_rows(L_, &c_, F, kept(), "Schur columns");
  }

  std::string description() const override { return column_method_description(FemColumnMethod::Schur); }
  double dense_seconds() const override { return dense_seconds_; }
  double dense_bytes() const override { return schur_dense_bytes(static_cast<Eigen::Index>(kept().size())); }

 private:
  // P K_ff P^T = L L^T with the interior DOFs in the fill-reducing order CHOLMOD picks
  // for K_ii alone, then the kept DOFs: L's trailing block L_kk L_kk^T = S.
  void factor(const CholmodSparse& Kff, int tet_nodes) {
    std::vector<SuiteSparse_long> perm;
    perm.reserve(nf_);
    std::vector<Eigen::Index> interior;
    for (Eigen::Index i = 0; i < nf_; ++i)
      if (kept_of()[i] < 0) interior.push_back(i);
    if (!interior.empty()) {
      std::vector<Eigen::Index> at(nf_, -1);
      for (size_t i = 0; i < interior.size(); ++i) at[interior[i]] = static_cast<Eigen::Index>(i);
      std::vector<Eigen::Triplet<double, SuiteSparse_long>> t;
      for (Eigen::Index c = 0; c < Kff.outerSize(); ++c)
        for (CholmodSparse::InnerIterator it(Kff, c); it; ++it)
          if (at[it.row()] >= 0 && at[c] >= 0 && it.row() >= c) t.emplace_back(at[it.row()], at[c], it.value());
      CholmodSparse Kii(interior.size(), interior.size());
      Kii.setFromTriplets(t.begin(), t.end());
      const CholmodSparse& Kc = Kii;  // viewAsCholmod takes a view of a const matrix
      cholmod_sparse A = Eigen::viewAsCholmod(Kc.selfadjointView<Eigen::Lower>());
      cholmod_factor* Li = cholmod_l_analyze(&A, &c_);  // symbolic only: the ordering
      if (!Li) throw_factor_failure(c_.status, nf_, tet_nodes);
      const auto* P = static_cast<const SuiteSparse_long*>(Li->Perm);
      for (size_t k = 0; k < interior.size(); ++k) perm.push_back(interior[P[k]]);
      cholmod_l_free_factor(&Li, &c_);
    }
    for (Eigen::Index q : kept()) perm.push_back(q);
    c_.nmethods = 1;
    c_.method[0].ordering = CHOLMOD_GIVEN;
    c_.postorder = false;  // a postorder could move kept DOFs off the end (several bodies)
    c_.supernodal = CHOLMOD_SUPERNODAL;
    cholmod_sparse A = Eigen::viewAsCholmod(Kff.selfadjointView<Eigen::Lower>());
    L_ = cholmod_l_analyze_p(&A, perm.data(), nullptr, 0, &c_);
    if (!L_) throw_factor_failure(c_.status, nf_, tet_nodes);
    cholmod_l_factorize(&A, L_, &c_);
    if (c_.status != CHOLMOD_OK || L_->minor < L_->n) throw_factor_failure(c_.status, nf_, tet_nodes);
    const auto* P = static_cast<const SuiteSparse_long*>(L_->Perm);
    const Eigen::Index n0 = nf_ - static_cast<Eigen::Index>(kept().size());
    for (size_t a = 0; a < kept().size(); ++a)
      if (P[n0 + a] != kept()[a]) throw std::logic_error("Schur columns: CHOLMOD did not keep the given ordering");
  }

  // inv_ = (L_kk L_kk^T)^-1, both triangles.
  void invert_trailing_block() {
    const Eigen::Index nk = static_cast<Eigen::Index>(kept().size()), n0 = nf_ - nk;
    inv_.setZero(nk, nk);
    const auto* super = static_cast<const SuiteSparse_long*>(L_->super);
    const auto* pi = static_cast<const SuiteSparse_long*>(L_->pi);
    const auto* px = static_cast<const SuiteSparse_long*>(L_->px);
    const auto* s = static_cast<const SuiteSparse_long*>(L_->s);
    const auto* x = static_cast<const double*>(L_->x);
    // supernode k: columns super[k]..super[k+1]-1, rows s[pi[k]..pi[k+1]), values a
    // column-major nsrow x nscol block at x + px[k] whose first rows are the diagonal block
    for (size_t k = 0; k < L_->nsuper; ++k) {
      const SuiteSparse_long k1 = super[k], k2 = super[k + 1], nsrow = pi[k + 1] - pi[k];
      for (SuiteSparse_long j = std::max<SuiteSparse_long>(k1, n0); j < k2; ++j)
        for (SuiteSparse_long r = j - k1; r < nsrow; ++r)
          inv_(s[pi[k] + r] - n0, j - n0) = x[px[k] + r + (j - k1) * nsrow];
    }
    const int n = static_cast<int>(nk);
    int info = 0;
    dpotri_("L", &n, inv_.data(), &n, &info);
    if (info != 0)
      throw std::runtime_error("Schur columns: LAPACK dpotri failed (info " + std::to_string(info) +
                               "): the surface Schur complement is singular");
    for (Eigen::Index j = 1; j < nk; ++j)
      for (Eigen::Index i = 0; i < j; ++i) inv_(i, j) = inv_(j, i);
  }

  Eigen::Index nf_;
  mutable CholmodCommon common_;
  cholmod_common& c_ = common_.c;
  CholmodFactor factor_{&common_.c};
  cholmod_factor*& L_ = factor_.L;
  Eigen::MatrixXd inv_;  // (K_ff^-1)_kk
  double dense_seconds_ = 0;
};

}  // namespace

std::unique_ptr<FreeDofSolver> factor_for_schur(const CholmodSparse& Kff, const std::vector<Eigen::Index>& kept,
                                                const Eigen::SparseMatrix<double>& G, int tet_nodes) {
  return std::make_unique<SchurColumns>(Kff, kept, G, tet_nodes);
}

}  // namespace deformable_gf
