// K_ff^-1 applied to the FEM GF loads (free-DOF stiffness block, thesis 2.1.5-2.1.6),
// three ways that give the same columns up to rounding:
//
// - Solves: one CHOLMOD supernodal LLT of K_ff (its own fill-reducing ordering), then
//   a forward/backward solve per right-hand side.
// - Schur: the same factorisation with the "kept" DOFs (those the loads and read-outs
//   touch: the free surface nodes' DOFs and the free DOFs coupled to the support)
//   ordered last. The trailing dense block L_kk of the factor is the Cholesky factor of
//   the Schur complement S = K_kk - K_ki K_ii^-1 K_ik, and (K_ff^-1)_kk = S^-1 =
//   L_kk^-T L_kk^-1 (LAPACK dpotri) is formed once; a column is then a combination of
//   columns of that dense inverse, with no sparse solve.
// - Forward: the factorisation of Solves, P K_ff P^T = L L^T. A GF column is a set of
//   reads G^T u of u = K_ff^-1 F, and G^T K_ff^-1 F = (L^-1 P G)^T (L^-1 P F): forward
//   solves only, each on the supernodes above its nonzeros in the elimination tree
//   (surface loads reach a path, not the whole factor). The reads' forward solutions are
//   formed once; a block of loads that are combinations of reads (the GF loads) costs one
//   product with them, other loads their own forward solves too. For float32 models
//   those solutions are kept in float (half the memory; products still in double), which
//   errs far less than the float32 columns' own rounding allows (forward_columns.cpp).
//   precompute_fem asks it only for the rows reciprocity does not give
//   (read_combination_from) when it makes every point GF in one run.
#pragma once

#include <Eigen/Core>
#include <Eigen/Sparse>
#include <SuiteSparse_config.h>
#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "deformable_gf/model/gf_matrix.h"

namespace deformable_gf {

/// How precompute_fem obtains its GF columns (choose_column_method resolves Auto).
enum class FemColumnMethod { Auto, Schur, Solves, Forward };
const char* fem_column_method_name(FemColumnMethod m);  ///< "auto", "schur", "solves", "forward"
/// Parses "auto" / "schur" / "solves" / "forward"; std::invalid_argument naming the bad value.
FemColumnMethod parse_fem_column_method(const std::string& name);

/// What the provenance details of a FEM model say after their first ';': the
/// factorisation and column method (Schur, Solves or Forward; Auto has none). Partial
/// files and shards of another column method are refused by it (io/model_checkpoint.h).
std::string column_method_description(FemColumnMethod m);

/// Dense memory of the Schur method for k kept DOFs: 16 k^2 bytes (the factor's
/// trailing k x k block and the k x k inverse, both double).
double schur_dense_bytes(Eigen::Index kept_dofs);
/// Half of the memory available now (MemAvailable of /proc/meminfo, else the physical
/// memory): the default limit for schur_dense_bytes (forward's default is half of what
/// its numeric factor will leave available, factor_for_forward). 0 if unknown.
double default_dense_memory_limit();

/// The method a run uses. Schur, Solves and Forward are taken as given, except that
/// Schur is refused (std::invalid_argument, naming the sizes) when
/// schur_dense_bytes(kept_dofs) exceeds `memory_limit` (bytes; 0:
/// default_dense_memory_limit()). Auto: Forward when the run computes the whole column
/// list (`share` false: no shard or range, so that every shard of a run resolves Auto
/// alike, to Solves) and that list has at least kAutoForwardColumnsPerRead * `reads`
/// scalar columns (`columns`; the reads' forward solutions are paid once, whatever the
/// number of columns); else Solves, with the reason in `note`. (Forward falls back to
/// Solves in precompute_fem when its reads do not fit in memory, ForwardReadsTooLarge.)
constexpr double kAutoForwardColumnsPerRead = 0.25;
FemColumnMethod choose_column_method(FemColumnMethod requested, double memory_limit, Eigen::Index kept_dofs,
                                     Eigen::Index reads, long long columns, bool share, std::string* note);

/// Thrown by factor_for_forward, before the numeric factorisation, when the reads'
/// forward solutions need more memory than its limit.
struct ForwardReadsTooLarge : std::runtime_error {
  using std::runtime_error::runtime_error;
};

using CholmodSparse = Eigen::SparseMatrix<double, Eigen::ColMajor, SuiteSparse_long>;

/// K_ff^-1 on loads, read on the kept DOFs only (sorted, unique free-DOF indices given
/// at factorisation), and the reads G^T K_ff^-1 F of the reads G given there.
class FreeDofSolver {
 public:
  /// Checks `kept` as kept_index does, and that G (nf x m) is nonzero only on kept DOFs
  /// (std::invalid_argument naming the first DOF that is not).
  FreeDofSolver(const std::vector<Eigen::Index>& kept, const Eigen::SparseMatrix<double>& G, Eigen::Index nf);
  virtual ~FreeDofSolver() = default;
  /// (K_ff^-1 F)_kept for loads F (nf x nb) that are nonzero only on kept DOFs. Throws
  /// std::logic_error if F has a nonzero elsewhere (Schur; the others do not need it).
  virtual Eigen::MatrixXd solve_kept(const Eigen::SparseMatrix<double>& F) const = 0;
  /// (K_ff^-1 F)_kept for any loads, by a solve with the sparse factor.
  virtual Eigen::MatrixXd solve(const Eigen::MatrixXd& F) const = 0;
  /// G^T K_ff^-1 F (m x nb) for any loads F (nf x nb).
  virtual Eigen::MatrixXd read(const Eigen::SparseMatrix<double>& F) const;
  /// read(G W) for loads that are combinations W (m x nb) of the reads (forward: from the
  /// reads' forward solutions, with no forward solve of its own).
  virtual Eigen::MatrixXd read_combination(const Eigen::SparseMatrix<double>& W) const { return read(reads_ * W); }
  /// read_combination(W) with only the reads from `first_read` on: the rows before it
  /// may be left zero (forward skips them; the others compute every row). For a caller
  /// that has those rows already, by reciprocity, from earlier columns.
  virtual Eigen::MatrixXd read_combination_from(const Eigen::SparseMatrix<double>& W, Eigen::Index /*first_read*/) const {
    return read_combination(W);
  }
  /// column_method_description of the method.
  virtual std::string description() const = 0;
  /// Seconds of the one-off dense work (Schur: extracting L_kk and dpotri; forward: the
  /// reads' forward solves), 0 for Solves.
  virtual double dense_seconds() const { return 0; }
  /// Bytes of the dense work's store (Schur: schur_dense_bytes; forward: the reads'
  /// forward solutions and the double chunk they are formed in), 0 for Solves.
  virtual double dense_bytes() const { return 0; }
  const std::vector<Eigen::Index>& kept() const { return kept_; }

 protected:
  const std::vector<Eigen::Index>& kept_of() const { return kept_of_; }
  const Eigen::SparseMatrix<double>& reads() const { return reads_; }

 private:
  std::vector<Eigen::Index> kept_;
  std::vector<Eigen::Index> kept_of_;          // free DOF -> index in kept_, or -1
  Eigen::SparseMatrix<double> reads_;          // G (nf x m)
  Eigen::SparseMatrix<double> reads_kept_;     // G^T on the kept DOFs (m x kept)
};

/// Solves: CHOLMOD supernodal LLT of K_ff (both triangles stored); `G`: the reads.
/// `tet_nodes` is for the error message. Throws std::runtime_error naming the failure
/// (too large / out of memory, or not positive definite: the support does not hold the
/// object), and std::invalid_argument for a bad kept list or reads.
std::unique_ptr<FreeDofSolver> factor_for_solves(const CholmodSparse& Kff, const std::vector<Eigen::Index>& kept,
                                                 const Eigen::SparseMatrix<double>& G, int tet_nodes);

/// Schur: K_ff factored with the kept DOFs last, (K_ff^-1)_kk formed. Throws as
/// factor_for_solves.
std::unique_ptr<FreeDofSolver> factor_for_schur(const CholmodSparse& Kff, const std::vector<Eigen::Index>& kept,
                                                const Eigen::SparseMatrix<double>& G, int tet_nodes);

/// Forward: CHOLMOD supernodal LLT of K_ff and the reads' forward solutions on their
/// reach, stored in `reads_precision` (Float32 for a float32 model: columns within
/// 2^-23 sqrt(R_aa R_bb) of the double ones, R = G^T K_ff^-1 G). Throws as
/// factor_for_solves, and ForwardReadsTooLarge (after the symbolic analysis, before the
/// numeric factorisation) when those solutions need more than `memory_limit` bytes (0:
/// half of the available memory less the numeric factor's).
std::unique_ptr<FreeDofSolver> factor_for_forward(const CholmodSparse& Kff, const std::vector<Eigen::Index>& kept,
                                                  const Eigen::SparseMatrix<double>& G, int tet_nodes,
                                                  double memory_limit, GFPrecision reads_precision);

/// Checks that `kept` are sorted, unique indices below nf (std::invalid_argument naming
/// the first bad entry); returns the map free DOF -> index in kept, or -1.
std::vector<Eigen::Index> kept_index(const std::vector<Eigen::Index>& kept, Eigen::Index nf);

/// The error thrown for a failed factorisation with CHOLMOD status `status` (shared by both).
[[noreturn]] void throw_factor_failure(int status, Eigen::Index free_dofs, int tet_nodes);

}  // namespace deformable_gf
