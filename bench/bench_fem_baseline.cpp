// Peer baseline, side by side in one run (issue 7, item 2): what a user would do without
// Green's functions — re-solve the FEM every frame with a fresh sparse Cholesky (CHOLMOD)
// — against the CMA on the same mesh and the same contact sequence: a ball (sticking
// contact) scraping across the top of the object. Per frame, both solve the same
// boundary-value problem (the CMA's active set and prescribed displacements); the FEM
// solution is the exact one, so the CMA's error is measured against it.
// Per force update, the CMA has two answers: the haptic loop's local buffer model (4.1),
// and the force from the maintained capacitance inverse, p_S = -C^-1 u_S, f = a_S^T p_S
// (eq. 4.10-4.11), O(s^2); the FEM baseline needs a re-solve for every new force.
// GF representations: "dense". Hook for the wavelet GFs at several epsilon (issue 5):
// add them to `representations` in run(); each gets its own row.
//   usage: bench_fem_baseline [--quick] [--frames N] [--out DIR]   (writes DIR/fem_baseline.csv)
// Times are medians [p25, p75] over the frames.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bench_common.h"
#include "deformable_gf/contact/haptic_buffer.h"
#include "deformable_gf/contact/unilateral_contact.h"
#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/mesh/vertex_selection.h"
#include "deformable_gf/precompute/fem_precompute.h"
#include "deformable_gf/precompute/linear_elasticity.h"

using namespace deformable_gf;
using Clock = std::chrono::steady_clock;

namespace {

struct Quartiles {
  double median = 0, p25 = 0, p75 = 0;
};

Quartiles quartiles(std::vector<double> t) {
  if (t.empty()) return {};
  std::sort(t.begin(), t.end());
  auto q = [&](double p) { return t[static_cast<size_t>(p * (t.size() - 1) + 0.5)]; };
  return {q(0.5), q(0.25), q(0.75)};
}

std::string fmt(const Quartiles& q, double scale, const char* unit) {
  char b[96];
  std::snprintf(b, sizeof b, "%.3g [%.3g, %.3g] %s", q.median * scale, q.p25 * scale, q.p75 * scale, unit);
  return b;
}

double seconds(const std::function<void()>& f) {
  const auto t0 = Clock::now();
  f();
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct Case {
  std::string name;
  TriangleMesh mesh;
};

void run(const Case& c, int frames, bench::Csv& csv) {
  const double G = 1e4;
  FemSetup setup;
  FemOptions fopt;  // float32 GFs, as gf_precompute stores them by default
  auto t0 = Clock::now();
  auto model = std::make_shared<const GFModel>(
      precompute_fem(c.mesh, select_bottom_fraction(c.mesh, 2, 0.15), 0.4, fopt, nullptr, &setup));
  const double precompute_s = std::chrono::duration<double>(Clock::now() - t0).count();
  const GFModel& m = *model;
  const double L = m.length_scale_m;
  const Eigen::Vector3d lo = L * m.mesh.vertices.rowwise().minCoeff(), hi = L * m.mesh.vertices.rowwise().maxCoeff();
  const double size = (hi - lo).maxCoeff(), r = 0.3 * size;

  // representations: {"dense", model}; wavelet models at several epsilon go here (issue 5)
  const std::string representation = "dense";
  CapacitanceSolver cma(model, G);
  ContactOptions opt;
  opt.mode = ContactMode::Sticking;
  opt.max_passes = 20;
  opt.broadphase = std::make_shared<const VertexBroadphase>(m);
  std::vector<int> warm;
  std::vector<double> t_cma, t_force, t_cforce, t_deform, t_fem, err_u, err_f;
  std::vector<int> sizes;
  for (int k = 0; k < frames; ++k) {
    const double a = frames > 1 ? static_cast<double>(k) / (frames - 1) : 0.5;
    RigidTool ball = RigidTool::sphere(r);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() << (-0.15 + 0.3 * a) * size, 0.05 * size * std::sin(6.28 * a), hi.z() + r - 0.06 * size;
    ball.set_pose(T);
    ContactResult res;
    t_cma.push_back(seconds([&] { res = solve_unilateral_contact(cma, {ball}, opt, warm); }));
    warm = res.vertices;
    if (res.vertices.empty()) continue;
    // one force update of the haptic loop from the local buffer model
    const HapticBuffer buf = make_haptic_buffer(cma, res, {ball});
    Eigen::Vector3d p = T.translation() + Eigen::Vector3d(1e-5, 0, -1e-5), F, tau;
    t_force.push_back(seconds([&] {
      for (int i = 0; i < 1000; ++i) render_haptic_buffer(buf, &p, &F, &tau);
    }) / 1000);
    Eigen::Matrix3Xd u_cma;
    t_deform.push_back(seconds([&] { u_cma = cma.displacements(res.solution); }));
    // the baseline: the same BVP by a fresh FEM factorisation and solve
    const std::vector<int>& S = res.vertices;
    std::vector<int> dir = m.fixed;
    dir.insert(dir.end(), S.begin(), S.end());
    Eigen::Matrix3Xd vals = Eigen::Matrix3Xd::Zero(3, dir.size());
    for (size_t i = 0; i < S.size(); ++i) {
      const Eigen::Vector3d x = L * m.mesh.vertices.col(S[i]);
      vals.col(m.fixed.size() + i) = (ball.query(x).surface_point - x) / L;
    }
    const Eigen::Matrix3Xd forces = Eigen::Matrix3Xd::Zero(3, setup.tets.nodes.cols());
    Eigen::Matrix3Xd reactions, u;
    // the force from the capacitance inverse for these prescribed displacements (4.10-4.11)
    const Eigen::Matrix3Xd uS = vals.rightCols(S.size()) * L;
    Eigen::Vector3d f_cap = Eigen::Vector3d::Zero();
    t_cforce.push_back(seconds([&] {
      for (int i = 0; i < 100; ++i) f_cap += cma.solve(uS).force;
    }) / 100);
    t_fem.push_back(seconds([&] { u = solve_dirichlet(setup.K, dir, vals, forces, &reactions); }));
    const Eigen::Matrix3Xd u_fem = u.leftCols(m.num_vertices()) * L;
    const Eigen::Vector3d f_fem = reactions.rightCols(S.size()).rowwise().sum() * G * L * L;
    err_u.push_back((u_cma - u_fem).norm() / u_fem.norm());
    err_f.push_back((res.solution.force - f_fem).norm() / f_fem.norm());
    sizes.push_back(static_cast<int>(S.size()));
  }
  const Quartiles qc = quartiles(t_cma), qf = quartiles(t_force), qd = quartiles(t_deform), qe = quartiles(t_fem);
  const Quartiles qs = quartiles(std::vector<double>(sizes.begin(), sizes.end())), qk = quartiles(t_cforce);
  const double eu = *std::max_element(err_u.begin(), err_u.end()), ef = *std::max_element(err_f.begin(), err_f.end());
  std::printf("| %s | %d | %d | %.1f | %s | %s | %s | %s | %.0fx | %.0fx | %.2g | %.2g | %s | %.0fx | %s |\n", c.name.c_str(),
              m.num_vertices(), static_cast<int>(setup.tets.nodes.cols()), precompute_s,
              fmt(qs, 1, "").c_str(), fmt(qe, 1e3, "ms").c_str(), fmt(qc, 1e3, "ms").c_str(),
              fmt(qf, 1e6, "us").c_str(), qe.median / (qc.median + qd.median), qe.median / qf.median, eu, ef,
              fmt(qk, 1e6, "us").c_str(), qe.median / qk.median, representation.c_str());
  using bench::num;
  csv.row({c.name, num(m.num_vertices()), num(static_cast<int>(setup.tets.nodes.cols())), num(precompute_s),
           representation, num(qs.median), num(qe.median * 1e3), num(qe.p25 * 1e3), num(qe.p75 * 1e3),
           num(qc.median * 1e3), num(qc.p25 * 1e3), num(qc.p75 * 1e3), num(qd.median * 1e3), num(qf.median * 1e6),
           num(qk.median * 1e6), num(qk.p25 * 1e6), num(qk.p75 * 1e6), num(qe.median / (qc.median + qd.median)),
           num(qe.median / qf.median), num(qe.median / qk.median), num(eu), num(ef), num(err_u.size())});
  std::printf("|   (full-surface deformation sum of the CMA: %s; frames with contact: %zu of %d) |||||||||||\n",
              fmt(qd, 1e3, "ms").c_str(), err_u.size(), frames);
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 40;
  const bench::Args args = bench::parse_args(argc, argv, "bench_fem_baseline [--quick] [--frames N] [--out DIR]",
                                             [&](int i) {
                                               if (std::strcmp(argv[i], "--frames") || i + 1 >= argc) return -1;
                                               frames = std::atoi(argv[i + 1]);
                                               return 1;
                                             });
  const bool quick = args.quick;
  if (frames < 1) {
    std::fprintf(stderr, "bench_fem_baseline: --frames must be >= 1\n");
    return 2;
  }
  std::vector<Case> cases;
  if (quick) {
    cases.push_back({"nodule L3", nodule(3).mesh});
    frames = std::min(frames, 8);
  } else {
    cases.push_back({"nodule L4", nodule(4).mesh});
    TriangleMesh ico = icosahedron();
    ico.vertices *= 0.05;
    cases.push_back({"icosphere L4", loop_subdivide(ico, 4).mesh});
  }
  std::printf("FEM re-solve per frame (CHOLMOD, fresh factorisation) vs CMA, sticking ball scraping the top, %d frames\n\n",
              frames);
  std::printf("| model | vertices | tet nodes | precompute [s] | contact vertices s | FEM re-solve per frame | CMA contact solve per frame | "
              "force update (haptic) | speedup per frame (FEM / CMA solve + deformation) | speedup per force update | max rel. error u | max rel. error force | "
              "force from C^-1 | speedup FEM / force from C^-1 | GFs |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  try {
    bench::Csv csv(args, "fem_baseline", {"model", "vertices", "tet_nodes", "precompute_s", "representation", "s_median",
                                          "fem_ms", "fem_p25_ms", "fem_p75_ms", "cma_solve_ms", "cma_solve_p25_ms",
                                          "cma_solve_p75_ms", "cma_deform_ms", "haptic_force_us", "cap_force_us",
                                          "cap_force_p25_us", "cap_force_p75_us", "speedup_frame",
                                          "speedup_haptic_force", "speedup_cap_force", "max_err_u", "max_err_force",
                                          "frames_in_contact"});
    for (const Case& c : cases) run(c, frames, csv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_fem_baseline: %s\n", e.what());
    return 1;
  }
  return 0;
}
