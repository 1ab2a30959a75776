// Nondimensionalisation (thesis 2.2.5, footnote 9) and Poisson's-ratio stability.
#include <gtest/gtest.h>

#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/precompute/linear_elasticity.h"
#include "fixtures.h"

using namespace deformable_gf;


TEST(Nondimensional, MetresAndMillimetresAndAnyShearModulusGiveTheSameForces) {
  const TriangleMesh m = nodule(2).mesh;
  TriangleMesh mm = m;
  mm.vertices *= 1000.0;  // the same object written in millimetres...
  TriangleMesh back = mm;
  back.vertices *= 0.001;  // ...and read with --scale 0.001
  auto a = std::make_shared<const GFModel>(precompute_fem(m, nodule_fixed_vertices(m), 0.4));
  auto b = std::make_shared<const GFModel>(precompute_fem(back, nodule_fixed_vertices(back), 0.4));
  const std::vector<int> S = test::top_vertices(*a, 6);
  const Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, S.size(), 0.0).colwise() + Eigen::Vector3d(2e-4, 0, -1e-3);
  CapacitanceSolver ref(a, 1.0);
  ref.set_constraints(S);
  const Eigen::Vector3d f1 = ref.solve(u).force;  // per pascal of G
  for (double G : {1e3, 1e5, 1e7, 1e9}) {
    for (const auto& model : {a, b}) {
      CapacitanceSolver cma(model, G);
      cma.set_constraints(S);
      const ContactSolution sol = cma.solve(u);
      EXPECT_LT((sol.force - G * f1).norm(), 1e-6 * G * f1.norm()) << "G = " << G;
      // displacements are the prescribed ones at S whatever G
      EXPECT_LT((cma.displacements(sol, S) - u).norm(), 1e-6 * u.norm());
    }
  }
}

TEST(Nondimensional, PoissonRatioUpToNearlyIncompressibleStaysStable) {
  const TriangleMesh m = nodule(2).mesh;
  for (double nu : {0.0, 0.3, 0.45, 0.49}) {
    FemSetup setup;
    FemOptions opt;
    opt.element = ElementOrder::Linear;  // test::direct_solve's discretisation (fixtures.h)
    opt.precision = GFPrecision::Float32;
    auto model_rw = std::make_shared<GFModel>(precompute_fem(m, nodule_fixed_vertices(m), nu, opt, nullptr, &setup));
    std::shared_ptr<const GFModel> model = model_rw;
    const std::vector<int> S = test::top_vertices(*model, 8);
    const double G = 1e4;
    const Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, S.size(), -1e-3);
    CapacitanceSolver cma(model, G);
    cma.set_constraints(S);
    const ContactSolution sol = cma.solve(u);
    ASSERT_TRUE(sol.tractions.allFinite()) << "nu = " << nu;
    EXPECT_GT(cma.capacitance_rcond(), 1e-8) << "nu = " << nu;
    const Eigen::Vector3d f = test::direct_solve(test::FemFixture{model_rw, setup}, G, S, u).force;
    EXPECT_LT((sol.force - f).norm(), 1e-5 * f.norm()) << "nu = " << nu;  // float32 GF storage
  }
}
