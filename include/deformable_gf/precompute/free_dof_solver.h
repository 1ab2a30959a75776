// K_ff^-1 applied to the FEM GF loads (free-DOF stiffness block, thesis 2.1.5-2.1.6),
// two ways that give the same columns up to rounding:
//
// - Solves: one CHOLMOD supernodal LLT of K_ff (its own fill-reducing ordering), then
//   a forward/backward solve per right-hand side.
// - Schur: the same factorisation with the "kept" DOFs (those the loads and read-outs
//   touch: the free surface nodes' DOFs and the free DOFs coupled to the support)
//   ordered last. The trailing dense block L_kk of the factor is the Cholesky factor of
//   the Schur complement S = K_kk - K_ki K_ii^-1 K_ik, and (K_ff^-1)_kk = S^-1 =
//   L_kk^-T L_kk^-1 (LAPACK dpotri) is formed once; a column is then a combination of
//   columns of that dense inverse, with no sparse solve.
#pragma once

#include <Eigen/Core>
#include <Eigen/Sparse>
#include <SuiteSparse_config.h>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace deformable_gf {

/// How precompute_fem obtains its GF columns (choose_column_method resolves Auto).
enum class FemColumnMethod { Auto, Schur, Solves };
const char* fem_column_method_name(FemColumnMethod m);  ///< "auto", "schur", "solves"
/// Parses "auto" / "schur" / "solves"; std::invalid_argument naming the bad value.
FemColumnMethod parse_fem_column_method(const std::string& name);

/// What the provenance details of a FEM model say after their first ';': the
/// factorisation and column method (Schur or Solves; Auto has none). Partial files and
/// shards of another column method are refused by it (io/model_checkpoint.h).
std::string column_method_description(FemColumnMethod m);

/// Dense memory of the Schur method for k kept DOFs: 16 k^2 bytes (the factor's
/// trailing k x k block and the k x k inverse, both double).
double schur_dense_bytes(Eigen::Index kept_dofs);
/// Half of the memory available now (MemAvailable of /proc/meminfo, else the physical
/// memory): the default limit for schur_dense_bytes. 0 if unknown.
double default_schur_memory_limit();

/// The method a run uses. Schur and Solves are taken as given, except that Schur is
/// refused (std::invalid_argument, naming the sizes) when schur_dense_bytes(kept_dofs)
/// exceeds `memory_limit` (bytes; 0: default_schur_memory_limit()). Auto: Schur when it
/// fits, the run computes the whole column list (`share` false: no shard or range, so
/// that every shard of a run resolves Auto alike, to Solves) and that list has at least
/// kAutoSchurColumnsPerKeptDof * kept_dofs scalar columns (`columns`); else Solves, with
/// the reason in `note`.
constexpr double kAutoSchurColumnsPerKeptDof = 0.25;
FemColumnMethod choose_column_method(FemColumnMethod requested, double memory_limit, Eigen::Index kept_dofs,
                                     long long columns, bool share, std::string* note);

using CholmodSparse = Eigen::SparseMatrix<double, Eigen::ColMajor, SuiteSparse_long>;

/// K_ff^-1 on loads, read on the kept DOFs only (sorted, unique free-DOF indices given
/// at factorisation): results are kept.size() x nb, row a for DOF kept[a].
class FreeDofSolver {
 public:
  virtual ~FreeDofSolver() = default;
  /// (K_ff^-1 F)_kept for loads F (nf x nb) that are nonzero only on kept DOFs. Throws
  /// std::logic_error if F has a nonzero elsewhere (Schur; the solves do not need it).
  virtual Eigen::MatrixXd solve_kept(const Eigen::SparseMatrix<double>& F) const = 0;
  /// (K_ff^-1 F)_kept for any loads, by a solve with the sparse factor.
  virtual Eigen::MatrixXd solve(const Eigen::MatrixXd& F) const = 0;
  /// column_method_description of the method.
  virtual std::string description() const = 0;
  /// Seconds of the one-off dense work (Schur: extracting L_kk and dpotri), 0 for Solves.
  virtual double dense_seconds() const { return 0; }
};

/// Solves: CHOLMOD supernodal LLT of K_ff (both triangles stored). `tet_nodes` is for the
/// error message. Throws std::runtime_error naming the failure (too large / out of
/// memory, or not positive definite: the support does not hold the object), and
/// std::invalid_argument for a bad kept list.
std::unique_ptr<FreeDofSolver> factor_for_solves(const CholmodSparse& Kff, const std::vector<Eigen::Index>& kept,
                                                 int tet_nodes);

/// Schur: K_ff factored with the kept DOFs last, (K_ff^-1)_kk formed. Throws as
/// factor_for_solves.
std::unique_ptr<FreeDofSolver> factor_for_schur(const CholmodSparse& Kff, const std::vector<Eigen::Index>& kept,
                                                int tet_nodes);

/// Checks that `kept` are sorted, unique indices below nf (std::invalid_argument naming
/// the first bad entry); returns the map free DOF -> index in kept, or -1.
std::vector<Eigen::Index> kept_index(const std::vector<Eigen::Index>& kept, Eigen::Index nf);

/// The error thrown for a failed factorisation with CHOLMOD status `status` (shared by both).
[[noreturn]] void throw_factor_failure(int status, Eigen::Index free_dofs, int tet_nodes);

}  // namespace deformable_gf
