// Benchmark: FEM precompute run time against accuracy for element order (linear /
// quadratic tetrahedra) x interior density (TetGen's maximum tetrahedron volume) on one
// thin shape, the 10:1 cantilever of test/core/cantilever_beam.h (20 x 2 x 2 surface
// cells, clamped at x = 0, nu = 0.3). All GF columns of every free vertex, float64.
// Accuracy: the tip deflection under the tip-face hats against the Timoshenko beam
// (analytic), and the RMS (eq. 7.1) of Xi_pp against the run with quadratic tets and the
// finest interior (the converged reference of the same surface). Each run is a child
// process, so its peak RSS is its own; the reference is computed first, in a child of its
// own that stores it in a temporary file (the parent runs no BLAS or OpenMP: a child
// forked after they started threads can hang).
//
// usage: bench_element_order [--quick]   (--quick: the two coarsest interiors only)
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "bench_common.h"
#include "cantilever_beam.h"
#include "deformable_gf/precompute/fem_precompute.h"

using namespace deformable_gf;
using Clock = std::chrono::steady_clock;

namespace {

struct Run {
  bool ok = false;
  int nodes = 0, tets = 0;
  double mesh = 0, factor = 0, solve = 0, total = 0, peak_mib = 0, tip_ratio = 0, rms = 0;
};

GFModel compute(const test::CantileverBeam& beam, ElementOrder order, double max_volume, double nu, FemReport* rep) {
  FemOptions opt;
  opt.element = order;
  opt.tet.max_volume = max_volume;
  opt.precision = GFPrecision::Float64;
  return precompute_fem(beam.surface, beam.fixed, nu, opt, rep);
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = bench::parse_args(argc, argv, "bench_element_order [--quick]").quick;
  const double nu = 0.3;
  const test::CantileverBeam beam = test::cantilever_beam({20, 2, 2});
  std::vector<double> volumes = {2e-5, 2.5e-6};  // m^3 (the beam is 1 m long)
  if (!quick) volumes.insert(volumes.end(), {3e-7, 6e-8});
  // the reference: quadratic tets, finest interior
  const std::string ref_path = "/tmp/bench_element_order_ref_" + std::to_string(getpid()) + ".bin";
  const Eigen::Index n3 = 3 * static_cast<Eigen::Index>(beam.surface.num_vertices() - beam.fixed.size());
  const Run made = bench::in_child<Run>([&](Run&) {
    const Eigen::MatrixXd xi = compute(beam, ElementOrder::Quadratic, volumes.back(), nu, nullptr).xi_pp.to_double();
    std::ofstream(ref_path, std::ios::binary).write(reinterpret_cast<const char*>(xi.data()), xi.size() * sizeof(double));
  });
  Eigen::MatrixXd ref(n3, n3);
  std::ifstream in(ref_path, std::ios::binary);
  if (!made.ok || !in.read(reinterpret_cast<char*>(ref.data()), ref.size() * sizeof(double))) {
    std::fprintf(stderr, "bench_element_order: the reference run failed\n");
    return 1;
  }
  std::remove(ref_path.c_str());
  std::printf("cantilever 1 x 0.1 x 0.1, %d surface vertices, %zu free; reference: quadratic, max volume %.1e\n\n",
              beam.surface.num_vertices(), beam.surface.num_vertices() - beam.fixed.size(), volumes.back());
  std::printf("| element | max tet volume [m^3] | tets | nodes | mesh + assemble [s] | factor [s] | columns [s] | "
              "total [s] | peak [MiB] | tip deflection / Timoshenko | Xi_pp RMS vs reference |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (ElementOrder order : {ElementOrder::Linear, ElementOrder::Quadratic})
    for (double v : volumes) {
      const Run r = bench::in_child<Run>([&](Run& r) {
        FemReport rep;
        const auto t0 = Clock::now();
        const GFModel m = compute(beam, order, v, nu, &rep);
        r.total = bench::seconds_since(t0);
        r.nodes = rep.tet_nodes;
        r.tets = rep.tets;
        r.mesh = rep.mesh_seconds + rep.assemble_seconds;
        r.factor = rep.factor_seconds;
        r.solve = rep.solve_seconds;
        r.tip_ratio = beam.tip_deflection(m) / beam.beam_deflection(nu);
        r.rms = (m.xi_pp.to_double() - ref).norm() / ref.norm();
      });
      if (!r.ok) {
        std::printf("| %s | %.1e | failed |\n", element_order_name(order), v);
        continue;
      }
      std::printf("| %s | %.1e | %d | %d | %.2f | %.2f | %.2f | %.2f | %.0f | %.4f | %.4f |\n", element_order_name(order), v,
                  r.tets, r.nodes, r.mesh, r.factor, r.solve, r.total, r.peak_mib, r.tip_ratio, r.rms);
      std::fflush(stdout);
    }
  return 0;
}
