// The fast-summation CMA (thesis 3.3.4) against the dense CMA on the decompressed GFs
// and on the original ones.
#include <gtest/gtest.h>

#include <algorithm>

#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/multires/fast_summation_solver.h"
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
      // what step 8 (3.65) would enforce holds already: at S the sum gives the prescribed values
      const Eigen::Matrix3Xd ub = fast.displacements(b);
      for (size_t i = 0; i < S.size(); ++i) EXPECT_LT((ub.col(S[i]) - u.col(i)).norm(), 1e-9 * u.norm());
    }
    // entries reconstructed once are reused: the later frames overlap the earlier ones
    EXPECT_LT(fast.counters().blocks_reconstructed, fast.counters().block_requests / 2);
    // the same wavelet GFs held apart from the (dense, uncompressed) model solve the same
    FastSummationSolver apart(f.model, mc->wavelet, h, kG);
    const std::vector<int> S(top.begin(), top.begin() + 12);
    fast.set_constraints(S);
    apart.set_constraints(S);
    const ContactSolution a = fast.solve(poke(12, 1e-3), T, pT), b = apart.solve(poke(12, 1e-3), T, pT);
    EXPECT_LT(rel(b.tractions, a.tractions), 1e-12);
    EXPECT_LT(rel(apart.displacements(b), fast.displacements(a)), 1e-12);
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
  const WaveletRowSpace rs(h, mc->wavelet->domains_pp, mc->free_index(), mc->areas, mc->wavelet->options.wavelet);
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

// Free vertices of a mesh-connected patch grown breadth-first from `seed` (a contact cluster).
std::vector<int> patch(const GFModel& m, int seed, int count) {
  std::vector<std::vector<int>> adj(m.num_vertices());
  for (Eigen::Index f = 0; f < m.mesh.faces.cols(); ++f)
    for (int k = 0; k < 3; ++k) adj[m.mesh.faces(k, f)].push_back(m.mesh.faces((k + 1) % 3, f)),
                                adj[m.mesh.faces((k + 1) % 3, f)].push_back(m.mesh.faces(k, f));
  std::vector<char> seen(m.num_vertices(), 0);
  std::vector<int> queue = {seed}, out;
  seen[seed] = 1;
  for (size_t q = 0; q < queue.size() && static_cast<int>(out.size()) < count; ++q) {
    if (m.free_index()[queue[q]] >= 0) out.push_back(queue[q]);
    for (int w : adj[queue[q]])
      if (!seen[w]) seen[w] = 1, queue.push_back(w);
  }
  return out;
}

TEST(FastSummation, LargeContactSetsStayFiniteAndBoundedUpToEpsHalf) {
  // Stability at high eps: nodule level 4 (1026 vertices, BEM GFs); contact patches of 100-200
  // adjacent vertices, all four wavelets, eps up to 0.5. Every set is accepted (keep_self:
  // without it eps = 0.5 drops the diagonal details and Xi_SS of 120 vertices has rank 99),
  // and forces and displacements stay finite and within a bound of the exact solution
  // (measured worst over these cases, at eps = 0.5: force 0.42, displacement 0.49 of the
  // exact maximum; the bounds below leave room for round-off across machines).
  const SubdivisionHierarchy h = nodule(4);
  auto m = std::make_shared<GFModel>(precompute_bem(h.mesh, nodule_fixed_vertices(h.mesh), 0.4));
  ASSERT_EQ(m->num_vertices(), 1026);
  std::vector<std::vector<int>> sets = {test::top_vertices(*m, 120)};
  for (int k = 0; k < 4; ++k) sets.push_back(patch(*m, m->free[(k * 331 + 17) % m->free.size()], 100 + 33 * k));
  std::vector<Eigen::Matrix3Xd> u;
  std::vector<ContactSolution> exact_sol;
  std::vector<Eigen::Matrix3Xd> exact_u;
  CapacitanceSolver exact(m, kG);
  for (const auto& S : sets) {
    ASSERT_GE(S.size(), 100u);
    Eigen::Matrix3Xd d(3, S.size());
    for (size_t i = 0; i < S.size(); ++i) d.col(i) = -1e-3 * m->mesh.vertices.col(S[i]).normalized() + Eigen::Vector3d(1e-4, -5e-5, 0) * (i % 5);
    exact.set_constraints(S);
    exact_sol.push_back(exact.solve(d));
    exact_u.push_back(exact.displacements(exact_sol.back()));
    u.push_back(d);
  }
  for (const WaveletOptions wo : {WaveletOptions{WaveletBasis::Linear, true}, WaveletOptions{WaveletBasis::Butterfly, true},
                                  WaveletOptions{WaveletBasis::Linear, false}, WaveletOptions{WaveletBasis::Butterfly, false}})
    for (double eps : {0.05, 0.2, 0.5}) {
      const auto mc = compressed(*m, h, eps, wo);
      FastSummationSolver fast(mc, h, kG);
      for (size_t k = 0; k < sets.size(); ++k) {
        const std::string what = wavelet_name(wo) + " eps " + std::to_string(eps) + " set " + std::to_string(k);
        ASSERT_NO_THROW(fast.set_constraints(sets[k])) << what;  // sequential: each set updates the last
        const ContactSolution b = fast.solve(u[k]);
        const Eigen::Matrix3Xd ub = fast.displacements(b);
        ASSERT_TRUE(b.tractions.allFinite() && ub.allFinite()) << what;
        EXPECT_LT((b.force - exact_sol[k].force).norm() / exact_sol[k].force.norm(), 0.25 + eps) << what;
        EXPECT_LT(rel(ub, exact_u[k]), 0.4 + eps) << what;
        // the updated inverse is the inverse of the compressed Xi_SS: a fresh factorisation agrees
        FastSummationSolver fresh(mc, h, kG);
        fresh.set_constraints(sets[k]);
        EXPECT_LT(rel(fresh.solve(u[k]).tractions, b.tractions), 1e-8) << what;
      }
    }
}

TEST(FastSummation, EveryStoredColumnKeepsItsOwnVertexCoefficient) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const SubdivisionHierarchy h = nodule(3);
  for (bool keep : {true, false}) {
    CompressOptions o;
    o.epsilon = 0.9;
    o.keep_self = keep;
    const auto w = compress_gf(*f.model, h, o);
    const WaveletRowSpace rs(h, w->domains_pp, f.model->free_index(), f.model->areas, o.wavelet);
    int missing = 0;
    for (int c = 0; c < w->pp.cols(); ++c) {
      const int self = rs.wavelet_row(c);
      if (!std::binary_search(w->pp.row.begin() + w->pp.col_ptr[c], w->pp.row.begin() + w->pp.col_ptr[c + 1], self))
        ++missing;
    }
    if (keep) EXPECT_EQ(missing, 0);
    else EXPECT_GT(missing, 0);  // at eps = 0.9 many own-vertex details fall below the threshold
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
  test::expect_msg([&] { FastSummationSolver(f.model, nullptr, h, kG); }, "no wavelet GFs");
  test::expect_msg([&] { FastSummationSolver(nullptr, compressed(*f.model, h, 0.1)->wavelet, h, kG); }, "null model");
  // wavelet GFs of another model (the level-3 nodule's) over the level-2 model
  test::expect_msg([&] { FastSummationSolver(f.model, compressed(*test::nodule_fixture(3, GFPrecision::Float64).model,
                                                                 nodule(3), 0.1)->wavelet, h, kG); },
                   "were not made from this model");
}

}  // namespace
}  // namespace deformable_gf
