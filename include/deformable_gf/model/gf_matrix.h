// Dense block Green's-function matrix stored in float32 (default) or float64.
// Column-major: GF column j (response to one unit boundary value) is contiguous,
// so the CMA summation v = sum_j Xi_:j vbar_j (eq. 2.15) streams memory.
#pragma once

#include <Eigen/Core>
#include <variant>
#include <vector>

namespace deformable_gf {

enum class GFPrecision { Float32, Float64 };

class GFMatrix {
 public:
  GFMatrix() = default;
  /// Stores `m` with the requested precision (rounding to float32 when asked).
  GFMatrix(const Eigen::MatrixXd& m, GFPrecision precision);
  explicit GFMatrix(Eigen::MatrixXf m) : data_(std::move(m)) {}
  explicit GFMatrix(Eigen::MatrixXd m) : data_(std::move(m)) {}

  /// A matrix of `total_cols` columns of which only `stored_cols` (ascending) are held, as
  /// the columns of `stored`; the others read as zero. A model precomputed for a
  /// contactable subset (thesis 2.1.6) keeps only its computed columns in memory.
  template <class Matrix>
  static GFMatrix with_columns(Matrix stored, const std::vector<Eigen::Index>& stored_cols, Eigen::Index total_cols) {
    GFMatrix g(std::move(stored));
    g.set_slots(stored_cols, total_cols);
    return g;
  }

  GFPrecision precision() const;
  Eigen::Index rows() const;
  Eigen::Index cols() const;  ///< logical columns (stored or zero)
  /// Storage position of logical column c, or -1 for a column that is not stored.
  Eigen::Index slot(Eigen::Index c) const { return slot_.empty() ? c : slot_[c]; }
  bool all_columns_stored() const { return slot_.empty(); }

  /// Scalar rows x cols submatrix, in double.
  Eigen::MatrixXd gather(const std::vector<Eigen::Index>& rows,
                         const std::vector<Eigen::Index>& cols) const;

  /// As gather, into `out` (already rows x cols): no allocation.
  void gather_into(const std::vector<Eigen::Index>& rows, const std::vector<Eigen::Index>& cols,
                   Eigen::Ref<Eigen::MatrixXd> out) const;

  /// y = M(:, cols) * x over whole rows (dense summation, O(rows * |cols|)).
  Eigen::VectorXd multiply_columns(const std::vector<Eigen::Index>& cols,
                                   const Eigen::VectorXd& x) const;

  /// y = M(rows, cols) * x (selective evaluation, thesis 2.2.6).
  Eigen::VectorXd multiply_block(const std::vector<Eigen::Index>& rows,
                                 const std::vector<Eigen::Index>& cols,
                                 const Eigen::VectorXd& x) const;

  /// The whole matrix in double (tests, tools).
  Eigen::MatrixXd to_double() const;

  /// The stored columns (all logical columns unless built with_columns).
  const std::variant<Eigen::MatrixXf, Eigen::MatrixXd>& data() const { return data_; }

 private:
  void set_slots(const std::vector<Eigen::Index>& stored_cols, Eigen::Index total_cols);

  std::variant<Eigen::MatrixXf, Eigen::MatrixXd> data_{Eigen::MatrixXf()};
  std::vector<Eigen::Index> slot_;  // logical column -> storage column or -1; empty: identity
};

/// Expands vertex indices into their 3 scalar (x, y, z) indices: i -> 3i, 3i+1, 3i+2.
std::vector<Eigen::Index> scalar_indices(const std::vector<int>& block_indices);

}  // namespace deformable_gf
