// Wavelet Green's functions (thesis 3.2.3-3.2.5): each GF column is transformed per
// boundary domain (3.44-3.47; rows within a domain, never across columns), and its 3x3
// blocks are thresholded on their Frobenius norm relative to the column's domain
// max-norm, with level-dependent tolerances eps_l = 2^(l-L) eps (3.49-3.51).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "deformable_gf/model/gf_model.h"
#include "deformable_gf/multires/domain_transform.h"

namespace deformable_gf {

/// Sparse 3x3-block columns, CSC-like: column c has the nonzero blocks
/// [col_ptr[c], col_ptr[c+1]) with block rows `row` (ascending) and 9 floats each
/// (column-major 3x3) in `blocks`.
struct SparseBlockColumns {
  int block_rows = 0;
  std::vector<int64_t> col_ptr{0};
  std::vector<int32_t> row;
  std::vector<float> blocks;

  int cols() const { return static_cast<int>(col_ptr.size()) - 1; }
  int64_t nnz() const { return col_ptr.back(); }
  Eigen::Map<const Eigen::Matrix3f> block(int64_t k) const { return Eigen::Map<const Eigen::Matrix3f>(&blocks[9 * k]); }
};

/// The rows of one GF block (free vertices for Xi_pp, fixed vertices for Xi_up) in
/// wavelet order: the domains one after another, each in coarse-to-fine order.
class WaveletRowSpace {
 public:
  WaveletRowSpace() = default;
  /// `domains`: vertex lists; `index` maps vertex id -> position in the GF block's row
  /// order (GFModel::free_index or fixed_index). Every domain vertex must have an index.
  WaveletRowSpace(const SubdivisionHierarchy& h, const std::vector<std::vector<int>>& domains,
                  const std::vector<int>& index, const Eigen::VectorXd& areas, const WaveletOptions& options);

  int size() const { return static_cast<int>(natural_.size()); }
  int levels() const { return transforms_.empty() ? 0 : transforms_.front().levels(); }
  const std::vector<DomainTransform>& domains() const { return transforms_; }
  int offset(int d) const { return offset_[d]; }
  int domain_of_row(int r) const { return domain_[r]; }
  /// Row r (wavelet order) is block row natural(r) of the GF block.
  int natural(int r) const { return natural_[r]; }
  /// Wavelet row of a GF block row, or -1.
  int wavelet_row(int natural_row) const { return wavelet_row_[natural_row]; }

  /// Natural-order blocks (3 size() x c) -> wavelet coefficients in wavelet order.
  Eigen::MatrixXd forward(const Eigen::MatrixXd& natural) const;
  /// In place on wavelet-order data (3 size() x c), up to `to_level` (see DomainTransform::inverse).
  void inverse_in_place(Eigen::Ref<Eigen::MatrixXd> wav, int to_level) const;

 private:
  std::vector<DomainTransform> transforms_;
  std::vector<int> offset_, domain_, natural_, wavelet_row_;
};

/// What gf_compress asks for.
struct CompressOptions {
  WaveletOptions wavelet;
  double epsilon = 0.05;        ///< relative threshold eps in (0, 1) (3.49-3.51)
  bool threshold_base = false;  ///< also threshold base-level coefficients (eps_0 = 2^-L eps)
  /// Keep each Xi_pp column's own-vertex coefficient (the block at the column vertex's
  /// row, which carries the GF's peak) whatever its norm. Without it a large eps drops
  /// the fine details of the diagonal too, and the capacitance matrix of a contact
  /// cluster loses rank (measured: rank 99 of 360 for 120 vertices at eps = 0.5).
  bool keep_self = true;
};

/// The wavelet representation of a model's GF columns (stored in wavelet model files, group /wavelet).
struct WaveletGF {
  CompressOptions options;
  int levels = 0;                                   ///< L of the hierarchy used
  std::vector<std::vector<int>> domains_pp, domains_up;  ///< vertex ids of the domains of Lambda_p, Lambda_u
  /// Column f: the GF column vertex free[f] (empty when it has no stored column);
  /// block rows in the wavelet order of domains_pp (domains_up for up).
  SparseBlockColumns pp, up;
};

/// Λp and Λu split into domains (split_domains) in natural coarse-to-fine order.
void model_domains(const GFModel& m, const SubdivisionHierarchy& h, std::vector<std::vector<int>>& pp,
                   std::vector<std::vector<int>>& up);

/// The subdivision hierarchy of a model's mesh (recovered from its nested ids). Throws
/// std::invalid_argument ("... run gf_remesh first") if the mesh has no subdivision connectivity.
SubdivisionHierarchy model_hierarchy(const GFModel& m);

/// Transforms and thresholds the dense GF columns of `m` (Xi_pp and Xi_up). Throws
/// std::invalid_argument for eps outside (0, 1), a hierarchy that does not belong to
/// the mesh, or a model that is already compressed.
std::shared_ptr<WaveletGF> compress_gf(const GFModel& m, const SubdivisionHierarchy& h, const CompressOptions& o);

/// Dense rows x (3 cols) matrix from sparse wavelet columns: inverse transform of each
/// column (the "decompressed" GFs W^-1 ~Xi).
Eigen::MatrixXd decompress(const SparseBlockColumns& c, const WaveletRowSpace& rows);
/// The same for the column vertices `cols` only (3 |cols| scalar columns, in that order).
Eigen::MatrixXd decompress(const SparseBlockColumns& c, const WaveletRowSpace& rows, const std::vector<int>& cols);

/// A copy of `m` with `w` attached and Xi_pp / Xi_up replaced by their decompressed
/// values (the matrix the wavelet representation stands for), stored in `precision`;
/// a contactable subset keeps only its columns (GFMatrix::with_columns). Decompressed 64
/// column vertices at a time: the peak is the stored matrix, not a dense double copy.
/// The solver that needs no dense matrix at all is FastSummationSolver(model, w, ...).
GFModel with_wavelet_gf(const GFModel& m, const SubdivisionHierarchy& h, std::shared_ptr<const WaveletGF> w,
                        GFPrecision precision = GFPrecision::Float64);

/// A copy of `m` with `w` attached and no dense Xi_pp / Xi_up at all (a wavelet-only
/// model: memory is the compressed size). Solvers over it: FastSummationSolver, or
/// make_solver (multires/solver_factory.h). Throws std::invalid_argument as with_wavelet_gf.
GFModel attach_wavelet_gf(const GFModel& m, const SubdivisionHierarchy& h, std::shared_ptr<const WaveletGF> w);

/// Relative Frobenius ("RMS", eq. 7.1) and worst relative column max-norm ("MAX", eq.
/// 7.2) error of an approximate Xi_pp against the exact one.
struct GFError {
  double rms = 0, max = 0;
};
GFError gf_error(const Eigen::MatrixXd& exact, const Eigen::MatrixXd& approx, const std::vector<int>& columns);
/// The same for wavelet GFs `w` (rows: its Xi_pp row space) against dense Xi_pp, without
/// decompressing the whole matrix (64 column vertices at a time): for large models.
GFError gf_error(const GFMatrix& exact, const WaveletGF& w, const WaveletRowSpace& rows, const std::vector<int>& columns);

/// Dense blocks of Xi_pp over its nonzero wavelet blocks (|free| x columns / nnz).
double compression_ratio(const WaveletGF& w, int stored_columns);

}  // namespace deformable_gf
