// keep_compression_definite: a definite model whose compression is indefinite is
// repaired by the documented point compliance, checked against eigenvalues and the
// decompressed GFs computed here.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/multires/definite_compression.h"
#include "fixtures.h"

namespace deformable_gf {
namespace {

Eigen::MatrixXd compliance_of(const Eigen::MatrixXd& xi, const GFModel& m) {
  Eigen::MatrixXd M = xi;
  for (Eigen::Index j = 0; j < M.cols(); ++j) M.col(j) /= m.areas(m.free[j / 3]);
  return M;
}

Eigen::VectorXd sym_eigenvalues(const Eigen::MatrixXd& M) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (M + M.transpose()), Eigen::EigenvaluesOnly).eigenvalues();
}

Eigen::MatrixXd decompressed(const GFModel& m, const SubdivisionHierarchy& h, const WaveletGF& w) {
  return with_wavelet_gf(m, h, std::make_shared<const WaveletGF>(w)).xi_pp.to_double();
}

TEST(DefiniteCompression, RepairsAnIllConditionedModelByTheStatedPointCompliance) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const SubdivisionHierarchy h = nodule(3);
  // the nodule made ill-conditioned but definite: M - c I, smallest eigenvalue 1e-5 of the largest
  GFModel m = *f.model;
  Eigen::MatrixXd xi = m.xi_pp.to_double();
  const Eigen::VectorXd ev = sym_eigenvalues(compliance_of(xi, m));
  const double c = ev(0) - 1e-5 * ev(ev.size() - 1);
  for (Eigen::Index j = 0; j < xi.cols(); ++j) xi(j, j) -= c * m.areas(m.free[j / 3]);
  m.xi_pp = GFMatrix(xi, GFPrecision::Float64);
  const Eigen::MatrixXd M0 = compliance_of(xi, m);
  ASSERT_GT(sym_eigenvalues(M0)(0), 0);

  CompressOptions o;
  o.epsilon = 0.1;
  auto w = compress_gf(m, h, o);
  const Eigen::MatrixXd before = decompressed(m, h, *w);
  ASSERT_LT(sym_eigenvalues(compliance_of(before, m))(0), 0) << "the case must be indefinite after thresholding";

  const DefiniteCompression d = keep_compression_definite(m, h, *w);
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
  const Eigen::VectorXd s = M0.diagonal().cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd Ms = s.asDiagonal() * compliance_of(after, m) * s.asDiagonal();
  EXPECT_NEAR(sym_eigenvalues(Ms)(0), std::min(d.input_min, 1e-3), 1e-4);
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
