// Stress: a long random walk of contact-set changes through the solver (updates,
// cache, drift guard), checked against fresh solves at sampled steps.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <random>
#include <set>

#include "deformable_gf/cma/capacitance_solver.h"
#include "fixtures.h"

using namespace deformable_gf;

namespace {
long rss_kib() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_maxrss;
}
}  // namespace

TEST(Stress, HundredThousandContactSetChangesStayAccurateAndBounded) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);  // 221 free vertices
  const GFModel& m = *f.model;
  CapacitanceSolver cma(f.model, 1e4);
  cma.set_inverse_cache(8u << 20, 4);
  std::mt19937 rng(2026);
  std::set<int> in;
  double worst_residual = 0, worst_error = 0;
  long rss_after_warmup = 0;
  const int steps = 100000;
  for (int step = 0; step < steps; ++step) {
    // grow towards 200 vertices and shrink back, a few vertices at a time
    const int target = 100 + static_cast<int>(99 * std::sin(step * 2e-3));
    const int n_change = std::uniform_int_distribution<int>(1, 3)(rng);
    for (int k = 0; k < n_change; ++k) {
      if (static_cast<int>(in.size()) < target) {
        in.insert(m.free[std::uniform_int_distribution<size_t>(0, m.free.size() - 1)(rng)]);
      } else if (in.size() > 1) {
        in.erase(std::next(in.begin(), std::uniform_int_distribution<size_t>(0, in.size() - 1)(rng)));
      }
    }
    const std::vector<int> S(in.begin(), in.end());
    cma.set_constraints(S);
    worst_residual = std::max(worst_residual, cma.inverse_residual());
    ASSERT_TRUE(std::isfinite(cma.inverse_residual()));
    if (step % 5000 == 0) {
      const Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, S.size(), -1e-3);
      CapacitanceSolver fresh(f.model, 1e4);
      fresh.set_constraints(S);
      const Eigen::Matrix3Xd a = cma.solve(u).tractions, b = fresh.solve(u).tractions;
      ASSERT_TRUE(a.allFinite());
      worst_error = std::max(worst_error, (a - b).norm() / b.norm());
    }
    if (step == 1000) rss_after_warmup = rss_kib();
  }
  EXPECT_LT(worst_residual, 1e-9);
  EXPECT_LT(worst_error, 1e-9);
  EXPECT_LT(rss_kib() - rss_after_warmup, 64 * 1024) << "memory grew by more than 64 MiB";
  const auto& c = cma.inverse_counters();
  std::printf("stress: %ld additions, %ld deletions, %ld refactorisations (%ld for drift); "
              "cache %ld hits, %ld near hits, %ld misses; worst residual %.2e, worst error %.2e\n",
              c.additions, c.deletions, c.refactorizations, c.drift_refactorizations, cma.inverse_cache()->counters().hits,
              cma.inverse_cache()->counters().near_hits, cma.inverse_cache()->counters().misses, worst_residual, worst_error);
}
