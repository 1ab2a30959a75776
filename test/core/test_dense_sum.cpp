// The blocked dense-sum kernel (dense_sum_kernel.h) against a plain column-by-column
// double loop, on sizes that exercise its edges: column counts that are not a multiple of
// the 4 columns per pass, row counts that are not a multiple of the vector width or of
// its 16-row iterations (so columns start unaligned) or of the row tiles, s = 0, 1, 3, 100
// vertices.
#include <gtest/gtest.h>

#include <cfloat>
#include <random>
#include <vector>

#include "deformable_gf/model/dense_sum_kernel.h"
#include "deformable_gf/model/gf_matrix.h"

using namespace deformable_gf;

namespace {

std::vector<DenseSumPath> paths() {
  std::vector<DenseSumPath> p = {DenseSumPath::Auto, DenseSumPath::Portable};
  if (dense_sum_avx2_supported()) p.push_back(DenseSumPath::Avx2Fma);
  return p;
}

// Both sums are within gamma_k |w|.|m| of the exact sum of the stored values (k terms
// added per row, double rounding), so of each other within twice that, whatever order of
// addition (groups of 4, FMA) a path takes; a dropped or repeated column, or a read past
// a column's end, is off by O(1).
double bound(const Eigen::MatrixXd& m, const Eigen::VectorXd& w, Eigen::Index row, double y0) {
  const double k = static_cast<double>(w.size()) + 1;
  return 2 * k * DBL_EPSILON * (std::abs(y0) + m.row(row).cwiseAbs().dot(w.cwiseAbs())) + 1e-300;
}

template <class Scalar>
void check_sizes(DenseSumPath path) {
  std::mt19937 rng(7);
  std::normal_distribution<double> N;
  for (int s : {0, 1, 3, 100}) {
    for (int cols : {3 * s, 3 * s + 1, 3 * s + 2}) {
      for (int rows : {0, 1, 3, 7, 15, 17, 33, 1001, 70001}) {
        if (rows > 1001 && s > 1) continue;  // more than two row tiles: the few-column cases
        Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> m(rows, cols);
        for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<Scalar>(N(rng));
        Eigen::VectorXd w(cols), y0(rows);
        for (Eigen::Index i = 0; i < w.size(); ++i) w(i) = N(rng);
        for (Eigen::Index i = 0; i < y0.size(); ++i) y0(i) = N(rng);
        // reference: the stored values in double, one column after the other
        const Eigen::MatrixXd md = m.template cast<double>();
        Eigen::VectorXd ref = y0;
        for (int c = 0; c < cols; ++c)
          for (int r = 0; r < rows; ++r) ref(r) += w(c) * md(r, c);
        std::vector<const Scalar*> ptr;
        for (int c = 0; c < cols; ++c) ptr.push_back(m.data() + static_cast<Eigen::Index>(c) * rows);
        Eigen::VectorXd y = y0;
        dense_column_sum(ptr.data(), w.data(), ptr.size(), rows, y.data(), path);
        for (int r = 0; r < rows; ++r)
          ASSERT_LE(std::abs(y(r) - ref(r)), bound(md, w, r, y0(r)))
              << to_string(path) << ": s = " << s << ", " << cols << " columns, " << rows << " rows, row " << r;
      }
    }
  }
}

}  // namespace

TEST(DenseSumKernel, EqualsDoubleReferenceOnAwkwardSizesFloat32) {
  for (DenseSumPath p : paths()) check_sizes<float>(p);
}

TEST(DenseSumKernel, EqualsDoubleReferenceOnAwkwardSizesFloat64) {
  for (DenseSumPath p : paths()) check_sizes<double>(p);
}

TEST(DenseSumKernel, AutoTakesTheAvx2PathWhereSupported) {
  EXPECT_EQ(dense_sum_auto_path(), dense_sum_avx2_supported() ? DenseSumPath::Avx2Fma : DenseSumPath::Portable);
  if (!dense_sum_avx2_supported()) {
    const float* none = nullptr;
    double w = 1, y = 0;
    EXPECT_THROW(dense_column_sum(&none, &w, 0, 0, &y, DenseSumPath::Avx2Fma), std::invalid_argument);
  }
}

// GFMatrix::multiply_columns goes through the kernel: stored columns, missing ones (read
// as zero), zero weights and repeated columns as the dense product.
TEST(DenseSumKernel, MultiplyColumnsEqualsDenseProduct) {
  const Eigen::Index rows = 37;
  const Eigen::MatrixXd stored = Eigen::MatrixXd::Random(rows, 9);
  const std::vector<Eigen::Index> at = {0, 2, 3, 5, 6, 8, 9, 10, 12};
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(rows, 13);
  for (size_t k = 0; k < at.size(); ++k) dense.col(at[k]) = stored.col(k);
  const std::vector<Eigen::Index> cols = {12, 1, 0, 3, 3, 5, 7, 9, 10, 2, 8};
  Eigen::VectorXd x = Eigen::VectorXd::Random(cols.size());
  x(5) = 0;
  for (GFPrecision p : {GFPrecision::Float32, GFPrecision::Float64}) {
    const GFMatrix g = p == GFPrecision::Float32
                           ? GFMatrix::with_columns(Eigen::MatrixXf(stored.cast<float>()), at, 13)
                           : GFMatrix::with_columns(stored, at, 13);
    const Eigen::MatrixXd d = GFMatrix(dense, p).to_double();
    EXPECT_LT((g.multiply_columns(cols, x) - d(Eigen::all, cols) * x).norm(), 1e-13);
  }
  const GFMatrix g(stored, GFPrecision::Float32);
  EXPECT_THROW(g.multiply_columns({0, 1}, Eigen::VectorXd::Ones(3)), std::invalid_argument);
}
