// Nondimensionalisation (thesis 2.2.5, footnote 9) and Poisson's-ratio stability.
#include <gtest/gtest.h>

#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/precompute/linear_elasticity.h"
#include "fixtures.h"

using namespace deformable_gf;

namespace {

std::vector<int> top(const GFModel& m, int count) {
  std::vector<int> ids = m.free;
  std::sort(ids.begin(), ids.end(), [&](int a, int b) { return m.mesh.vertices(2, a) > m.mesh.vertices(2, b); });
  ids.resize(count);
  return ids;
}

}  // namespace

TEST(Nondimensional, MetresAndMillimetresAndAnyShearModulusGiveTheSameForces) {
  const TriangleMesh m = nodule(2).mesh;
  TriangleMesh mm = m;
  mm.vertices *= 1000.0;  // the same object written in millimetres...
  TriangleMesh back = mm;
  back.vertices *= 0.001;  // ...and read with --scale 0.001
  auto a = std::make_shared<const GFModel>(precompute_fem(m, nodule_fixed_vertices(m), 0.4));
  auto b = std::make_shared<const GFModel>(precompute_fem(back, nodule_fixed_vertices(back), 0.4));
  const std::vector<int> S = top(*a, 6);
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
    opt.precision = GFPrecision::Float32;
    auto model = std::make_shared<const GFModel>(precompute_fem(m, nodule_fixed_vertices(m), nu, opt, nullptr, &setup));
    const std::vector<int> S = top(*model, 8);
    const double G = 1e4, L = model->length_scale_m;
    const Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, S.size(), -1e-3);
    CapacitanceSolver cma(model, G);
    cma.set_constraints(S);
    const ContactSolution sol = cma.solve(u);
    ASSERT_TRUE(sol.tractions.allFinite()) << "nu = " << nu;
    EXPECT_GT(cma.capacitance_rcond(), 1e-8) << "nu = " << nu;
    std::vector<int> dir = model->fixed;
    dir.insert(dir.end(), S.begin(), S.end());
    Eigen::Matrix3Xd vals = Eigen::Matrix3Xd::Zero(3, dir.size());
    vals.rightCols(S.size()) = u / L;
    Eigen::Matrix3Xd reac;
    solve_dirichlet(setup.K, dir, vals, Eigen::Matrix3Xd::Zero(3, setup.tets.nodes.cols()), &reac);
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < S.size(); ++i) f += reac.col(model->fixed.size() + i) * G * L * L;
    EXPECT_LT((sol.force - f).norm(), 1e-5 * f.norm()) << "nu = " << nu;  // float32 GF storage
  }
}
