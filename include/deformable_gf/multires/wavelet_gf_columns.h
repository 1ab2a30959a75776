// Wavelet GFs as the CMA's GF block (thesis 3.3): entries of the capacitance by selective
// reconstruction E^T W^-1 of the wavelet columns (3.57, 3.3.3), memoised per GF column and
// domain so that later frames reuse them; sums of loaded columns in the wavelet domain
// (3.54, 3.60, 3.63) followed by selective reconstruction at a few rows (3.61) or by one
// inverse FWT (3.64), optionally stopped at a coarser level (3.3.5). No dense Xi is formed.
#pragma once

#include <memory>
#include <vector>

#include "deformable_gf/cma/gf_columns.h"
#include "deformable_gf/multires/selective_reconstruction.h"
#include "deformable_gf/multires/wavelet_gf.h"

namespace deformable_gf {

class WaveletGFColumns final : public GFColumns {
 public:
  enum class Block { pp, up };
  /// Block `b` of `w` over its row space `rows` (Xi_pp: the domains of Lambda_p with
  /// GFModel::free_index; Xi_up: those of Lambda_u with fixed_index). Throws
  /// std::invalid_argument if the sizes do not match.
  WaveletGFColumns(std::shared_ptr<const WaveletGF> w, Block b, WaveletRowSpace rows);

  Eigen::Index rows() const override { return 3 * static_cast<Eigen::Index>(rows_.size()); }
  Eigen::Index cols() const override { return 3 * static_cast<Eigen::Index>(c_->cols()); }
  // The matrix solved is the one the float coefficients represent, reconstructed in double:
  // its rounding is double's (thresholding changed the GFs, not the precision of this matrix).
  double unit_roundoff() const override { return 0x1p-53; }
  // thresholded: not reciprocal, unless symmetrise() made the gathered entries so
  bool keeps_symmetry() const override { return sym_areas_.size() > 0; }
  bool imposes_symmetry() const override { return sym_areas_.size() > 0; }
  /// From now on gather_into returns the symmetric part of the compressed compliance,
  /// times the areas: (Xi_ij + Xi_ji a_j / a_i) / 2, so that Xi D_a^-1 is symmetric and the
  /// CMA's Cholesky pivots certify each contact set's capacitance positive definite.
  /// `column_areas`: per column vertex (free position) its nodal area, 0 for a vertex
  /// without a GF column (its entries are then returned as stored). The sums
  /// (multiply_block, multiply_columns) keep the stored columns. Throws
  /// std::invalid_argument if the size is not the number of column vertices or an area
  /// is negative or not finite.
  void symmetrise(Eigen::VectorXd column_areas);
  void gather_into(const std::vector<Eigen::Index>& rows, const std::vector<Eigen::Index>& cols,
                   Eigen::Ref<Eigen::MatrixXd> out) const override;
  Eigen::VectorXd multiply_block(const std::vector<Eigen::Index>& rows, const std::vector<Eigen::Index>& cols,
                                 const Eigen::VectorXd& x) const override;
  Eigen::VectorXd multiply_columns(const std::vector<Eigen::Index>& cols, const Eigen::VectorXd& x) const override {
    return multiply_columns_to_level(cols, x, -1);
  }

  /// As multiply_columns plus `natural_extra` (natural row order, or empty), with the
  /// inverse FWT stopped at `level` (-1: finest): rows of vertices finer than `level` are
  /// zero, the others hold the level's scaling coefficients (a smooth approximation).
  /// Throws std::invalid_argument for a level outside [-1, finest].
  Eigen::VectorXd multiply_columns_to_level(const std::vector<Eigen::Index>& cols, const Eigen::VectorXd& x,
                                            int level, const Eigen::VectorXd& natural_extra = Eigen::VectorXd()) const;
  /// 3x3 block (natural block row, column vertex position) by selective reconstruction, memoised.
  const Eigen::Matrix3d& block(int row, int column) const;

  struct Counters {
    long block_requests = 0;        ///< blocks asked for
    long blocks_reconstructed = 0;  ///< of which were not in the per-column cache
  };
  const Counters& counters() const { return counters_; }
  /// Drops the memoised entries (also dropped when they exceed `max_cache_entries`,
  /// default 2^21 memoised blocks).
  void clear_cache() const;
  void set_max_cache_entries(size_t n) { max_cache_ = n; }
  int levels() const { return rows_.levels(); }
  const WaveletRowSpace& row_space() const { return rows_; }

 private:
  int check_level(int level) const;
  void add_columns(const std::vector<Eigen::Index>& cols, const Eigen::VectorXd& x, Eigen::VectorXd& acc) const;

  std::shared_ptr<const WaveletGF> w_;
  const SparseBlockColumns* c_;
  Eigen::VectorXd sym_areas_;  // empty: entries as stored
  WaveletRowSpace rows_;
  // per GF column vertex and row domain: memoised reconstruction (one solver per thread)
  mutable std::vector<std::vector<std::unique_ptr<SelectiveReconstruction<Eigen::Matrix3d>>>> cache_;
  mutable size_t cache_entries_ = 0;
  size_t max_cache_ = size_t(1) << 21;
  mutable Counters counters_;
};

}  // namespace deformable_gf
