// Scaling (benchmark suite): how each cost grows with the number of vertices n and of
// constrained vertices s; scripts/bench_report.py draws them log-log with fitted slopes.
//  - precompute time and peak memory vs n, FEM (by each column method: solves, schur) and
//    BEM (small sizes; a child per run), and the model file size vs n (save_model of the
//    FEM model, float32);
//  - dense GF summation (the full deformation, eq. 2.15, O(n s)) vs n and s;
//  - capacitance factorisation (fresh inversion of C, O(s^3)) and a single-vertex
//    update (bordering, thesis 2.3, O(s^2)) vs s;
//  - dense vs fast summation (wavelet GFs, FastSummationSolver::sum_columns: sparse
//    wavelet-domain sum + one inverse FWT, 3.54) of the same 60 GF columns (the 20 top
//    vertices, random weights) vs n and vs the nonzeros per column (thesis Fig. 7.11), on
//    the nodule L = 2..5 (--quick 2..3) with GF columns for those 20 vertices only (FEM,
//    float32), eps = 0.01, 0.05, 0.2, 0.5; the inverse FWT alone is timed too (its share
//    per GF is 1/60 of it), and the wavelet-domain sum per GF is the rest;
//  - the dense sum at the memory limit: the single-thread streaming read bandwidth of this
//    machine (a 256 MiB buffer, read before each cold sum, which flushes the caches and
//    samples the bandwidth beside the sum), then the sum of 3s float32 GF columns of 3n
//    rows as bytes of GF entries read per second and as a fraction of that bandwidth, cold
//    and hot (the same sum repeated), n = 1,026 .. 40,962, s = 10 and 100 (--quick:
//    n = 10,242, s = 100), for
//    the previous kernel (one double axpy per column), the blocked kernel's portable path
//    and the path GFMatrix::multiply_columns takes on this CPU, side by side. Only the
//    sum's memory traffic matters there, so the matrices are synthetic (random entries);
//  - the full-surface deformation rate at s = 100 of the remeshed bunny (10,242 vertices,
//    GF columns for the 100 contact vertices only; --quick: nodule L3, s = 20): capacitance
//    solve + displacements of every vertex, dense and by fast summation of wavelet GFs at
//    several eps, each with its RMS error against the direct FEM solve of the same BVP.
// Medians [p25, p75] over repetitions. Writes scaling_precompute.csv, scaling_summation.csv,
// scaling_capacitance.csv, scaling_fast_summation.csv, scaling_bandwidth.csv,
// full_deformation.csv and summary_bench_scaling.json (dense_sum_bandwidth_fraction: the
// n = 10,242, s = 100, cold row of multiply_columns; full_deformation_10k_s100_hz and _rms:
// the fastest path at <= 5 % RMS error; full_deformation_10k_s100_dense_hz and _rms).
//   usage: bench_scaling [--quick] [--only-dense-sum] [--out DIR]
//   (--only-dense-sum: the last two parts only)
#include <sys/stat.h>

#include <random>

#include "bench_bandwidth.h"
#include "bench_common.h"
#include "bench_scenes.h"
#include "deformable_gf/multires/fast_summation_solver.h"
#include "deformable_gf/model/dense_sum_kernel.h"
#include "deformable_gf/io/model_file.h"
#include "deformable_gf/precompute/bem_precompute.h"

using namespace deformable_gf;
using namespace deformable_gf::bench;

namespace {

struct Run {
  bool ok;
  double seconds, peak_mib, file_mib;
  int kept_dofs, reads;  // FemReport's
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
  std::printf("FEM by each column method (FemOptions::column_method; \"auto picks\": the one the default, "
              "`--fem-columns auto`, resolves to for the model), all columns; BEM; peaks of a child process per "
              "run.\n\n"
              "| model | n | FEM solves [s] | FEM solves peak [MiB] | FEM schur [s] | FEM schur peak [MiB] | "
              "FEM forward [s] | FEM forward peak [MiB] | auto picks | model file [MiB] | BEM [s] | BEM peak [MiB] |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  const std::string file = (args.out.empty() ? std::string("/tmp") : args.out) + "/scaling_model_" + std::to_string(getpid()) + ".h5";
  for (const Case& c : cases) {
    const std::vector<int> fixed = select_bottom_fraction(c.mesh, 2, 0.15);
    std::vector<Run> fem;
    for (FemColumnMethod method : {FemColumnMethod::Solves, FemColumnMethod::Schur, FemColumnMethod::Forward})
      fem.push_back(in_child<Run>([&](Run& r) {
        FemOptions opt;
        opt.column_method = method;
        FemReport rep;
        const auto t0 = Clock::now();
        const GFModel m = precompute_fem(c.mesh, fixed, 0.4, opt, &rep);
        r.seconds = seconds_since(t0);
        r.kept_dofs = rep.kept_dofs;
        r.reads = rep.reads;
        save_model(m, file);
        struct stat st{};
        stat(file.c_str(), &st);
        r.file_mib = st.st_size / (1024.0 * 1024.0);
      }));
    const Run bem = in_child<Run>([&](Run& r) {
      const auto t0 = Clock::now();
      precompute_bem(c.mesh, fixed, 0.4, BemOptions{});
      r.seconds = seconds_since(t0);
    });
    std::remove(file.c_str());
    if (!fem[0].ok || !fem[1].ok || !fem[2].ok || !bem.ok) throw std::runtime_error("precompute of " + c.name + " failed");
    const int n = c.mesh.num_vertices();
    const long long columns = 3LL * (n - static_cast<long long>(fixed.size()));
    const char* pick = fem_column_method_name(
        choose_column_method(FemColumnMethod::Auto, 0, fem[0].kept_dofs, fem[0].reads, columns, false, nullptr));
    csv.row({c.name, num(n), "fem solves", num(fem[0].seconds), num(fem[0].peak_mib), num(fem[0].file_mib)});
    csv.row({c.name, num(n), "fem schur", num(fem[1].seconds), num(fem[1].peak_mib), num(fem[1].file_mib)});
    csv.row({c.name, num(n), "fem forward", num(fem[2].seconds), num(fem[2].peak_mib), num(fem[2].file_mib)});
    csv.row({c.name, num(n), "bem", num(bem.seconds), num(bem.peak_mib), ""});
    std::printf("| %s | %d | %.3f | %.0f | %.3f | %.0f | %.3f | %.0f | %s | %.2f | %.3f | %.0f |\n", c.name.c_str(), n,
                fem[0].seconds, fem[0].peak_mib, fem[1].seconds, fem[1].peak_mib, fem[2].seconds, fem[2].peak_mib, pick,
                fem[1].file_mib, bem.seconds, bem.peak_mib);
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
      for (int a = 0; a < 3; ++a) cols.push_back(3 * m.free_index()[v] + a);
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

// The previous dense sum, kept as the reference row: one double axpy per column.
Eigen::VectorXd axpy_sum(const Eigen::MatrixXf& m, const std::vector<Eigen::Index>& cols, const Eigen::VectorXd& x) {
  Eigen::VectorXd y = Eigen::VectorXd::Zero(m.rows());
  for (size_t c = 0; c < cols.size(); ++c) y.noalias() += x(c) * m.col(cols[c]).cast<double>();
  return y;
}

/// One summary value and its note (bench_common.h's Summary writes them).
struct SummaryItem {
  std::string key;
  double value;
  std::string note;
};

// Returns the fraction of the n = 10,242, s = 100, cold multiply_columns row.
double bandwidth(const Args& args, Csv& csv) {
  const StreamBuffer buf(size_t(256) << 20);
  // one stream against four side by side (the 4 columns of a pass); flushes read four
  std::vector<double> one, four, discard;
  buf.timed_read(1, discard);
  for (int r = 0; r < (args.quick ? 2 : 5); ++r) {
    buf.timed_read(1, one);
    buf.timed_read(4, four);
  }
  std::printf("\nDense GF sum at the memory limit. Streaming read bandwidth of one thread over a %zu MiB buffer in "
              "16 MiB pieces: %.1f GB/s as one stream, %.1f GB/s as four side by side (medians over %zu pieces). "
              "Every cold sum follows a read of that buffer as four streams (the flush); the median bandwidth of "
              "the pieces of a row's flushes is the row's reference (the machine is shared: it varies with the "
              "load). Times are the thread's CPU time (a preempted run counts only the time it ran). The kernel "
              "on this CPU: %s. Synthetic float32 GFs of 3n rows, 3s columns; GB/s = GF bytes "
              "read per sum / time; hot: the same sum repeated at once (beyond the last-level cache it still "
              "streams from memory). Medians [p25, p75].\n\n"
              "| n | s | GF bytes per sum [MB] | kernel | cold [us] | cold [GB/s] | hot [us] | hot [GB/s] | "
              "streaming read beside [GB/s] | cold / streaming | hot / streaming |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|\n",
              buf.bytes() >> 20, stats(one).median / 1e9, stats(four).median / 1e9, one.size(),
              to_string(dense_sum_auto_path()));
  const int reps = args.quick ? 5 : 15;
  const std::vector<int> sizes = args.quick ? std::vector<int>{10242} : std::vector<int>{1026, 2562, 10242, 40962};
  const std::vector<int> svals = args.quick ? std::vector<int>{100} : std::vector<int>{10, 100};
  double key = NAN;
  std::mt19937 rng(3);
  std::normal_distribution<double> N;
  for (int n : sizes) {
    const int smax = *std::max_element(svals.begin(), svals.end());
    const GFMatrix g(Eigen::MatrixXf(Eigen::MatrixXf::Random(3 * n, 3 * smax)));
    const Eigen::MatrixXf& m = std::get<Eigen::MatrixXf>(g.data());
    for (int s : svals) {
      std::vector<Eigen::Index> cols(3 * s);
      for (int c = 0; c < 3 * s; ++c) cols[c] = c;
      Eigen::VectorXd x(cols.size());
      for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = N(rng);
      std::vector<const float*> ptr;
      for (Eigen::Index c : cols) ptr.push_back(m.data() + c * m.rows());
      const std::vector<std::pair<std::string, std::function<Eigen::VectorXd()>>> kernels = {
          {"one axpy per column (previous)", [&] { return axpy_sum(m, cols, x); }},
          {"blocked portable", [&] {
             Eigen::VectorXd y = Eigen::VectorXd::Zero(m.rows());
             dense_column_sum(ptr.data(), x.data(), ptr.size(), m.rows(), y.data(), DenseSumPath::Portable);
             return y;
           }},
          {std::string("blocked ") + to_string(dense_sum_auto_path()) + " (multiply_columns)",
           [&] { return g.multiply_columns(cols, x); }}};
      // the kernels agree (double sums of the same floats)
      const Eigen::VectorXd y0 = kernels[0].second();
      for (const auto& k : kernels)
        if ((k.second() - y0).norm() > 1e-12 * y0.norm()) throw std::logic_error(k.first + " differs from the axpy sum");
      std::vector<std::vector<double>> cold(kernels.size()), hot(kernels.size()), stream(kernels.size());
      Eigen::VectorXd y;
      for (int r = 0; r < reps; ++r)  // side by side, alternating
        for (size_t k = 0; k < kernels.size(); ++k) {
          buf.timed_read(4, stream[k]);
          cold[k].push_back(thread_seconds([&] { y = kernels[k].second(); }));
          hot[k].push_back(thread_seconds([&] { y = kernels[k].second(); }));
        }
      const double bytes = 4.0 * m.rows() * cols.size();
      for (size_t k = 0; k < kernels.size(); ++k) {
        const Stats c = stats(cold[k]), h = stats(hot[k]);
        const double cg = bytes / c.median, hg = bytes / h.median, bw = stats(stream[k]).median;
        csv.row({num(n), num(s), kernels[k].first, num(bytes), num(bw / 1e9), num(c.median * 1e6), num(c.p25 * 1e6),
                 num(c.p75 * 1e6), num(cg / bw), num(h.median * 1e6), num(h.p25 * 1e6), num(h.p75 * 1e6),
                 num(hg / bw)});
        std::printf("| %d | %d | %.1f | %s | %s | %.1f | %s | %.1f | %.1f | %.2f | %.2f |\n", n, s, bytes / 1e6,
                    kernels[k].first.c_str(), fmt(c, 1e6, "%.1f").c_str(), cg / 1e9, fmt(h, 1e6, "%.1f").c_str(),
                    hg / 1e9, bw / 1e9, cg / bw, hg / bw);
        if (n == 10242 && s == 100 && k + 1 == kernels.size()) key = cg / bw;
      }
      std::fflush(stdout);
    }
  }
  return key;
}

// Full-surface deformation (capacitance solve + displacements of every vertex) at s
// contact vertices, dense and by fast summation, against the direct FEM solve.
std::vector<SummaryItem> full_deformation(const Args& args, Csv& csv) {
  std::vector<int> fixed;
  TriangleMesh mesh;
  std::string name;
  int s = 100;
  if (args.quick) {
    mesh = nodule(3).mesh;
    fixed = select_bottom_fraction(mesh, 2, 0.15);
    name = "nodule L3";
    s = 20;
  } else {
    mesh = bunny_10k(fixed);
    name = "bunny 10k";
  }
  const double G = 1e4, max_rms = 0.05;
  const FemScene sc = fem_scene(mesh, 0.4, GFPrecision::Float32, fixed, nearest_top(mesh, fixed, s));
  const GFModel& m = *sc.model;
  const std::vector<int> S = m.columns;  // every vertex with GF columns is in contact
  Eigen::Matrix3Xd uS = Eigen::Matrix3Xd::Zero(3, S.size());
  uS.row(2).setConstant(-1e-3 * bounds(m).size);  // pressed down
  const DirectSolution ref = direct_solve(sc, G, S, uS);
  auto rms = [&](const Eigen::Matrix3Xd& u) { return (u - ref.u).norm() / ref.u.norm(); };
  const int reps = args.quick ? 11 : 51;
  std::printf("\n%s (n = %d, GF columns for the %zu contact vertices only): full-surface deformation at s = %zu, "
              "capacitance solve + displacements of all vertices, %d repetitions; RMS error of u against the direct "
              "FEM solve (same tet mesh)\n\n| path | per frame [ms] | rate [Hz] | RMS error |\n|---|---|---|---|\n",
              name.c_str(), m.num_vertices(), S.size(), S.size(), reps);
  struct Row {
    std::string path;
    double hz, rms;
  };
  std::vector<Row> rows;
  auto report = [&](const std::string& path, const std::vector<double>& t, double err) {
    const Stats q = stats(t);
    rows.push_back({path, 1 / q.median, err});
    csv.row({name, num(m.num_vertices()), num(S.size()), path, num(q.median * 1e3), num(q.p25 * 1e3),
             num(q.p75 * 1e3), num(1 / q.median), num(err)});
    std::printf("| %s | %s | %.0f | %.2g |\n", path.c_str(), fmt(q, 1e3, "%.3g").c_str(), 1 / q.median, err);
    std::fflush(stdout);
  };
  {
    CapacitanceSolver cma(sc.model, G);
    cma.set_constraints(S);
    std::vector<double> t;
    Eigen::Matrix3Xd u;
    for (int r = 0; r < reps; ++r) t.push_back(time_seconds([&] { u = cma.displacements(cma.solve(uS)); }));
    report(std::string("dense (") + to_string(dense_sum_auto_path()) + ")", t, rms(u));
  }
  const SubdivisionHierarchy h = model_hierarchy(m);
  for (const WaveletScene& w : wavelet_scenes(m, h, {0.002, 0.005, 0.01, 0.02, 0.05})) {
    FastSummationSolver fs(w.model, h, G);
    try {
      fs.set_constraints(S);
    } catch (const SingularCapacitanceError&) {
      std::printf("| fast summation (%s) | refused (singular capacitance) | | |\n", w.name.c_str());
      continue;
    }
    std::vector<double> t;
    Eigen::Matrix3Xd u;
    for (int r = 0; r < reps; ++r) t.push_back(time_seconds([&] { u = fs.displacements(fs.solve(uS)); }));
    report("fast summation (" + w.name + ")", t, rms(u));
  }
  const Row* best = nullptr;
  for (const Row& r : rows)
    if (r.rms <= max_rms && (!best || r.hz > best->hz)) best = &r;
  const std::string where = args.quick ? "quick run: " + name + ", s = " + std::to_string(S.size()) + " (not the 10k model); "
                                       : name + ", s = " + std::to_string(S.size()) + "; ";
  std::vector<SummaryItem> out;
  out.push_back({"full_deformation_10k_s100_hz", best ? best->hz : NAN,
                 where + (best ? best->path + ", the fastest path at <= 5 % RMS error" : "no path at <= 5 % RMS error")});
  out.push_back({"full_deformation_10k_s100_rms", best ? best->rms : NAN, "RMS error of that path against the direct FEM solve"});
  out.push_back({"full_deformation_10k_s100_dense_hz", rows[0].hz, where + rows[0].path});
  out.push_back({"full_deformation_10k_s100_dense_rms", rows[0].rms, "RMS error of the dense path against the direct FEM solve"});
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  bool only_dense = false;
  const Args args = parse_args(argc, argv, "bench_scaling [--quick] [--only-dense-sum] [--out DIR]", [&](int i) {
    if (std::strcmp(argv[i], "--only-dense-sum")) return -1;
    only_dense = true;
    return 0;
  });
  try {
    if (!only_dense) {
      Csv pre(args, "scaling_precompute", {"model", "n", "method", "seconds", "peak_mib", "file_mib"});
      Csv sum(args, "scaling_summation", {"model", "n", "s", "median_us", "p25_us", "p75_us"});
      Csv fsum(args, "scaling_fast_summation", {"model", "n", "eps", "nnz_per_column", "fast_median_us", "fast_p25_us",
                                                "fast_p75_us", "dense_median_us", "dense_p25_us", "dense_p75_us",
                                                "ifwt_us", "sparse_us"});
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
    }
    Csv band(args, "scaling_bandwidth", {"n", "s", "kernel", "gf_bytes", "stream_gbps", "cold_median_us", "cold_p25_us",
                                         "cold_p75_us", "cold_fraction", "hot_median_us", "hot_p25_us", "hot_p75_us",
                                         "hot_fraction"});
    Csv full(args, "full_deformation", {"model", "n", "s", "path", "median_ms", "p25_ms", "p75_ms", "hz", "rms"});
    const double fraction = bandwidth(args, band);
    std::vector<SummaryItem> items = {
        {"dense_sum_bandwidth_fraction", fraction,
         std::string(args.quick ? "quick run; " : "") + "synthetic float32 GFs, n = 10242, s = 100, cold, " +
             to_string(dense_sum_auto_path()) + " path, over the single-thread streaming read bandwidth"}};
    for (SummaryItem& it : full_deformation(args, full)) items.push_back(std::move(it));
    Summary summary(args, "bench_scaling");
    for (const SummaryItem& it : items) summary.set(it.key, it.value, it.note);
    summary.write();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_scaling: %s\n", e.what());
    return 1;
  }
  return 0;
}
