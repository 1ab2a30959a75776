#include "deformable_gf/precompute/free_dof_solver.h"

#include "cholmod_factor.h"

#include <Eigen/CholmodSupport>
#include <unistd.h>

#include <fstream>
#include <stdexcept>

namespace deformable_gf {
namespace {

// CHOLMOD's own fill-reducing ordering, one solve per block of right-hand sides.
class ColumnSolves : public FreeDofSolver {
 public:
  ColumnSolves(const CholmodSparse& Kff, const std::vector<Eigen::Index>& kept, const Eigen::SparseMatrix<double>& G,
               int tet_nodes)
      : FreeDofSolver(kept, G, Kff.rows()) {
    // CHOLMOD tries several fill-reducing orderings and prints "CHOLMOD error: out of memory"
    // for one it abandons (seen on the 16,386-vertex nodule, which then factors fine): no
    // printing; a real failure is reported with CHOLMOD's status.
    chol_.cholmod().print = 0;
    chol_.compute(Kff);
    if (chol_.info() != Eigen::Success) throw_factor_failure(chol_.cholmod().status, Kff.rows(), tet_nodes);
  }
  Eigen::MatrixXd solve_kept(const Eigen::SparseMatrix<double>& F) const override { return solve(Eigen::MatrixXd(F)); }
  Eigen::MatrixXd solve(const Eigen::MatrixXd& F) const override {
    const Eigen::MatrixXd U = chol_.solve(F);
    return U(kept(), Eigen::all);
  }
  std::string description() const override { return column_method_description(FemColumnMethod::Solves); }

 private:
  // 64-bit indices: CHOLMOD's long interface (cholmod_l_*), because the int32 one refuses
  // large supernodal factors ("problem too large": the 16,386-vertex nodule).
  mutable Eigen::CholmodSupernodalLLT<CholmodSparse> chol_;
};

}  // namespace

FreeDofSolver::FreeDofSolver(const std::vector<Eigen::Index>& kept, const Eigen::SparseMatrix<double>& G,
                             Eigen::Index nf)
    : kept_(kept), kept_of_(kept_index(kept, nf)), reads_(G) {
  if (G.rows() != nf)
    throw std::invalid_argument("reads: " + std::to_string(G.rows()) + " rows for " + std::to_string(nf) + " free DOFs");
  std::vector<Eigen::Triplet<double>> t;
  for (Eigen::Index c = 0; c < G.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(G, c); it; ++it) {
      if (kept_of_[it.row()] < 0)
        throw std::invalid_argument("reads: free DOF " + std::to_string(it.row()) +
                                    " is read but is not a kept (surface or support-coupled) DOF");
      t.emplace_back(c, kept_of_[it.row()], it.value());
    }
  reads_kept_.resize(G.cols(), static_cast<Eigen::Index>(kept_.size()));
  reads_kept_.setFromTriplets(t.begin(), t.end());
}

Eigen::MatrixXd FreeDofSolver::read(const Eigen::SparseMatrix<double>& F) const {
  bool on_kept = true;
  for (Eigen::Index c = 0; c < F.outerSize() && on_kept; ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(F, c); it; ++it)
      if (kept_of_[it.row()] < 0) on_kept = false;
  return reads_kept_ * (on_kept ? solve_kept(F) : solve(Eigen::MatrixXd(F)));
}

const char* fem_column_method_name(FemColumnMethod m) {
  switch (m) {
    case FemColumnMethod::Schur: return "schur";
    case FemColumnMethod::Solves: return "solves";
    case FemColumnMethod::Forward: return "forward";
    default: return "auto";
  }
}

FemColumnMethod parse_fem_column_method(const std::string& name) {
  if (name == "auto") return FemColumnMethod::Auto;
  if (name == "schur") return FemColumnMethod::Schur;
  if (name == "solves") return FemColumnMethod::Solves;
  if (name == "forward") return FemColumnMethod::Forward;
  throw std::invalid_argument("FEM column method must be auto, schur, solves or forward, got '" + name + "'");
}

std::string column_method_description(FemColumnMethod m) {
  if (m == FemColumnMethod::Solves) return "CHOLMOD supernodal LLT";
  if (m == FemColumnMethod::Forward)
    return "CHOLMOD supernodal LLT, columns as products of forward solves on their elimination-tree reach";
  if (m == FemColumnMethod::Schur)
    return "CHOLMOD supernodal LLT with the surface-coupled DOFs last, their Schur complement inverted by LAPACK dpotri";
  return {};
}

double schur_dense_bytes(Eigen::Index kept_dofs) {
  return 16.0 * static_cast<double>(kept_dofs) * static_cast<double>(kept_dofs);
}

double default_dense_memory_limit() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kib = 0;
  while (in >> key >> kib) {
    if (key == "MemAvailable:") return 0.5 * 1024.0 * kib;
    in.ignore(256, '\n');
  }
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  return pages > 0 && page > 0 ? 0.5 * static_cast<double>(pages) * static_cast<double>(page) : 0;
}

FemColumnMethod choose_column_method(FemColumnMethod requested, double memory_limit, Eigen::Index kept_dofs,
                                     Eigen::Index reads, long long columns, bool share, std::string* note) {
  if (note) note->clear();
  if (requested == FemColumnMethod::Solves || requested == FemColumnMethod::Forward) return requested;
  if (requested == FemColumnMethod::Schur) {
    const double need = schur_dense_bytes(kept_dofs);
    const double limit = memory_limit > 0 ? memory_limit : default_dense_memory_limit();
    if (!(need <= limit))
      throw std::invalid_argument("the Schur column method needs " + mib(need) + " of dense memory for its " +
                                  std::to_string(kept_dofs) + " surface-coupled DOFs (16 bytes per DOF squared), above the " +
                                  (memory_limit > 0 ? "given limit of " : "limit (half the available memory) of ") + mib(limit) +
                                  "; use the forward solves or the column solves (--fem-columns forward|solves)");
    return requested;
  }
  if (share) {
    if (note) *note = "a share of the column list (shard or range): column solves, as every share resolves 'auto'";
    return FemColumnMethod::Solves;
  }
  if (columns < kAutoForwardColumnsPerRead * reads) {
    if (note)
      *note = std::to_string(columns) + " columns for " + std::to_string(reads) +
              " reads: fewer column solves cost less than the reads' forward solves";
    return FemColumnMethod::Solves;
  }
  return FemColumnMethod::Forward;
}

void throw_factor_failure(int status, Eigen::Index free_dofs, int tet_nodes) {
  if (status == CHOLMOD_TOO_LARGE || status == CHOLMOD_OUT_OF_MEMORY)
    throw std::runtime_error("sparse Cholesky of the free stiffness block failed: CHOLMOD " +
                             std::string(status == CHOLMOD_TOO_LARGE ? "found the problem too large"
                                                                     : "ran out of memory") +
                             " for " + std::to_string(free_dofs) + " unknowns (" + std::to_string(tet_nodes) +
                             " tetrahedral nodes); a larger --max-volume makes the interior coarser");
  throw std::runtime_error("sparse Cholesky of the free stiffness block failed: the fixed "
                           "region does not hold the object against rigid motion");
}

std::unique_ptr<FreeDofSolver> factor_for_solves(const CholmodSparse& Kff, const std::vector<Eigen::Index>& kept,
                                                 const Eigen::SparseMatrix<double>& G, int tet_nodes) {
  return std::make_unique<ColumnSolves>(Kff, kept, G, tet_nodes);
}

std::vector<Eigen::Index> kept_index(const std::vector<Eigen::Index>& kept, Eigen::Index nf) {
  std::vector<Eigen::Index> at(nf, -1);
  if (kept.empty()) throw std::invalid_argument("kept DOFs: none given");
  for (size_t a = 0; a < kept.size(); ++a) {
    if (kept[a] < 0 || kept[a] >= nf || (a && kept[a] <= kept[a - 1]))
      throw std::invalid_argument("kept DOFs must be sorted, unique free DOFs (entry " + std::to_string(a) + " is " +
                                  std::to_string(kept[a]) + " of " + std::to_string(nf) + ")");
    at[kept[a]] = static_cast<Eigen::Index>(a);
  }
  return at;
}

}  // namespace deformable_gf
