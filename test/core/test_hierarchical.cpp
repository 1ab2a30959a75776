// Hierarchical basis, hierarchical GFs (3.79) and the hierarchical CMA (3.6.1), each
// against an independent dense computation.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <set>

#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/multires/coarse_point_mask.h"
#include "deformable_gf/multires/hierarchical_gf.h"
#include "deformable_gf/multires/hierarchical_solver.h"
#include <random>
#include <cstdlib>
#include <fstream>
#include "deformable_gf/io/model_file.h"
#include "deformable_gf/precompute/bem_precompute.h"
#include "fixtures.h"

namespace deformable_gf {
namespace {

// phi_l built independently of parent_edge: at level j an odd vertex is joined to exactly
// two even vertices in the level-j faces (its edge's ends); it takes half of each.
Eigen::MatrixXd independent_basis(const SubdivisionHierarchy& h, int level) {
  const int L = h.levels();
  Eigen::MatrixXd phi = Eigen::MatrixXd::Identity(h.level_vertex_count[level], h.level_vertex_count[level]);
  for (int j = level + 1; j <= L; ++j) {
    const int ne = h.level_vertex_count[j - 1], nj = h.level_vertex_count[j];
    std::vector<std::set<int>> even(nj);
    const Eigen::Matrix3Xi& F = h.level_faces[j];
    for (int f = 0; f < F.cols(); ++f)
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
          if (F(a, f) >= ne && F(b, f) < ne) even[F(a, f)].insert(F(b, f));
    Eigen::MatrixXd P = Eigen::MatrixXd::Zero(nj, ne);
    P.topRows(ne).setIdentity();
    for (int m = ne; m < nj; ++m) {
      EXPECT_EQ(even[m].size(), 2u) << "odd vertex " << m;
      for (int p : even[m]) P(m, p) = 0.5;
    }
    phi = P * phi;
  }
  return phi;  // n_L x n_level
}

struct HierSetup {
  SubdivisionHierarchy h = nodule(2);
  const test::FemFixture& f = test::nodule_fixture(2, GFPrecision::Float64);
  HierarchicalBasis basis{h};
};
const HierSetup& setup() {
  static HierSetup s;
  return s;
}

TEST(HierarchicalBasis, MatchesIndependentInterpolationAndIsInterpolating) {
  const HierSetup& s = setup();
  ASSERT_EQ(s.basis.levels(), 2);
  for (int l = 0; l <= 2; ++l) {
    const Eigen::MatrixXd ref = independent_basis(s.h, l);
    const Eigen::MatrixXd phi = Eigen::MatrixXd(s.basis.basis(l));
    ASSERT_EQ(phi.rows(), ref.rows());
    ASSERT_EQ(phi.cols(), ref.cols());
    EXPECT_LT((phi - ref).cwiseAbs().maxCoeff(), 1e-15) << "level " << l;
    // (3.72) unit at its own node, zero at the other level-l nodes; partition of unity
    EXPECT_LT((phi.topRows(phi.cols()) - Eigen::MatrixXd::Identity(phi.cols(), phi.cols())).cwiseAbs().maxCoeff(), 0.0 + 1e-15);
    EXPECT_LT((phi.rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-14);
  }
  // one refinement step (3.73-3.74): phi_0 = phi_1 H_0^T
  const Eigen::MatrixXd chain = Eigen::MatrixXd(s.basis.basis(1)) * Eigen::MatrixXd(s.basis.refinement(0));
  EXPECT_LT((chain - Eigen::MatrixXd(s.basis.basis(0))).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(HierarchicalBasis, RefusesBadInput) {
  const HierSetup& s = setup();
  test::expect_msg([&] { s.basis.basis(3); }, "level 3 is not in 0..2");
  test::expect_msg([&] { HierarchicalBasis({12, 10}, std::vector<std::array<int, 2>>(10, {-1, -1})); },
                   "not more than level 0");
  std::vector<std::array<int, 2>> bad = s.h.parent_edge;
  bad[20] = {0, 30};
  test::expect_msg([&] { HierarchicalBasis(s.h.level_vertex_count, bad); }, "outside level");
  test::expect_msg([&] { HierarchicalBasis(s.h.level_vertex_count, {}); }, "parent_edge has 0 entries");
  test::expect_msg([&] { level_model(*s.f.model, s.basis, 3); }, "above the model's finest level 2");
  std::vector<int> cl(s.f.model->num_vertices(), -1);
  cl[s.f.model->free.back()] = 0;  // a level-2 vertex cannot be a level-0 constraint
  test::expect_msg([&] { hierarchical_model(*s.f.model, s.basis, cl); }, "cannot be constrained on level 0");
}

// (3.79) Xi_l = Xi phi_l against the explicit dense product with the independent basis.
TEST(HierarchicalGF, RefinementRelationEqualsDenseProduct) {
  const HierSetup& s = setup();
  const GFModel& m = *s.f.model;
  const Eigen::MatrixXd X = m.xi_pp.to_double();
  for (int l = 0; l < 2; ++l) {
    const Eigen::MatrixXd ref = independent_basis(s.h, l);
    const FreeLevelBasis b = free_level_basis(m, s.basis, l);
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(X.cols(), 3 * b.vertices.size());
    for (size_t c = 0; c < b.vertices.size(); ++c)
      for (size_t i = 0; i < m.free.size(); ++i)
        for (int d = 0; d < 3; ++d) B(3 * i + d, 3 * c + d) = ref(m.free[i], b.vertices[c]);
    const Eigen::MatrixXd expect = X * B;
    const Eigen::MatrixXd got = hierarchical_gf(m.xi_pp, m, b);
    EXPECT_LT((got - expect).norm(), 1e-12 * expect.norm()) << "level " << l;
    // hierarchical areas: the integral of the hat over the free surface
    for (size_t c = 0; c < b.vertices.size(); ++c) {
      double a = 0;
      for (int v : m.free) a += m.areas(v) * ref(v, b.vertices[c]);
      EXPECT_NEAR(b.areas(c), a, 1e-14);
    }
    // the level model carries these columns
    const GFModel lm = level_model(m, s.basis, l);
    EXPECT_FALSE(lm.reciprocal());
    const Eigen::MatrixXd lx = lm.xi_pp.to_double();
    for (size_t c = 0; c < b.vertices.size(); ++c)
      EXPECT_LT((lx.middleCols<3>(3 * m.free_index()[b.vertices[c]]) - expect.middleCols<3>(3 * c)).norm(),
                1e-12 * expect.norm());
  }
}

// A mixed-level constraint set (3.88-3.89) through CapacitanceSolver on a hierarchical
// model, against the same BVP built from the dense point GFs: traction sum_i phi_i lambda_i
// with the displacement prescribed at each node x_k, solved by a fresh LU.
TEST(HierarchicalCMA, MixedLevelsMatchDenseSolve) {
  const HierSetup& s = setup();
  const GFModel& m = *s.f.model;
  const double G = 1e4, L = m.length_scale_m;
  std::vector<int> S, lev;
  // (vertex's own level, constraint level): coarse hats, a point at a coarse node, fine points
  std::vector<std::pair<int, int>> want = {{0, 0}, {1, 1}, {2, 2}, {2, 2}, {1, 2}};
  for (int v : test::top_vertices(m, static_cast<int>(m.free.size())))
    for (auto& w : want)
      if (w.first == s.basis.vertex_level(v)) {
        S.push_back(v);
        lev.push_back(w.second);
        w.first = -1;
        break;
      }
  ASSERT_EQ(S.size(), 5u);
  std::vector<int> cl(m.num_vertices(), -1);
  for (size_t i = 0; i < S.size(); ++i) cl[S[i]] = lev[i];
  auto hm = std::make_shared<GFModel>(hierarchical_model(m, s.basis, cl));
  CapacitanceSolver solver(hm, G);
  solver.set_constraints(S);
  Eigen::Matrix3Xd u(3, S.size());
  for (size_t i = 0; i < S.size(); ++i) u.col(i) << 1e-4 * i, -2e-4, -1e-3 + 1e-4 * i;
  const ContactSolution sol = solver.solve(u);
  const Eigen::Matrix3Xd disp = solver.displacements(sol);

  // independent dense problem
  const Eigen::MatrixXd X = m.xi_pp.to_double();
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(X.cols(), 3 * S.size());
  for (size_t c = 0; c < S.size(); ++c) {
    const Eigen::MatrixXd ref = independent_basis(s.h, lev[c]);
    for (size_t i = 0; i < m.free.size(); ++i)
      for (int d = 0; d < 3; ++d) B(3 * i + d, 3 * c + d) = ref(m.free[i], S[c]);
  }
  const Eigen::MatrixXd XB = X * B;
  Eigen::MatrixXd A(3 * S.size(), 3 * S.size());
  for (size_t i = 0; i < S.size(); ++i) A.middleRows<3>(3 * i) = XB.middleRows<3>(3 * m.free_index()[S[i]]);
  const Eigen::VectorXd lambda =
      Eigen::FullPivLU<Eigen::MatrixXd>(A).solve(Eigen::Map<const Eigen::VectorXd>(u.data(), u.size()) / L);
  const Eigen::VectorXd uf = XB * lambda * L, p = B * lambda * G;
  double err = 0;
  for (size_t i = 0; i < m.free.size(); ++i) err = std::max(err, (disp.col(m.free[i]) - uf.segment<3>(3 * i)).norm());
  EXPECT_LT(err, 1e-10 * uf.cwiseAbs().maxCoeff());
  for (size_t i = 0; i < S.size(); ++i) EXPECT_LT((disp.col(S[i]) - u.col(i)).norm(), 1e-12);  // interpolating
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < m.free.size(); ++i) f += m.areas(m.free[i]) * L * L * p.segment<3>(3 * i);
  EXPECT_LT((sol.force - f).norm(), 1e-9 * f.norm());
  // the coarse constraints differ from point constraints at the same nodes
  CapacitanceSolver point(s.f.model, G);
  point.set_constraints(S);
  EXPECT_GT((point.solve(u).force - f).norm(), 1e-3 * f.norm());
}

TEST(HierarchicalCMA, FinestLevelReproducesOrdinaryCMA) {
  const HierSetup& s = setup();
  const GFModel& m = *s.f.model;
  std::vector<int> cl(m.num_vertices(), -1);
  for (int v : m.free) cl[v] = 2;
  auto hm = std::make_shared<GFModel>(hierarchical_model(m, s.basis, cl));
  CapacitanceSolver hier(hm, 1e4), plain(s.f.model, 1e4);
  const std::vector<int> S = test::top_vertices(m, 12);
  hier.set_constraints(S);
  plain.set_constraints(S);
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, S.size());
  u.row(2).setConstant(-1e-3);
  u.row(0).setLinSpaced(-1e-4, 2e-4);
  const ContactSolution a = hier.solve(u), b = plain.solve(u);
  EXPECT_LT((a.tractions - b.tractions).norm(), 1e-9 * b.tractions.norm());
  EXPECT_LT((hier.displacements(a) - plain.displacements(b)).norm(), 1e-10 * plain.displacements(b).norm());
  // a vertex without a column at this level is refused with the reason
  std::vector<int> c0 = uniform_column_level(m, s.basis, 0);
  CapacitanceSolver coarse(std::make_shared<GFModel>(hierarchical_model(m, s.basis, c0)), 1e4);
  test::expect_msg([&] { coarse.set_constraints({m.free.back()}); }, "not a vertex of this constraint level");
}

}  // namespace
}  // namespace deformable_gf

namespace deformable_gf {
namespace {

// 3.6.2: with a cost model whose refactoring cost is known, the level predicted within
// the budget is the one used, and its solution is that of the level's own model.
TEST(HierarchicalDegradation, ResolvesOnACoarserLevelOverBudget) {
  const HierSetup& s = setup();
  const GFModel& m = *s.f.model;
  auto basis = std::make_shared<const HierarchicalBasis>(s.h);
  HierarchicalSolver hs(s.f.model, basis, 1e4);
  CostModel cost;
  cost.c3 = 1e-9;
  cost.c2 = cost.c0 = 0;
  hs.set_cost_model(cost);
  const std::vector<int> S = test::top_vertices(m, 40);
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, S.size());
  u.row(2).setConstant(-5e-4);
  size_t n[3] = {0, 0, 0};
  for (int v : S)
    for (int l = 0; l < 3; ++l) n[l] += v < s.h.level_vertex_count[l];
  ASSERT_GT(n[1], n[0]);
  ASSERT_GT(n[0], 0u);
  auto t = [&](size_t k) { return 1e-9 * std::pow(3.0 * k, 3); };
  const double budget = 0.5 * (t(n[1]) + t(n[2]));  // level 2 over, level 1 within
  const HierarchicalSolver::Solved r = hs.solve(S, u, budget);
  EXPECT_EQ(r.level, 1);
  EXPECT_TRUE(r.within_budget);
  EXPECT_NEAR(r.predicted_seconds, t(n[1]), 1e-15);
  EXPECT_EQ(r.solution.constrained.size(), n[1]);
  EXPECT_EQ(r.dropped.size(), S.size() - n[1]);
  // the same constraints on the level-1 model, built and solved directly
  CapacitanceSolver direct(std::make_shared<GFModel>(level_model(m, *basis, 1)), 1e4);
  std::vector<int> S1;
  for (int v : S)
    if (v < s.h.level_vertex_count[1]) S1.push_back(v);
  direct.set_constraints(S1);
  const ContactSolution d = direct.solve(Eigen::Matrix3Xd(u.leftCols(S1.size())));
  EXPECT_LT((r.solution.force - d.force).norm(), 1e-12 * d.force.norm());
  // no budget: the level set explicitly; an impossible budget: the coarsest, flagged
  hs.set_level(2);
  EXPECT_EQ(hs.solve(S, u).level, 2);
  EXPECT_EQ(hs.solve(S, u, 1e-30).level, 2);  // an unchanged set costs nothing to update
  const std::vector<int> S2 = test::top_vertices(m, 25);
  const HierarchicalSolver::Solved tight = hs.solve(S2, Eigen::Matrix3Xd::Zero(3, S2.size()), 1e-30);
  EXPECT_EQ(tight.level, 0);
  EXPECT_FALSE(tight.within_budget);
  test::expect_msg([&] { hs.set_level(3); }, "constraint level 3 is above the model's finest level 2");
  test::expect_msg([&] { hs.solver(5); }, "above the model's finest level 2");
}

// 5.3: on a mesh whose finer vertices are edge midpoints (linear subdivision), the
// parametric barycentric coordinates in the coarse triangle are the geometric ones.
TEST(CoarsePointMask, EqualsGeometricBarycentricsInTheCoarseTriangle) {
  const HierSetup& s = setup();
  SubdivisionHierarchy h = s.h;
  for (int v = h.level_vertex_count[0]; v < h.mesh.num_vertices(); ++v)
    h.mesh.vertices.col(v) = 0.5 * (h.mesh.vertices.col(h.parent_edge[v][0]) + h.mesh.vertices.col(h.parent_edge[v][1]));
  const HierarchicalBasis basis(h);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(0, 1);
  for (int level = 0; level <= 2; ++level) {
    const Eigen::Matrix3Xi& F = h.level_faces[level];
    for (int trial = 0; trial < 20; ++trial) {
      const int t = static_cast<int>(U(rng) * h.mesh.num_faces()) % h.mesh.num_faces();
      Eigen::Vector3d b(U(rng), U(rng), U(rng));
      b /= b.sum();
      Eigen::Vector3d x = Eigen::Vector3d::Zero();
      for (int i = 0; i < 3; ++i) x += b(i) * h.mesh.vertices.col(h.mesh.faces(i, t));
      // the coarse triangle that contains x, by geometry alone
      int found = -1;
      Eigen::Vector3d g;
      for (int f = 0; f < F.cols() && found < 0; ++f) {
        const Eigen::Vector3d a = h.mesh.vertices.col(F(0, f)), e1 = h.mesh.vertices.col(F(1, f)) - a,
                              e2 = h.mesh.vertices.col(F(2, f)) - a;
        Eigen::Matrix<double, 3, 2> A;
        A << e1, e2;
        const Eigen::Vector2d st = A.colPivHouseholderQr().solve(x - a);
        if ((A * st + a - x).norm() > 1e-12 || st.minCoeff() < -1e-12 || st.sum() > 1 + 1e-12) continue;
        found = f;
        g << 1 - st.sum(), st(0), st(1);
      }
      ASSERT_GE(found, 0);
      const CoarseBarycentric c = coarse_barycentric(basis, h.mesh, t, b, level);
      EXPECT_NEAR(c.weights.sum(), 1.0, 1e-14);
      for (int i = 0; i < 3; ++i) {
        double wi = 0;
        for (size_t j = 0; j < c.vertices.size(); ++j)
          if (c.vertices[j] == F(i, found)) wi = c.weights(j);
        EXPECT_NEAR(wi, g(i), 1e-12) << "level " << level << " corner " << i;
      }
    }
  }
  // the mask puts exactly the force f on the coarse model
  const GFModel lm = level_model(*s.f.model, s.basis, 1);
  const int t = test::top_triangle_scene().t0;
  const PressureMask mask = coarse_point_mask(lm, s.basis, t, Eigen::Vector3d(0.2, 0.3, 0.5), 1);
  double total = 0;
  for (size_t i = 0; i < mask.vertices.size(); ++i)
    total += lm.areas(mask.vertices[i]) * lm.length_scale_m * lm.length_scale_m * mask.density(i);
  EXPECT_NEAR(total, 1.0, 1e-12);
  test::expect_msg([&] { coarse_barycentric(s.basis, h.mesh, t, Eigen::Vector3d(0.5, 0.6, -0.1), 1); },
                   "barycentric coordinates must be");
  test::expect_msg([&] { coarse_barycentric(s.basis, h.mesh, t, Eigen::Vector3d(0.2, 0.3, 0.5), 4); },
                   "above the model's finest level 2");
}

}  // namespace
}  // namespace deformable_gf

namespace deformable_gf {
namespace {

// (3.83) solved directly by the FEM precompute equals the refinement relation (3.79) on
// the point GFs of the same discretisation; the file keeps it and marks it version 5.
TEST(HierarchicalGF, DirectPrecomputeEqualsRefinementRelationAndRoundTrips) {
  const HierSetup& s = setup();
  const GFModel& fine = *s.f.model;
  FemOptions opt;
  opt.element = fine.provenance.details.rfind(fem_discretisation(ElementOrder::Linear), 0) == 0 ? ElementOrder::Linear
                                                                                               : ElementOrder::Quadratic;
  opt.precision = GFPrecision::Float64;
  opt.hierarchy = std::make_shared<const HierarchicalBasis>(s.h);
  opt.hierarchical_level = 1;
  FemReport rep;
  const GFModel direct = precompute_fem(s.h.mesh, nodule_fixed_vertices(s.h.mesh), 0.4, opt, &rep);
  const GFModel refined = level_model(fine, s.basis, 1);
  ASSERT_EQ(direct.columns, refined.columns);
  EXPECT_EQ(direct.column_level, refined.column_level);
  EXPECT_EQ(rep.gf_columns, 3 * static_cast<int>(direct.columns.size()));
  EXPECT_LT(direct.columns.size(), fine.free.size());
  EXPECT_LT((direct.areas - refined.areas).norm(), 1e-14 * refined.areas.norm());
  const Eigen::MatrixXd a = direct.xi_pp.to_double(), b = refined.xi_pp.to_double();
  EXPECT_LT((a - b).norm(), 1e-9 * b.norm());
  EXPECT_LT((direct.xi_up.to_double() - refined.xi_up.to_double()).norm(), 1e-9 * refined.xi_up.to_double().norm());
  // the model file: hierarchical columns are named in gf_columns, under the root checksum
  const std::string path = ::testing::TempDir() + "/hier_level1.h5";
  save_model(direct, path);
  const GFModel back = load_model(path);
  EXPECT_EQ(back.provenance.format_version, kModelFormatVersion);
  EXPECT_EQ(back.column_level, direct.column_level);
  EXPECT_LT((back.xi_pp.to_double() - a).norm(), 1e-12 * a.norm());
  // a CMA on the loaded level: the HierarchicalSolver of its single level
  HierarchicalSolver hs(std::make_shared<const GFModel>(back), 1e4);
  EXPECT_EQ(hs.levels(), std::vector<int>{1});
  test::expect_msg([&] { hs.set_level(0); }, "only level 1");
  test::expect_msg([&] { hs.set_level(2); }, "above the model's finest level 1");
}

// The same for the BEM precompute: each hierarchical column solves the traction of its
// hat (3.84) with the one LU, against the refinement relation on the BEM point GFs; a
// contactable subset keeps its level-0 vertices only.
TEST(HierarchicalGF, DirectBemPrecomputeEqualsRefinementRelation) {
  const HierSetup& s = setup();
  const std::vector<int> fixed = nodule_fixed_vertices(s.h.mesh);
  BemOptions point_opt;
  point_opt.precision = GFPrecision::Float64;
  const GFModel fine = precompute_bem(s.h.mesh, fixed, 0.4, point_opt);
  for (int level : {0, 1}) {
    BemOptions opt = point_opt;
    opt.hierarchy = std::make_shared<const HierarchicalBasis>(s.h);
    opt.hierarchical_level = level;
    BemReport rep;
    const GFModel direct = precompute_bem(s.h.mesh, fixed, 0.4, opt, &rep);
    const GFModel refined = level_model(fine, s.basis, level);
    ASSERT_EQ(direct.columns, refined.columns) << "level " << level;
    EXPECT_EQ(direct.column_level, refined.column_level);
    EXPECT_EQ(rep.gf_columns, 3 * static_cast<int>(direct.columns.size()));
    EXPECT_LT((direct.areas - refined.areas).norm(), 1e-14 * refined.areas.norm());
    const Eigen::MatrixXd a = direct.xi_pp.to_double(), b = refined.xi_pp.to_double();
    EXPECT_LT((a - b).norm(), 1e-9 * b.norm()) << "level " << level;
    EXPECT_LT((direct.xi_up.to_double() - refined.xi_up.to_double()).norm(), 1e-9 * refined.xi_up.to_double().norm());
  }
  BemOptions sub = point_opt;
  sub.hierarchy = std::make_shared<const HierarchicalBasis>(s.h);
  sub.hierarchical_level = 0;
  const std::vector<int> all0 = level_model(fine, s.basis, 0).columns;
  sub.columns.vertices = {all0.front(), fine.free.back()};  // one level-0 vertex and one finer one
  const GFModel part = precompute_bem(s.h.mesh, fixed, 0.4, sub);
  EXPECT_EQ(part.columns, std::vector<int>{all0.front()});
}

}  // namespace
}  // namespace deformable_gf

namespace deformable_gf {
namespace {

TEST(HierarchicalBench, QuickModeRuns) {
  const std::string out = ::testing::TempDir() + "/bench_hier.txt";
  ASSERT_EQ(std::system((std::string(DGF_BENCH_HIER) + " --quick > " + out).c_str()), 0);
  std::ifstream in(out);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("hierarchical level 1"), std::string::npos) << text;
  EXPECT_NE(text.find("direct (3.83) vs refinement relation (3.79)"), std::string::npos) << text;
  EXPECT_EQ(std::system((std::string(DGF_BENCH_HIER) + " --levels 2 --coarse 2 > /dev/null 2>&1").c_str()) >> 8, 2);
}

}  // namespace
}  // namespace deformable_gf
