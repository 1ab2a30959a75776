// Scaling (benchmark suite): how each cost grows with the number of vertices n and of
// constrained vertices s; scripts/bench_report.py draws them log-log with fitted slopes.
//  - precompute time and peak memory vs n, FEM and BEM (small sizes; a child per run),
//    and the model file size vs n (save_model of the FEM model, float32);
//  - dense GF summation (the full deformation, eq. 2.15, O(n s)) vs n and s;
//  - capacitance factorisation (fresh inversion of C, O(s^3)) and a single-vertex
//    update (bordering, thesis 2.3, O(s^2)) vs s;
//  - dense vs fast summation (wavelet GFs, FastSummationSolver::sum_columns: sparse
//    wavelet-domain sum + one inverse FWT, 3.54) of the same 60 GF columns (the 20 top
//    vertices, random weights) vs n and vs the nonzeros per column (thesis Fig. 7.11), on
//    the nodule L = 2..5 (--quick 2..3) with GF columns for those 20 vertices only (FEM,
//    float32), eps = 0.01, 0.05, 0.2, 0.5; the inverse FWT alone is timed too (its share
//    per GF is 1/60 of it), and the wavelet-domain sum per GF is the rest.
// Medians [p25, p75] over repetitions. Writes scaling_precompute.csv, scaling_summation.csv,
// scaling_capacitance.csv, scaling_fast_summation.csv.
//   usage: bench_scaling [--quick] [--out DIR]
#include <sys/stat.h>

#include <random>

#include "bench_common.h"
#include "bench_scenes.h"
#include "deformable_gf/cma/fast_summation_solver.h"
#include "deformable_gf/model/model_file.h"
#include "deformable_gf/precompute/bem_precompute.h"

using namespace deformable_gf;
using namespace deformable_gf::bench;

namespace {

struct Run {
  bool ok;
  double seconds, peak_mib, file_mib;
};

struct Case {
  std::string name;
  TriangleMesh mesh;
};

Stats repeat_us(int reps, const std::function<void()>& setup, const std::function<void()>& f) {
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    if (setup) setup();
    t.push_back(time_seconds(f) * 1e6);
  }
  return stats(t);
}

void precompute(const Args& args, Csv& csv) {
  std::vector<Case> cases;
  for (int l = 1; l <= (args.quick ? 2 : 4); ++l) cases.push_back({"nodule L" + std::to_string(l), nodule(l).mesh});
  for (int l = 1; l <= (args.quick ? 1 : 3); ++l) cases.push_back({"icosphere L" + std::to_string(l), icosphere(l)});
  std::printf("| model | n | FEM [s] | FEM peak [MiB] | model file [MiB] | BEM [s] | BEM peak [MiB] |\n"
              "|---|---|---|---|---|---|---|\n");
  const std::string file = (args.out.empty() ? std::string("/tmp") : args.out) + "/scaling_model_" + std::to_string(getpid()) + ".h5";
  for (const Case& c : cases) {
    const std::vector<int> fixed = select_bottom_fraction(c.mesh, 2, 0.15);
    const Run fem = in_child<Run>([&](Run& r) {
      const auto t0 = Clock::now();
      const GFModel m = precompute_fem(c.mesh, fixed, 0.4, FemOptions{});
      r.seconds = seconds_since(t0);
      save_model(m, file);
      struct stat st{};
      stat(file.c_str(), &st);
      r.file_mib = st.st_size / (1024.0 * 1024.0);
    });
    const Run bem = in_child<Run>([&](Run& r) {
      const auto t0 = Clock::now();
      precompute_bem(c.mesh, fixed, 0.4, BemOptions{});
      r.seconds = seconds_since(t0);
    });
    std::remove(file.c_str());
    if (!fem.ok || !bem.ok) throw std::runtime_error("precompute of " + c.name + " failed");
    const int n = c.mesh.num_vertices();
    csv.row({c.name, num(n), "fem", num(fem.seconds), num(fem.peak_mib), num(fem.file_mib)});
    csv.row({c.name, num(n), "bem", num(bem.seconds), num(bem.peak_mib), ""});
    std::printf("| %s | %d | %.3f | %.0f | %.2f | %.3f | %.0f |\n", c.name.c_str(), n, fem.seconds, fem.peak_mib,
                fem.file_mib, bem.seconds, bem.peak_mib);
    std::fflush(stdout);
  }
}

void summation(const Args& args, Csv& csv, const std::vector<std::pair<std::string, FemScene>>& scenes) {
  std::printf("\n| model | n | s | full deformation sum [us] |\n|---|---|---|---|\n");
  for (const auto& [name, sc] : scenes) {
    const GFModel& m = *sc.model;
    for (int s : {1, 4, 16, 64}) {
      CapacitanceSolver cma(sc.model, 1e4);
      const std::vector<int> S = top_patch(m, s);
      cma.set_constraints(S);
      const ContactSolution sol = cma.solve(Eigen::Matrix3Xd::Constant(3, S.size(), -1e-4));
      Eigen::Matrix3Xd u;
      const Stats st = repeat_us(args.quick ? 10 : 50, nullptr, [&] { u = cma.displacements(sol); });
      csv.row({name, num(m.num_vertices()), num(s), num(st.median), num(st.p25), num(st.p75)});
      std::printf("| %s | %d | %d | %s |\n", name.c_str(), m.num_vertices(), s, fmt(st, 1, "%.1f").c_str());
    }
  }
}

void capacitance(const Args& args, Csv& csv, const std::string& name, const FemScene& sc) {
  const GFModel& m = *sc.model;
  std::printf("\n%s (n = %d): fresh inversion of C and adding one vertex to s - 1 (cache off)\n\n"
              "| s | fresh factorisation [us] | single-vertex update [us] | update / fresh |\n|---|---|---|---|\n",
              name.c_str(), m.num_vertices());
  const int reps = args.quick ? 5 : 15;
  for (int s : {4, 8, 16, 32, 64, 128, 256}) {
    if (s > static_cast<int>(m.free.size()) / 2) break;
    const std::vector<int> S = top_patch(m, s);
    const std::vector<int> S1(S.begin(), S.end() - 1);
    std::unique_ptr<CapacitanceSolver> cma;
    const Stats fresh = repeat_us(reps, [&] { cma = std::make_unique<CapacitanceSolver>(sc.model, 1e4); },
                                  [&] { cma->set_constraints(S); });
    CapacitanceSolver upd(sc.model, 1e4);
    upd.set_inverse_cache(0);
    const Stats add = repeat_us(reps, [&] { upd.set_constraints(S1); }, [&] { upd.set_constraints(S); });
    const long additions = upd.inverse_counters().additions;
    if (additions < reps) std::printf("(s = %d: the cost model refactored instead of updating in %ld of %d runs)\n", s,
                                      reps - additions, reps);
    csv.row({name, num(m.num_vertices()), num(s), num(fresh.median), num(fresh.p25), num(fresh.p75), num(add.median),
             num(add.p25), num(add.p75)});
    std::printf("| %d | %s | %s | %.2f |\n", s, fmt(fresh, 1, "%.1f").c_str(), fmt(add, 1, "%.1f").c_str(),
                add.median / fresh.median);
  }
}

void fast_summation(const Args& args, Csv& csv) {
  std::printf("\nDense vs fast summation of 60 GF columns (20 top vertices), per GF summed; medians [p25, p75]\n\n"
              "| model | n | eps | nonzero blocks per column | fast sum [us/GF] | of which the sparse sum [us/GF] | "
              "one inverse FWT [us] | dense sum [us/GF] | dense / fast |\n"
              "|---|---|---|---|---|---|---|---|---|\n");
  const int reps = args.quick ? 11 : 51;
  for (int l = 2; l <= (args.quick ? 3 : 5); ++l) {
    const std::string name = "nodule L" + std::to_string(l);
    const TriangleMesh mesh = nodule(l).mesh;
    const std::vector<int> fixed = select_bottom_fraction(mesh, 2, 0.15);
    const FemScene sc = fem_scene(mesh, 0.4, GFPrecision::Float32, fixed, nearest_top(mesh, fixed, 20));
    const GFModel& m = *sc.model;
    std::vector<Eigen::Index> cols;
    for (int v : m.columns)
      for (int a = 0; a < 3; ++a) cols.push_back(3 * m.free_index[v] + a);
    std::mt19937 rng(1);
    std::normal_distribution<double> N;
    Eigen::VectorXd x(cols.size());
    for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = N(rng);
    const double per_gf = 1e6 / cols.size();
    const SubdivisionHierarchy h = model_hierarchy(m);
    for (const WaveletScene& w : wavelet_scenes(m, h, {0.01, 0.05, 0.2, 0.5})) {
      FastSummationSolver fast(w.model, h, 1e4);
      std::vector<double> tf, td, ti;
      volatile double sink = 0;
      for (int r = 0; r < reps; ++r) {  // side by side, alternating
        Eigen::VectorXd a, b;
        tf.push_back(time_seconds([&] { a = fast.sum_columns(cols, x); }) * per_gf);
        td.push_back(time_seconds([&] { b = m.xi_pp.multiply_columns(cols, x); }) * per_gf);
        ti.push_back(time_seconds([&] { a = fast.sum_columns({}, Eigen::VectorXd(0)); }) * 1e6);  // the inverse FWT alone
        sink = sink + a(0) + b(0);
      }
      const Stats f = stats(tf), d = stats(td), i = stats(ti);
      const double sparse = f.median - i.median * per_gf / 1e6;  // the wavelet-domain sum alone, per GF
      const double nnz = static_cast<double>(w.model->wavelet->pp.nnz()) / m.columns.size();
      csv.row({name, num(m.num_vertices()), num(w.eps), num(nnz), num(f.median), num(f.p25), num(f.p75),
               num(d.median), num(d.p25), num(d.p75), num(i.median), num(sparse)});
      std::printf("| %s | %d | %g | %.0f | %s | %.3g | %.3g | %s | %.2f |\n", name.c_str(), m.num_vertices(), w.eps, nnz,
                  fmt(f, 1, "%.3g").c_str(), sparse, i.median, fmt(d, 1, "%.3g").c_str(), d.median / f.median);
      std::fflush(stdout);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = parse_args(argc, argv, "bench_scaling [--quick] [--out DIR]");
  try {
    Csv pre(args, "scaling_precompute", {"model", "n", "method", "seconds", "peak_mib", "file_mib"});
    Csv sum(args, "scaling_summation", {"model", "n", "s", "median_us", "p25_us", "p75_us"});
    Csv fsum(args, "scaling_fast_summation", {"model", "n", "eps", "nnz_per_column", "fast_median_us", "fast_p25_us",
                                              "fast_p75_us", "dense_median_us", "dense_p25_us", "dense_p75_us", "ifwt_us",
                                              "sparse_us"});
    Csv cap(args, "scaling_capacitance", {"model", "n", "s", "fresh_median_us", "fresh_p25_us", "fresh_p75_us",
                                          "update_median_us", "update_p25_us", "update_p75_us"});
    precompute(args, pre);
    std::vector<std::pair<std::string, FemScene>> scenes;
    for (int l = 2; l <= (args.quick ? 3 : 4); ++l)
      scenes.emplace_back("nodule L" + std::to_string(l), fem_scene(nodule(l).mesh, 0.4, GFPrecision::Float32));
    if (!args.quick) scenes.emplace_back("icosphere L3", fem_scene(icosphere(3), 0.4, GFPrecision::Float32));
    summation(args, sum, scenes);
    capacitance(args, cap, scenes.back().first, scenes.back().second);
    fast_summation(args, fsum);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_scaling: %s\n", e.what());
    return 1;
  }
  return 0;
}
