#include "deformable_gf/precompute/support_factor.h"

#include <Eigen/CholmodSupport>
#include <Eigen/Cholesky>
#include <algorithm>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "deformable_gf/precompute/linear_elasticity.h"

namespace deformable_gf {

struct SupportFactor::Impl {
  // 64-bit indices, as precompute_fem: CHOLMOD's int32 interface refuses large factors
  using Sparse = Eigen::SparseMatrix<double, Eigen::ColMajor, SuiteSparse_long>;
  Eigen::CholmodSupernodalLLT<Sparse> chol;
  std::vector<int> dof_to_free;
  int N = 0, recovered = 0;
  std::unordered_map<int, Eigen::VectorXd> kept;  // DOF -> rows [0, 3 recovered) of K_00^-1 e_dof

  // Rows [0, 3 recovered) of K_00^-1 E for the DOFs `dofs` (support rows zero), solved in
  // blocks of right-hand sides (CHOLMOD's supernodal solve is BLAS-3 over a block; whole
  // blocks of 3s columns of 10^5 nodes would be GBs).
  Eigen::MatrixXd solve_columns(const std::vector<int>& dofs) const {
    const Eigen::Index nf = chol.rows(), k = static_cast<Eigen::Index>(dofs.size()), block = 48;
    Eigen::MatrixXd out = Eigen::MatrixXd::Zero(3 * recovered, k);
    Eigen::MatrixXd rhs;
    for (Eigen::Index c0 = 0; c0 < k; c0 += block) {
      const Eigen::Index nb = std::min(block, k - c0);
      rhs.setZero(nf, nb);
      for (Eigen::Index c = 0; c < nb; ++c) rhs(dof_to_free[dofs[c0 + c]], c) = 1;
      const Eigen::MatrixXd X = chol.solve(rhs);
      for (int r = 0; r < 3 * recovered; ++r)
        if (dof_to_free[r] >= 0) out.block(r, c0, 1, nb) = X.row(dof_to_free[r]);
    }
    return out;
  }
};

SupportFactor::SupportFactor(const Eigen::SparseMatrix<double>& K, const std::vector<int>& support,
                             int recovered_nodes)
    : impl_(std::make_unique<Impl>()) {
  if (K.rows() != K.cols() || K.rows() % 3 != 0)
    throw std::invalid_argument("SupportFactor: K must be square with 3 DOFs per node, got " +
                                std::to_string(K.rows()) + " x " + std::to_string(K.cols()));
  Impl& d = *impl_;
  d.N = static_cast<int>(K.rows() / 3);
  if (recovered_nodes < 0 || recovered_nodes > d.N)
    throw std::invalid_argument("SupportFactor: recovered_nodes " + std::to_string(recovered_nodes) +
                                " outside [0, " + std::to_string(d.N) + "]");
  d.recovered = recovered_nodes;
  for (int v : support)
    if (v < 0 || v >= d.N)
      throw std::invalid_argument("SupportFactor: support node " + std::to_string(v) + " out of range");
  std::vector<int> free_dofs, fixed_dofs;
  partition_dofs(d.N, support, free_dofs, fixed_dofs, d.dof_to_free);
  std::vector<Eigen::Triplet<double>> t;
  for (int c = 0; c < K.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(K, c); it; ++it)
      if (d.dof_to_free[it.row()] >= 0 && d.dof_to_free[it.col()] >= 0)
        t.emplace_back(d.dof_to_free[it.row()], d.dof_to_free[it.col()], it.value());
  Impl::Sparse K00(free_dofs.size(), free_dofs.size());
  K00.setFromTriplets(t.begin(), t.end());
  d.chol.cholmod().print = 0;  // abandoned orderings print "out of memory" (see precompute_fem)
  d.chol.compute(K00);
  if (d.chol.info() != Eigen::Success)
    throw std::runtime_error("SupportFactor: the stiffness of the free DOFs is not positive definite: the "
                             "support does not prevent rigid motion");
}

SupportFactor::~SupportFactor() = default;

SupportFactor::Frame SupportFactor::solve(const std::vector<int>& S, const Eigen::Matrix3Xd& uS, bool reuse_columns) {
  Impl& d = *impl_;
  if (uS.cols() != static_cast<Eigen::Index>(S.size()))
    throw std::invalid_argument("SupportFactor::solve: " + std::to_string(uS.cols()) + " displacements for " +
                                std::to_string(S.size()) + " nodes");
  std::vector<char> seen(d.recovered, 0);
  for (int v : S) {
    if (v < 0 || v >= d.recovered)
      throw std::invalid_argument("SupportFactor::solve: node " + std::to_string(v) + " is not a recovered node [0, " +
                                  std::to_string(d.recovered) + ")");
    if (d.dof_to_free[3 * v] < 0)
      throw std::invalid_argument("SupportFactor::solve: node " + std::to_string(v) + " is held by the support");
    if (seen[v]++) throw std::invalid_argument("SupportFactor::solve: node " + std::to_string(v) + " is repeated");
  }
  const Eigen::Index k = 3 * static_cast<Eigen::Index>(S.size());
  std::vector<int> dofs(k);
  for (Eigen::Index c = 0; c < k; ++c) dofs[c] = 3 * S[c / 3] + static_cast<int>(c % 3);
  Frame f;
  Eigen::MatrixXd X;  // rows [0, 3 recovered) of K_00^-1 E
  if (!reuse_columns) {
    X = d.solve_columns(dofs);
    f.solved_columns = static_cast<int>(k);
  } else {
    std::vector<int> missing;
    for (int q : dofs)
      if (!d.kept.count(q)) missing.push_back(q);
    if (!missing.empty()) {
      const Eigen::MatrixXd Xn = d.solve_columns(missing);
      for (size_t c = 0; c < missing.size(); ++c) d.kept.emplace(missing[c], Xn.col(c));
    }
    f.solved_columns = static_cast<int>(missing.size());
    X.resize(3 * d.recovered, k);
    for (Eigen::Index c = 0; c < k; ++c) X.col(c) = d.kept.at(dofs[c]);
  }
  // Schur complement of the contact DOFs: E^T K_00^-1 E (symmetric positive definite)
  Eigen::MatrixXd A(k, k);
  for (Eigen::Index r = 0; r < k; ++r) A.row(r) = X.row(dofs[r]);
  const Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (A + A.transpose()));
  if (llt.info() != Eigen::Success)
    throw std::runtime_error("SupportFactor::solve: the Schur complement of the contact DOFs is not positive definite");
  const Eigen::VectorXd lambda = llt.solve(Eigen::Map<const Eigen::VectorXd>(uS.data(), k));
  const Eigen::VectorXd u = X * lambda;
  f.u = Eigen::Map<const Eigen::Matrix3Xd>(u.data(), 3, d.recovered);
  f.reactions = Eigen::Map<const Eigen::Matrix3Xd>(lambda.data(), 3, S.size());
  return f;
}

size_t SupportFactor::kept_columns() const { return impl_->kept.size(); }
size_t SupportFactor::kept_bytes() const { return impl_->kept.size() * 3 * impl_->recovered * sizeof(double); }
void SupportFactor::clear_kept_columns() { impl_->kept.clear(); }
Eigen::Index SupportFactor::free_dofs() const { return impl_->chol.rows(); }

}  // namespace deformable_gf
