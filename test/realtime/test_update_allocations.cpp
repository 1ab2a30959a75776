// The capacitance update on the haptic path allocates nothing once its workspaces have
// grown to the largest constraint set seen, and stays equal to a fresh solve.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <vector>

#include "../core/fixtures.h"
#include "count_malloc.h"
#include "deformable_gf/cma/capacitance_solver.h"

using namespace deformable_gf;

namespace {

// A contact walk as a tool sliding over a patch produces: one vertex joins, one leaves,
// s stays near `s`; every set is new to the solver's inverse (no cache).
std::vector<std::vector<int>> sliding_walk(const GFModel& m, int s, int steps) {
  std::vector<int> patch(m.free.begin(), m.free.end());
  std::sort(patch.begin(), patch.end(), [&](int a, int b) { return m.mesh.vertices(2, a) > m.mesh.vertices(2, b); });
  patch.resize(static_cast<size_t>(s + steps));  // the highest free vertices
  std::vector<std::vector<int>> walk;
  std::vector<int> S(patch.begin(), patch.begin() + s);
  walk.push_back(S);
  for (int k = 0; k < steps; ++k) {
    S.push_back(patch[static_cast<size_t>(s + k)]);  // a vertex joins ...
    walk.push_back(S);
    S.erase(S.begin());  // ... and one leaves
    walk.push_back(S);
  }
  return walk;
}

long allocations_of_walk(CapacitanceSolver& cma, const std::vector<std::vector<int>>& walk,
                         const std::vector<Eigen::Matrix3Xd>& normals, bool normal_only, bool report) {
  long total = 0;
  for (size_t i = 0; i < walk.size(); ++i) {
    test::AllocationCounter counter;
    if (normal_only) cma.set_constraints({}, walk[i], normals[i]);
    else cma.set_constraints(walk[i]);
    total += counter.count();
    if (report && counter.count()) ADD_FAILURE() << "step " << i << " allocated " << counter.count() << " times";
  }
  return total;
}

void check_walk(bool normal_only) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float32);
  const GFModel& m = *f.model;
  const auto walk = sliding_walk(m, 10, 40);
  const Eigen::Matrix3Xd vn = vertex_normals(m.mesh);
  std::vector<Eigen::Matrix3Xd> normals;
  for (const auto& S : walk) {
    Eigen::Matrix3Xd n(3, S.size());
    for (size_t j = 0; j < S.size(); ++j) n.col(j) = vn.col(S[j]);
    normals.push_back(n);
  }
  CapacitanceSolver cma(f.model, 1e4);
  cma.set_inverse_cache(0);
  allocations_of_walk(cma, walk, normals, normal_only, false);  // warm-up: workspaces grow here
  const long before = cma.inverse_counters().additions + cma.inverse_counters().deletions;
  EXPECT_EQ(allocations_of_walk(cma, walk, normals, normal_only, true), 0) << "heap allocations on the update path";
  EXPECT_GT(cma.inverse_counters().additions + cma.inverse_counters().deletions - before,
            static_cast<long>(walk.size()) - 2)
      << "the walk was not served by updates";
  // the updated inverse is the fresh one
  const std::vector<int>& S = walk.back();
  CapacitanceSolver fresh(f.model, 1e4);
  const Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, S.size(), -1e-4);
  ContactSolution a, b;
  if (normal_only) {
    fresh.set_constraints({}, S, normals.back());
    const Eigen::VectorXd un = Eigen::VectorXd::Constant(S.size(), -1e-4);
    a = cma.solve(Eigen::Matrix3Xd(3, 0), un, {}, Eigen::Matrix3Xd(3, 0));
    b = fresh.solve(Eigen::Matrix3Xd(3, 0), un, {}, Eigen::Matrix3Xd(3, 0));
  } else {
    fresh.set_constraints(S);
    a = cma.solve(u);
    b = fresh.solve(u);
  }
  EXPECT_LT((a.tractions - b.tractions).norm(), 1e-9 * b.tractions.norm());
  EXPECT_GT(b.force.norm(), 0.0);
}

}  // namespace

TEST(RealtimeUpdate, OneVertexContactChangesAllocateNothing) { check_walk(false); }

TEST(RealtimeUpdate, OneVertexNormalContactChangesAllocateNothing) { check_walk(true); }

// The counter itself works (a test that cannot fail proves nothing).
TEST(RealtimeUpdate, CounterSeesAllocations) {
  test::AllocationCounter counter;
  std::vector<double> v(1000);
  v[3] = 1;
  EXPECT_GE(counter.count(), 1) << v[3];
}
