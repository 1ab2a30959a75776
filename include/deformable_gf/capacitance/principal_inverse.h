// Sequential capacitance matrix inverse updating (thesis 2.3).
//
// Keeps Q = M_II^-1 explicitly for a changing index set I of a large matrix M whose
// entries are looked up on demand (M is a GF submatrix), so that Q has random
// access (4.1.3) and a change of a few indices costs O(|I|^2 |delta|), not O(|I|^3).
//
// Formulae: the bordering / Schur-complement form of block inversion.
//   add A to K:    X = Q M_KA,  S = M_AA - M_AK X,  Y = M_AK Q,
//                  Q' = [[Q + X S^-1 Y, -X S^-1], [-S^-1 Y, S^-1]]
//   delete R:      Q_KK' = Q_KK - Q_KR Q_RR^-1 Q_RK
// These are algebraically the thesis's addition formulae (2.64-2.70) and a direct
// deletion instead of its redundant-update deletion (2.84-2.89): the deletion needs
// only an |R| x |R| solve and no bookkeeping of "deleted but kept" nodes, and both
// steps are dense BLAS-3 products. For SPD M (FEM GFs scaled by the nodal areas,
// see CapacitanceSolver) S and Q_RR are SPD: Cholesky instead of LU, half the work,
// and a non-positive pivot is the built-in diagnostic of a (near) singular M_II.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <functional>
#include <random>
#include <stdexcept>
#include <vector>

#include "deformable_gf/capacitance/cost_model.h"

namespace deformable_gf {

/// Thrown when M_II is (numerically) singular; what() names the indices involved.
class SingularCapacitanceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class PrincipalInverse {
 public:
  /// Returns M(rows, cols) for scalar indices.
  using BlockFn = std::function<Eigen::MatrixXd(const std::vector<Eigen::Index>& rows,
                                                const std::vector<Eigen::Index>& cols)>;

  struct Options {
    bool symmetric_positive_definite = false;  ///< M is SPD: Cholesky path
    double drift_tolerance = 1e-9;  ///< refactor when the residual max|e_j^T M_II Q - e_j^T| exceeds it
    int drift_columns = 4;          ///< random rows sampled per residual check
    double min_rcond = 1e-13;       ///< general path: refuse LU pivots below this reciprocal condition
    CostModel cost;                 ///< decides update vs refactor (calibrate it for this machine)
  };

  struct Counters {
    long refactorizations = 0, additions = 0, deletions = 0, drift_refactorizations = 0;
  };

  PrincipalInverse(BlockFn block, Options options);

  /// Fresh inversion of M_II for I = `indices` (O(|I|^3)).
  void reset(const std::vector<Eigen::Index>& indices);

  /// Changes I to (I \ remove) u add by updating (or refactoring when the flop
  /// estimate says that is cheaper); then checks the drift residual and refactors if
  /// it is above tolerance. Indices to add must not be in I; to remove must be in I.
  /// On any exception the previous state is kept.
  void update(const std::vector<Eigen::Index>& add, const std::vector<Eigen::Index>& remove);

  /// Current index set, in the order of Q's rows and columns.
  const std::vector<Eigen::Index>& indices() const { return I_; }
  /// Q = M_II^-1 in the order of indices().
  const Eigen::MatrixXd& inverse() const { return Q_; }

  /// Residual max_j |e_j^T M_II Q - e_j^T|_inf over `columns` random rows j (all if <= 0).
  double residual(int columns) const;
  double last_residual() const { return last_residual_; }
  const Counters& counters() const { return counters_; }

  /// Predicted seconds of updating from the index set `from` to `to`, or of a fresh
  /// inversion of `to` (thesis 2.3.7), from the cost model.
  double predicted_update_seconds(const std::vector<Eigen::Index>& from, const std::vector<Eigen::Index>& to) const;
  double predicted_refactor_seconds(size_t n) const { return opt_.cost.refactor_seconds(static_cast<double>(n)); }

  void set_cost_model(const CostModel& cost) { opt_.cost = cost; }
  const CostModel& cost_model() const { return opt_.cost; }

  /// Replaces the state by a known inverse (e.g. from a cache); no checks beyond sizes.
  void assign(std::vector<Eigen::Index> indices, Eigen::MatrixXd inverse);

 private:
  Eigen::MatrixXd block(const std::vector<Eigen::Index>& r, const std::vector<Eigen::Index>& c) const;
  Eigen::MatrixXd invert(const Eigen::MatrixXd& m, const std::vector<Eigen::Index>& idx, const char* what) const;
  double residual_of(const std::vector<Eigen::Index>& I, const Eigen::MatrixXd& Q, int columns) const;

  BlockFn block_;
  Options opt_;
  std::vector<Eigen::Index> I_;
  Eigen::MatrixXd Q_;
  double last_residual_ = 0;
  Counters counters_;
  mutable std::mt19937 rng_{12345};
};

}  // namespace deformable_gf
