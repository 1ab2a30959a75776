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
//
// Real-time use (a haptic loop updates on every contact change): an update works in
// place on a buffer of fixed capacity, with persistent index maps and workspaces, so
// once the buffers have grown to the largest set seen it allocates nothing and does
// no work proportional to the size of M. Everything that can fail (a singular pivot)
// is computed before the inverse is touched, so a refused update leaves it as it was.
// The drift residual is amortised: each update checks `drift_columns` random rows.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <random>
#include <stdexcept>
#include <vector>

#include "deformable_gf/capacitance/cost_model.h"
#include "deformable_gf/capacitance/marks.h"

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
  /// Writes M(rows, cols) into `out` (already rows x cols): lets the caller avoid allocating.
  using BlockIntoFn = std::function<void(const std::vector<Eigen::Index>& rows, const std::vector<Eigen::Index>& cols,
                                         Eigen::Ref<Eigen::MatrixXd> out)>;

  struct Options {
    bool symmetric_positive_definite = false;  ///< M is SPD: Cholesky path
    double drift_tolerance = 1e-9;  ///< refactor when the residual max|e_j^T M_II Q - e_j^T| exceeds it
    int drift_columns = 1;          ///< random rows of the residual checked after each update
    /// Refuse M_II (or an added block's Schur complement relative to M_AA) below this
    /// reciprocal condition. It should be a small multiple of the unit roundoff of M's
    /// entries: below it the pivot is rounding noise (min_rcond_for).
    double min_rcond = 1e-13;
    CostModel cost;                 ///< decides update vs refactor (calibrate it for this machine)
    /// Indices are below this bound (0: grown on demand); sizes the index map up front.
    Eigen::Index index_domain = 0;
  };

  /// min_rcond for entries with unit roundoff `unit_roundoff` (2^-24 for float32 GFs,
  /// 2^-53 for double): 16 u, and never below 1e-13.
  static double min_rcond_for(double unit_roundoff);

  struct Counters {
    long refactorizations = 0, additions = 0, deletions = 0, drift_refactorizations = 0;
    long failed_drift_refactorizations = 0;  ///< drift refactor found M_II singular: update kept
  };

  PrincipalInverse(BlockFn block, Options options);
  PrincipalInverse(BlockIntoFn block, Options options);

  /// Fresh inversion of M_II for I = `indices` (O(|I|^3)). On throw the state is kept.
  void reset(const std::vector<Eigen::Index>& indices);

  /// Changes I to (I \ remove) u add by updating (or refactoring when the flop
  /// estimate says that is cheaper); kept indices keep their relative order only if
  /// nothing is removed (a removal moves other indices into the freed rows). Indices to
  /// add must not be in I; to remove must be in I. On any exception the previous state
  /// is kept, except that a drift refactorisation that finds M_II singular keeps the
  /// updated inverse (counted in failed_drift_refactorizations).
  void update(const std::vector<Eigen::Index>& add, const std::vector<Eigen::Index>& remove);

  /// Changes I to `indices` (no repeats; any order): the difference from the current set
  /// by update(), or a fresh inversion when nothing would be kept. O(|I| + |indices|)
  /// bookkeeping. Same guarantees as update().
  void change_to(const std::vector<Eigen::Index>& indices);
  /// Positions of `ids` in indices() (-1 if absent), into `pos`.
  void positions(const std::vector<Eigen::Index>& ids, std::vector<Eigen::Index>& pos) const {
    pos.resize(ids.size());
    for (size_t k = 0; k < ids.size(); ++k) pos[k] = position(ids[k]);
  }

  /// Current index set, in the order of Q's rows and columns.
  const std::vector<Eigen::Index>& indices() const { return I_; }
  /// Position of scalar index `id` in indices(), or -1.
  Eigen::Index position(Eigen::Index id) const {
    return id >= 0 && id < static_cast<Eigen::Index>(where_.size()) ? where_[id] : -1;
  }
  /// Q = M_II^-1 in the order of indices().
  Eigen::Block<const Eigen::MatrixXd> inverse() const { return Q_.topLeftCorner(n_, n_); }

  /// Residual max_j |e_j^T M_II Q - e_j^T|_inf over `columns` random rows j (all if <= 0).
  double residual(int columns) const;
  double last_residual() const { return last_residual_; }
  const Counters& counters() const { return counters_; }

  /// Predicted seconds of updating from the index set `from` to `to`, or of a fresh
  /// inversion of `to` (thesis 2.3.7), from the cost model.
  double predicted_update_seconds(const std::vector<Eigen::Index>& from, const std::vector<Eigen::Index>& to) const;
  /// As above from the current set, in O(|to|) through the index map.
  double predicted_update_seconds_from_current(const std::vector<Eigen::Index>& to) const;
  double predicted_refactor_seconds(size_t n) const { return opt_.cost.refactor_seconds(static_cast<double>(n)); }

  void set_cost_model(const CostModel& cost) { opt_.cost = cost; }
  const CostModel& cost_model() const { return opt_.cost; }
  const Options& options() const { return opt_; }

  /// Replaces the state by a known inverse (e.g. from a cache); no checks beyond sizes.
  void assign(const std::vector<Eigen::Index>& indices, const Eigen::Ref<const Eigen::MatrixXd>& inverse);

 private:
  void gather(const std::vector<Eigen::Index>& r, const std::vector<Eigen::Index>& c, Eigen::Ref<Eigen::MatrixXd> out) const;
  bool cholesky(Eigen::Ref<Eigen::MatrixXd> a, double* dmin, double* dmax) const;
  void inverse_from_cholesky(Eigen::Ref<Eigen::MatrixXd> a, const char* what) const;
  double lu_rcond(Eigen::Ref<Eigen::MatrixXd> a, double* norm) const;
  void inverse_from_lu(Eigen::Ref<Eigen::MatrixXd> a, const char* what) const;
  void invert_in_place(Eigen::Ref<Eigen::MatrixXd> a, const std::vector<Eigen::Index>& idx, const char* what) const;
  void schur_inverse(Eigen::Ref<Eigen::MatrixXd> s, Eigen::Ref<const Eigen::MatrixXd> m_aa,
                     const std::vector<Eigen::Index>& add) const;
  void prepare_update(const std::vector<Eigen::Index>& add, const std::vector<Eigen::Index>& remove);
  void commit_update(const std::vector<Eigen::Index>& add);
  void reserve(Eigen::Index n);
  void set_indices(const std::vector<Eigen::Index>& indices);
  void swap_positions(Eigen::Index p, Eigen::Index q, Eigen::Ref<Eigen::MatrixXd> x_rows, Eigen::Ref<Eigen::MatrixXd> y_cols);
  double residual_rows(int rows) const;
  void check_drift();

  BlockIntoFn block_;
  Options opt_;
  std::vector<Eigen::Index> I_;      // index set in row order of Q
  std::vector<Eigen::Index> where_;  // index -> position in I_ or -1
  Eigen::MatrixXd Q_, spare_;        // inverse in the top-left n_ x n_ of a capacity buffer
  Eigen::Index n_ = 0;
  // workspaces (grown, never shrunk), named by their role in update()
  Eigen::MatrixXd qr_, qrr_, z_, m_full_, m_aa_, s_, x_, m_row_, y_, small_;
  mutable Eigen::MatrixXd res_rows_, res_e_, sym_;
  mutable std::vector<Eigen::Index> rows_, next_;
  std::vector<Eigen::Index> rem_pos_, add_, remove_;
  Marks id_marks_;
  mutable std::vector<double> lapack_work_;
  mutable std::vector<int> lapack_ipiv_;
  std::vector<char> pos_mark_;
  double last_residual_ = 0;
  Counters counters_;
  mutable std::mt19937 rng_{12345};
};

}  // namespace deformable_gf
