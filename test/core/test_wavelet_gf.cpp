// Wavelet GFs (thesis 3.2.3-3.2.5): thresholding rule, reconstruction error, base level.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/multires/wavelet_gf.h"
#include "fixtures.h"

namespace deformable_gf {
namespace {

struct Compressed {
  std::shared_ptr<WaveletGF> w;
  Eigen::MatrixXd pp, up;  // decompressed
};

Compressed compress(const GFModel& m, const SubdivisionHierarchy& h, const CompressOptions& o) {
  Compressed c;
  c.w = compress_gf(m, h, o);
  const GFModel d = with_wavelet_gf(m, h, c.w);
  c.pp = d.xi_pp.to_double();
  c.up = d.xi_up.to_double();
  return c;
}

std::vector<int> all_columns(const GFModel& m) {
  std::vector<int> cols(m.free.size());
  for (size_t i = 0; i < cols.size(); ++i) cols[i] = static_cast<int>(i);
  return cols;
}

TEST(WaveletGF, TinyThresholdReconstructsTheGFs) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const SubdivisionHierarchy h = nodule(3);
  for (auto basis : {WaveletBasis::Linear, WaveletBasis::Butterfly}) {
    CompressOptions o;
    o.wavelet.basis = basis;
    o.epsilon = 1e-9;
    o.threshold_base = true;
    const Compressed c = compress(*f.model, h, o);
    const GFError e = gf_error(f.model->xi_pp.to_double(), c.pp, all_columns(*f.model));
    EXPECT_LT(e.rms, 1e-6);  // float32 blocks
    EXPECT_LT(e.max, 1e-6);
    const Eigen::MatrixXd up = f.model->xi_up.to_double();
    EXPECT_LT((c.up - up).norm(), 1e-6 * up.norm());
  }
}

TEST(WaveletGF, ThresholdingFollowsTheLevelTolerances) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const SubdivisionHierarchy h = nodule(3);
  const Eigen::MatrixXd xi = m.xi_pp.to_double();
  for (bool base : {false, true}) {
    CompressOptions o;
    o.epsilon = 0.05;
    o.threshold_base = base;
    const auto w = compress_gf(m, h, o);
    // count by hand: transform every column on each domain, keep |b|_F >= 2^(l-L) eps max_i |Xi_ij|_F
    int64_t expect = 0, base_blocks = 0;
    std::vector<std::vector<int>> dp, du;
    model_domains(m, h, dp, du);
    for (const auto& dom : dp) {
      const DomainTransform t(h, dom, m.areas, o.wavelet);
      for (size_t j = 0; j < m.free.size(); ++j) {
        Eigen::MatrixXd X(3 * t.size(), 3);
        for (int p = 0; p < t.size(); ++p) X.middleRows<3>(3 * p) = xi.block<3, 3>(3 * m.free_index()[dom[p]], 3 * j);
        double mx = 0;
        for (int p = 0; p < t.size(); ++p) mx = std::max(mx, X.middleRows<3>(3 * p).norm());
        t.forward(X);
        for (int p = 0; p < t.size(); ++p) {
          const double nb = X.middleRows<3>(3 * p).norm();
          const int l = t.level(p);
          const bool keep = nb > 0 && ((l == 0 && !base) || nb >= std::pow(2.0, l - 3) * 0.05 * mx);
          expect += keep;
          base_blocks += keep && l == 0;
        }
      }
    }
    EXPECT_EQ(w->pp.nnz(), expect) << "threshold_base " << base;
    int64_t stored_base = 0;
    for (int32_t r : w->pp.row) stored_base += h.vertex_level[m.free[r]] == 0;  // one domain: wavelet row order = free order
    EXPECT_EQ(stored_base, base_blocks);
    ASSERT_EQ(dp.size(), 1u);
    int64_t free_base = 0;
    for (int v : m.free) free_base += h.vertex_level[v] == 0;
    if (!base) {
      EXPECT_EQ(stored_base, static_cast<int64_t>(m.free.size()) * free_base);  // the base level is kept
    }
    EXPECT_GT(compression_ratio(*w, static_cast<int>(m.free.size())), 1.5);
  }
}

TEST(WaveletGF, ErrorIsBoundedByTheThresholdAndCompressionGrows) {
  // stable reconstruction (3.52): MAX error below C eps with C near 1
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const SubdivisionHierarchy h = nodule(3);
  const Eigen::MatrixXd xi = m.xi_pp.to_double();
  for (bool lifted : {true, false})
    for (auto basis : {WaveletBasis::Linear, WaveletBasis::Butterfly}) {
      double last_ratio = 0, last_rms = 0;
      for (double eps : {0.01, 0.05, 0.2}) {
        CompressOptions o;
        o.wavelet = {basis, lifted};
        o.epsilon = eps;
        const Compressed c = compress(m, h, o);
        const GFError e = gf_error(xi, c.pp, all_columns(m));
        const double ratio = compression_ratio(*c.w, static_cast<int>(m.free.size()));
        EXPECT_LT(e.max, 3 * eps) << wavelet_name(o.wavelet) << " eps " << eps;
        // the chunked error of the sparse blocks (large models) is the same number
        const WaveletRowSpace rs(h, c.w->domains_pp, m.free_index(), m.areas, o.wavelet);
        const GFError e2 = gf_error(m.xi_pp, *c.w, rs, all_columns(m));
        EXPECT_NEAR(e2.rms, e.rms, 1e-12 * e.rms);
        EXPECT_NEAR(e2.max, e.max, 1e-12 * e.max);
        EXPECT_GT(ratio, last_ratio);
        EXPECT_GT(e.rms, last_rms);
        last_ratio = ratio, last_rms = e.rms;
      }
    }
}

TEST(WaveletGF, SubsetModelsKeepOnlyTheirColumnsWhenDecompressed) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const SubdivisionHierarchy h = nodule(3);
  // a contactable subset: the GF columns of 12 free vertices only
  GFModel sub = *f.model;
  sub.columns.assign(f.model->free.begin() + 20, f.model->free.begin() + 32);
  std::sort(sub.columns.begin(), sub.columns.end());
  derive_indices(sub);  // the column mask
  std::vector<int> pos;
  for (int v : sub.columns) pos.push_back(f.model->free_index()[v]);
  const std::vector<Eigen::Index> stored = scalar_indices(pos);
  std::vector<Eigen::Index> rows_p(f.model->xi_pp.rows()), rows_u(f.model->xi_up.rows());
  for (size_t i = 0; i < rows_p.size(); ++i) rows_p[i] = static_cast<Eigen::Index>(i);
  for (size_t i = 0; i < rows_u.size(); ++i) rows_u[i] = static_cast<Eigen::Index>(i);
  sub.xi_pp = GFMatrix::with_columns(f.model->xi_pp.gather(rows_p, stored), stored, f.model->xi_pp.cols());
  sub.xi_up = GFMatrix::with_columns(f.model->xi_up.gather(rows_u, stored), stored, f.model->xi_up.cols());
  ASSERT_EQ(sub.validate(), "");
  CompressOptions o;
  o.epsilon = 0.05;
  const GFModel cs = with_wavelet_gf(sub, h, compress_gf(sub, h, o), GFPrecision::Float32);
  const GFModel cf = with_wavelet_gf(*f.model, h, compress_gf(*f.model, h, o));
  EXPECT_FALSE(cs.xi_pp.all_columns_stored());
  EXPECT_EQ(cs.xi_pp.precision(), GFPrecision::Float32);
  EXPECT_EQ(cs.xi_pp.slot(stored[0]), 0);
  EXPECT_EQ(cs.xi_pp.slot(0), -1);
  // each column is transformed on its own: the subset's columns are the full model's
  const Eigen::MatrixXd a = cs.xi_pp.gather(rows_p, stored), b = cf.xi_pp.gather(rows_p, stored);
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-6 * b.cwiseAbs().maxCoeff());
  EXPECT_LT((cs.xi_up.gather(rows_u, stored) - cf.xi_up.gather(rows_u, stored)).cwiseAbs().maxCoeff(),
            1e-6 * b.cwiseAbs().maxCoeff());
}

TEST(WaveletGF, BadInputIsRefused) {
  const auto& f = test::nodule_fixture(2, GFPrecision::Float64);
  const SubdivisionHierarchy h = nodule(2);
  for (double eps : {0.0, 1.0, -0.1, 2.0, std::nan("")}) {
    CompressOptions o;
    o.epsilon = eps;
    test::expect_msg([&] { compress_gf(*f.model, h, o); }, "epsilon must be in (0, 1)");
  }
  test::expect_msg([&] { compress_gf(*f.model, nodule(3), {}); }, "does not belong to the model's mesh");
  SubdivisionHierarchy flat = loop_subdivide(f.model->mesh, 0);
  test::expect_msg([&] { compress_gf(*f.model, flat, {}); }, "use gf_remesh first");
  const GFModel c = with_wavelet_gf(*f.model, h, compress_gf(*f.model, h, {}));
  test::expect_msg([&] { compress_gf(c, h, {}); }, "already wavelet-compressed");
}

}  // namespace
}  // namespace deformable_gf
