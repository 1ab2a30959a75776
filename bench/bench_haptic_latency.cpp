// Haptic latency under load (benchmark suite): N haptic steps (10^6; --quick 10^4) on one
// core while a concurrent "graphics" thread on the other core runs contact solves
// (Bullet, node-based unilateral contact 5.3, the CMA with sequential updating) and the
// full deformation sum, frame after frame, on its own solver over the same model.
// One haptic step is what a 1 kHz loop does per tick: the collision check of the tool
// against the s active contact vertices through Bullet (signed distance; a vertex the
// tool left would end the contact) and the force and torque of the local buffer model
// (thesis 4.1, from the maintained C^-1). Steps run back to back (no sleeping), each timed;
// s = 1, 10, 100 sticking contact vertices. The same is measured with the graphics thread
// idle ("alone", 1/10 of the steps) for the ratio.
// Representations: "dense" GFs, and wavelet GFs at several eps (compress_gf). With wavelet
// GFs the buffer model comes from the capacitance of the compressed GFs and the graphics
// thread runs the fast-summation CMA (FastSummationSolver: capacitance set-up by selective
// reconstruction, solve, full deformation by fast summation) on the vertices inside the
// ball (one pass: the unilateral-contact iteration takes the dense solver).
// Models: nodule L4 (1,026 vertices, every column), icosphere L4 (2,562; columns of the
// top 35%) and the remeshed bunny (10,242 vertices; columns of the vertices the graphics
// ball and the haptic patch reach, thesis 2.1.6). --quick: nodule L3, dense and eps 0.2.
// Writes haptic_latency.csv (one row per case) and haptic_latency_hist.csv (log bins).
//   usage: bench_haptic_latency [--quick] [--no-10k] [--out DIR]
#include <pthread.h>

#include <atomic>
#include <cstring>
#include <thread>

#include "bench_common.h"
#include "bench_scenes.h"
#include "deformable_gf/cma/fast_summation_solver.h"
#include "deformable_gf/contact/haptic_buffer.h"
#include "deformable_gf/contact/unilateral_contact.h"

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
        // 10,242 vertices: columns of the vertices the graphics ball and the s = 100 patch reach
        std::vector<int> bfixed;
        const TriangleMesh bunny = bunny_10k(bfixed);
        const Eigen::Vector3d lo = bunny.vertices.rowwise().minCoeff(), hi = bunny.vertices.rowwise().maxCoeff();
        const double size = (hi - lo).maxCoeff();
        std::vector<Eigen::Vector3d> centres;
        for (long k = 0; k < 126; ++k) centres.push_back(graphics_ball(k, size, hi.z(), 0.3 * size));
        std::vector<int> cols = near_balls(bunny, bfixed, centres, 0.3 * size, 0.01 * size);
        for (int v : nearest_top(bunny, bfixed, 100)) cols.push_back(v);
        std::sort(cols.begin(), cols.end());
        cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
        models.push_back({"bunny 10k", fem_scene(bunny, 0.4, GFPrecision::Float32, bfixed, cols), nullptr, {}});
      }
    }
    for (Model& md : models) {
      md.hierarchy = std::make_unique<SubdivisionHierarchy>(model_hierarchy(*md.scene.model));
      md.wavelet = wavelet_scenes(*md.scene.model, *md.hierarchy, eps);
    }
    std::printf("Haptic step (Bullet check at the s contact vertices + local buffer force) with a concurrent graphics "
                "thread (contact solve + full deformation); %ld steps per case\n\n", steps);
    for (const Model& md : models) {
      std::printf("%s: %d vertices, %zu with GF columns, precompute %.1f s", md.name.c_str(),
                  md.scene.model->num_vertices(),
                  md.scene.model->columns.empty() ? md.scene.model->free.size() : md.scene.model->columns.size(),
                  md.scene.precompute_seconds);
      for (const WaveletScene& w : md.wavelet)
        std::printf("; %s: compression %.1f (%.1f s)", w.name.c_str(), w.compression, w.compress_seconds);
      std::printf("\n");
    }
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
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_haptic_latency: %s\n", e.what());
    return 1;
  }
  return 0;
}
