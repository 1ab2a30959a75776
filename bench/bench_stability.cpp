// Numerical-stability stress (benchmark suite), fixed seeds:
//  1. a long random walk of contact-set changes (10^5; --quick 2,000) through the solver's
//     sequential updating, inverse cache and drift guard, on float64 and float32 GF storage:
//     the drift residual max|e_j^T M_II Q - e_j^T| of every update (thesis 2.3), the
//     maintained inverse's solution against a fresh factorisation, and against a direct
//     sparse FEM solve, at sampled steps; RSS sampled over the run;
//  2. 10^6 haptic steps (--quick 10^4): Bullet queries of a moving ball at the active
//     contact vertices and the force of the local buffer model (4.1), with a contact
//     re-solve (Simulation::step, as the node's contact loop) every 100 steps; every force
//     finite; RSS sampled;
//  3. ill-conditioned cases: nu = 0.45 / 0.49 / 0.499, a thin plate, G = 1e8 Pa with float32
//     storage, a millimetre-sized object: the CMA against a direct solve;
//  4. a near-singular capacitance: vertex b's GF row and column made a copy of vertex a's
//     plus delta * (a's diagonal block), so C is singular as delta -> 0: rcond and residual
//     as the diagnostic, and the fallback (the set refused with SingularCapacitanceError,
//     the last good constraint set and inverse kept);
//  5. compressed models at high eps (stability of thresholded GFs): a walk of contact patches of 1 to 150
//     vertices through the fast-summation CMA's sequential updating on wavelet GFs at
//     eps = 0.05 / 0.2 / 0.5: refusals, NaN, the maintained inverse against a fresh one and
//     the force against the uncompressed CMA's.
// Writes stability_walk.csv, stability_rss.csv, stability_haptic.csv, stability_cases.csv,
// stability_singular.csv, stability_compressed.csv. Exits 1 if a bound below is broken.
//   usage: bench_stability [--quick] [--out DIR]
#include <random>
#include <set>

#include "bench_common.h"
#include "bench_scenes.h"
#include "bench_simulation.h"
#include "deformable_gf/multires/fast_summation_solver.h"
#include "deformable_gf/contact/haptic_buffer.h"
#include "deformable_gf/mesh/box_surface.h"

using namespace deformable_gf;
using namespace deformable_gf::bench;

namespace {

int failures = 0;
void check(bool ok, const std::string& what) {
  if (!ok) {
    ++failures;
    std::fprintf(stderr, "bench_stability: FAILED: %s\n", what.c_str());
  }
}

constexpr double kDriftBound = 1e-9;       // double path: maintained vs fresh inverse
constexpr double kFloat32Bound = 1e-5;     // float32 storage: CMA vs direct float64 FEM solve
constexpr double kDoubleDirectBound = 1e-8;

double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / b.norm(); }

// CMA solution (tractions as nodal forces, displacements) against the direct FEM solve.
std::pair<double, double> error_vs_direct(const FemScene& sc, const CapacitanceSolver& cma, double G,
                                          const Eigen::Matrix3Xd& uS) {
  const ContactSolution sol = cma.solve(uS);
  const DirectSolution d = direct_solve(sc, G, cma.constrained(), uS);
  return {rel(sol.nodal_forces, d.fS), rel(cma.displacements(sol), d.u)};
}

void walk(const Args& args, Csv& csv, Csv& rss, const char* path, const FemScene& sc) {
  const GFModel& m = *sc.model;
  const double G = 1e4;
  CapacitanceSolver cma(sc.model, G);
  std::mt19937 rng(2026);
  std::set<int> in;
  const int steps = args.quick ? 2000 : 100000, sample = steps / 20;
  const int amp = std::min<int>(50, m.free.size() / 4);  // sets of up to 101 vertices
  double worst_res = 0, worst_fresh = 0, worst_direct = 0, window_res = 0;
  const double size = bounds(m).size;
  bool finite = true;
  const auto t0 = Clock::now();
  for (int step = 1; step <= steps; ++step) {
    const int target = amp + 1 + static_cast<int>(amp * std::sin(step * 2e-3));  // 1 .. 2 amp + 1 vertices
    const int n_change = std::uniform_int_distribution<int>(1, 3)(rng);
    for (int k = 0; k < n_change; ++k) {
      if (static_cast<int>(in.size()) < target)
        in.insert(m.free[std::uniform_int_distribution<size_t>(0, m.free.size() - 1)(rng)]);
      else if (in.size() > 1)
        in.erase(std::next(in.begin(), std::uniform_int_distribution<size_t>(0, in.size() - 1)(rng)));
    }
    const std::vector<int> S(in.begin(), in.end());
    cma.set_constraints(S);
    const double r = cma.inverse_residual();
    finite = finite && std::isfinite(r);
    window_res = std::max(window_res, r);
    if (step % sample == 0) {
      Eigen::Matrix3Xd uS(3, S.size());
      for (size_t i = 0; i < S.size(); ++i) uS.col(i) = -0.01 * size * Eigen::Vector3d(0.2, -0.1, 1.0);
      CapacitanceSolver fresh(sc.model, G);
      fresh.set_constraints(S);
      const ContactSolution a = cma.solve(uS), b = fresh.solve(uS);
      finite = finite && a.tractions.allFinite();
      const double e_fresh = rel(a.tractions, b.tractions);
      const auto [e_force, e_u] = error_vs_direct(sc, cma, G, uS);
      worst_res = std::max(worst_res, window_res);
      worst_fresh = std::max(worst_fresh, e_fresh);
      worst_direct = std::max(worst_direct, std::max(e_force, e_u));
      csv.row({path, num(step), num(S.size()), num(window_res), num(e_fresh), num(e_force), num(e_u)});
      window_res = 0;
    }
    if (step % (steps / 100) == 0) rss.row({std::string("walk ") + path, num(step), num(seconds_since(t0)), num(rss_mib())});
  }
  const auto& c = cma.inverse_counters();
  std::printf("| %s | %d | %ld / %ld / %ld (%ld drift) | %.2e | %.2e | %.2e | %s |\n", path, steps, c.additions,
              c.deletions, c.refactorizations, c.drift_refactorizations, worst_res, worst_fresh, worst_direct,
              finite ? "none" : "YES");
  check(finite, std::string("NaN/Inf in the ") + path + " walk");
  check(worst_res < kDriftBound, std::string(path) + " drift residual above 1e-9");
  check(worst_fresh < kDriftBound, std::string(path) + " maintained inverse differs from a fresh one by more than 1e-9");
  const bool f32 = m.xi_pp.precision() == GFPrecision::Float32;
  check(worst_direct < (f32 ? kFloat32Bound : kDoubleDirectBound), std::string(path) + " error against the direct solve");
}

void haptic_steps(const Args& args, Csv& csv, Csv& rss, const FemScene& sc) {
  const GFModel& m = *sc.model;
  const double L = m.length_scale_m;
  const Eigen::Vector3d hi = bounds(m).hi;
  const double size = bounds(m).size, r = 0.3 * size;
  Simulation sim(ball_simulation_config(m, r, 1e4, ContactMode::Sticking));
  sim.load_model(sc.model);
  RigidTool probe = RigidTool::sphere(r);  // the haptic thread's own Bullet check at the active vertices
  std::mt19937 rng(7);
  std::normal_distribution<double> step_dist(0, 2e-4 * size);
  Eigen::Vector3d centre(0, 0, hi.z() + r - 0.05 * size), p = centre;
  HapticBuffer buf;
  long k = 0;
  auto resolve = [&] {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = p;
    probe.set_pose(T);
    sim.set_tool_pose(0, T, 1e-3 * k);
    if (!sim.step(1e-3 * k).solved) throw std::runtime_error("haptic run: a contact re-solve was refused");
    buf = sim.haptic_buffer();
  };
  resolve();
  const long steps = args.quick ? 10000 : 1000000;
  long nonfinite = 0, in_contact = 0, solves = 1;
  double fmax = 0, dmin = 0;
  const auto t0 = Clock::now();
  for (k = 1; k <= steps; ++k) {
    // bounded random walk of the device around the press point
    p += Eigen::Vector3d(step_dist(rng), step_dist(rng), step_dist(rng));
    p = centre + (p - centre).cwiseMax(-0.04 * size).cwiseMin(0.04 * size);
    // collision check of the tool at the active vertices (Bullet) and the force (4.1)
    for (int v : sim.contact().vertices) dmin = std::min(dmin, probe.query(L * m.mesh.vertices.col(v)).signed_distance);
    Eigen::Vector3d F, tau;
    render_haptic_buffer(buf, &p, &F, &tau);
    if (!F.allFinite() || !tau.allFinite()) ++nonfinite;
    if (F.squaredNorm() > 0) ++in_contact;
    fmax = std::max(fmax, F.norm());
    if (k % 100 == 0) {
      resolve();
      ++solves;
    }
    if (k % (steps / 100) == 0) rss.row({"haptic", num(k), num(seconds_since(t0)), num(rss_mib())});
  }
  csv.row({num(steps), num(solves), num(nonfinite), num(in_contact), num(fmax), num(seconds_since(t0))});
  std::printf("\n%ld haptic steps (%ld contact re-solves): %ld non-finite forces, %ld steps in contact, max |f| %.3g N, "
              "%.1f s\n", steps, solves, nonfinite, in_contact, fmax, seconds_since(t0));
  check(nonfinite == 0, "non-finite haptic force");
  check(in_contact > steps / 2, "the haptic run was mostly out of contact");
}

// One ill-conditioned case: s = 10 vertices at the top pressed by 1% of the size.
void ill_case(Csv& csv, const std::string& name, const FemScene& sc, double G) {
  const GFModel& m = *sc.model;
  const double size = bounds(m).size;
  CapacitanceSolver cma(sc.model, G);
  const std::vector<int> S = top_patch(m, 10);
  cma.set_constraints(S);
  const Eigen::Matrix3Xd uS = Eigen::Vector3d(0, 0, -0.01 * size).replicate(1, S.size());
  const auto [e_f, e_u] = error_vs_direct(sc, cma, G, uS);
  const bool f32 = m.xi_pp.precision() == GFPrecision::Float32;
  const double force = cma.solve(uS).force.norm();
  csv.row({name, f32 ? "float32" : "float64", num(m.num_vertices()), num(cma.capacitance_rcond()), num(force),
           num(e_f), num(e_u)});
  std::printf("| %s | %s | %d | %.2e | %.3g | %.2e | %.2e |\n", name.c_str(), f32 ? "float32" : "float64",
              m.num_vertices(), cma.capacitance_rcond(), force, e_f, e_u);
  check(std::isfinite(e_f) && std::isfinite(e_u), name + ": non-finite error");
  check(std::max(e_f, e_u) < (f32 ? 1e-3 : 1e-6), name + ": error against the direct solve");
}

void ill_conditioned(const Args& args, Csv& csv) {
  std::printf("\n| case | GF storage | vertices | rcond(C) | force [N] | force rel. error | displacement rel. error |\n"
              "|---|---|---|---|---|---|---|\n");
  const int level = args.quick ? 2 : 3;
  const TriangleMesh nod = nodule(level).mesh;
  for (double nu : {0.3, 0.45, 0.49, 0.499})
    for (GFPrecision p : {GFPrecision::Float64, GFPrecision::Float32})
      ill_case(csv, "nodule nu=" + num(nu), fem_scene(nod, nu, p), 1e4);
  // a thin plate 10 cm x 10 cm x 2 mm (aspect 50), held along one edge (x < 1 cm)
  const int c = args.quick ? 8 : 16;
  const TriangleMesh plate = box_surface({0.1, 0.1, 0.002}, {c, c, 1});
  const std::vector<int> edge = select_in_box(plate, {-1, -1, -1}, {0.0101, 1, 1});
  for (GFPrecision p : {GFPrecision::Float64, GFPrecision::Float32})
    ill_case(csv, "thin plate 50:1", fem_scene(plate, 0.3, p, edge), 1e4);
  ill_case(csv, "nodule G=1e8 Pa", fem_scene(nod, 0.4, GFPrecision::Float32), 1e8);
  TriangleMesh mm = nod;
  mm.vertices *= 1e-3;  // a 0.1 mm nodule: lengths of order mm and below
  for (GFPrecision p : {GFPrecision::Float64, GFPrecision::Float32})
    ill_case(csv, "nodule in mm (x1e-3)", fem_scene(mm, 0.4, p), 1e4);
}

void near_singular(Csv& csv) {
  const FemScene sc = fem_scene(nodule(2).mesh, 0.4, GFPrecision::Float64);
  const GFModel& m0 = *sc.model;
  const std::vector<int> patch = top_patch(m0, 4);
  const int a = patch[0], b = patch[1];
  const Eigen::Index ia = 3 * m0.free_index()[a], ib = 3 * m0.free_index()[b];
  // M = Xi D_a^-1 is the SPD matrix the solver inverts (Maxwell-Betti); copy a into b
  Eigen::MatrixXd Xi = m0.xi_pp.to_double();
  Eigen::VectorXd d(Xi.cols());
  for (Eigen::Index j = 0; j < Xi.cols(); ++j) d(j) = m0.areas(m0.free[j / 3]);
  const Eigen::MatrixXd M0 = Xi * d.cwiseInverse().asDiagonal();
  std::printf("\nnear-singular capacitance: vertex %d's GF row/column := vertex %d's + delta * its diagonal block;\n"
              "the solver first holds {%d, %d}, then is asked for {%d, %d, %d, %d}\n\n"
              "| delta | accepted | rcond(C) | inverse residual | traction rel. error vs dense LU | message |\n"
              "|---|---|---|---|---|---|\n", b, a, patch[2], patch[3], a, b, patch[2], patch[3]);
  for (double delta : {1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12, 1e-14, 0.0}) {
    Eigen::MatrixXd M = M0;
    M.middleRows(ib, 3) = M0.middleRows(ia, 3);
    M.middleCols(ib, 3) = M.middleCols(ia, 3);
    M.block(ib, ib, 3, 3) = (1 + delta) * M0.block(ia, ia, 3, 3);
    auto mod = std::make_shared<GFModel>(m0);
    mod->xi_pp = GFMatrix(Eigen::MatrixXd(M * d.asDiagonal()), GFPrecision::Float64);
    CapacitanceSolver cma(mod, 1e4);
    const std::vector<int> good{patch[2], patch[3]}, S{a, b, patch[2], patch[3]};
    cma.set_constraints(good);
    const Eigen::Matrix3Xd u_good = Eigen::Matrix3Xd::Constant(3, 2, -1e-4);
    const Eigen::Matrix3Xd p_good = cma.solve(u_good).tractions;
    std::string message = "";
    bool accepted = true;
    double err = NAN;
    try {
      cma.set_constraints(S);
      // independent reference: dense LU of p = -C^-1 u = Xi_SS^-1 u (eq. 4.10, nondimensional)
      const std::vector<Eigen::Index> idx = scalar_indices({m0.free_index()[a], m0.free_index()[b],
                                                            m0.free_index()[patch[2]], m0.free_index()[patch[3]]});
      const Eigen::MatrixXd XiSS = mod->xi_pp.gather(idx, idx);
      Eigen::VectorXd u = Eigen::VectorXd::Zero(12);
      for (int i = 0; i < 4; ++i) u.segment<3>(3 * i) << 1e-4 * (i + 1), -2e-4, -1e-4 * i;
      const Eigen::VectorXd p_ref = XiSS.fullPivLu().solve(u / m0.length_scale_m) * 1e4;
      const Eigen::Matrix3Xd p = cma.solve(Eigen::Map<const Eigen::Matrix3Xd>(u.data(), 3, 4)).tractions;
      err = (Eigen::Map<const Eigen::VectorXd>(p.data(), 12) - p_ref).norm() / p_ref.norm();
    } catch (const SingularCapacitanceError& e) {
      accepted = false;
      message = e.what();
      // the fallback: the last good set and inverse stay in force
      check(cma.constrained() == good, "a refused set changed the constraint set");
      check(rel(cma.solve(u_good).tractions, p_good) < 1e-12, "a refused set changed the solution");
    }
    const std::string shown = message.substr(0, 90);
    csv.row({num(delta), accepted ? "1" : "0", num(cma.capacitance_rcond()), num(cma.inverse_residual()), num(err),
             "\"" + shown + "\""});
    std::printf("| %.0e | %s | %.2e | %.2e | %.2e | %s |\n", delta, accepted ? "yes" : "refused",
                cma.capacitance_rcond(), cma.inverse_residual(), err, shown.c_str());
    if (delta == 0.0) check(!accepted, "an exactly singular capacitance was accepted");
    if (delta >= 1e-6) check(accepted && err < 1e-6, "a well-separated set was refused or inaccurate");
  }
}

void compressed_walk(const Args& args, Csv& csv) {
  const int level = args.quick ? 3 : 4;
  const SubdivisionHierarchy h = nodule(level);
  const FemScene sc = fem_scene(h.mesh, 0.4, GFPrecision::Float32);
  const GFModel& m = *sc.model;
  const double G = 1e4, size = bounds(m).size;
  const int steps = args.quick ? 200 : 2000, sample = steps / 20;
  const int smax = std::min<int>(150, static_cast<int>(m.free.size()) / 2);
  CapacitanceSolver exact(sc.model, G);
  std::printf("\nCompressed GFs at high eps: nodule L%d (%d vertices, FEM, float32), %d contact patches of 1 to %d "
              "vertices (nearest to a centre that moves every 100 steps), fixed seed 2027\n\n"
              "| wavelet | eps | compression | refused | NaN | additions / deletions / refactorisations | "
              "max rel. diff. vs fresh inverse | max force rel. error vs uncompressed CMA |\n"
              "|---|---|---|---|---|---|---|---|\n",
              level, m.num_vertices(), steps, smax);
  for (const WaveletOptions wo : {WaveletOptions{WaveletBasis::Linear, true}, WaveletOptions{WaveletBasis::Butterfly, true}})
    for (double eps : {0.05, 0.2, 0.5}) {
      CompressOptions o;
      o.wavelet = wo;
      o.epsilon = eps;
      const std::shared_ptr<const WaveletGF> w = compress_gf(m, h, o);
      FastSummationSolver fast(sc.model, w, h, G);
      std::mt19937 rng(2027);
      int centre = m.free[0];
      long refused = 0, nonfinite = 0;
      double worst_fresh = 0, worst_force = 0;
      for (int step = 1; step <= steps; ++step) {
        if (step % 100 == 1) centre = m.free[std::uniform_int_distribution<size_t>(0, m.free.size() - 1)(rng)];
        const int s = 1 + static_cast<int>((smax - 1) * (0.5 - 0.5 * std::cos(2 * M_PI * step / 200.0)));
        const std::vector<int> S = patch_around(m, centre, s);
        try {
          fast.set_constraints(S);
        } catch (const SingularCapacitanceError&) {
          ++refused;
          continue;
        }
        Eigen::Matrix3Xd uS(3, S.size());
        for (size_t i = 0; i < S.size(); ++i)
          uS.col(i) = -0.01 * size * m.mesh.vertices.col(S[i]).normalized() + 1e-3 * size * Eigen::Vector3d(0.2, -0.1, 0) * (i % 3);
        const ContactSolution a = fast.solve(uS);
        if (!a.tractions.allFinite()) ++nonfinite;
        if (step % sample == 0) {
          FastSummationSolver fresh(sc.model, w, h, G);
          fresh.set_constraints(S);
          worst_fresh = std::max(worst_fresh, rel(a.tractions, fresh.solve(uS).tractions));
          exact.set_constraints(S);
          const Eigen::Vector3d f = exact.solve(uS).force;
          worst_force = std::max(worst_force, (a.force - f).norm() / f.norm());
        }
      }
      const auto& c = fast.inverse_counters();
      const double ratio = compression_ratio(*w, static_cast<int>(m.free.size()));
      csv.row({wavelet_name(wo), num(eps), num(ratio), num(refused), num(nonfinite), num(c.additions), num(c.deletions),
               num(c.refactorizations), num(worst_fresh), num(worst_force)});
      std::printf("| %s | %g | %.1f | %ld | %ld | %ld / %ld / %ld | %.2e | %.2e |\n", wavelet_name(wo).c_str(), eps, ratio,
                  refused, nonfinite, c.additions, c.deletions, c.refactorizations, worst_fresh, worst_force);
      const std::string what = wavelet_name(wo) + " eps " + num(eps);
      check(refused == 0, what + ": a contact patch was refused");
      check(nonfinite == 0, what + ": non-finite tractions");
      check(worst_fresh < 1e-6, what + ": maintained inverse differs from a fresh one");
      check(worst_force < 1.0, what + ": force error against the uncompressed CMA not below 100%");
    }
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = parse_args(argc, argv, "bench_stability [--quick] [--out DIR]");
  try {
    Csv walk_csv(args, "stability_walk", {"path", "step", "s", "max_residual", "err_vs_fresh", "err_force_vs_direct",
                                          "err_u_vs_direct"});
    Csv rss(args, "stability_rss", {"run", "step", "seconds", "rss_mib"});
    Csv hap(args, "stability_haptic", {"steps", "solves", "nonfinite", "in_contact", "max_force_n", "seconds"});
    Csv cases(args, "stability_cases", {"case", "storage", "vertices", "rcond", "force_n", "err_force", "err_u"});
    Csv sing(args, "stability_singular", {"delta", "accepted", "rcond", "residual", "err_vs_lu", "message"});
    Csv comp(args, "stability_compressed", {"wavelet", "eps", "compression", "refused", "nonfinite", "additions",
                                            "deletions", "refactorizations", "err_vs_fresh", "err_force"});
    const int level = args.quick ? 2 : 3;
    std::printf("Random walk of contact sets (1 to min(101, free/2) vertices) on the nodule L%d, fixed seed 2026\n\n"
                "| GF storage | set changes | additions / deletions / refactorisations | max drift residual | "
                "max rel. diff. vs fresh inverse | max rel. error vs direct FEM | NaN |\n|---|---|---|---|---|---|---|\n",
                level);
    const FemScene f64 = fem_scene(nodule(level).mesh, 0.4, GFPrecision::Float64);
    const FemScene f32 = fem_scene(nodule(level).mesh, 0.4, GFPrecision::Float32);
    walk(args, walk_csv, rss, "float64", f64);
    walk(args, walk_csv, rss, "float32", f32);
    haptic_steps(args, hap, rss, f32);
    ill_conditioned(args, cases);
    near_singular(sing);
    compressed_walk(args, comp);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_stability: %s\n", e.what());
    return 1;
  }
  std::printf("\nbounds: drift and fresh-inverse difference < %.0e (both storages); CMA vs direct FEM < %.0e (float64), "
              "< %.0e (float32)\n%s\n", kDriftBound, kDoubleDirectBound, kFloat32Bound,
              failures ? "SOME BOUNDS BROKEN" : "all bounds hold");
  return failures ? 1 : 0;
}
