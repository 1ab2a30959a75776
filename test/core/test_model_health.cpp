// Model health (model/model_health.h): reciprocity, the eigenvalues of the symmetric
// part of the compliance and the force balance, on a hand-built model whose answers are
// known (checked against an independent Eigen eigen-solve), on FEM models (reciprocal,
// positive definite, balanced) and on BEM (force balance within its discretisation).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <cstdio>
#include <random>

#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/io/model_file.h"
#include "deformable_gf/model/model_health.h"
#include "deformable_gf/precompute/bem_precompute.h"
#include "deformable_gf/precompute/rbvp_setup.h"
#include "fixtures.h"
#include "tool_run.h"

using namespace deformable_gf;

namespace {

// Octahedron nodule with one Loop step (18 vertices), bottom fixed, and a compliance
// M = S + K (S symmetric with the given eigenvalues, K skew) stored as Xi = M D_a;
// support tractions that balance every column exactly except column `bad`, off by `off`.
struct HandModel {
  GFModel m;
  Eigen::MatrixXd M;
};

GFModel hand_skeleton() {
  const TriangleMesh mesh = nodule(1, 1.0).mesh;
  return model_skeleton(mesh, 1.0, 0.3, nodule_fixed_vertices(mesh));
}

// scalar size of the hand-built model's compliance
Eigen::Index hand_size() { return 3 * static_cast<Eigen::Index>(hand_skeleton().free.size()); }

HandModel hand_model(const Eigen::VectorXd& eigenvalues, double skew, int bad = -1, double off = 0) {
  HandModel h;
  h.m = hand_skeleton();
  const Eigen::Index n = 3 * static_cast<Eigen::Index>(h.m.free.size());
  EXPECT_EQ(eigenvalues.size(), n);
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  Eigen::MatrixXd A(n, n), B(n, n);
  for (Eigen::Index i = 0; i < n * n; ++i) A.data()[i] = g(rng), B.data()[i] = g(rng);
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(A).householderQ();
  h.M = Q * eigenvalues.asDiagonal() * Q.transpose() + skew * (B - B.transpose());
  Eigen::MatrixXd xi = h.M;
  for (Eigen::Index j = 0; j < n; ++j) xi.col(j) *= h.m.areas(h.m.free[j / 3]);
  h.m.xi_pp = GFMatrix(xi, GFPrecision::Float64);
  // all the reaction on the first fixed vertex: a_u p_u = -a_j e_k
  Eigen::MatrixXd up = Eigen::MatrixXd::Zero(3 * h.m.fixed.size(), n);
  const double au = h.m.areas(h.m.fixed[0]);
  for (Eigen::Index c = 0; c < n; ++c) {
    const double aj = h.m.areas(h.m.free[c / 3]);
    up(c % 3, c) = -aj / au * (c == bad ? 1 - off : 1.0);
  }
  h.m.xi_up = GFMatrix(up, GFPrecision::Float64);
  stamp_provenance(h.m, "measured", "hand-built test model", "");
  return h;
}

Eigen::VectorXd spectrum(Eigen::Index n, double lo, double hi) {
  return Eigen::VectorXd::LinSpaced(n, lo, hi);
}

Eigen::VectorXd sym_eigenvalues(const Eigen::MatrixXd& M) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (M + M.transpose()), Eigen::EigenvaluesOnly).eigenvalues();
}

}  // namespace

TEST(ModelHealth, HandBuiltIndefiniteAsymmetricCompliance) {
  const Eigen::Index n = hand_size();
  Eigen::VectorXd lambda = spectrum(n, 0.2, 3.0);
  lambda(0) = -0.7;
  lambda(1) = -0.1;
  const HandModel hm = hand_model(lambda, 0.05, 10, 0.25);
  ASSERT_EQ(hm.m.validate(), "");
  const ModelHealth h = model_health(hm.m);
  // independent: the same matrix through Eigen
  const Eigen::VectorXd ev = sym_eigenvalues(hm.M);
  const double asym = (hm.M - hm.M.transpose()).norm() / hm.M.norm();
  EXPECT_EQ(h.size, n);
  EXPECT_EQ(h.asymmetry_rows, n);
  EXPECT_NEAR(h.asymmetry, asym, 1e-12 * asym);
  EXPECT_NEAR(h.eig_min, ev(0), 1e-10);
  EXPECT_NEAR(h.eig_max, ev(n - 1), 1e-10);
  EXPECT_NEAR(h.eig_min, -0.7, 1e-10);  // the skew part does not move the symmetric part's spectrum
  EXPECT_EQ(h.negative_eigenvalues, 2);
  EXPECT_EQ(h.eig_size, n);
  EXPECT_EQ(h.verdict, HealthVerdict::Indefinite);
  // force balance: column 10 is off by 25 %, the others exact
  ASSERT_TRUE(h.has_force_balance);
  EXPECT_EQ(h.balance_columns, n);
  EXPECT_NEAR(h.imbalance_max, 0.25, 1e-12);
  EXPECT_LT(h.imbalance_median, 1e-14);
  EXPECT_EQ(h.imbalance_worst_vertex, hm.m.free[10 / 3]);
  const std::string report = health_report(h);
  EXPECT_NE(report.find("indefinite"), std::string::npos) << report;
  EXPECT_NE(report.find("negative compliance"), std::string::npos) << report;
  EXPECT_NE(report.find("do not balance"), std::string::npos) << report;

  // Above the eigenvalue limit: the Cholesky certificate of the whole set fails, and a
  // sampled principal submatrix (interlacing: its smallest eigenvalue >= -0.7) is reported.
  HealthOptions o;
  o.eigen_limit = 12;
  const ModelHealth c = model_health(hm.m, o);
  EXPECT_EQ(c.cholesky, ModelHealth::Certificate::NotPositiveDefinite);
  EXPECT_EQ(c.eig_size, 12);
  EXPECT_GE(c.eig_min, ev(0) - 1e-12);
  EXPECT_LE(c.eig_max, ev(n - 1) + 1e-12);
  EXPECT_EQ(c.verdict, HealthVerdict::Indefinite);
  // Above the exact limit with every row sampled: the same asymmetry as the exact one.
  o.exact_limit = 3;
  o.sample_rows = n;
  const ModelHealth s = model_health(hm.m, o);
  EXPECT_EQ(s.asymmetry_rows, n);
  EXPECT_NEAR(s.asymmetry, asym, 1e-12 * asym);
  EXPECT_EQ(s.cholesky, ModelHealth::Certificate::NotAttempted);
}

TEST(ModelHealth, HandBuiltPositiveDefiniteSymmetricIsHealthyAndSubsetsAreChecked) {
  const Eigen::Index n = hand_size();
  const HandModel hm = hand_model(spectrum(n, 0.5, 2.0), 0.0);
  const ModelHealth h = model_health(hm.m);
  EXPECT_EQ(h.verdict, HealthVerdict::Healthy) << health_report(h);
  EXPECT_LT(h.asymmetry, 1e-13);
  EXPECT_NEAR(h.eig_min, 0.5, 1e-12);
  EXPECT_NEAR(h.eig_max, 2.0, 1e-12);
  EXPECT_TRUE(h.findings.empty());
  // a subset of the contactable set: the principal submatrix of its vertices
  HealthOptions o;
  o.vertices = {hm.m.free[2], hm.m.free[5], hm.m.free[7]};
  const ModelHealth sub = model_health(hm.m, o);
  EXPECT_EQ(sub.size, 9);
  std::vector<Eigen::Index> idx;
  for (int p : {2, 5, 7})
    for (int k = 0; k < 3; ++k) idx.push_back(3 * p + k);
  Eigen::MatrixXd Ms(9, 9);
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j) Ms(i, j) = hm.M(idx[i], idx[j]);
  EXPECT_NEAR(sub.eig_min, sym_eigenvalues(Ms)(0), 1e-12);
  // bad sets are refused naming the vertex
  o.vertices = {hm.m.fixed[0]};
  EXPECT_THROW(model_health(hm.m, o), std::invalid_argument);
  o.vertices = {hm.m.free[1], hm.m.free[1]};
  EXPECT_THROW(model_health(hm.m, o), std::invalid_argument);
}

TEST(ModelHealth, RenderingPolicyRefusesOrSymmetrisesAnIndefiniteModel) {
  const Eigen::Index n = hand_size();
  Eigen::VectorXd lambda = spectrum(n, 0.2, 3.0);
  lambda(0) = -0.7;
  HandModel hm = hand_model(lambda, 0.05);
  GFModel refused = hm.m;
  try {
    check_model_health_for_rendering(refused, IndefinitePolicy::Refuse);
    ADD_FAILURE() << "an indefinite model was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("indefinite"), std::string::npos) << e.what();
  }
  EXPECT_EQ((refused.xi_pp.to_double() - hm.m.xi_pp.to_double()).norm(), 0.0);  // untouched
  GFModel fixed_model = hm.m;
  const RenderingCheck note = check_model_health_for_rendering(fixed_model, IndefinitePolicy::Symmetrize);
  EXPECT_EQ(note.verdict, HealthVerdict::Indefinite);
  EXPECT_TRUE(note.symmetrised);
  EXPECT_NE(note.report.find("symmetrised"), std::string::npos) << note.report;
  const ModelHealth after = model_health(fixed_model);
  EXPECT_NE(after.verdict, HealthVerdict::Indefinite) << health_report(after);
  EXPECT_LT(after.asymmetry, 1e-14);
  // the negative eigenvalue is raised to the smallest positive one, the rest kept
  const Eigen::VectorXd before = sym_eigenvalues(hm.M);
  EXPECT_NEAR(after.eig_min, before(1), 1e-10);
  EXPECT_NEAR(after.eig_max, before(n - 1), 1e-10);
  EXPECT_EQ(parse_indefinite_policy("refuse"), IndefinitePolicy::Refuse);
  EXPECT_EQ(parse_indefinite_policy("symmetrize"), IndefinitePolicy::Symmetrize);
  EXPECT_THROW(parse_indefinite_policy("clip"), std::invalid_argument);
  // a healthy model passes unchanged
  HandModel good = hand_model(spectrum(n, 0.5, 2.0), 0.0);
  const Eigen::MatrixXd xi = good.m.xi_pp.to_double();
  EXPECT_FALSE(check_model_health_for_rendering(good.m, IndefinitePolicy::Symmetrize).symmetrised);
  EXPECT_EQ((good.m.xi_pp.to_double() - xi).norm(), 0.0);
}

TEST(ModelHealth, GfInfoReportsHealthAndCheckFailsOnIndefinite) {
  Eigen::VectorXd lambda = spectrum(hand_size(), 0.2, 3.0);
  lambda(0) = -0.7;
  const HandModel bad = hand_model(lambda, 0.0);
  const std::string path = "/tmp/dgf_health_indefinite.h5";
  save_model(bad.m, path);
  test::ToolRun r = test::run(std::string(DGF_GF_INFO) + " " + path);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("health          indefinite"), std::string::npos) << r.output;
  r = test::run(std::string(DGF_GF_INFO) + " --check " + path);
  EXPECT_EQ(r.status, 3) << r.output;
  r = test::run(std::string(DGF_GF_INFO) + " --no-health " + path);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("reciprocity"), std::string::npos) << r.output;
  r = test::run(std::string(DGF_GF_INFO) + " --no-health --check " + path);
  EXPECT_EQ(r.status, 2) << r.output;
  std::remove(path.c_str());
}

TEST(ModelHealth, FemNoduleIsReciprocalPositiveDefiniteAndBalanced) {
  for (GFPrecision precision : {GFPrecision::Float64, GFPrecision::Float32}) {
    const GFModel& m = *test::nodule_fixture(2, precision).model;
    const ModelHealth h = model_health(m);
    // reciprocal to the rounding of the stored GFs (float32: a few unit roundoffs; double:
    // the sparse solves' own rounding)
    EXPECT_LT(h.asymmetry, precision == GFPrecision::Float32 ? 1e-6 : 1e-10) << health_report(h);
    EXPECT_GT(h.eig_min, 0);
    EXPECT_EQ(h.negative_eigenvalues, 0);
    EXPECT_EQ(h.verdict, HealthVerdict::Healthy) << health_report(h);
    // nodal reactions balance the nodal loads to solver and storage rounding
    ASSERT_TRUE(h.has_force_balance);
    EXPECT_LT(h.imbalance_max, precision == GFPrecision::Float32 ? 1e-5 : 1e-9) << health_report(h);
    // the extreme eigenvalues against Eigen's on the same matrix
    Eigen::MatrixXd M = m.xi_pp.to_double();
    for (Eigen::Index j = 0; j < M.cols(); ++j) M.col(j) /= m.areas(m.free[j / 3]);
    const Eigen::VectorXd ev = sym_eigenvalues(M);
    EXPECT_NEAR(h.eig_min, ev(0), 1e-9 * ev(ev.size() - 1));
    EXPECT_NEAR(h.eig_max, ev(ev.size() - 1), 1e-9 * ev(ev.size() - 1));
  }
}

TEST(ModelHealth, BemForceBalanceOnAClosedSurfaceWithHeldBottom) {
  // nodule with 2 and 3 Loop steps (66, 258 vertices), bottom 15 % held: every column's
  // support reactions carry its load within the linear elements' discretisation error,
  // which falls with refinement
  double previous_max = 0;
  for (int levels : {2, 3}) {
    const TriangleMesh mesh = nodule(levels).mesh;
    BemReport rep;
    BemOptions opt;
    opt.precision = GFPrecision::Float64;
    const GFModel m = precompute_bem(mesh, nodule_fixed_vertices(mesh), 0.4, opt, &rep);
    const std::vector<double> imb = column_force_imbalance(m);
    ASSERT_EQ(imb.size(), 3 * m.free.size());
    // the precompute's own per-column diagnostic is the same identity
    ASSERT_EQ(rep.force_imbalance.size(), imb.size());
    for (size_t c = 0; c < imb.size(); ++c) EXPECT_NEAR(rep.force_imbalance[c], imb[c], 1e-12) << c;
    const ImbalanceSummary s = summarize_imbalance(imb);
    EXPECT_LT(s.max, levels == 2 ? 0.06 : 0.025) << levels;
    EXPECT_LT(s.median, levels == 2 ? 0.03 : 0.01) << levels;
    if (levels == 3) {
      EXPECT_LT(s.max, 0.6 * previous_max);
    }
    previous_max = s.max;
    const ModelHealth h = model_health(m);
    EXPECT_NEAR(h.imbalance_max, s.max, 1e-15);
    EXPECT_GT(h.asymmetry, 1e-6);  // BEM is not reciprocal by construction
  }
}
