// Peer baseline, side by side in one run (benchmark suite): what a user would do without
// Green's functions — re-solve the FEM every frame with a fresh sparse Cholesky (CHOLMOD)
// — against the CMA on the same mesh and the same contact sequence: a ball (sticking
// contact) scraping across the top of the object. Per frame, both solve the same
// boundary-value problem (the CMA's active set and prescribed displacements); the FEM
// solution is the exact one, so the CMA's error is measured against it.
// Per force update, the CMA has two answers: the haptic loop's local buffer model (4.1),
// and the force from the maintained capacitance inverse, p_S = -C^-1 u_S, f = a_S^T p_S
// (eq. 4.10-4.11), O(s^2); the FEM baseline needs a re-solve for every new force.
// GF representations, one row each: "dense" (the CMA of 2.2 with the unilateral-contact
// solve of 5.3: Bullet queries and all active-set passes), and the wavelet GFs at several
// eps (fast-summation CMA of 3.3.4, FastSummationSolver over compress_gf). The wavelet
// rows solve the dense row's active set and prescribed displacements of each frame (the
// unilateral-contact iteration takes the dense solver): their "contact solve" is the
// capacitance set-up (selective reconstruction, updating) and the solve; their
// deformation is the fast summation; their haptic force renders the buffer model built
// from the capacitance of the compressed GFs. For comparison on the same footing, the
// last column times the dense CMA's set-up + solve of the same S and u_S too.
// Models: nodule L4 (1,026 vertices), icosphere L4 (2,562), and the remeshed bunny
// (10,242 vertices, data/bunny_remeshed_10242.off) with GF columns for the vertices the
// ball sequence can reach only (contactable subset, 2.1.6), computed on the same TetGen
// mesh the FEM re-solve uses. A 10k re-solve factorises ~10^5 nodes (about a minute), so
// that row re-solves the FEM on --fem-frames-10k frames (default 3, spread over the
// sequence) while the CMA runs every frame; its errors are over those frames. --quick:
// nodule L3 (258 vertices), 8 frames, eps 0.2, dense and as a contactable subset with 3
// FEM frames (the 10k row's set-up in small).
//   usage: bench_fem_baseline [--quick] [--frames N] [--fem-frames-10k N] [--no-10k] [--out DIR]
//   (writes DIR/fem_baseline.csv). Times are medians [p25, p75] over the frames.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "bench_common.h"
#include "bench_scenes.h"
#include "deformable_gf/cma/fast_summation_solver.h"
#include "deformable_gf/contact/haptic_buffer.h"

using namespace deformable_gf;
using namespace deformable_gf::bench;

namespace {

std::string fmt_unit(const Stats& s, double scale, const char* unit) { return fmt(s, scale) + " " + unit; }

struct Case {
  std::string name;
  TriangleMesh mesh;
  std::vector<int> fixed;
  bool subset = false;  ///< GF columns only for the vertices the sequence can touch
  int fem_frames = 0;   ///< frames with a FEM re-solve (0: all)
};

/// Centre of the ball of radius r at frame k of `frames`: scraping across the top.
Eigen::Vector3d ball_centre(int k, int frames, double size, double top, double r) {
  const double a = frames > 1 ? static_cast<double>(k) / (frames - 1) : 0.5;
  return {(-0.15 + 0.3 * a) * size, 0.05 * size * std::sin(6.28 * a), top + r - 0.06 * size};
}

/// Timings and errors of one GF representation over the frames.
struct Acc {
  std::string name;
  std::vector<double> solve, setup, deform, haptic, cap, err_u, err_f;
  int refused = 0;  ///< frames the solver refused (singular capacitance of thresholded GFs)
};

void run(const Case& c, int frames, const std::vector<double>& eps_list, Csv& csv) {
  const double G = 1e4;
  // geometry of the sequence (the model frame is the mesh's, in metres)
  const Eigen::Vector3d lo = c.mesh.vertices.rowwise().minCoeff(), hi = c.mesh.vertices.rowwise().maxCoeff();
  const double size = (hi - lo).maxCoeff(), r = 0.3 * size;
  std::vector<int> contactable;
  if (c.subset) {
    std::vector<Eigen::Vector3d> centres;
    for (int k = 0; k < frames; ++k) centres.push_back(ball_centre(k, frames, size, hi.z(), r));
    contactable = near_balls(c.mesh, c.fixed, centres, r, 0.01 * size);
  }
  const FemScene sc = fem_scene(c.mesh, 0.4, GFPrecision::Float32, c.fixed, contactable);  // float32 as gf_precompute
  const GFModel& m = *sc.model;

  CapacitanceSolver cma(sc.model, G);
  CapacitanceSolver bvp(sc.model, G);  // the dense CMA on each frame's S, u_S alone, as the wavelet rows
  ContactOptions opt = loop_contact_options(m, ContactMode::Sticking);
  opt.max_passes = 20;
  // wavelet representations (need the mesh's subdivision hierarchy)
  const SubdivisionHierarchy h = model_hierarchy(m);
  const std::vector<WaveletScene> wav = wavelet_scenes(m, h, eps_list);
  std::vector<std::unique_ptr<FastSummationSolver>> fast;
  std::vector<std::unique_ptr<CapacitanceSolver>> wcap;  // the compressed GFs' C for the buffer model
  std::vector<Acc> acc(1 + wav.size());
  acc[0].name = "dense";
  for (size_t w = 0; w < wav.size(); ++w) {
    fast.push_back(std::make_unique<FastSummationSolver>(wav[w].model, h, G));
    wcap.push_back(std::make_unique<CapacitanceSolver>(wav[w].model, G));
    acc[1 + w].name = wav[w].name;
  }
  std::vector<bool> fem_frame(frames, c.fem_frames == 0);
  for (int i = 0; i < c.fem_frames && i < frames; ++i)
    fem_frame[c.fem_frames > 1 ? (i * (frames - 1)) / (c.fem_frames - 1) : frames / 2] = true;

  std::vector<int> warm;
  std::vector<double> t_fem, sizes;
  int contact_frames = 0;
  for (int k = 0; k < frames; ++k) {
    RigidTool ball = RigidTool::sphere(r);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = ball_centre(k, frames, size, hi.z(), r);
    ball.set_pose(T);
    ContactResult res;
    acc[0].solve.push_back(time_seconds([&] { res = solve_unilateral_contact(cma, {ball}, opt, warm); }));
    warm = res.vertices;
    if (res.vertices.empty()) continue;
    ++contact_frames;
    const std::vector<int>& S = res.vertices;
    sizes.push_back(static_cast<double>(S.size()));
    // the prescribed displacements [m] of this frame's BVP: the contact's own at S (held
    // at their gaps; a vertex that slides keeps its tangential motion, which with zero
    // tangential traction is what prescribing the whole displacement reproduces)
    const Eigen::Matrix3Xd uS = cma.displacements(res.solution, S);
    const Eigen::Vector3d p0 = T.translation() + Eigen::Vector3d(1e-5, 0, -1e-5);
    auto haptic_force = [&](const HapticBuffer& buf) {
      Eigen::Vector3d p = p0, F, tau;
      return time_seconds([&] {
               for (int i = 0; i < 1000; ++i) render_haptic_buffer(buf, &p, &F, &tau);
             }) / 1000;
    };
    // dense: one force update from the local buffer model and from C^-1; the deformation
    acc[0].haptic.push_back(haptic_force(make_haptic_buffer(cma, res, {ball})));
    Eigen::Vector3d f_cap = Eigen::Vector3d::Zero();
    acc[0].cap.push_back(time_seconds([&] {
                           for (int i = 0; i < 100; ++i) f_cap += cma.solve(uS).force;
                         }) / 100);
    std::vector<Eigen::Matrix3Xd> u_rep(acc.size());
    std::vector<Eigen::Vector3d> f_rep(acc.size());
    acc[0].deform.push_back(time_seconds([&] { u_rep[0] = cma.displacements(res.solution); }));
    acc[0].setup.push_back(time_seconds([&] {
      bvp.set_constraints(S);
      f_cap += bvp.solve(uS).force;
    }));
    f_rep[0] = res.solution.force;
    // wavelet: the same S and u_S by fast summation
    for (size_t w = 0; w < fast.size(); ++w) {
      Acc& a = acc[1 + w];
      FastSummationSolver& fs = *fast[w];
      ContactSolution sol;
      try {
        a.solve.push_back(time_seconds([&] {
          fs.set_constraints(S);
          sol = fs.solve(uS);
        }));
        a.setup.push_back(a.solve.back());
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
      a.haptic.push_back(haptic_force(make_haptic_buffer(*wcap[w], wcap[w]->solve(uS), std::vector<int>(S.size(), 0),
                                                          {T.translation()})));
    }
    if (!std::isfinite(f_cap.norm())) throw std::runtime_error("non-finite force from C^-1");
    if (!fem_frame[k]) continue;
    // the baseline: the same BVP by a fresh FEM factorisation and solve
    DirectSolution fem;
    t_fem.push_back(time_seconds([&] { fem = direct_solve(sc, G, S, uS); }));
    const Eigen::Vector3d f_fem = fem.fS.rowwise().sum();
    for (size_t i = 0; i < acc.size(); ++i) {
      if (u_rep[i].cols() == 0) continue;
      acc[i].err_u.push_back((u_rep[i] - fem.u).norm() / fem.u.norm());
      acc[i].err_f.push_back((f_rep[i] - f_fem).norm() / f_fem.norm());
    }
  }
  const Stats qe = stats(t_fem), qs = stats(sizes);
  const int nodes = static_cast<int>(sc.setup.tets.nodes.cols());
  for (size_t i = 0; i < acc.size(); ++i) {
    const Acc& a = acc[i];
    const Stats qb = stats(a.setup);
    const Stats qc = stats(a.solve), qd = stats(a.deform), qf = stats(a.haptic), qk = stats(a.cap);
    const double eu = a.err_u.empty() ? NAN : *std::max_element(a.err_u.begin(), a.err_u.end());
    const double ef = a.err_f.empty() ? NAN : *std::max_element(a.err_f.begin(), a.err_f.end());
    const std::string gfs = a.name + (c.subset ? " (" + std::to_string(m.columns.size()) + " column vertices)" : "");
    if (a.solve.empty()) {  // every frame refused: thresholded GFs whose capacitance lost its rank
      std::printf("| %s | %d | %d | %.1f | %s | %s | refused in all %d frames (singular capacitance) |||||||| %s | |  |\n",
                  c.name.c_str(), m.num_vertices(), nodes, sc.precompute_seconds, fmt(qs, 1, "%.0f").c_str(),
                  fmt_unit(qe, 1e3, "ms").c_str(), a.refused, a.name.c_str());
    } else {
      std::printf("| %s | %d | %d | %.1f | %s | %s | %s | %s | %.0fx | %.0fx | %.2g | %.2g | %s | %.0fx | %s | %zu of %d | %s |\n",
                  c.name.c_str(), m.num_vertices(), nodes, sc.precompute_seconds, fmt(qs, 1, "%.0f").c_str(),
                  fmt_unit(qe, 1e3, "ms").c_str(), fmt_unit(qc, 1e3, "ms").c_str(), fmt_unit(qf, 1e6, "us").c_str(),
                  qe.median / (qc.median + qd.median), qe.median / qf.median, eu, ef, fmt_unit(qk, 1e6, "us").c_str(),
                  qe.median / qk.median, gfs.c_str(), t_fem.size(), contact_frames, fmt_unit(qb, 1e3, "ms").c_str());
    }
    csv.row({c.name, num(m.num_vertices()), num(nodes), num(sc.precompute_seconds), a.name, num(qs.median),
             num(qe.median * 1e3), num(qe.p25 * 1e3), num(qe.p75 * 1e3), num(qc.median * 1e3), num(qc.p25 * 1e3),
             num(qc.p75 * 1e3), num(qd.median * 1e3), num(qf.median * 1e6), num(qk.median * 1e6), num(qk.p25 * 1e6),
             num(qk.p75 * 1e6), num(qe.median / (qc.median + qd.median)), num(qe.median / qf.median),
             num(qe.median / qk.median), num(eu), num(ef), num(contact_frames), num(t_fem.size()),
             num(m.columns.empty() ? m.free.size() : m.columns.size()), num(a.refused), num(qb.median * 1e3)});
  }
  std::printf("|   (%s: full-surface deformation sum per frame:", c.name.c_str());
  for (const Acc& a : acc) std::printf(" %s %s;", a.name.c_str(), fmt_unit(stats(a.deform), 1e3, "ms").c_str());
  for (size_t w = 0; w < wav.size(); ++w)
    std::printf(" %s: compression %.1f in %.1f s, %d frames refused;", wav[w].name.c_str(), wav[w].compression,
                wav[w].compress_seconds, acc[1 + w].refused);
  std::printf(") ||||||||||||||||\n");
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 40, fem_frames_10k = 3;
  bool big = true;
  const Args args = parse_args(
      argc, argv, "bench_fem_baseline [--quick] [--frames N] [--fem-frames-10k N] [--no-10k] [--out DIR]", [&](int i) {
        if (!std::strcmp(argv[i], "--no-10k")) {
          big = false;
          return 0;
        }
        if (i + 1 >= argc) return -1;
        if (!std::strcmp(argv[i], "--frames")) frames = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--fem-frames-10k")) fem_frames_10k = std::atoi(argv[i + 1]);
        else return -1;
        return 1;
      });
  if (frames < 1 || fem_frames_10k < 1) {
    std::fprintf(stderr, "bench_fem_baseline: --frames and --fem-frames-10k must be >= 1\n");
    return 2;
  }
  std::vector<Case> cases;
  std::vector<double> eps = {0.05, 0.2, 0.5};
  if (args.quick) {
    const TriangleMesh n3 = nodule(3).mesh;
    cases.push_back({"nodule L3", n3, select_bottom_fraction(n3, 2, 0.15)});
    // the 10k row's set-up in small: columns where the ball reaches, FEM on 3 frames
    cases.push_back({"nodule L3 subset", n3, select_bottom_fraction(n3, 2, 0.15), true, 3});
    frames = std::min(frames, 8);
    eps = {0.2};
  } else {
    const TriangleMesh n4 = nodule(4).mesh, ico = icosphere(4);
    cases.push_back({"nodule L4", n4, select_bottom_fraction(n4, 2, 0.15)});
    cases.push_back({"icosphere L4", ico, select_bottom_fraction(ico, 2, 0.15)});
    if (big) {
      Case b{"bunny 10k", TriangleMesh(), {}, true, fem_frames_10k};
      b.mesh = bunny_10k(b.fixed);
      cases.push_back(std::move(b));
    }
  }
  std::printf("FEM re-solve per frame (CHOLMOD, fresh factorisation) vs CMA, sticking ball scraping the top, %d frames\n\n",
              frames);
  std::printf("| model | vertices | tet nodes | precompute [s] | contact vertices s | FEM re-solve per frame | CMA contact solve per frame | "
              "force update (haptic) | speedup per frame (FEM / CMA solve + deformation) | speedup per force update | max rel. error u | max rel. error force | "
              "force from C^-1 | speedup FEM / force from C^-1 | GFs | frames re-solved by FEM (of frames in contact) | "
              "capacitance set-up + solve of the frame's S, u_S |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  try {
    Csv csv(args, "fem_baseline", {"model", "vertices", "tet_nodes", "precompute_s", "representation", "s_median",
                                   "fem_ms", "fem_p25_ms", "fem_p75_ms", "cma_solve_ms", "cma_solve_p25_ms",
                                   "cma_solve_p75_ms", "cma_deform_ms", "haptic_force_us", "cap_force_us",
                                   "cap_force_p25_us", "cap_force_p75_us", "speedup_frame", "speedup_haptic_force",
                                   "speedup_cap_force", "max_err_u", "max_err_force", "frames_in_contact",
                                   "fem_frames", "column_vertices", "frames_refused", "setup_solve_ms"});
    for (const Case& c : cases) run(c, frames, eps, csv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_fem_baseline: %s\n", e.what());
    return 1;
  }
  return 0;
}
