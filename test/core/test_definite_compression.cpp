// keep_compression_definite: a definite model whose compression is indefinite is
// repaired by the documented point compliance, checked against eigenvalues and the
// decompressed GFs computed here.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>

#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/model/model_health.h"
#include "deformable_gf/multires/definite_compression.h"
#include "definite_fixtures.h"
#include "fixtures.h"

namespace deformable_gf {
namespace {

using namespace test;

TEST(DefiniteCompression, UniformRepairsAnIllConditionedModelByTheStatedPointCompliance) {
  const SubdivisionHierarchy h = nodule(3);
  const GFModel m = ill_conditioned_nodule();
  const Eigen::MatrixXd xi = m.xi_pp.to_double();
  const Eigen::MatrixXd M0 = compliance_of(xi, m);
  ASSERT_GT(sym_eigenvalues(M0)(0), 0);

  CompressOptions o;
  o.epsilon = 0.1;
  auto w = compress_gf(m, h, o);
  const Eigen::MatrixXd before = decompressed(m, h, *w);
  ASSERT_LT(sym_eigenvalues(compliance_of(before, m))(0), 0) << "the case must be indefinite after thresholding";

  const DefiniteCompression d =
      keep_compression_definite(m, h, *w, 1e-3, 3000, 32768, 4, DefiniteRepair::Uniform);
  EXPECT_EQ(d.method, DefiniteCompression::Method::Exact);
  ASSERT_TRUE(d.checked) << d.why;
  EXPECT_GT(d.shift, 0);
  EXPECT_LT(d.compressed_min, 0);
  const Eigen::MatrixXd after = decompressed(m, h, *w);
  EXPECT_GT(sym_eigenvalues(compliance_of(after, m))(0), 0);
  // exactly delta diag(M0) a_j added on the diagonal, nothing elsewhere (float32 blocks)
  Eigen::MatrixXd expected = before;
  for (Eigen::Index j = 0; j < xi.cols(); ++j) expected(j, j) += d.shift * M0(j, j) * m.areas(m.free[j / 3]);
  EXPECT_LT((after - expected).cwiseAbs().maxCoeff(), 1e-5 * xi.cwiseAbs().maxCoeff());
  // the scaled smallest eigenvalue is at the target min(input's, 1e-3)
  EXPECT_NEAR(scaled_min(compliance_of(after, m), M0), std::min(d.input_min, 1e-3), 1e-4);
}

// Above the dense-eigenvalue limit (lowered here to a test size): Lanczos estimates pick
// delta, a Cholesky factorisation certifies it; checked against Eigen's eigenvalues of
// the decompressed GFs, and the load-time health check (sampled and whole-set) accepts it.
TEST(DefiniteCompression, UniformAboveTheEigenvalueLimitLanczosChoosesAndCholeskyCertifiesTheShift) {
  const SubdivisionHierarchy h = nodule(3);
  const GFModel m = ill_conditioned_nodule();
  const Eigen::MatrixXd M0 = compliance_of(m.xi_pp.to_double(), m);
  const Eigen::Index n = M0.rows();
  const Eigen::Index limit = n / 3;  // the set is above it
  CompressOptions o;
  o.epsilon = 0.1;
  auto w = compress_gf(m, h, o);
  const double exact_input = scaled_min(M0, M0);
  const double exact_compressed = scaled_min(compliance_of(decompressed(m, h, *w), m), M0);
  ASSERT_LT(exact_compressed, 0) << "the case must be indefinite after thresholding";

  const DefiniteCompression d = keep_compression_definite(m, h, *w, 1e-3, limit, 32768, 4, DefiniteRepair::Uniform);
  ASSERT_TRUE(d.checked) << d.why;
  EXPECT_EQ(d.method, DefiniteCompression::Method::Lanczos);
  EXPECT_EQ(d.size, n);
  EXPECT_GT(d.products, 0);
  EXPECT_GE(d.cholesky_attempts, 1);
  // the estimates are Ritz values: not below the exact eigenvalues, and close to them
  EXPECT_GE(d.input_min, exact_input - 1e-9);
  EXPECT_NEAR(d.input_min, exact_input, 1e-2 * exact_input);
  EXPECT_GE(d.compressed_min, exact_compressed - 1e-9);
  EXPECT_NEAR(d.compressed_min, exact_compressed, 1e-2 * std::abs(exact_compressed));
  // the shift needed to reach the target exactly, and the one chosen: not grossly larger
  const double target = std::min(exact_input, 1e-3);
  const double needed = target - exact_compressed;
  EXPECT_GT(d.shift, 0);
  EXPECT_LE(d.shift, needed + 0.1 * target) << "needed " << needed;
  // certified: the repaired compliance's symmetric part is definite (Eigen, independent of
  // the LAPACK factorisation), its smallest scaled eigenvalue near the target
  const Eigen::MatrixXd after = compliance_of(decompressed(m, h, *w), m);
  const double after_min = scaled_min(after, M0);
  EXPECT_GT(after_min, 0);
  EXPECT_NEAR(after_min, exact_compressed + d.shift, 1e-4);  // every scaled eigenvalue rose by delta
  EXPECT_NEAR(d.after_min, after_min, 1e-3 * after_min);     // measured on the certified factor
  EXPECT_GT(sym_eigenvalues(after)(0), 0);

  // the load-time check on the repaired model: a sampled principal submatrix (above
  // exact_limit), and the whole set's Cholesky certificate (above eigen_limit only)
  const GFModel repaired = with_wavelet_gf(m, h, std::make_shared<const WaveletGF>(*w), GFPrecision::Float32);
  HealthOptions sampled;
  sampled.exact_limit = limit;
  sampled.eigen_limit = limit / 2;
  EXPECT_NE(model_health(repaired, sampled).verdict, HealthVerdict::Indefinite);
  HealthOptions whole;
  whole.eigen_limit = limit;
  const ModelHealth hw = model_health(repaired, whole);
  EXPECT_EQ(hw.cholesky, ModelHealth::Certificate::PositiveDefinite);
  EXPECT_NE(hw.verdict, HealthVerdict::Indefinite) << health_report(hw);
  // the thresholded model fails that whole-set certificate
  const GFModel thresholded = with_wavelet_gf(m, h, compress_gf(m, h, o), GFPrecision::Float32);
  EXPECT_EQ(model_health(thresholded, whole).cholesky, ModelHealth::Certificate::NotPositiveDefinite);
}

// The local repair on the same case, exact and above the eigenvalue limit: the stored
// change is exactly diag(e_j M0_jj a_j), the result definite at the target by Eigen, the
// softening never more on the whole than the uniform one's, and the load-time
// certificate accepts it.
TEST(DefiniteCompression, LocalRepairIsTheStatedSofteningAndReachesTheTarget) {
  const SubdivisionHierarchy h = nodule(3);
  const GFModel m = ill_conditioned_nodule();
  const Eigen::MatrixXd xi = m.xi_pp.to_double();
  const Eigen::MatrixXd M0 = compliance_of(xi, m);
  CompressOptions o;
  o.epsilon = 0.1;
  const Eigen::MatrixXd before = decompressed(m, h, *compress_gf(m, h, o));
  const double target = std::min(scaled_min(M0, M0), 1e-3);
  const double uniform_need = target - scaled_min(compliance_of(before, m), M0);
  ASSERT_GT(uniform_need, 0) << "the case must be indefinite after thresholding";
  for (const Eigen::Index limit : {Eigen::Index(3000), M0.rows() / 3}) {
    SCOPED_TRACE(limit);
    auto w = compress_gf(m, h, o);
    const DefiniteCompression d = keep_compression_definite(m, h, *w, 1e-3, limit, 32768, 4, DefiniteRepair::Local);
    ASSERT_TRUE(d.checked) << d.why;
    ASSERT_EQ(d.softening.size(), M0.rows());
    EXPECT_GE(d.softening.minCoeff(), 0);
    EXPECT_EQ(d.softened_scalars, (d.softening.array() > 0).count());
    EXPECT_GT(d.softened_scalars, 0);
    EXPECT_EQ(d.shift, d.softening.maxCoeff());
    EXPECT_LE(d.softening.mean(), 1.1 * uniform_need) << "more softening than the uniform repair";
    const Eigen::MatrixXd after = decompressed(m, h, *w);
    Eigen::MatrixXd expected = before;
    for (Eigen::Index j = 0; j < xi.cols(); ++j) expected(j, j) += d.softening(j) * M0(j, j) * m.areas(m.free[j / 3]);
    EXPECT_LT((after - expected).cwiseAbs().maxCoeff(), 1e-5 * xi.cwiseAbs().maxCoeff());
    const double after_min = scaled_min(compliance_of(after, m), M0);
    EXPECT_GE(after_min, target * (1 - 1e-3));
    EXPECT_NEAR(d.after_min, after_min, 1e-3 * after_min);
    HealthOptions whole;
    whole.eigen_limit = M0.rows() / 3;
    const GFModel repaired = with_wavelet_gf(m, h, std::make_shared<const WaveletGF>(*w), GFPrecision::Float32);
    EXPECT_EQ(model_health(repaired, whole).cholesky, ModelHealth::Certificate::PositiveDefinite);
  }
}

// A defect planted at three neighbouring vertices: the nodule's own compliance lowered
// there until its scaled smallest eigenvalue is 2e-4 (definite; elsewhere it stays well
// conditioned), so thresholding makes it indefinite there. The local repair softens
// those vertices, hardly any other, far less on the whole than the uniform shift.
TEST(DefiniteCompression, LocalRepairSoftensWhereTheDefectIs) {
  const SubdivisionHierarchy h = nodule(3);
  GFModel m = *test::nodule_fixture(3, GFPrecision::Float64).model;
  const std::vector<int> pos = m.column_positions();
  // the planted vertices: the first free vertex and its two nearest free neighbours
  std::vector<int> near(pos.size());
  for (size_t c = 0; c < pos.size(); ++c) near[c] = static_cast<int>(c);
  const Eigen::Vector3d x0 = m.mesh.vertices.col(m.free[pos[0]]);
  std::sort(near.begin(), near.end(), [&](int a, int b) {
    return (m.mesh.vertices.col(m.free[pos[a]]) - x0).norm() < (m.mesh.vertices.col(m.free[pos[b]]) - x0).norm();
  });
  near.resize(3);
  const Eigen::MatrixXd xi0 = m.xi_pp.to_double();
  auto lowered = [&](double t) {  // own compliance of the planted scalars times (1 - t)
    Eigen::MatrixXd xi = xi0;
    for (const int c : near)
      for (int k = 0; k < 3; ++k) xi(3 * pos[c] + k, 3 * pos[c] + k) *= 1 - t;
    return xi;
  };
  double lo = 0, hi = 1;  // bisection for scaled smallest eigenvalue 2e-4
  for (int it = 0; it < 60; ++it) {
    const double t = 0.5 * (lo + hi);
    const Eigen::MatrixXd M = compliance_of(lowered(t), m);
    (scaled_min(M, M) > 2e-4 ? lo : hi) = t;
  }
  m.xi_pp = GFMatrix(lowered(lo), GFPrecision::Float64);
  const Eigen::MatrixXd M0 = compliance_of(m.xi_pp.to_double(), m);
  ASSERT_NEAR(scaled_min(M0, M0), 2e-4, 1e-5);
  CompressOptions o;
  o.epsilon = 0.05;
  auto w = compress_gf(m, h, o);
  const double uniform_need = std::min(scaled_min(M0, M0), 1e-3) - scaled_min(compliance_of(decompressed(m, h, *w), m), M0);
  ASSERT_GT(uniform_need, 0) << "the planted case must be indefinite after thresholding";
  const DefiniteCompression d = keep_compression_definite(m, h, *w, 1e-3, 3000, 32768, 4, DefiniteRepair::Local);
  ASSERT_TRUE(d.checked) << d.why;
  double planted = 0;
  for (const int c : near) planted += d.softening.segment<3>(3 * c).sum();
  EXPECT_GE(planted, 0.9 * d.softening.sum()) << "softening away from the defect";
  EXPECT_LE(d.softening.sum(), 0.1 * uniform_need * d.softening.size()) << "not local: near the uniform shift";
  EXPECT_GE(scaled_min(compliance_of(decompressed(m, h, *w), m), M0), 0.5 * std::min(d.input_min, 1e-3));
}

TEST(DefiniteCompression, LeavesAWellConditionedCompressionAndAnIndefiniteInputAlone) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const SubdivisionHierarchy h = nodule(3);
  CompressOptions o;
  o.epsilon = 0.05;
  auto w = compress_gf(*f.model, h, o);
  const SparseBlockColumns pp = w->pp;
  const DefiniteCompression d = keep_compression_definite(*f.model, h, *w);
  EXPECT_TRUE(d.checked);
  EXPECT_EQ(d.shift, 0);
  EXPECT_EQ(w->pp.blocks, pp.blocks);
  // the same above the eigenvalue limit: certified as it is, nothing added
  const DefiniteCompression dl = keep_compression_definite(*f.model, h, *w, 1e-3, 30, 32768, 4, DefiniteRepair::Local);
  EXPECT_TRUE(dl.checked) << dl.why;
  EXPECT_EQ(dl.method, DefiniteCompression::Method::Lanczos);
  EXPECT_EQ(dl.shift, 0);
  EXPECT_EQ(dl.cholesky_attempts, 1);
  EXPECT_EQ(dl.softened_scalars, 0);
  EXPECT_EQ(w->pp.blocks, pp.blocks);
  const DefiniteCompression du = keep_compression_definite(*f.model, h, *w, 1e-3, 30, 32768, 4, DefiniteRepair::Uniform);
  EXPECT_EQ(du.shift, 0);
  EXPECT_EQ(w->pp.blocks, pp.blocks);
  // an indefinite input is not repaired: that would hide its error
  GFModel bad = *f.model;
  Eigen::MatrixXd xi = bad.xi_pp.to_double();
  const Eigen::VectorXd ev = sym_eigenvalues(compliance_of(xi, bad));
  for (Eigen::Index j = 0; j < xi.cols(); ++j) xi(j, j) -= 1.01 * ev(0) * bad.areas(bad.free[j / 3]);
  bad.xi_pp = GFMatrix(xi, GFPrecision::Float64);
  auto wb = compress_gf(bad, h, o);
  const DefiniteCompression db = keep_compression_definite(bad, h, *wb);
  EXPECT_FALSE(db.checked);
  EXPECT_NE(db.why.find("itself indefinite"), std::string::npos) << db.why;
}

}  // namespace
}  // namespace deformable_gf
