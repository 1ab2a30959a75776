// The CMA with fast summation of wavelet GFs (thesis 3.3, algorithm of 3.3.4).
//
// Over a model with wavelet GFs (GFModel::wavelet, from gf_compress or compress_gf):
//   step 2: C^-1 for the constrained set S, kept and updated sequentially (2.3) by the
//           same PrincipalInverse as the dense solver; its entries come from selective
//           reconstruction E^T W^-1 of the wavelet columns (3.57, 3.3.3), memoised per GF
//           column so that entries are reconstructed once and reused in later frames;
//   steps 3-4: ~g1 = sum over loaded vertices T of ~Xi_t p_t (+ body force) in the wavelet
//           domain, then E^T v0 = E^T W^-1 ~g1 - u_S by selective reconstruction (3.60-3.61);
//   step 5: the contact tractions g2 = C^-1 (E^T v0) (3.62);
//   steps 6-7: ~g1 += ~Xi_S g2, then one inverse FWT v = W^-1 ~g1 (3.63-3.64), optionally
//           stopped at a coarser level for level of detail (3.3.5).
// Step 8 (3.65) replaces the values at S by the prescribed ones in the thesis's unknown
// vector; here displacements() returns displacements everywhere, as the dense solver
// does (at S they are Xi_S: p = the prescribed values up to the round-off of the solve).
#pragma once

#include <memory>
#include <vector>

#include "deformable_gf/capacitance/principal_inverse.h"
#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/multires/selective_reconstruction.h"
#include "deformable_gf/multires/wavelet_gf.h"

namespace deformable_gf {

class FastSummationSolver {
 public:
  /// `h` is the model mesh's subdivision hierarchy (model_hierarchy()). Throws
  /// std::invalid_argument if the model has no wavelet GFs, is invalid, or G is not a
  /// positive finite number.
  FastSummationSolver(std::shared_ptr<const GFModel> model, const SubdivisionHierarchy& h, double shear_modulus_pa);
  /// Over wavelet GFs `w` of `model` (compress_gf(*model, h, ...)) held apart from the
  /// model: its dense Xi (if any) is not used and need not be decompressed or copied, which
  /// is what a large model needs (a 10k-vertex dense Xi_pp is 3.4 GB as floats).
  FastSummationSolver(std::shared_ptr<const GFModel> model, std::shared_ptr<const WaveletGF> w,
                      const SubdivisionHierarchy& h, double shear_modulus_pa);
  FastSummationSolver(const FastSummationSolver&) = delete;
  FastSummationSolver& operator=(const FastSummationSolver&) = delete;

  /// As CapacitanceSolver::set_constraints(S) (whole-vertex constraints): the same
  /// errors, the same updating; the needed capacitance entries are reconstructed
  /// selectively or taken from the per-column cache.
  void set_constraints(const std::vector<int>& S);
  const std::vector<int>& constrained() const { return S_; }

  /// Steps 3-5: tractions, nodal forces, force and torque for prescribed displacements
  /// u_S [m] and optional tractions [Pa] at other free vertices (as CapacitanceSolver::solve).
  ContactSolution solve(const Eigen::Matrix3Xd& u_S, const std::vector<int>& traction_ids = {},
                        const Eigen::Matrix3Xd& tractions = Eigen::Matrix3Xd()) const;

  /// Steps 6-7: displacements [m] (3 x n) of the solution. With `level` < finest, the
  /// inverse FWT stops at that level and only the vertices of level <= `level` are filled
  /// (with the level's scaling coefficients, a smooth approximation); the others are
  /// zero. Throws std::invalid_argument for a level outside [0, finest].
  Eigen::Matrix3Xd displacements(const ContactSolution& sol, int level = -1) const;

  /// Fast summation alone (3.54): Xi_pp(:, cols) x for scalar GF columns `cols`, returned
  /// in the free-vertex order of Xi_pp (3|free|), reconstructed up to `level` (-1 finest;
  /// entries of finer vertices are then zero).
  Eigen::VectorXd sum_columns(const std::vector<Eigen::Index>& cols, const Eigen::VectorXd& x, int level = -1) const;

  /// Turns gravity on or off, as CapacitanceSolver::set_gravity.
  void set_gravity(const Eigen::Vector3d& gravity_mps2, double density_kgm3);

  /// 3x3 block Xi_pp(i, f) (free positions) by selective reconstruction, memoised.
  const Eigen::Matrix3d& gf_block(int row_free_pos, int column_free_pos) const;

  struct Counters {
    long block_requests = 0;       ///< capacitance blocks asked for
    long blocks_reconstructed = 0; ///< of which were not in the per-column cache
  };
  const Counters& counters() const { return counters_; }
  /// Drops the per-column caches of reconstructed entries (they are also dropped when
  /// they exceed `max_cache_entries`, default 2^21 memoised blocks).
  void clear_cache() const;
  void set_max_cache_entries(size_t n) { max_cache_ = n; }
  const PrincipalInverse::Counters& inverse_counters() const { return inv_.counters(); }
  int finest_level() const { return rows_pp_.levels(); }
  const GFModel& model() const { return *model_; }

 private:
  Eigen::MatrixXd capacitance_block(const std::vector<Eigen::Index>& r, const std::vector<Eigen::Index>& c) const;
  void add_columns(const std::vector<Eigen::Index>& cols, const Eigen::VectorXd& x, Eigen::VectorXd& acc) const;
  int check_level(int level) const;
  Eigen::VectorXd reconstruct(Eigen::VectorXd& acc, int l) const;  // inverse FWT, to free order

  std::shared_ptr<const GFModel> model_;
  std::shared_ptr<const WaveletGF> wavelet_;
  const WaveletGF* w_;
  double G_;
  WaveletRowSpace rows_pp_;
  Eigen::MatrixXd gravity_wav_;  // W gravity_pp (wavelet order), 3|free| x 3, or empty
  std::vector<int> S_;
  std::vector<Eigen::Index> S_cols_, perm_;
  PrincipalInverse inv_;
  Eigen::Vector3d gamma_ = Eigen::Vector3d::Zero();
  // per GF column vertex (free position) and row domain: memoised reconstruction
  mutable std::vector<std::vector<std::unique_ptr<SelectiveReconstruction<Eigen::Matrix3d>>>> cache_;
  mutable size_t cache_entries_ = 0;
  size_t max_cache_ = size_t(1) << 21;
  mutable Counters counters_;
};

}  // namespace deformable_gf
