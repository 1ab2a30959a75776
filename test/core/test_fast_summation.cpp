// The fast-summation CMA (thesis 3.3.4) against the dense CMA on the decompressed GFs
// and on the original ones.
#include <gtest/gtest.h>

#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/cma/fast_summation_solver.h"
#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/precompute/bem_precompute.h"
#include "fixtures.h"

namespace deformable_gf {
namespace {

constexpr double kG = 1e4;

std::shared_ptr<const GFModel> compressed(const GFModel& m, const SubdivisionHierarchy& h, double eps,
                                          WaveletOptions wo = {}) {
  CompressOptions o;
  o.wavelet = wo;
  o.epsilon = eps;
  return std::make_shared<GFModel>(with_wavelet_gf(m, h, compress_gf(m, h, o)));
}

Eigen::Matrix3Xd poke(int s, double depth) {
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, s);
  for (int i = 0; i < s; ++i) u.col(i) << 1e-4 * (i % 3), -2e-4 * (i % 2), -depth;
  return u;
}

double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff(); }

TEST(FastSummation, EqualsDenseCmaOnTheDecompressedGFs) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const SubdivisionHierarchy h = nodule(3);
  for (const WaveletOptions wo : {WaveletOptions{WaveletBasis::Linear, true}, WaveletOptions{WaveletBasis::Butterfly, false}}) {
    const auto mc = compressed(*f.model, h, 0.05, wo);
    CapacitanceSolver dense(mc, kG);
    FastSummationSolver fast(mc, h, kG);
    const std::vector<int> top = test::top_vertices(*mc, 40);
    const std::vector<int> T = {top[30], top[35]};
    const Eigen::Matrix3Xd pT = Eigen::Matrix3Xd::Constant(3, 2, -50.0);
    // a moving contact: overlapping sets, updated sequentially
    for (int frame = 0; frame < 4; ++frame) {
      const std::vector<int> S(top.begin() + 3 * frame, top.begin() + 3 * frame + 12);
      dense.set_constraints(S);
      fast.set_constraints(S);
      const Eigen::Matrix3Xd u = poke(12, 1e-3);
      const ContactSolution a = dense.solve(u, T, pT), b = fast.solve(u, T, pT);
      EXPECT_LT(rel(b.tractions, a.tractions), 1e-9) << wavelet_name(wo) << " frame " << frame;
      EXPECT_LT((b.force - a.force).norm(), 1e-9 * a.force.norm());
      EXPECT_LT((b.torque - a.torque).norm(), 1e-9 * a.torque.norm());
      EXPECT_LT(rel(fast.displacements(b), dense.displacements(a)), 1e-9);
    }
    // entries reconstructed once are reused: the later frames overlap the earlier ones
    EXPECT_LT(fast.counters().blocks_reconstructed, fast.counters().block_requests / 2);
  }
}

TEST(FastSummation, SmallThresholdApproachesTheUncompressedCma) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const SubdivisionHierarchy h = nodule(3);
  CapacitanceSolver exact(f.model, kG);
  const std::vector<int> S = test::top_vertices(*f.model, 10);
  exact.set_constraints(S);
  const ContactSolution a = exact.solve(poke(10, 1e-3));
  const Eigen::Matrix3Xd ua = exact.displacements(a);
  double last = 1e300;
  for (double eps : {0.2, 0.02, 1e-4, 1e-7}) {
    FastSummationSolver fast(compressed(*f.model, h, eps), h, kG);
    fast.set_constraints(S);
    const ContactSolution b = fast.solve(poke(10, 1e-3));
    const double e = rel(fast.displacements(b), ua);
    EXPECT_LT((b.force - a.force).norm(), std::max(3 * eps, 1e-5) * a.force.norm()) << "eps " << eps;
    EXPECT_LT(e, std::max(3 * eps, 1e-5)) << "eps " << eps;
    EXPECT_LT(e, last * 1.01);
    last = e;
  }
  EXPECT_LT(last, 1e-5);
}

TEST(FastSummation, LevelOfDetailIsThePartialReconstruction) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const SubdivisionHierarchy h = nodule(3);
  const auto mc = compressed(*f.model, h, 0.05);
  FastSummationSolver fast(mc, h, kG);
  const std::vector<int> S = test::top_vertices(*mc, 8);
  fast.set_constraints(S);
  const ContactSolution sol = fast.solve(poke(8, 1e-3));
  const Eigen::Matrix3Xd full = fast.displacements(sol);
  // independent: transform the full displacement field, drop the details above level l, reconstruct
  const WaveletRowSpace rs(h, mc->wavelet->domains_pp, mc->free_index, mc->areas, mc->wavelet->options.wavelet);
  Eigen::VectorXd nat(3 * mc->free.size());
  for (size_t i = 0; i < mc->free.size(); ++i) nat.segment<3>(3 * i) = full.col(mc->free[i]);
  for (int l = 0; l < 3; ++l) {
    Eigen::MatrixXd w = rs.forward(nat);
    const DomainTransform& t = rs.domains()[0];
    w.bottomRows(w.rows() - 3 * t.level_end(l)).setZero();
    rs.inverse_in_place(w, 3);
    const Eigen::Matrix3Xd lod = fast.displacements(sol, l);
    double err = 0;
    for (int p = 0; p < t.level_end(l); ++p)
      err = std::max(err, (lod.col(t.vertices()[p]) - w.block<3, 1>(3 * p, 0)).cwiseAbs().maxCoeff());
    EXPECT_LT(err, 1e-12 * full.cwiseAbs().maxCoeff()) << "level " << l;
    for (int p = t.level_end(l); p < t.size(); ++p) EXPECT_TRUE(lod.col(t.vertices()[p]).isZero());
  }
  EXPECT_LT(rel(fast.displacements(sol, 3), full), 1e-15);
  test::expect_msg([&] { fast.displacements(sol, 4); }, "level 4 is above the model's finest level 3");
}

TEST(FastSummation, LargeContactSetsSolveBoundedOrAreRefusedCleanly) {
  // issue 5 item 8, as far as it holds: nodule level 4 (1026 vertices, BEM GFs), 120
  // adjacent constrained vertices. At eps = 0.05 the solve is finite with errors of the
  // order of eps; at larger eps the thresholded Xi_SS of such a cluster can lose its rank,
  // and then set_constraints refuses with SingularCapacitanceError (the state is kept),
  // never returning non-finite or unbounded values. (Measured: refused at eps = 0.2.)
  const SubdivisionHierarchy h = nodule(4);
  auto m = std::make_shared<GFModel>(precompute_bem(h.mesh, nodule_fixed_vertices(h.mesh), 0.4));
  ASSERT_EQ(m->num_vertices(), 1026);
  CapacitanceSolver exact(m, kG);
  const std::vector<int> S = test::top_vertices(*m, 120);
  exact.set_constraints(S);
  const Eigen::Matrix3Xd u = poke(120, 1e-3);
  const ContactSolution a = exact.solve(u);
  const Eigen::Matrix3Xd ua = exact.displacements(a);
  for (const WaveletOptions wo : {WaveletOptions{WaveletBasis::Linear, true}, WaveletOptions{WaveletBasis::Butterfly, true}})
    for (double eps : {0.05, 0.2, 0.5}) {
      FastSummationSolver fast(compressed(*m, h, eps, wo), h, kG);
      try {
        fast.set_constraints(S);
      } catch (const SingularCapacitanceError& e) {
        EXPECT_GT(eps, 0.1) << wavelet_name(wo) << ": " << e.what();
        EXPECT_NE(std::string(e.what()).find("for constrained vertices ["), std::string::npos);
        EXPECT_TRUE(fast.constrained().empty());  // the previous (empty) set stays in force
        continue;
      }
      const ContactSolution b = fast.solve(u);
      const Eigen::Matrix3Xd ub = fast.displacements(b);
      ASSERT_TRUE(b.tractions.allFinite() && ub.allFinite()) << wavelet_name(wo) << " eps " << eps;
      EXPECT_LT((b.force - a.force).norm() / a.force.norm(), 3 * eps) << wavelet_name(wo) << " eps " << eps;
      EXPECT_LT(rel(ub, ua), 3 * eps) << wavelet_name(wo) << " eps " << eps;
    }
}

TEST(FastSummation, BadInputIsRefused) {
  const auto& f = test::nodule_fixture(2, GFPrecision::Float64);
  const SubdivisionHierarchy h = nodule(2);
  test::expect_msg([&] { FastSummationSolver(f.model, h, kG); }, "has no wavelet GFs");
  FastSummationSolver fast(compressed(*f.model, h, 0.1), h, kG);
  test::expect_msg([&] { fast.set_constraints({f.model->fixed[0]}); }, "is fixed by the support");
  test::expect_msg([&] { fast.set_constraints({f.model->free[0], f.model->free[0]}); }, "appears more than once");
  test::expect_msg([&] { FastSummationSolver(compressed(*f.model, h, 0.1), h, -1); }, "shear modulus");
}

}  // namespace
}  // namespace deformable_gf
