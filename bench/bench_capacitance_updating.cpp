// Benchmark of capacitance inverse updating against fresh inversion (thesis Tables
// 7.1-7.4, 2.3.7), side by side in one run on a FEM GF model (Loop sphere, 642
// vertices, float32 GFs, the SPD path). Times are medians [p25, p75] in microseconds.
//   usage: bench_capacitance_updating
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <memory>
#include <vector>

#include "deformable_gf/capacitance/cost_model.h"
#include "deformable_gf/capacitance/principal_inverse.h"
#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/mesh/vertex_selection.h"
#include "deformable_gf/precompute/fem_precompute.h"

using namespace deformable_gf;
using Clock = std::chrono::steady_clock;

namespace {

struct Stats {
  double median, p25, p75;
};

Stats time_it(int reps, const std::function<void()>& setup, const std::function<void()>& f) {
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    setup();
    const auto t0 = Clock::now();
    f();
    t.push_back(std::chrono::duration<double>(Clock::now() - t0).count() * 1e6);
  }
  std::sort(t.begin(), t.end());
  auto q = [&](double p) { return t[static_cast<size_t>(p * (t.size() - 1) + 0.5)]; };
  return {q(0.5), q(0.25), q(0.75)};
}

const char* fmt(const Stats& s) {
  static char buf[8][64];
  static int k = 0;
  k = (k + 1) % 8;
  std::snprintf(buf[k], sizeof buf[k], "%.1f [%.1f, %.1f]", s.median, s.p25, s.p75);
  return buf[k];
}

}  // namespace

int main() {
  TriangleMesh ico = icosahedron();
  ico.vertices *= 0.05;
  const TriangleMesh mesh = loop_subdivide(ico, 3).mesh;
  auto model = std::make_shared<const GFModel>(precompute_fem(mesh, select_bottom_fraction(mesh, 2, 0.15), 0.4));
  const GFModel& m = *model;
  // contact patch order: free vertices by distance from the top
  int top = m.free[0];
  for (int v : m.free) if (m.mesh.vertices(2, v) > m.mesh.vertices(2, top)) top = v;
  std::vector<int> order = m.free;
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return (m.mesh.vertices.col(a) - m.mesh.vertices.col(top)).norm() < (m.mesh.vertices.col(b) - m.mesh.vertices.col(top)).norm();
  });
  auto scalar = [&](int begin, int end) {
    std::vector<Eigen::Index> idx;
    for (int i = begin; i < end; ++i)
      for (int k = 0; k < 3; ++k) idx.push_back(3 * m.free_index()[order[i]] + k);
    return idx;
  };
  auto block = [&m](const std::vector<Eigen::Index>& r, const std::vector<Eigen::Index>& c) {
    Eigen::MatrixXd b = m.xi_pp.gather(r, c);
    for (size_t j = 0; j < c.size(); ++j) b.col(j) /= m.areas(m.free[c[j] / 3]);
    return b;
  };
  PrincipalInverse::Options opt;
  opt.symmetric_positive_definite = true;
  opt.drift_tolerance = 1e300;   // time the update formulae alone
  opt.cost.c3 = 1.0;             // and never let the cost model switch to refactoring
  opt.cost.d1 = opt.cost.d3 = opt.cost.d0 = 0;
  PrincipalInverse inv(block, opt);

  std::printf("## Capacitance inversion, solve and GF summation (%d vertices, %zu free; cf. thesis Table 7.1)\n\n",
              m.num_vertices(), m.free.size());
  std::printf("| s (vertices) | fresh inversion of C [us] | solve p = C^-1 y [us] | full GF summation [us] |\n|---|---|---|---|\n");
  CapacitanceSolver cma(model, 1e4);
  cma.set_inverse_cache(0);
  for (int s : {10, 20, 40, 100}) {
    const std::vector<Eigen::Index> I = scalar(0, s);
    const Stats tf = time_it(s == 100 ? 30 : 200, [] {}, [&] { inv.reset(I); });
    std::vector<int> S(order.begin(), order.begin() + s);
    cma.set_constraints(S);
    const Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, s, -1e-3);
    ContactSolution sol;
    const Stats ts = time_it(500, [] {}, [&] { sol = cma.solve(u); });
    Eigen::Matrix3Xd d;
    const Stats tg = time_it(100, [] {}, [&] { d = cma.displacements(sol); });
    std::printf("| %d | %s | %s | %s |\n", s, fmt(tf), fmt(ts), fmt(tg));
  }

  std::printf("\n## Updating to s2 vertices vs fresh inversion of s2 (cf. thesis Tables 7.2-7.4)\n\n");
  std::printf("Adding s+ vertices to an inverse of s2 - s+, or deleting s- from s2 + s-; ratio = update / fresh.\n\n");
  std::printf("| s2 | s+ or s- | add [us] | ratio | delete [us] | ratio |\n|---|---|---|---|---|---|\n");
  const CostModel calibrated = CostModel::calibrate(true);
  for (int s2 : {20, 40, 100}) {
    const std::vector<Eigen::Index> I2 = scalar(0, s2);
    const Stats fresh = time_it(s2 == 100 ? 30 : 100, [] {}, [&] { inv.reset(I2); });
    double add_break = -1, del_break = -1;
    for (int d : {1, 2, 4, 8, 16, 32}) {
      if (d >= s2) break;
      const std::vector<Eigen::Index> base_add = scalar(0, s2 - d), extra = scalar(s2 - d, s2);
      const Stats ta = time_it(30, [&] { inv.reset(base_add); }, [&] { inv.update(extra, {}); });
      const std::vector<Eigen::Index> base_del = scalar(0, s2 + d), gone = scalar(s2, s2 + d);
      const Stats td = time_it(30, [&] { inv.reset(base_del); }, [&] { inv.update({}, gone); });
      const double ra = ta.median / fresh.median, rd = td.median / fresh.median;
      if (ra >= 1 && add_break < 0) add_break = static_cast<double>(d) / s2;
      if (rd >= 1 && del_break < 0) del_break = static_cast<double>(d) / s2;
      std::printf("| %d | %d | %s | %.2f | %s | %.2f |\n", s2, d, fmt(ta), ra, fmt(td), rd);
    }
    // predicted break-even from the calibrated cost model: smallest r with update >= fresh
    double pa = -1, pd = -1;
    const double n2 = 3.0 * s2;
    for (int d3 = 1; d3 <= static_cast<int>(n2); ++d3) {
      if (pa < 0 && calibrated.update_seconds(n2 - d3, d3, 0) >= calibrated.refactor_seconds(n2)) pa = d3 / n2;
      if (pd < 0 && calibrated.update_seconds(n2, 0, d3) >= calibrated.refactor_seconds(n2)) pd = d3 / n2;
    }
    auto r = [](double v, const char* none) {
      static char b[2][32];
      static int k = 0;
      k ^= 1;
      if (v < 0) std::snprintf(b[k], sizeof b[k], "%s", none);
      else std::snprintf(b[k], sizeof b[k], "%.2f", v);
      return b[k];
    };
    std::printf("| %d | break-even r = s/s2 | measured %s | predicted %s | measured %s | predicted %s |\n", s2,
                r(add_break, "> largest tested"), r(pa, "none (< 1)"), r(del_break, "> largest tested"),
                r(pd, "none"));
  }
  std::printf("\nThesis (2.3.7): predicted break-even r < 0.12 for addition, r- < 0.095 for deletion; "
              "2001 Java at 450 MHz: LU of s = 100 took 310 ms, adding one node to s2 = 100 took 36 ms.\n");
  return 0;
}
