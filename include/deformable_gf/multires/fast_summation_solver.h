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
// It is the CapacitanceSolver over WaveletGFColumns: normal-only constraints, support
// motion, the inverse cache, contact and translation stiffness and selective deformation
// work as on dense GFs, with no dense Xi formed.
#pragma once

#include <memory>
#include <vector>

#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/multires/wavelet_gf_columns.h"

namespace deformable_gf {

class FastSummationSolver : public CapacitanceSolver {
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

  using CapacitanceSolver::displacements;
  /// Steps 6-7 with level of detail (3.3.5): displacements [m] (3 x n) of the solution with
  /// the inverse FWT stopped at `level` (-1: finest); only the vertices of level <= `level`
  /// are filled (with the level's scaling coefficients, a smooth approximation), the
  /// others are zero. Throws std::invalid_argument for a level outside [-1, finest].
  Eigen::Matrix3Xd displacements(const ContactSolution& sol, int level) const;

  /// Fast summation alone (3.54): Xi_pp(:, cols) x for scalar GF columns `cols`, returned
  /// in the free-vertex order of Xi_pp (3|free|), reconstructed up to `level` (-1 finest;
  /// entries of finer vertices are then zero).
  Eigen::VectorXd sum_columns(const std::vector<Eigen::Index>& cols, const Eigen::VectorXd& x, int level = -1) const;

  /// 3x3 block Xi_pp(i, f) (free positions) by selective reconstruction, memoised.
  const Eigen::Matrix3d& gf_block(int row_free_pos, int column_free_pos) const { return pp_->block(row_free_pos, column_free_pos); }

  using Counters = WaveletGFColumns::Counters;
  const Counters& counters() const { return pp_->counters(); }
  /// Drops the per-column caches of reconstructed capacitance entries.
  void clear_cache() const { pp_->clear_cache(); }
  void set_max_cache_entries(size_t n) { pp_cols().set_max_cache_entries(n); }
  int finest_level() const { return pp_->levels(); }

 private:
  struct Blocks {
    std::unique_ptr<GFColumns> pp, up;
  };
  static Blocks make_blocks(const std::shared_ptr<const GFModel>& model, const std::shared_ptr<const WaveletGF>& w,
                            const SubdivisionHierarchy& h);
  FastSummationSolver(std::shared_ptr<const GFModel> model, double shear_modulus_pa, Blocks b);
  WaveletGFColumns& pp_cols() { return static_cast<WaveletGFColumns&>(gf_pp_mutable()); }
  const WaveletGFColumns* pp_;  // the base's Xi_pp block
};

}  // namespace deformable_gf
