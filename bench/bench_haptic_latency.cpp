// Haptic latency under load (benchmark suite), two tables.
// 1. The whole haptic step when contact changes, what a 1 kHz loop needs on a contact
// change: the Bullet query of the tool against the object (the vertex broadphase's
// AABB tree for the vertices near the tool, then RigidTool::gap_along for each of them,
// as solve_unilateral_contact's first pass does), the capacitance update for a change of
// one vertex (CapacitanceSolver::set_constraints: s -> s + 1 on even steps, "add", and
// back, "delete"), and the force (solve of the prescribed displacements delta n from the
// gaps, and its force). The set alternates between two fixed sets, so that every step is
// exactly a one-vertex change; the query's gaps give u_S. Inverse cache off (each change
// a sequential update, thesis 2.3) and on (set_inverse_cache default: every change after
// the first two is an exact hit, 2.3.8). p50/p99/p99.9/max over 10^6 steps for s = 1, 10
// (5 x 10^5 each of add and delete) and 2 x 10^5 for s = 100 (10^5 each, enough for a
// p99.9): an s = 100 step takes 2-5 x 10^2 us with today's update, so 10^6 of them for
// each of the 6 cases (3 models, cache off and on) would add about half an hour to the
// suite. --quick: 2,000. The graphics thread (below) runs concurrently on the other core.
// 2. Buffer evaluation only, no contact change: N steps (10^6; --quick 10^4) of the
// collision check of the tool against the s active contact vertices through Bullet
// (signed distance; a vertex the tool left would end the contact) and the force and
// torque of the local buffer model (thesis 4.1, from the maintained C^-1): what the
// loop does between contact changes. Measured with the graphics thread idle ("alone",
// 1/10 of the steps) and running.
// The concurrent "graphics" thread runs contact solves (Bullet, node-based unilateral
// contact 5.3, the CMA with sequential updating) and the full deformation sum, frame
// after frame, on its own solver over the same model. Steps run back to back (no
// sleeping), each timed; s = 1, 10, 100 sticking contact vertices. BLAS/LAPACK run
// single-threaded (openblas_set_num_threads(1), as the library's real-time threads).
// Representations (table 2): "dense" GFs, and wavelet GFs at several eps (compress_gf).
// With wavelet GFs the buffer model comes from the capacitance of the compressed GFs and
// the graphics thread runs the fast-summation CMA (FastSummationSolver: capacitance
// set-up by selective reconstruction, solve, full deformation by fast summation) on the
// vertices inside the ball (one pass: the unilateral-contact iteration takes the dense
// solver). Table 1 uses dense GFs.
// Models: nodule L4 (1,026 vertices, every column), icosphere L4 (2,562; columns of the
// top 35%) and the remeshed bunny (10,242 vertices; columns of the vertices the graphics
// ball and the haptic patch reach, thesis 2.1.6). --quick: nodule L3, dense and eps 0.2.
// Writes haptic_step.csv, haptic_latency.csv (one row per case), haptic_latency_hist.csv
// (log bins) and summary_bench_haptic_latency.json (haptic_step_p99_us: the whole step,
// 10k model, s = 10, cache off, add and delete).
//   usage: bench_haptic_latency [--quick] [--no-10k] [--out DIR]
#include <pthread.h>

#include <atomic>
#include <cstring>
#include <thread>

#include "bench_common.h"
#include "bench_scenes.h"
#include "deformable_gf/multires/fast_summation_solver.h"
#include "deformable_gf/contact/haptic_buffer.h"
#include "deformable_gf/contact/unilateral_contact.h"
#include "deformable_gf/contact/vertex_broadphase.h"

using namespace deformable_gf;
using namespace deformable_gf::bench;

namespace {

void pin_to_cpu(int cpu) {
  const unsigned n = std::thread::hardware_concurrency();
  if (n < 2) return;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu % n, &set);
  pthread_setaffinity_np(pthread_self(), sizeof set, &set);  // best effort
}

struct Representation {
  std::string name;
  std::shared_ptr<const GFModel> model;
  const SubdivisionHierarchy* hierarchy = nullptr;  ///< set: wavelet GFs (fast-summation graphics loop)
};

/// The graphics ball of radius r at frame k: scraping to and fro across the top.
Eigen::Vector3d graphics_ball(long k, double size, double top, double r) {
  const double a = 0.5 + 0.5 * std::sin(0.05 * k);
  return {(-0.1 + 0.2 * a) * size, 0, top + r - 0.04 * size};
}

// The graphics loop: a ball scraping across the top, contact solve + full deformation.
void graphics_loop(const Representation& rep, std::atomic<bool>& run, std::atomic<long>& frames) {
  pin_to_cpu(1);
  const GFModel& m = *rep.model;
  const Eigen::Vector3d hi = bounds(m).hi;
  const double size = bounds(m).size, r = 0.3 * size, L = m.length_scale_m;
  std::unique_ptr<CapacitanceSolver> cma;
  std::unique_ptr<FastSummationSolver> fast;
  if (rep.hierarchy) fast = std::make_unique<FastSummationSolver>(rep.model, *rep.hierarchy, 1e4);
  else cma = std::make_unique<CapacitanceSolver>(rep.model, 1e4);
  const ContactOptions opt = loop_contact_options(m, ContactMode::Sticking);
  const std::vector<int>& ids = m.columns.empty() ? m.free : m.columns;
  std::vector<RigidTool> tools{RigidTool::sphere(r)};
  std::vector<int> warm;
  Eigen::Matrix3Xd u;
  for (long k = 0; run.load(std::memory_order_relaxed); ++k) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = graphics_ball(k, size, hi.z(), r);
    tools[0].set_pose(T);
    try {
      if (cma) {
        const ContactResult res = solve_unilateral_contact(*cma, tools, opt, warm);
        warm = res.vertices;
        u = cma->displacements(res.solution);
      } else {  // wavelet: the vertices inside the ball pushed onto its surface
        std::vector<int> S;
        std::vector<Eigen::Vector3d> target;
        for (int v : ids) {
          const Eigen::Vector3d x = L * m.mesh.vertices.col(v);
          const auto q = tools[0].query(x);
          if (q.signed_distance < 0) {
            S.push_back(v);
            target.push_back(q.surface_point - x);
          }
        }
        Eigen::Matrix3Xd uS(3, S.size());
        for (size_t i = 0; i < S.size(); ++i) uS.col(i) = target[i];
        fast->set_constraints(S);
        u = fast->displacements(fast->solve(uS));
      }
    } catch (const std::exception&) {
      warm.clear();  // a refused frame keeps the last state, as the node does
    }
    frames.fetch_add(1, std::memory_order_relaxed);
  }
}

struct Result {
  Stats st;
  std::vector<double> t_ns;
  long frames = 0;
};

Result haptic_run(const Representation& rep, int s, long steps, bool with_graphics) {
  const std::shared_ptr<const GFModel>& model = rep.model;
  const GFModel& m = *model;
  const double L = m.length_scale_m, size = bounds(m).size;
  // s sticking contact vertices around the top, pressed 1% of the size by a ball
  const std::vector<int> S = top_patch(m, s);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int v : S) c += L * m.mesh.vertices.col(v) / S.size();
  double reach = 0;
  for (int v : S) reach = std::max(reach, (L * m.mesh.vertices.col(v) - c).norm());
  const double r = std::max(0.1 * size, 2 * reach);
  RigidTool ball = RigidTool::sphere(r);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = c + Eigen::Vector3d(0, 0, r - 0.01 * size);
  ball.set_pose(T);
  CapacitanceSolver cma(model, 1e4);
  cma.set_constraints(S);
  Eigen::Matrix3Xd uS(3, S.size());
  for (size_t i = 0; i < S.size(); ++i) uS.col(i) = ball.query(L * m.mesh.vertices.col(S[i])).surface_point - L * m.mesh.vertices.col(S[i]);
  const ContactSolution sol = cma.solve(uS);
  const HapticBuffer buf = make_haptic_buffer(cma, sol, std::vector<int>(S.size(), 0), {T.translation()});
  Eigen::Matrix3Xd xs(3, S.size());
  for (size_t i = 0; i < S.size(); ++i) xs.col(i) = L * m.mesh.vertices.col(S[i]) + uS.col(i);

  std::atomic<bool> run{true};
  std::atomic<long> frames{0};
  std::thread gfx;
  if (with_graphics) gfx = std::thread(graphics_loop, std::cref(rep), std::ref(run), std::ref(frames));
  pin_to_cpu(0);
  // let the graphics loop finish its first frame (solver set-up and first contact solve):
  // on the 10k bunny that took longer than a whole s = 1 run of 10^6 steps (about 0.2 s),
  // which then ran next to 1 graphics frame instead of a loaded core
  for (int w = 0; with_graphics && frames.load() == 0 && w < 600; ++w)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  Result res;
  res.t_ns.reserve(steps);
  Eigen::Vector3d p = T.translation(), F, tau;
  double sink = 0;
  for (long k = 0; k < steps; ++k) {
    p.x() = T.translation().x() + 1e-4 * size * std::sin(1e-3 * k);  // the device moves
    const auto t0 = Clock::now();
    Eigen::Isometry3d Tk = T;
    Tk.translation() = p;
    ball.set_pose(Tk);
    int released = 0;
    for (Eigen::Index i = 0; i < xs.cols(); ++i) released += ball.query(xs.col(i)).signed_distance > 1e-6 * size;
    render_haptic_buffer(buf, &p, &F, &tau);
    const auto t1 = Clock::now();
    sink += F.z() + released;
    res.t_ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
  }
  run = false;
  if (gfx.joinable()) gfx.join();
  res.frames = frames.load();
  res.st = stats(res.t_ns);
  if (!std::isfinite(sink)) throw std::runtime_error("non-finite haptic force");
  return res;
}


/// The whole step's timings: every step, and its parts (query, update, solve + force).
struct StepResult {
  std::vector<double> t_ns[2];  ///< add (s -> s + 1) and delete steps
  std::vector<double> query_ns, update_ns, solve_ns;
  long frames = 0, cache_hits = 0;
  double candidates = 0;  ///< vertices near the tool per step (mean)
};

StepResult whole_step_run(const Representation& rep, int s, long steps, bool cache) {
  const GFModel& m = *rep.model;
  const double L = m.length_scale_m, size = bounds(m).size;
  // the s + 1 column vertices nearest the top; the step alternates between all of them and the first s
  const std::vector<int> S1 = top_patch(m, s + 1);
  const std::vector<int> S(S1.begin(), S1.begin() + s);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int v : S1) c += L * m.mesh.vertices.col(v) / S1.size();
  double reach = 0;
  for (int v : S1) reach = std::max(reach, (L * m.mesh.vertices.col(v) - c).norm());
  const double r = std::max(0.1 * size, 2 * reach), margin = 0.01 * size;
  RigidTool ball = RigidTool::sphere(r);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = c + Eigen::Vector3d(0, 0, r - 0.01 * size);
  const VertexBroadphase bp(m);
  const Eigen::Matrix3Xd X = L * m.mesh.vertices;
  CapacitanceSolver cma(rep.model, 1e4);
  if (!cache) cma.set_inverse_cache(0);
  cma.set_constraints(S);
  // buffers of the loop, allocated once
  std::vector<int> near;
  near.reserve(m.num_vertices());
  std::vector<double> gap(m.num_vertices(), 0.0);
  Eigen::Matrix3Xd u[2] = {Eigen::Matrix3Xd(3, s + 1), Eigen::Matrix3Xd(3, s)};
  const std::vector<int>* sets[2] = {&S1, &S};

  std::atomic<bool> run{true};
  std::atomic<long> frames{0};
  std::thread gfx(graphics_loop, std::cref(rep), std::ref(run), std::ref(frames));
  pin_to_cpu(0);
  for (int w = 0; frames.load() == 0 && w < 600; ++w) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  StepResult res;
  for (auto& t : res.t_ns) t.reserve(steps / 2 + 1);
  res.query_ns.reserve(steps);
  res.update_ns.reserve(steps);
  res.solve_ns.reserve(steps);
  const long warmup = 100;  // the first changes fill the cache and the allocator's pools
  double sink = 0, cand = 0;
  for (long k = -warmup; k < steps; ++k) {
    const int kind = static_cast<int>(k & 1);  // 0: add, 1: delete
    Eigen::Isometry3d Tk = T;
    Tk.translation().x() += 1e-4 * size * std::sin(1e-3 * k);  // the device moves
    const auto t0 = Clock::now();
    ball.set_pose(Tk);
    Eigen::Vector3d lo, hi;
    ball.bounds(lo, hi);
    near.clear();
    bp.query(lo, hi, margin, near);
    for (int v : near) {
      const std::optional<double> g = m.has_column(v) ? ball.gap_along(X.col(v), bp.rest_normals().col(v), margin)
                                                      : std::nullopt;
      gap[v] = g ? *g : 0.0;
    }
    const auto t1 = Clock::now();
    const std::vector<int>& set = *sets[kind];
    cma.set_constraints(set);
    const auto t2 = Clock::now();
    for (size_t i = 0; i < set.size(); ++i) u[kind].col(i) = gap[set[i]] * bp.rest_normals().col(set[i]);
    const ContactSolution sol = cma.solve(u[kind]);
    const Eigen::Vector3d F = sol.force;
    const auto t3 = Clock::now();
    sink += F.z();
    if (k < 0) continue;
    cand += near.size();
    auto ns = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::nano>(b - a).count(); };
    res.t_ns[kind].push_back(ns(t0, t3));
    res.query_ns.push_back(ns(t0, t1));
    res.update_ns.push_back(ns(t1, t2));
    res.solve_ns.push_back(ns(t2, t3));
  }
  run = false;
  gfx.join();
  res.frames = frames.load();
  res.candidates = cand / std::max(1L, steps);
  if (cma.inverse_cache()) res.cache_hits = cma.inverse_cache()->counters().hits;
  if (!std::isfinite(sink)) throw std::runtime_error("non-finite haptic force");
  return res;
}


/// Table 1: the whole step for s = 1, 10, 100, cache off and on, on every model.
void whole_step_table(const std::vector<std::pair<std::string, std::shared_ptr<const GFModel>>>& models, bool quick,
                      Csv& csv, Summary& summary) {
  std::printf("## The whole step when contact changes\n\nBullet query (broadphase + gap of every column vertex near "
              "the tool) + capacitance update of a one-vertex change (add s -> s + 1 / delete back, alternating) + "
              "solve + force; dense GFs; graphics thread running. Parts: medians of the query, the update "
              "(set_constraints) and the solve + force.\n\n"
              "| model | vertices | s | inverse cache | change | steps | p50 [us] | p99 [us] | p99.9 [us] | max [us] | "
              "query / update / solve p50 [us] | vertices near the tool | cache hits | graphics frames |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  double key = NAN;
  std::string key_model;
  for (const auto& [name, model] : models)
    for (int s : {1, 10, 100})
      for (bool cache : {false, true}) {
        const long steps = quick ? 2000 : (s < 100 ? 1000000 : 200000);
        const auto t0 = Clock::now();
        const StepResult r = whole_step_run({"dense", model, nullptr}, s, steps, cache);
        const double secs = seconds_since(t0);
        std::vector<double> all = r.t_ns[0];
        all.insert(all.end(), r.t_ns[1].begin(), r.t_ns[1].end());
        const Stats q = stats(r.query_ns), u = stats(r.update_ns), v = stats(r.solve_ns);
        const char* names[3] = {"add + delete", "add (s -> s + 1)", "delete (s + 1 -> s)"};
        for (int c = 0; c < 3; ++c) {
          const Stats st = stats(c == 0 ? all : r.t_ns[c - 1]);
          char parts[96] = "";
          if (c == 0) std::snprintf(parts, sizeof parts, "%.2f / %.2f / %.2f", q.median / 1e3, u.median / 1e3, v.median / 1e3);
          std::printf("| %s | %d | %d | %s | %s | %zu | %.2f | %.2f | %.2f | %.1f | %s | %.0f | %ld | %ld |\n",
                      name.c_str(), model->num_vertices(), s, cache ? "on" : "off", names[c], st.count,
                      st.median / 1e3, st.p99 / 1e3, st.p999 / 1e3, st.max / 1e3, parts, r.candidates, r.cache_hits,
                      r.frames);
          csv.row({name, num(model->num_vertices()), num(s), cache ? "on" : "off", c == 0 ? "both" : c == 1 ? "add" : "delete",
                   num(st.count), num(st.median / 1e3), num(st.p99 / 1e3), num(st.p999 / 1e3), num(st.max / 1e3),
                   num(q.median / 1e3), num(u.median / 1e3), num(v.median / 1e3), num(r.candidates), num(r.cache_hits),
                   num(r.frames), num(secs)});
          // the headline: the largest model (the 10k bunny in the full run), s = 10, cache off
          if (c == 0 && s == 10 && !cache) {
            key = st.p99 / 1e3;
            key_model = name + " (" + std::to_string(model->num_vertices()) + " vertices)";
          }
        }
        std::fflush(stdout);
      }
  summary.set("haptic_step_p99_us", key,
              "p99 of the whole haptic step (Bullet query + one-vertex capacitance update, add and delete, + solve "
              "and force), s = 10, inverse cache off, graphics thread running, " + key_model + (quick ? ", --quick" : ""));
}

}  // namespace

int main(int argc, char** argv) {
  bool big = true;
  const Args args = parse_args(argc, argv, "bench_haptic_latency [--quick] [--no-10k] [--out DIR]", [&](int i) {
    if (std::strcmp(argv[i], "--no-10k")) return -1;
    big = false;
    return 0;
  });
  try {
    Csv csv(args, "haptic_latency", {"model", "vertices", "representation", "s", "graphics", "steps", "graphics_frames",
                                     "p50_us", "p99_us", "max_us", "seconds"});
    Csv hist(args, "haptic_latency_hist", {"model", "representation", "s", "bin_lo_us", "bin_hi_us", "count"});
    struct Model {
      std::string name;
      FemScene scene;
      std::unique_ptr<SubdivisionHierarchy> hierarchy;
      std::vector<WaveletScene> wavelet;
    };
    std::vector<Model> models;
    const long steps = args.quick ? 10000 : 1000000;
    const std::string blas = use_blas_threads(1);  // the real-time threads' BLAS/LAPACK: one thread
    Csv step_csv(args, "haptic_step", {"model", "vertices", "s", "cache", "change", "steps", "p50_us", "p99_us",
                                       "p999_us", "max_us", "query_p50_us", "update_p50_us", "solve_p50_us",
                                       "candidates", "cache_hits", "graphics_frames", "seconds"});
    Summary summary(args, "bench_haptic_latency");
    const std::vector<double> eps = args.quick ? std::vector<double>{0.2} : std::vector<double>{0.05, 0.2, 0.5};
    if (args.quick) {
      models.push_back({"nodule L3", fem_scene(nodule(3).mesh, 0.4, GFPrecision::Float32), nullptr, {}});
    } else {
      models.push_back({"nodule L4", fem_scene(nodule(4).mesh, 0.4, GFPrecision::Float32), nullptr, {}});
      // 2,562 vertices: GF columns for the top 35% only (the contact region, 2.1.6)
      const TriangleMesh sph = icosphere(4);
      const std::vector<int> fixed = select_bottom_fraction(sph, 2, 0.15);
      models.push_back({"icosphere L4", fem_scene(sph, 0.4, GFPrecision::Float32, fixed, top_region(sph, fixed, 0.35)),
                        nullptr, {}});
      if (big) {
        // 10,242 vertices: columns of the vertices the graphics ball and the s + 1 = 101 patch reach
        std::vector<int> bfixed;
        const TriangleMesh bunny = bunny_10k(bfixed);
        const Eigen::Vector3d lo = bunny.vertices.rowwise().minCoeff(), hi = bunny.vertices.rowwise().maxCoeff();
        const double size = (hi - lo).maxCoeff();
        std::vector<Eigen::Vector3d> centres;
        for (long k = 0; k < 126; ++k) centres.push_back(graphics_ball(k, size, hi.z(), 0.3 * size));
        models.push_back({"bunny 10k", contactable_scene(bunny, bfixed, centres, 0.3 * size, nearest_top(bunny, bfixed, 101)),
                          nullptr, {}});
      }
    }
    for (Model& md : models) {
      md.hierarchy = std::make_unique<SubdivisionHierarchy>(model_hierarchy(*md.scene.model));
      md.wavelet = wavelet_scenes(*md.scene.model, *md.hierarchy, eps);
    }
    std::printf("Haptic step with a concurrent graphics thread (contact solve + full deformation) on the other core; "
                "%s\n\n", blas.c_str());
    for (const Model& md : models) {
      std::printf("%s: %d vertices, %zu with GF columns, precompute %.1f s", md.name.c_str(),
                  md.scene.model->num_vertices(),
                  md.scene.model->columns.empty() ? md.scene.model->free.size() : md.scene.model->columns.size(),
                  md.scene.precompute_seconds);
      for (const WaveletScene& w : md.wavelet)
        std::printf("; %s: compression %.1f (%.1f s)", w.name.c_str(), w.compression, w.compress_seconds);
      std::printf("\n");
    }
    std::vector<std::pair<std::string, std::shared_ptr<const GFModel>>> dense;
    for (const Model& md : models) dense.emplace_back(md.name, md.scene.model);
    whole_step_table(dense, args.quick, step_csv, summary);
    std::printf("\n## Buffer evaluation only, no contact change\n\nBullet check at the s contact vertices + the local "
                "buffer model's force (thesis 4.1); %ld steps per case with the graphics thread, 1/10 alone\n", steps);
    std::printf("\n| model | vertices | GFs | s | graphics | steps | graphics frames | p50 [us] | p99 [us] | max [us] |\n"
                "|---|---|---|---|---|---|---|---|---|---|\n");
    for (const Model& md : models) {
      std::vector<Representation> reps{{"dense", md.scene.model, nullptr}};
      for (const WaveletScene& w : md.wavelet) reps.push_back({w.name, w.model, md.hierarchy.get()});
      for (const Representation& rep : reps)
        for (int s : {1, 10, 100}) {
          for (bool g : {false, true}) {
            const long n = g ? steps : steps / 10;
            const auto t0 = Clock::now();
            Result r;
            try {
              r = haptic_run(rep, s, n, g);
            } catch (const SingularCapacitanceError&) {  // thresholded GFs: C lost its rank
              std::printf("| %s | %d | %s | %d | %s | refused: singular capacitance |||||\n", md.name.c_str(),
                          rep.model->num_vertices(), rep.name.c_str(), s, g ? "concurrent" : "alone");
              break;
            }
            const double secs = seconds_since(t0);
            csv.row({md.name, num(rep.model->num_vertices()), rep.name, num(s), g ? "concurrent" : "alone", num(n),
                     num(r.frames), num(r.st.median / 1e3), num(r.st.p99 / 1e3), num(r.st.max / 1e3), num(secs)});
            std::printf("| %s | %d | %s | %d | %s | %ld | %ld | %.2f | %.2f | %.1f |\n", md.name.c_str(),
                        rep.model->num_vertices(), rep.name.c_str(), s, g ? "concurrent" : "alone", n, r.frames,
                        r.st.median / 1e3, r.st.p99 / 1e3, r.st.max / 1e3);
            std::fflush(stdout);
            if (!g) continue;
            // log-spaced histogram, 10 bins per decade from 0.1 us
            std::vector<long> bins(60, 0);
            for (double t : r.t_ns) {
              const int b = static_cast<int>(std::floor(10 * std::log10(std::max(t, 100.0) / 100.0)));
              ++bins[std::min<int>(b, bins.size() - 1)];
            }
            for (size_t b = 0; b < bins.size(); ++b)
              if (bins[b])
                hist.row({md.name, rep.name, num(s), num(0.1 * std::pow(10, b / 10.0)),
                          num(0.1 * std::pow(10, (b + 1) / 10.0)), num(bins[b])});
          }
        }
    }
    summary.write();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_haptic_latency: %s\n", e.what());
    return 1;
  }
  return 0;
}
