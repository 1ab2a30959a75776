// Peer baseline, side by side in one run (benchmark suite): what a user would do without
// Green's functions -- solve the FEM every frame -- against the CMA on the same mesh and
// the same contact sequence: a ball (sticking contact) scraping across the top of the
// object. Per frame, every solver solves the same boundary-value problem (the CMA's
// active set S and prescribed displacements u_S), so the CMA's error is measured against
// the FEM's exact solution. Three FEM variants, one row each:
//   fair: K_ff of the support factored once (CHOLMOD, kept; SupportFactor), each frame's
//     contact through the Schur complement of its 3s DOFs (3s solves against the kept
//     factor, the dense 3s x 3s system, displacements recovered): what a competent user runs;
//   fair + column reuse: as fair, keeping every solved column (keyed by DOF) and solving
//     only the DOFs a frame has not seen before;
//   naive re-solve: solve_dirichlet per frame (K_ff rebuilt, fresh CHOLMOD analysis and
//     factorisation), kept to check the fair solutions (printed: they agree to ~1e-10)
//     and as the cost of the obvious code; no speed-up is quoted against it.
// Two speed-ups against each fair variant. Whole step: (fair FEM per frame) / (the user's
// step, Simulation::step + Simulation::deformation: Bullet queries of the ball, every
// active-set pass with its capacitance updates (5.3), the force, the full-surface
// deformation), the figure quoted (fair_fem_speedup_min); the FEM side is charged one
// solve of the final S only, so the ratio is a lower bound. Same BVP: (fair FEM per frame)
// / (capacitance set-up of the frame's S, updated from the last frame's, + solve +
// full-surface deformation), the two solvers on the same problem. Besides: the force from
// the maintained C^-1 for a new u_S on the same S (p_S = -C^-1 u_S, f = a_S^T p_S, eq.
// 4.10-4.11, O(s^2)), and the haptic buffer's evaluation (4.1: no solve at all), as times.
// Both sides run single-threaded BLAS by default (the CMA as in the real-time loop; the
// FEM's CHOLMOD on --fem-threads OpenBLAS threads, default 1: the same core count, and
// on the shared 2-core machine under load two threads made its solves up to 8x slower).
// GF representations, one row each: "dense" (the CMA of 2.2), and the wavelet GFs at
// several eps (fast-summation CMA of 3.3.4, FastSummationSolver over compress_gf) on the
// dense row's S and u_S of each frame; their capacitance set-up is by selective
// reconstruction, their deformation the fast summation.
// Models: nodule L4 (1,026 vertices), icosphere L4 (2,562), and the remeshed bunny
// (10,242 vertices, data/bunny_remeshed_10242.off) with GF columns for the vertices the
// ball sequence can reach only (contactable subset, 2.1.6), computed on the same TetGen
// mesh the FEM uses. The naive re-solve only checks the fair variants and shows the cost
// of the obvious code, so it runs on 5 frames spread over the sequence (the 10k model,
// where one factorises ~10^5 nodes in about a minute: --fem-frames-10k, default 3). The
// fair variant with reuse and the CMA run on every frame (the errors are over every frame,
// against the fair + reuse solution); the fair variant without reuse, whose cost does not
// depend on the frames before, on every frame but on the 10k model (5 frames there, ~6 s
// each). --quick: nodule L3 (258 vertices), 8 frames, eps 0.2, dense and as a
// contactable subset with 3 naive frames (the 10k row's set-up in small).
//   usage: bench_fem_baseline [--quick] [--frames N] [--fem-frames-10k N] [--fem-threads N] [--no-10k] [--out DIR]
//   (writes DIR/fem_baseline.csv and DIR/summary_bench_fem_baseline.json with
//   fair_fem_speedup_min). Times are medians [p25, p75] over the frames.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "bench_common.h"
#include "bench_scenes.h"
#include "bench_simulation.h"
#include "deformable_gf/multires/fast_summation_solver.h"
#include "deformable_gf/contact/haptic_buffer.h"
#include "deformable_gf/precompute/support_factor.h"

using namespace deformable_gf;
using namespace deformable_gf::bench;

namespace {

std::string fmt_unit(const Stats& s, double scale, const char* unit) { return fmt(s, scale) + " " + unit; }

double max_of(const std::vector<double>& v) { return v.empty() ? NAN : *std::max_element(v.begin(), v.end()); }
double mean_of(const std::vector<double>& v) {
  double t = 0;
  for (double x : v) t += x;
  return v.empty() ? NAN : t / v.size();
}

struct Case {
  std::string name;
  TriangleMesh mesh;
  std::vector<int> fixed;
  bool subset = false;  ///< GF columns only for the vertices the sequence can touch
  int fem_frames = 0;   ///< frames with a naive FEM re-solve (0: all)
  int fair_frames = 0;  ///< frames with the fair FEM without reuse besides the naive ones (0: all)
};

/// Centre of the ball of radius r at frame k of `frames`: scraping across the top.
Eigen::Vector3d ball_centre(int k, int frames, double size, double top, double r) {
  const double a = frames > 1 ? static_cast<double>(k) / (frames - 1) : 0.5;
  return {(-0.15 + 0.3 * a) * size, 0.05 * size * std::sin(6.28 * a), top + r - 0.06 * size};
}

/// Timings and errors of one GF representation over the frames.
struct Acc {
  std::string name;
  std::vector<double> whole, setup, deform, haptic, cap, err_u, err_f;
  int refused = 0;  ///< frames the solver refused (singular capacitance of thresholded GFs)
  int whole_refused = 0;  ///< the same in the whole step (the Simulation's own contact solve)
};

/// Timings of one FEM variant and its largest difference from the naive re-solve.
struct FemAcc {
  std::vector<double> t, diff_u, diff_f;
};

/// The FEM's solution of one frame in SI units: surface displacements [m], force on the object [N].
struct FemFrame {
  Eigen::Matrix3Xd u;
  Eigen::Vector3d force;
};

double rel(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b) { return (a - b).norm() / b.norm(); }

/// One model: the sequence, the FEM variants and every GF representation; prints its two
/// tables and returns the smaller fair speed-up of the dense row (NaN if it has none).
double run(const Case& c, int frames, const std::vector<double>& eps_list, int fem_threads, Csv& csv) {
  const double G = 1e4;
  // geometry of the sequence (the model frame is the mesh's, in metres)
  const Eigen::Vector3d lo = c.mesh.vertices.rowwise().minCoeff(), hi = c.mesh.vertices.rowwise().maxCoeff();
  const double size = (hi - lo).maxCoeff(), r = 0.3 * size;
  std::vector<Eigen::Vector3d> centres;
  for (int k = 0; k < frames; ++k) centres.push_back(ball_centre(k, frames, size, hi.z(), r));
  const FemScene sc = c.subset ? contactable_scene(c.mesh, c.fixed, centres, r)
                               : fem_scene(c.mesh, 0.4, GFPrecision::Float32, c.fixed);  // float32 as gf_precompute
  const GFModel& m = *sc.model;
  const double L = m.length_scale_m;

  // the fair FEM: the support's K_ff factored once, kept for the whole sequence
  use_blas_threads(fem_threads);
  std::unique_ptr<SupportFactor> factor;
  const double factor_s = time_seconds([&] { factor = std::make_unique<SupportFactor>(sc.setup.K, m.fixed, m.num_vertices()); });
  use_blas_threads(1);

  // the user's step: the Simulation the node runs, one per GF representation
  SimulationConfig config = ball_simulation_config(m, r, G, ContactMode::Sticking);  // the finest level, as the FEM
  config.max_passes = 20;
  config.max_penetration = 10 * size;  // the sequence presses the ball deep into a thin part; not the guard's test
  std::vector<std::unique_ptr<Simulation>> sims;
  auto add_sim = [&](std::shared_ptr<const GFModel> model) {
    sims.push_back(std::make_unique<Simulation>(config));
    sims.back()->load_model(std::move(model));
  };
  add_sim(sc.model);
  CapacitanceSolver bvp(sc.model, G);  // the dense CMA on each frame's S, u_S alone, as the FEM and the wavelet rows
  // wavelet representations (need the mesh's subdivision hierarchy)
  const SubdivisionHierarchy h = model_hierarchy(m);
  const std::vector<WaveletScene> wav = wavelet_scenes(m, h, eps_list);
  std::vector<std::unique_ptr<FastSummationSolver>> fast;
  std::vector<std::unique_ptr<CapacitanceSolver>> wcap;  // the compressed GFs' C for the buffer model
  std::vector<Acc> acc(1 + wav.size());
  acc[0].name = "dense";
  for (size_t w = 0; w < wav.size(); ++w) {
    fast.push_back(std::make_unique<FastSummationSolver>(wav[w].model, h, G));
    add_sim(wav[w].model);
    wcap.push_back(std::make_unique<CapacitanceSolver>(wav[w].model, G));
    acc[1 + w].name = wav[w].name;
  }
  // the frames of the naive re-solve and of the fair variant without reuse, spread over the sequence
  auto spread = [&](int count) {
    std::vector<bool> on(frames, count == 0);
    for (int i = 0; i < count && i < frames; ++i) on[count > 1 ? (i * (frames - 1)) / (count - 1) : frames / 2] = true;
    return on;
  };
  const std::vector<bool> naive_frame = spread(c.fem_frames), fair_frame = spread(c.fair_frames);

  std::vector<double> sizes, solved_reuse;
  FemAcc naive, fair, reuse;
  int contact_frames = 0;
  for (int k = 0; k < frames; ++k) {
    RigidTool ball = RigidTool::sphere(r);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = centres[k];
    ball.set_pose(T);
    const double now = 0.001 * k;
    for (size_t i = 0; i < sims.size(); ++i) {
      Simulation& sim = *sims[i];
      sim.set_tool_pose(0, T, now);
      StepResult st;
      double t = 0;
      try {
        t = time_seconds([&] {
          st = sim.step(now);
          sim.deformation();
        });
      } catch (const SingularCapacitanceError&) {  // thresholded GFs: the last good state stays
        ++acc[i].whole_refused;
        continue;
      }
      if (!st.solved) throw std::runtime_error(c.name + ": frame " + std::to_string(k) + " was not solved");
      if (!sim.contact().vertices.empty()) acc[i].whole.push_back(t);
    }
    const Simulation& dense_sim = *sims[0];
    const ContactResult& res = dense_sim.contact();
    if (res.vertices.empty()) continue;
    ++contact_frames;
    const std::vector<int>& S = res.vertices;
    sizes.push_back(static_cast<double>(S.size()));
    // the prescribed displacements [m] of this frame's BVP: the contact's own at S (held
    // at their gaps; a vertex that slides keeps its tangential motion, which with zero
    // tangential traction is what prescribing the whole displacement reproduces)
    const Eigen::Matrix3Xd uS = dense_sim.solver().displacements(dense_sim.solution(), S);
    const Eigen::Vector3d p0 = T.translation() + Eigen::Vector3d(1e-5, 0, -1e-5);
    auto buffer_eval = [&](const HapticBuffer& buf) {
      Eigen::Vector3d p = p0, F, tau;
      return time_seconds([&] {
               for (int i = 0; i < 1000; ++i) render_haptic_buffer(buf, &p, &F, &tau);
             }) / 1000;
    };
    // dense: the frame's S, u_S by the CMA (set-up updated from the last frame's S, solve,
    // full deformation); a new force on the same S from C^-1; the buffer evaluation
    std::vector<Eigen::Matrix3Xd> u_rep(acc.size());
    std::vector<Eigen::Vector3d> f_rep(acc.size());
    ContactSolution sol0;
    acc[0].setup.push_back(time_seconds([&] {
      bvp.set_constraints(S);
      sol0 = bvp.solve(uS);
    }));
    acc[0].deform.push_back(time_seconds([&] { u_rep[0] = bvp.displacements(sol0); }));
    f_rep[0] = sol0.force;
    acc[0].haptic.push_back(buffer_eval(make_haptic_buffer(dense_sim.solver(), res, {ball})));
    Eigen::Vector3d f_cap = Eigen::Vector3d::Zero();
    acc[0].cap.push_back(time_seconds([&] {
                           for (int i = 0; i < 100; ++i) f_cap += bvp.solve(uS).force;
                         }) / 100);
    // wavelet: the same S and u_S by fast summation
    for (size_t w = 0; w < fast.size(); ++w) {
      Acc& a = acc[1 + w];
      FastSummationSolver& fs = *fast[w];
      ContactSolution sol;
      try {
        a.setup.push_back(time_seconds([&] {
          fs.set_constraints(S);
          sol = fs.solve(uS);
        }));
        wcap[w]->set_constraints(S);
      } catch (const SingularCapacitanceError&) {
        ++a.refused;
        u_rep[1 + w].resize(3, 0);
        continue;
      }
      a.deform.push_back(time_seconds([&] { u_rep[1 + w] = fs.displacements(sol); }));
      f_rep[1 + w] = sol.force;
      a.cap.push_back(time_seconds([&] {
                        for (int i = 0; i < 100; ++i) f_cap += fs.solve(uS).force;
                      }) / 100);
      a.haptic.push_back(buffer_eval(make_haptic_buffer(*wcap[w], wcap[w]->solve(uS), std::vector<int>(S.size(), 0),
                                                         {T.translation()})));
    }
    if (!std::isfinite(f_cap.norm())) throw std::runtime_error("non-finite force from C^-1");
    // the FEM on the same BVP: fair + reuse (the errors' reference), and on their frames
    // fair and the naive re-solve
    use_blas_threads(fem_threads);
    auto fem_frame = [&](SupportFactor::Frame f) {
      return FemFrame{f.u * L, f.reactions.rowwise().sum() * G * L * L};
    };
    FemFrame plain, ref;
    const bool with_fair = fair_frame[k] || naive_frame[k];
    if (with_fair) fair.t.push_back(time_seconds([&] { plain = fem_frame(factor->solve(S, uS / L, false)); }));
    int solved = 0;
    reuse.t.push_back(time_seconds([&] {
      SupportFactor::Frame f = factor->solve(S, uS / L, true);
      solved = f.solved_columns;
      ref = fem_frame(std::move(f));
    }));
    solved_reuse.push_back(solved);
    if (naive_frame[k]) {
      DirectSolution d;
      naive.t.push_back(time_seconds([&] { d = direct_solve(sc, G, S, uS); }));
      const Eigen::Vector3d f_naive = d.fS.rowwise().sum();
      for (auto [v, sol] : {std::make_pair(&fair, &plain), std::make_pair(&reuse, &ref)}) {
        v->diff_u.push_back(rel(sol->u, d.u));
        v->diff_f.push_back((sol->force - f_naive).norm() / f_naive.norm());
      }
    }
    use_blas_threads(1);
    for (size_t i = 0; i < acc.size(); ++i) {
      if (u_rep[i].cols() == 0) continue;
      acc[i].err_u.push_back(rel(u_rep[i], ref.u));
      acc[i].err_f.push_back((f_rep[i] - ref.force).norm() / ref.force.norm());
    }
  }
  const Stats qs = stats(sizes), qn = stats(naive.t), qf = stats(fair.t), qr = stats(reuse.t);
  const int nodes = static_cast<int>(sc.setup.tets.nodes.cols());
  const double diff = std::max({max_of(fair.diff_u), max_of(fair.diff_f), max_of(reuse.diff_u), max_of(reuse.diff_f)});
  if (!(diff < 1e-8))  // the fair solutions are the naive re-solve's, up to rounding
    throw std::runtime_error(c.name + ": the fair FEM solutions differ from the naive re-solve by " + std::to_string(diff));
  std::printf("### %s: %d vertices, %d tet nodes, %ld free DOFs, contact vertices s = %s, %d frames in contact\n\n",
              c.name.c_str(), m.num_vertices(), nodes, static_cast<long>(factor->free_dofs()),
              fmt(qs, 1, "%.0f").c_str(), contact_frames);
  std::printf("| FEM variant | per frame | mean per frame | frames timed | once per model | RHS solved per frame | "
              "max rel. diff. from naive u / force |\n|---|---|---|---|---|---|---|\n");
  std::printf("| fair: kept factor, Schur complement of the 3s contact DOFs | %s | %.3g ms | %zu | factorisation %.2f s | "
              "%s | %.1e / %.1e |\n", fmt_unit(qf, 1e3, "ms").c_str(), 1e3 * mean_of(fair.t), fair.t.size(), factor_s,
              fmt(stats(sizes), 3, "%.0f").c_str(), max_of(fair.diff_u), max_of(fair.diff_f));
  std::printf("| fair + column reuse (solved columns kept, keyed by DOF) | %s | %.3g ms | %zu | factorisation (shared); "
              "%zu columns kept, %.0f MiB | %s | %.1e / %.1e |\n", fmt_unit(qr, 1e3, "ms").c_str(), 1e3 * mean_of(reuse.t),
              reuse.t.size(), factor->kept_columns(), factor->kept_bytes() / 1048576.0,
              fmt(stats(solved_reuse), 1, "%.0f").c_str(), max_of(reuse.diff_u), max_of(reuse.diff_f));
  std::printf("| naive re-solve: K_ff rebuilt, fresh CHOLMOD analysis + factorisation per frame | %s | %.3g ms | %zu | - | "
              "%s | (reference) |\n\n", fmt_unit(qn, 1e3, "ms").c_str(), 1e3 * mean_of(naive.t), naive.t.size(),
              fmt(stats(sizes), 3, "%.0f").c_str());
  std::printf("| model | vertices | GFs | whole step (Simulation: query + active set + force + deformation) | "
              "fair FEM per frame | speed-up vs fair FEM, whole step | fair FEM + reuse per frame | speed-up vs fair "
              "FEM + reuse, whole step | CMA on the same BVP (set-up + solve + deformation) | speed-up vs fair FEM, same "
              "BVP | speed-up vs fair FEM + reuse, same BVP | max rel. error u | max rel. error force | force from C^-1, "
              "same S | haptic buffer evaluation (no solve) | full deformation | precompute [s] |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  double worst = NAN;
  for (size_t i = 0; i < acc.size(); ++i) {
    const Acc& a = acc[i];
    std::vector<double> frame;
    for (size_t k = 0; k < a.setup.size() && k < a.deform.size(); ++k) frame.push_back(a.setup[k] + a.deform[k]);
    const Stats qc = stats(frame), qd = stats(a.deform), qh = stats(a.haptic), qk = stats(a.cap), qa = stats(a.whole);
    const double sp_fair = qf.median / qc.median, sp_reuse = qr.median / qc.median;
    const double wf = qf.median / qa.median, wr = qr.median / qa.median;
    if (i == 0) worst = std::min(wf, wr);
    const double eu = max_of(a.err_u), ef = max_of(a.err_f);
    const std::string gfs = a.name + (c.subset ? " (" + std::to_string(m.columns.size()) + " column vertices)" : "") +
                            (a.refused ? " (" + std::to_string(a.refused) + " frames refused)" : "") +
                            (a.whole_refused ? " (" + std::to_string(a.whole_refused) + " whole steps refused)" : "");
    if (frame.empty()) {  // every frame refused: thresholded GFs whose capacitance lost its rank
      std::printf("| %s | %d | %s | refused in all %d frames (singular capacitance) ||||||||||||||\n", c.name.c_str(),
                  m.num_vertices(), a.name.c_str(), a.refused);
    } else {
      std::printf("| %s | %d | %s | %s | %s | %.0fx | %s | %.0fx | %s | %.0fx | %.0fx | %.2g | %.2g | %s | %s | %s | "
                  "%.1f |\n",
                  c.name.c_str(), m.num_vertices(), gfs.c_str(), fmt_unit(qa, 1e3, "ms").c_str(),
                  fmt_unit(qf, 1e3, "ms").c_str(), wf, fmt_unit(qr, 1e3, "ms").c_str(), wr,
                  fmt_unit(qc, 1e3, "ms").c_str(), sp_fair, sp_reuse, eu, ef, fmt_unit(qk, 1e6, "us").c_str(),
                  fmt_unit(qh, 1e6, "us").c_str(), fmt_unit(qd, 1e3, "ms").c_str(), sc.precompute_seconds);
    }
    csv.row({c.name, num(m.num_vertices()), num(nodes), num(sc.precompute_seconds), a.name, num(qs.median),
             num(qn.median * 1e3), num(qf.median * 1e3), num(qf.p25 * 1e3), num(qf.p75 * 1e3), num(qr.median * 1e3),
             num(mean_of(reuse.t) * 1e3), num(qc.median * 1e3), num(qc.p25 * 1e3), num(qc.p75 * 1e3),
             num(stats(a.setup).median * 1e3), num(qd.median * 1e3), num(qa.median * 1e3), num(qk.median * 1e6),
             num(qh.median * 1e6), num(sp_fair), num(sp_reuse), num(wf), num(wr), num(eu), num(ef),
             num(std::max(max_of(fair.diff_u), max_of(reuse.diff_u))),
             num(std::max(max_of(fair.diff_f), max_of(reuse.diff_f))), num(contact_frames), num(naive.t.size()),
             num(fair.t.size()), num(m.columns.empty() ? m.free.size() : m.columns.size()), num(a.refused),
             num(factor_s), num(factor->kept_bytes() / 1048576.0)});
  }
  std::printf("\n");
  for (size_t w = 0; w < wav.size(); ++w)
    std::printf("%s: compression %.1f in %.1f s, %d frames refused. ", wav[w].name.c_str(), wav[w].compression,
                wav[w].compress_seconds, acc[1 + w].refused);
  std::printf("%s\n\n", wav.empty() ? "" : "Wavelet rows solve the dense row's S and u_S of each frame.");
  std::fflush(stdout);
  return worst;
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 40, fem_frames_10k = 3, fem_threads = 1;
  bool big = true;
  const Args args = parse_args(
      argc, argv, "bench_fem_baseline [--quick] [--frames N] [--fem-frames-10k N] [--fem-threads N] [--no-10k] [--out DIR]",
      [&](int i) {
        if (!std::strcmp(argv[i], "--no-10k")) {
          big = false;
          return 0;
        }
        if (i + 1 >= argc) return -1;
        if (!std::strcmp(argv[i], "--frames")) frames = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--fem-frames-10k")) fem_frames_10k = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--fem-threads")) fem_threads = std::atoi(argv[i + 1]);
        else return -1;
        return 1;
      });
  if (frames < 1 || fem_frames_10k < 1 || fem_threads < 1) {
    std::fprintf(stderr, "bench_fem_baseline: --frames, --fem-frames-10k and --fem-threads must be >= 1\n");
    return 2;
  }
  std::vector<Case> cases;
  std::vector<double> eps = {0.05, 0.2, 0.5};
  if (args.quick) {
    const TriangleMesh n3 = nodule(3).mesh;
    cases.push_back({"nodule L3", n3, select_bottom_fraction(n3, 2, 0.15)});
    // the 10k row's set-up in small: columns where the ball reaches, naive FEM on 3 frames
    cases.push_back({"nodule L3 subset", n3, select_bottom_fraction(n3, 2, 0.15), true, 3});
    frames = std::min(frames, 8);
    eps = {0.2};
  } else {
    const TriangleMesh n4 = nodule(4).mesh, ico = icosphere(4);
    cases.push_back({"nodule L4", n4, select_bottom_fraction(n4, 2, 0.15), false, 5});
    cases.push_back({"icosphere L4", ico, select_bottom_fraction(ico, 2, 0.15), false, 5});
    if (big) {
      // the fair variant without reuse costs the same on every frame (3s solves): 5 frames
      Case b{"bunny 10k", TriangleMesh(), {}, true, fem_frames_10k, 5};
      b.mesh = bunny_10k(b.fixed);
      cases.push_back(std::move(b));
    }
  }
  const std::string blas = use_blas_threads(1);
  std::printf("FEM per frame (fair: kept CHOLMOD factor + Schur complement; fair + column reuse; naive re-solve) vs "
              "the CMA, sticking ball scraping the top, %d frames. %s for the CMA; the FEM with %d.\n\n",
              frames, blas.c_str(), fem_threads);
  try {
    Csv csv(args, "fem_baseline", {"model", "vertices", "tet_nodes", "precompute_s", "representation", "s_median",
                                   "naive_ms", "fair_ms", "fair_p25_ms", "fair_p75_ms", "fair_reuse_ms",
                                   "fair_reuse_mean_ms", "cma_frame_ms", "cma_frame_p25_ms", "cma_frame_p75_ms",
                                   "cma_setup_solve_ms", "cma_deform_ms", "whole_step_ms", "cap_force_us",
                                   "haptic_buffer_us", "speedup_fair", "speedup_fair_reuse", "speedup_whole_fair",
                                   "speedup_whole_fair_reuse", "max_err_u",
                                   "max_err_force", "fair_vs_naive_u", "fair_vs_naive_force", "frames_in_contact",
                                   "naive_frames", "fair_frames", "column_vertices", "frames_refused", "factor_s",
                                   "kept_columns_mib"});
    Summary summary(args, "bench_fem_baseline");
    double worst = NAN;
    std::string worst_model;
    for (const Case& c : cases) {
      const double w = run(c, frames, eps, fem_threads, csv);
      if (std::isfinite(w) && !(w >= worst)) {
        worst = w;
        worst_model = c.name;
      }
    }
    summary.set("fair_fem_speedup_min", worst,
                "smallest (fair FEM per frame) / (dense CMA whole step: Simulation::step, i.e. Bullet queries, "
                "active set, force, + full deformation) over the models, against the faster fair variant (kept "
                "factor + Schur complement, with or without column reuse); at " + worst_model +
                    "; same contact sequence, errors in bench_fem_baseline.md");
    summary.write();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_fem_baseline: %s\n", e.what());
    return 1;
  }
  return 0;
}
