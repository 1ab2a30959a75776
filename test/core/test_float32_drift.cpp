// Sequential updating on float32 GF storage (found by bench_stability): the stored GFs
// are reciprocal only to float rounding, and the SPD path must invert one symmetric
// matrix throughout, or the drift guard refactors after nearly every update.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "deformable_gf/cma/capacitance_solver.h"
#include "fixtures.h"

using namespace deformable_gf;

TEST(Float32Drift, UpdatesOnFloat32StorageStayBelowTheDriftToleranceWithoutRefactoring) {
  const auto& f = test::nodule_fixture(2, GFPrecision::Float32);
  const GFModel& m = *f.model;
  CapacitanceSolver cma(f.model, 1e4);
  cma.set_inverse_cache(0);
  std::mt19937 rng(11);
  std::set<int> in;
  double worst = 0;
  for (int step = 0; step < 1500; ++step) {
    const int target = 13 + static_cast<int>(12 * std::sin(step * 0.01));
    if (static_cast<int>(in.size()) < target)
      in.insert(m.free[std::uniform_int_distribution<size_t>(0, m.free.size() - 1)(rng)]);
    else if (in.size() > 1)
      in.erase(std::next(in.begin(), std::uniform_int_distribution<size_t>(0, in.size() - 1)(rng)));
    const std::vector<int> S(in.begin(), in.end());
    cma.set_constraints(S);
    if (step % 100 == 0) {
      const Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, S.size(), -1e-4);
      CapacitanceSolver fresh(f.model, 1e4);
      fresh.set_constraints(S);
      const Eigen::Matrix3Xd a = cma.solve(u).tractions, b = fresh.solve(u).tractions;
      worst = std::max(worst, (a - b).norm() / b.norm());
    }
  }
  const auto& c = cma.inverse_counters();
  EXPECT_GT(c.additions, 500);
  EXPECT_EQ(c.drift_refactorizations, 0) << "of " << c.additions + c.deletions << " updates";
  EXPECT_LT(cma.inverse_residual(), 1e-9);
  EXPECT_LT(worst, 1e-9);
}
