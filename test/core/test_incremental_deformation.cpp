// Temporal coherence (eq. 2.20-2.21) against full re-summation.
#include <gtest/gtest.h>

#include <random>

#include "deformable_gf/cma/incremental_deformation.h"
#include "fixtures.h"

using namespace deformable_gf;

TEST(IncrementalDeformation, EqualsFullSummationAndSkipsWhatDidNotChange) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float32);
  CapacitanceSolver cma(f.model, 2e4);
  IncrementalDeformation inc;
  std::mt19937 rng(3);
  const std::vector<int> T = {f.model->free[10], f.model->free[11]};
  const Eigen::Matrix3Xd pT = Eigen::Matrix3Xd::Constant(3, 2, 30.0);
  for (int step = 0; step < 40; ++step) {
    std::vector<int> S;
    const int s = 1 + step % 7;
    for (int k = 0; k < s; ++k) S.push_back(f.model->free[40 + 3 * k + (step / 7) % 3]);
    cma.set_constraints(S);
    const ContactSolution sol = cma.solve(Eigen::Matrix3Xd::Random(3, s) * 1e-3, T, pT);
    const Eigen::Matrix3Xd& u = inc.update(cma, sol);
    const Eigen::Matrix3Xd full = cma.displacements(sol);
    ASSERT_LT((u - full).norm(), 1e-12 * full.norm()) << "step " << step;
    // same loads again: nothing to sum
    inc.update(cma, sol);
    EXPECT_EQ(inc.columns_summed(), 0);
  }
  // Only u_S changes with S and T fixed: the T columns are skipped.
  const std::vector<int> S = {f.model->free[50], f.model->free[60]};
  cma.set_constraints(S);
  inc.update(cma, cma.solve(Eigen::Matrix3Xd::Constant(3, 2, -1e-3), T, pT));
  const ContactSolution sol = cma.solve(Eigen::Matrix3Xd::Constant(3, 2, -2e-3), T, pT);
  const Eigen::Matrix3Xd& u = inc.update(cma, sol);
  EXPECT_EQ(inc.columns_summed(), 6);
  EXPECT_LT((u - cma.displacements(sol)).norm(), 1e-12 * u.norm());
  const double loaded = u.norm();  // u aliases the state, which the next update overwrites
  // Release: every previously loaded column is summed once more, to zero.
  cma.set_constraints({});
  const Eigen::Matrix3Xd& rest = inc.update(cma, cma.solve(Eigen::Matrix3Xd(3, 0)));
  EXPECT_EQ(inc.columns_summed(), 12);
  EXPECT_LT(rest.norm(), 1e-12 * loaded);
}
