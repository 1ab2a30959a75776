// Benchmark: FEM and BEM precompute side by side (a Table 7.7-like table): vertices,
// tetrahedra (FEM), total precompute time, the share of it spent factorising (CHOLMOD
// LLT for FEM, LAPACK LU for BEM), the BEM/FEM time ratio, and peak memory. Each run is a
// child process, so its peak RSS is its own. All GF columns of every free vertex. FEM runs
// with the default options, so its column method is what `auto` picks (named per row;
// bench_fem_columns compares the methods).
//
// usage: bench_precompute_methods [--quick]   (--quick: nodule levels 1-3 and a 642-vertex sphere)
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "bench_common.h"
#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/mesh/vertex_selection.h"
#include "deformable_gf/precompute/bem_precompute.h"
#include "deformable_gf/precompute/fem_precompute.h"

using namespace deformable_gf;
using Clock = std::chrono::steady_clock;

namespace {

struct Run {
  bool ok = false;
  int tets = 0;
  char method[8] = {};  // FemReport::column_method (FEM)
  double total = 0, factor = 0, peak_mib = 0;
};

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  struct Case {
    std::string name;
    TriangleMesh mesh;
  };
  std::vector<Case> cases;
  for (int l = 1; l <= (quick ? 3 : 4); ++l) cases.push_back({"nodule L" + std::to_string(l), nodule(l).mesh});
  TriangleMesh ico = icosahedron();
  ico.vertices *= 0.05;
  for (int l = 3; l <= (quick ? 3 : 4); ++l)
    cases.push_back({"icosphere L" + std::to_string(l), loop_subdivide(ico, l).mesh});
  const double nu = 0.4;
  std::printf("FEM columns: the column method the default (`--fem-columns auto`) picked for the model; the dense "
              "work of schur (the inverse of the surface block) and forward (the reads' forward solves) counts as "
              "columns, not as factorisation.\n\n");
  std::printf("| model | vertices | free | FEM tets | FEM columns | FEM time [s] | FEM factor share | FEM peak [MiB] | "
              "BEM time [s] | BEM factor share | BEM peak [MiB] | BEM/FEM time |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : cases) {
    const std::vector<int> fixed = select_bottom_fraction(c.mesh, 2, 0.15);
    const Run fem = bench::in_child<Run>([&](Run& r) {
      FemReport rep;
      const auto t0 = Clock::now();
      precompute_fem(c.mesh, fixed, nu, FemOptions{}, &rep);
      r.total = since(t0);
      r.factor = rep.factor_seconds;
      r.tets = rep.tets;
      std::snprintf(r.method, sizeof r.method, "%s", rep.column_method.c_str());
    });
    const Run bem = bench::in_child<Run>([&](Run& r) {
      BemReport rep;
      const auto t0 = Clock::now();
      precompute_bem(c.mesh, fixed, nu, BemOptions{}, &rep);
      r.total = since(t0);
      r.factor = rep.factor_seconds;
    });
    if (!fem.ok || !bem.ok) {
      std::printf("| %s | failed |\n", c.name.c_str());
      continue;
    }
    std::printf("| %s | %d | %zu | %d | %s | %.2f | %.0f%% | %.0f | %.2f | %.0f%% | %.0f | %.2f |\n", c.name.c_str(),
                c.mesh.num_vertices(), c.mesh.num_vertices() - fixed.size(), fem.tets, fem.method, fem.total,
                100 * fem.factor / fem.total, fem.peak_mib, bem.total, 100 * bem.factor / bem.total, bem.peak_mib,
                bem.total / fem.total);
    std::fflush(stdout);
  }
  return 0;
}
