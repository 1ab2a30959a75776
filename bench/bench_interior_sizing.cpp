// Benchmark: FEM precompute cost against accuracy for the interior sizing (uniform: the
// surface's spacing everywhere; graded: TetGen's sizing function, fine at the contactable
// vertices and coarser away from them) on a large surface with contactable patches of
// growing size — the measurement behind gf_precompute's default (--interior default).
// A small and a large surface: the 1,026-vertex nodule and the remeshed bunny (5,122
// vertices), each with its bottom 5 % held, nu = 0.4; each patch is the free vertices
// nearest the top, nested. Accuracy: the contactable compliance (the 3 x 3 diagonal
// blocks of Xi) at probe vertices (the smallest patch and every 20th vertex of the
// largest, which is a quarter of the free vertices: the default's limit) against a
// uniform interior of 0.6 of the spacing (the finer reference of test_fem_graded.cpp).
// Each run is a child process: its peak RSS is its own. --quick: the nodule only.
//
// usage: bench_interior_sizing [--quick]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <string>
#include <vector>

#include "bench_common.h"
#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/mesh/off_file.h"
#include "deformable_gf/mesh/vertex_selection.h"
#include "deformable_gf/model/model_health.h"
#include "deformable_gf/precompute/fem_precompute.h"

using namespace deformable_gf;

namespace {

constexpr int kMaxProbes = 256;

struct Run {
  bool ok = false;
  int nodes = 0, tets = 0;
  double total = 0, factor = 0, peak_mib = 0;
  double blocks[9 * kMaxProbes] = {};  // the probes' diagonal compliance blocks
};

Run compute(const TriangleMesh& s, const std::vector<int>& fixed, const std::vector<int>& columns,
            const std::vector<int>& probes, InteriorSizing sizing, double max_volume) {
  return bench::in_child<Run>([&](Run& r) {
    FemOptions o;
    // linear tets: this bench measures interior sizing, not the element order (bench_element_order)
    o.element = ElementOrder::Linear;
    o.columns.vertices = columns;
    o.interior = sizing;
    o.tet.max_volume = max_volume;
    FemReport rep;
    const auto t0 = bench::Clock::now();
    const GFModel m = precompute_fem(s, fixed, 0.4, o, &rep);
    r.total = bench::seconds_since(t0);
    r.factor = rep.factor_seconds;
    r.nodes = rep.tet_nodes;
    r.tets = rep.tets;
    const Eigen::MatrixXd C = compliance_block(m, probes);
    for (size_t p = 0; p < probes.size(); ++p)
      for (int i = 0; i < 9; ++i) r.blocks[9 * p + i] = C(3 * p + i % 3, 3 * p + i / 3);
  });
}

double difference(const Run& a, const Run& ref, size_t probes) {
  double d = 0, n = 0;
  for (size_t i = 0; i < 9 * probes; ++i) d += std::pow(a.blocks[i] - ref.blocks[i], 2), n += std::pow(ref.blocks[i], 2);
  return std::sqrt(d / n);
}

}  // namespace

// One surface's table; false if its reference run failed.
bool table(const TriangleMesh& s, const std::string& name, int up) {
  const std::vector<int> fixed = select_bottom_fraction(s, up, 0.05);
  // patch centre: the highest vertex; patches: the free vertices nearest it
  int top = 0;
  for (int v = 0; v < s.num_vertices(); ++v)
    if (s.vertices(up, v) > s.vertices(up, top)) top = v;
  std::vector<int> order;
  for (int v = 0; v < s.num_vertices(); ++v)
    if (!std::binary_search(fixed.begin(), fixed.end(), v)) order.push_back(v);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return (s.vertices.col(a) - s.vertices.col(top)).squaredNorm() < (s.vertices.col(b) - s.vertices.col(top)).squaredNorm();
  });
  const std::vector<double> fractions = {0.01, 0.05, 0.25};
  std::vector<int> probes(order.begin(), order.begin() + std::max<size_t>(1, fractions[0] * order.size()));
  const size_t largest = static_cast<size_t>(fractions.back() * order.size());
  for (size_t i = probes.size(); i < largest && probes.size() < kMaxProbes; i += 20) probes.push_back(order[i]);
  std::sort(probes.begin(), probes.end());
  const double fine_volume = std::pow(0.6, 3) * default_max_volume(s);  // 0.6 of the default's edge
  const Run ref = compute(s, fixed, probes, probes, InteriorSizing::Uniform, fine_volume);
  if (!ref.ok) {
    std::fprintf(stderr, "bench_interior_sizing: %s: the reference run failed\n", name.c_str());
    return false;
  }
  std::printf("%s, bottom 5 %% held (%zu), %zu free; %zu probe vertices; reference: uniform at 0.6 of the spacing, "
              "%d nodes, %.1f s, %.0f MiB\n\n",
              name.c_str(), fixed.size(), order.size(), probes.size(), ref.nodes, ref.total, ref.peak_mib);
  std::printf("| contactable | interior | tets | nodes | factor [s] | total [s] | peak [MiB] | compliance vs reference | "
              "graded / uniform: nodes, time, peak |\n|---|---|---|---|---|---|---|---|---|\n");
  for (double f : fractions) {
    std::vector<int> patch(order.begin(), order.begin() + static_cast<size_t>(f * order.size()));
    patch.insert(patch.end(), probes.begin(), probes.end());  // the probes need their columns
    std::sort(patch.begin(), patch.end());
    patch.erase(std::unique(patch.begin(), patch.end()), patch.end());
    Run runs[2];
    const InteriorSizing sizing[2] = {InteriorSizing::Uniform, InteriorSizing::Graded};
    for (int k = 0; k < 2; ++k) {
      runs[k] = compute(s, fixed, patch, probes, sizing[k], 0);
      const Run& r = runs[k];
      if (!r.ok) {
        std::printf("| %zu (%.0f %%) | %s | failed |\n", patch.size(), 100 * f, k ? "graded" : "uniform");
        continue;
      }
      std::string ratio = "";
      if (k == 1 && runs[0].ok) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "%.2f, %.2f, %.2f", double(r.nodes) / runs[0].nodes, r.total / runs[0].total,
                      r.peak_mib / runs[0].peak_mib);
        ratio = buf;
      }
      std::printf("| %zu (%.0f %%) | %s | %d | %d | %.2f | %.2f | %.0f | %.2f %% | %s |\n", patch.size(), 100 * f,
                  k ? "graded" : "uniform", r.tets, r.nodes, r.factor, r.total, r.peak_mib,
                  100 * difference(r, ref, probes.size()), ratio.c_str());
      std::fflush(stdout);
    }
  }
  std::printf("\n");
  return true;
}

int main(int argc, char** argv) {
  const bool quick = bench::parse_args(argc, argv, "bench_interior_sizing [--quick]").quick;
  std::printf("%s\n", bench::use_blas_threads(1).c_str());
  for (int model = 0; model < (quick ? 1 : 2); ++model) {
    TriangleMesh s;
    std::string name;
    int up = 2;
    if (model == 0) {
      s = nodule(4).mesh;
      name = "nodule (1,026 vertices, 5 cm)";
    } else {
      s = read_off(std::string(DGF_SOURCE_DIR) + "/data/bunny_remeshed_5122.off");
      s.vertices *= 0.01;  // the bunny in metres, as tools.md precomputes it
      name = "bunny_remeshed_5122 (5,122 vertices, scale 0.01)";
      up = 1;
    }
    if (!table(s, name, up)) return 1;
  }
  std::printf("The compliance column is the RMS difference of the probes' blocks from the reference's. gf_precompute's "
              "default interior (resolve_interior_sizing) is graded for a surface of %d or more vertices with a "
              "contactable subset of at most a quarter of its free vertices, uniform otherwise.\n",
              kGradedDefaultVertices);
  return 0;
}
