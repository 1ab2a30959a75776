// SupportFactor (the FEM peer baseline's kept factor + Schur complement) against an
// independent direct solve of the same constrained system: solve_dirichlet with the
// support and S prescribed, a fresh factorisation of the other DOFs.
#include <gtest/gtest.h>

#include "deformable_gf/precompute/linear_elasticity.h"
#include "deformable_gf/precompute/support_factor.h"
#include "fixtures.h"

using namespace deformable_gf;

namespace {

struct Direct {
  Eigen::Matrix3Xd u, reactions;
};

Direct direct(const test::FemFixture& f, const std::vector<int>& S, const Eigen::Matrix3Xd& uS) {
  const GFModel& m = *f.model;
  std::vector<int> dir = m.fixed;
  dir.insert(dir.end(), S.begin(), S.end());
  Eigen::Matrix3Xd vals = Eigen::Matrix3Xd::Zero(3, dir.size());
  vals.rightCols(S.size()) = uS;
  Eigen::Matrix3Xd reactions;
  const Eigen::Matrix3Xd u = solve_dirichlet(f.setup.K, dir, vals, Eigen::Matrix3Xd::Zero(3, f.setup.tets.nodes.cols()),
                                             &reactions);
  return {u, reactions.rightCols(S.size())};
}

double rel(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b) { return (a - b).norm() / b.norm(); }

}  // namespace

TEST(SupportFactor, SchurComplementSolveEqualsDirectSolve) {
  const auto& f = test::nodule_fixture(2, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const int N = static_cast<int>(f.setup.tets.nodes.cols());
  SupportFactor all(f.setup.K, m.fixed, N);  // every node recovered: the whole solution compared
  SupportFactor surface(f.setup.K, m.fixed, m.num_vertices());
  // two overlapping frames, so that the second reuses columns of the first
  const std::vector<std::vector<int>> frames = {{m.free[3], m.free[10], m.free[11], m.free[40]},
                                                {m.free[10], m.free[40], m.free[41]}};
  int reused = 0;
  for (const std::vector<int>& S : frames) {
    Eigen::Matrix3Xd uS(3, S.size());
    for (size_t i = 0; i < S.size(); ++i) uS.col(i) = Eigen::Vector3d(0.001 * i, -0.002, 0.003 - 0.001 * i);
    const Direct d = direct(f, S, uS);
    for (bool reuse : {false, true}) {
      const SupportFactor::Frame a = all.solve(S, uS, reuse);
      EXPECT_LT(rel(a.u, d.u), 1e-10) << "reuse " << reuse;
      EXPECT_LT(rel(a.reactions, d.reactions), 1e-10) << "reuse " << reuse;
      const SupportFactor::Frame s = surface.solve(S, uS, reuse);
      EXPECT_LT(rel(s.u, d.u.leftCols(m.num_vertices())), 1e-10);
      EXPECT_LT(rel(s.reactions, d.reactions), 1e-10);
      if (reuse) reused += 3 * static_cast<int>(S.size()) - s.solved_columns;
      else EXPECT_EQ(s.solved_columns, 3 * static_cast<int>(S.size()));
      for (size_t i = 0; i < S.size(); ++i) EXPECT_LT((s.u.col(S[i]) - uS.col(i)).norm(), 1e-12);
    }
  }
  EXPECT_EQ(reused, 6);  // the second frame's two shared vertices
  EXPECT_EQ(surface.kept_columns(), 15u);
  EXPECT_THROW(surface.solve({m.fixed[0]}, Eigen::Matrix3Xd::Zero(3, 1), false), std::invalid_argument);
  EXPECT_THROW(surface.solve({m.free[1], m.free[1]}, Eigen::Matrix3Xd::Zero(3, 2), false), std::invalid_argument);
  EXPECT_THROW(surface.solve({N - 1}, Eigen::Matrix3Xd::Zero(3, 1), false), std::invalid_argument);
  EXPECT_THROW(surface.solve({m.free[1]}, Eigen::Matrix3Xd::Zero(3, 2), false), std::invalid_argument);
}
