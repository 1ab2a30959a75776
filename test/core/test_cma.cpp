// The CMA against independent computations: fresh direct FEM solves with the
// constrained vertices added to the Dirichlet set, and closed forms.
#include <gtest/gtest.h>

#include <random>

#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/mesh/mesh_io.h"
#include "deformable_gf/mesh/vertex_selection.h"
#include "deformable_gf/precompute/linear_elasticity.h"
#include "fixtures.h"

using namespace deformable_gf;

namespace {

double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / b.norm(); }

void expect_cma_equals_direct(const test::FemFixture& f, const std::vector<int>& S,
                              const std::vector<int>& T, double tol) {
  const double G = 2.5e4;
  std::mt19937 rng(7);
  std::normal_distribution<double> n01;
  Eigen::Matrix3Xd uS(3, S.size()), pT(3, T.size());
  for (Eigen::Index i = 0; i < uS.size(); ++i) uS.data()[i] = 1e-3 * n01(rng);
  for (Eigen::Index i = 0; i < pT.size(); ++i) pT.data()[i] = 50.0 * n01(rng);
  CapacitanceSolver cma(f.model, G);
  cma.set_constraints(S);
  const ContactSolution sol = cma.solve(uS, T, pT);
  const test::DirectResult d = test::direct_solve(f, G, S, uS, T, pT);
  EXPECT_LT(rel(sol.tractions, d.pS), tol) << "contact tractions, s = " << S.size();
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
  const double L = f.model->length_scale_m;
  for (size_t i = 0; i < S.size(); ++i) {
    const Eigen::Vector3d fi = f.model->areas(S[i]) * L * L * d.pS.col(i);
    force += fi;
    torque += (L * f.model->mesh.vertices.col(S[i])).cross(fi);
  }
  EXPECT_LT((sol.force - force).norm(), tol * force.norm()) << "contact force";
  EXPECT_LT((sol.torque - torque).norm(), tol * torque.norm()) << "contact torque";
  EXPECT_LT(rel(cma.displacements(sol), d.u), tol) << "displacements";
}

}  // namespace

TEST(CMA, EqualsDirectSolveOnTheDoublePath) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  for (int s : {1, 10, 40}) expect_cma_equals_direct(f, test::top_vertices(*f.model, s), {}, 1e-8);
}

TEST(CMA, EqualsDirectSolveWithAppliedTractionsElsewhere) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const std::vector<int> S = test::top_vertices(*f.model, 12);
  std::vector<int> T;
  for (int v : f.model->free)
    if (f.model->mesh.vertices(0, v) > 0.3 && std::find(S.begin(), S.end(), v) == S.end()) T.push_back(v);
  ASSERT_GT(T.size(), 5u);
  expect_cma_equals_direct(f, S, T, 1e-8);
}

// float32 GF storage rounds each entry to 2^-24 relative; the capacitance solve
// amplifies that by cond(C) (~10^2 here). 1e-5 is the stated bound.
TEST(CMA, EqualsDirectSolveOnTheFloat32PathWithinTheStatedBound) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float32);
  for (int s : {1, 10, 40}) expect_cma_equals_direct(f, test::top_vertices(*f.model, s), {}, 1e-5);
}

TEST(CMA, EqualsDirectSolveOnTheStanfordBunny) {
  static test::FemFixture f;
  const TriangleMesh bunny = read_mesh(std::string(DGF_TEST_DATA) + "/bunny.obj", 0.01);
  FemOptions opt;
  opt.element = ElementOrder::Linear;  // test::direct_solve's discretisation (fixtures.h)
  opt.precision = GFPrecision::Float64;
  f.model = std::make_shared<GFModel>(precompute_fem(bunny, select_bottom_fraction(bunny, 1, 0.08), 0.45,
                                                     opt, nullptr, &f.setup));
  // contact on the bunny's back (largest z among free vertices)
  expect_cma_equals_direct(f, test::top_vertices(*f.model, 25), {}, 1e-8);
}

TEST(CMA, SingleConstraintIsTheInverseGFBlock) {
  // s = 1: C = -Xi_kk, p_k = Xi_kk^-1 u_k (eq. 4.13); global u = Xi_:k p_k.
  const auto& f = test::nodule_fixture(2, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const int v = m.free[5], j = 5;
  CapacitanceSolver cma(f.model, 1.0);
  cma.set_constraints({v});
  const Eigen::Vector3d u(1e-3, -2e-3, 5e-4);
  const ContactSolution sol = cma.solve(u);
  const Eigen::MatrixXd xi = m.xi_pp.to_double();
  const Eigen::Matrix3d xkk = xi.block<3, 3>(3 * j, 3 * j);
  const Eigen::Vector3d p = xkk.inverse() * (u / m.length_scale_m);
  EXPECT_LT((sol.tractions.col(0) - p).norm(), 1e-12 * p.norm());
  const Eigen::Matrix3Xd full = cma.displacements(sol);
  EXPECT_LT((full.col(v) - u).norm(), 1e-12 * u.norm());  // the constraint holds
}

TEST(CMA, SelectiveEvaluationEqualsFullEvaluation) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float32);
  CapacitanceSolver cma(f.model, 1e5);
  const std::vector<int> S = test::top_vertices(*f.model, 8);
  cma.set_constraints(S);
  const ContactSolution sol = cma.solve(Eigen::Matrix3Xd::Constant(3, S.size(), -1e-3));
  const Eigen::Matrix3Xd full = cma.displacements(sol);
  const std::vector<int> D = {0, 3, f.model->fixed[0], 100, 257, S[2]};
  const Eigen::Matrix3Xd sel = cma.displacements(sol, D);
  for (size_t i = 0; i < D.size(); ++i) EXPECT_LT((sel.col(i) - full.col(D[i])).norm(), 1e-15 + 1e-12 * full.norm());
  EXPECT_EQ(sel.col(2).norm(), 0.0);  // fixed vertex does not move
}

TEST(CMA, SupportTractionsBalanceTheContactForce) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  CapacitanceSolver cma(f.model, 3e4);
  const std::vector<int> S = test::top_vertices(*f.model, 15);
  cma.set_constraints(S);
  const ContactSolution sol = cma.solve(Eigen::Matrix3Xd::Constant(3, S.size(), -2e-3));
  const Eigen::Matrix3Xd ps = cma.support_tractions(sol);
  Eigen::Vector3d total = sol.force;
  const double L = f.model->length_scale_m;
  for (size_t i = 0; i < f.model->fixed.size(); ++i) total += f.model->areas(f.model->fixed[i]) * L * L * ps.col(i);
  EXPECT_LT(total.norm(), 1e-9 * sol.force.norm());
}

TEST(CMA, BadConstraintsAreRefusedAndTheLastGoodStateKept) {
  const auto& f = test::nodule_fixture(2, GFPrecision::Float32);
  CapacitanceSolver cma(f.model, 1e4);
  const std::vector<int> good = {f.model->free[0], f.model->free[1]};
  cma.set_constraints(good);
  auto expect_msg = [&](const std::vector<int>& S, const std::string& what) {
    try {
      cma.set_constraints(S);
      FAIL() << "accepted " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
    EXPECT_EQ(cma.constrained(), good);
  };
  expect_msg({f.model->free[0], 100000}, "out of range");
  expect_msg({f.model->fixed[0]}, "fixed by the support");
  expect_msg({f.model->free[3], f.model->free[3]}, "more than once");
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, 2);
  u(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(cma.solve(u), std::invalid_argument);
  EXPECT_THROW(cma.solve(Eigen::Matrix3Xd::Zero(3, 3)), std::invalid_argument);
  EXPECT_THROW(CapacitanceSolver(f.model, -1.0), std::invalid_argument);
}
