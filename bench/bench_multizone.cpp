// Benchmark: multizone objects (thesis 5.1) against the competent user's alternative, one
// FEM precompute of the whole object. Elastic chains of 2-4 cubes (20 mm) stacked along z,
// bonded at held seams (each cube precomputed with its seam faces fixed), the first held at
// its base, pressed on the top of the last by a 6 mm sphere. Per chain, medians side by
// side in one run:
//  - the seam system's refactorisation when the top cube turns (set_zone_poses, 5.1.3);
//  - the multizone press solved in the zones' GFs: set_constraints + solve (its Schur
//    complement of the seam system, 5.8 and 2.35);
//  - making the union model (the bonded object as one GF model), i.e. what the node pays
//    when a joint turns, and the user's whole step on it (Simulation::step: Bullet query,
//    capacitance update, force);
//  - the peer: precompute_fem of the same surface (the union's) with the same support,
//    which a user without zones redoes for every configuration, and the same step on it;
//    the force difference between the two at the same pose (the two tetrahedral meshes'
//    discretisation difference; the zones are meshed separately);
// then traction seams bonded in full or by surface-only seam unknowns (the cut's rim):
// seam size, union and press times, and the rim bond's force error.
//
// usage: bench_multizone [--quick] [--out DIR]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "bench_common.h"
#include "deformable_gf/mesh/box_surface.h"
#include "deformable_gf/multizone/seam_matching.h"
#include "deformable_gf/multizone/union_model.h"
#include "deformable_gf/precompute/fem_precompute.h"
#include "deformable_gf/simulation/simulation.h"

using namespace deformable_gf;

namespace {

FemOptions linear_fem() {
  FemOptions o;
  o.element = ElementOrder::Linear;  // this bench measures multizone solves, not the element order (bench_element_order)
  return o;
}

constexpr double kSide = 0.02, kG = 1e4, kNu = 0.4, kRadius = 0.006;

std::vector<int> on_plane_z(const TriangleMesh& m, double z) {
  std::vector<int> out;
  for (int v = 0; v < m.num_vertices(); ++v)
    if (std::abs(m.vertices(2, v) - z) < 1e-12) out.push_back(v);
  return out;
}

// Cube k of the chain [0, s]^2 x [k s, (k + 1) s], its bottom (the base or a seam) and
// its top (a seam, but for the last) fixed.
std::vector<Zone> chain(int count, int cells) {
  std::vector<Zone> zones;
  FemOptions opt = linear_fem();
  opt.fixed_columns = true;
  opt.precision = GFPrecision::Float64;
  for (int k = 0; k < count; ++k) {
    TriangleMesh m = box_surface(Eigen::Vector3d::Constant(kSide), Eigen::Vector3i::Constant(cells));
    m.vertices.row(2).array() += k * kSide;
    std::vector<int> fixed = on_plane_z(m, k * kSide);  // the base, or the seam below
    if (k + 1 < count) {                                 // the seam above
      const std::vector<int> top = on_plane_z(m, (k + 1) * kSide);
      fixed.insert(fixed.end(), top.begin(), top.end());
    }
    std::sort(fixed.begin(), fixed.end());
    zones.push_back(Zone{std::make_shared<GFModel>(precompute_fem(m, fixed, kNu, opt)), kG, Eigen::Isometry3d::Identity(),
                         "cube " + std::to_string(k)});
  }
  return zones;
}

SimulationConfig sphere_config() {
  SimulationConfig c;
  c.shear_modulus = kG;
  SimulationTool t;
  t.name = "ball";
  t.parts.push_back({RigidTool::sphere(kRadius), Eigen::Isometry3d::Identity(), "ball"});
  c.tools = {t};
  return c;
}

// Steps with the ball alternating between two depths over a vertex near the top's centre:
// every step moves.
struct Steps {
  bench::Stats time;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // at the deeper pose
};
Steps press(Simulation& sim, double top, int cells, int reps) {
  const double at = std::floor(0.5 * cells) * kSide / cells;  // over a vertex near the top's centre
  std::vector<double> t;
  Steps s;
  for (int i = 0; i < reps; ++i) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    const double depth = (i % 2) ? 4e-4 : 3e-4;
    pose.translation() << at, at, top + kRadius - depth;
    sim.set_tool_pose(0, pose, i);
    const auto t0 = bench::Clock::now();
    const StepResult r = sim.step(i);
    t.push_back(bench::seconds_since(t0));
    if (i % 2) s.force = r.tool_force_object[0];
  }
  s.time = bench::stats(t);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const bench::Args args = bench::parse_args(argc, argv, "bench_multizone [--quick] [--out DIR]");
  std::printf("%s\n", bench::use_blas_threads(1).c_str());
  const std::vector<int> counts = args.quick ? std::vector<int>{2} : std::vector<int>{2, 3, 4};
  const std::vector<int> cells_list = args.quick ? std::vector<int>{3} : std::vector<int>{3, 5};
  const int reps = args.quick ? 6 : 40, union_reps = args.quick ? 1 : 3;
  bench::Csv csv(args, "multizone", {"zones", "seam_vertices", "union_vertices", "refactor_ms", "multizone_press_ms",
                                    "union_ms", "union_step_ms", "fem_precompute_s", "fem_step_ms", "force_difference"});
  std::printf("| zones | seam vertices | union vertices | refactor [ms] | multizone press [ms] | make union [ms] | "
              "step on the union [ms] | FEM precompute of the whole [s] | step on the FEM model [ms] | "
              "FEM precompute / (refactor + union) | force difference |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  bench::Summary summary(args, "multizone");
  double last_ratio = NAN;
  for (int cells : cells_list)
    for (int count : counts) {
      std::vector<Zone> zones = chain(count, cells);
      std::vector<Seam> seams;
      for (int k = 0; k + 1 < count; ++k) seams.push_back(find_held_seam(zones, k, k + 1, 1e-9));
      MultizoneSolver solver(zones, seams);

      // Turning the top cube about its lower seam's centre line: each call refactors.
      std::vector<double> refactor;
      const Eigen::Vector3d joint(0.5 * kSide, 0.5 * kSide, (count - 1) * kSide);
      for (int i = 0; i < reps; ++i) {
        std::vector<Eigen::Isometry3d> poses(count, Eigen::Isometry3d::Identity());
        Eigen::Isometry3d& turn = poses.back();
        turn.linear() = Eigen::AngleAxisd((i % 2) ? 0.02 : -0.02, Eigen::Vector3d::UnitX()).toRotationMatrix();
        turn.translation() = joint - turn.linear() * joint;
        refactor.push_back(bench::time_seconds([&] { solver.set_zone_poses(poses); }));
      }
      solver.set_zone_poses(std::vector<Eigen::Isometry3d>(count, Eigen::Isometry3d::Identity()));

      // The press in the zones' GFs: the top face's central vertices pushed down.
      const GFModel& tip = *zones.back().model;
      std::vector<int> patch;
      for (int v : tip.free) {
        const Eigen::Vector3d x = tip.length_scale_m * tip.mesh.vertices.col(v);
        if (std::abs(x.z() - count * kSide) < 1e-12 && (x.head<2>().array() - 0.5 * kSide).abs().maxCoeff() <= 0.2 * kSide)
          patch.push_back(v);
      }
      std::vector<double> mz;
      for (int i = 0; i < reps; ++i) {
        std::vector<std::vector<int>> S(count);
        S.back() = patch;
        if (i % 2) S.back().pop_back();  // a changed set: a new Schur complement
        std::vector<ZoneLoad> loads(count);
        loads.back().prescribed = Eigen::Vector3d(0, 0, -1e-4).replicate(1, S.back().size());
        mz.push_back(bench::time_seconds([&] {
          solver.set_constraints(S);
          solver.solve(loads);
        }));
      }
      solver.set_constraints(std::vector<std::vector<int>>(count));

      std::vector<double> un;
      std::shared_ptr<const UnionModel> u;
      for (int i = 0; i < union_reps; ++i)
        un.push_back(bench::time_seconds([&] { u = std::make_shared<const UnionModel>(build_union_model(solver, kG)); }));
      Simulation on_union(sphere_config());
      on_union.load_model(u->model, "union");
      const Steps su = press(on_union, count * kSide, cells, reps);

      // The peer: the whole surface precomputed by FEM, held at its base.
      TriangleMesh whole = u->model->mesh;
      whole.vertices *= u->model->length_scale_m;
      std::shared_ptr<const GFModel> fem;
      const double fem_s = bench::time_seconds([&] {
        fem = share_model(precompute_fem(whole, on_plane_z(whole, 0), kNu, linear_fem()));
      });
      Simulation on_fem(sphere_config());
      on_fem.load_model(fem, "fem");
      const Steps sf = press(on_fem, count * kSide, cells, reps);

      const bench::Stats rf = bench::stats(refactor), mp = bench::stats(mz), ub = bench::stats(un);
      const double ratio = fem_s / (rf.median + ub.median);
      const double diff = (su.force - sf.force).norm() / sf.force.norm();
      last_ratio = ratio;
      std::printf("| %d | %zu | %d | %s | %s | %.3g | %s | %.3g | %s | %.3g | %.1f %% |\n", count, seams[0].vertices_a.size(),
                  u->model->num_vertices(), bench::fmt(rf, 1e3).c_str(), bench::fmt(mp, 1e3).c_str(), 1e3 * ub.median,
                  bench::fmt(su.time, 1e3).c_str(), fem_s, bench::fmt(sf.time, 1e3).c_str(), ratio, 100 * diff);
      csv.row({bench::num(count), bench::num(seams[0].vertices_a.size()), bench::num(u->model->num_vertices()),
               bench::num(1e3 * rf.median), bench::num(1e3 * mp.median), bench::num(1e3 * ub.median),
               bench::num(1e3 * su.time.median), bench::num(fem_s), bench::num(1e3 * sf.time.median), bench::num(diff)});
    }
  std::printf("\nMedians [p25, p75] over %d steps (union: %d makes). The step is the user's whole step "
              "(Simulation::step: the Bullet query, the capacitance update, the force) with the ball moving "
              "between two depths; the FEM precompute is what a user without zones redoes for every "
              "configuration of the chain (the node makes the union again instead: refactor + make union).\n",
              reps, union_reps);
  // Surface-only seam unknowns (surface_only_seam): two cubes side by side, each held at
  // its base, bonded at their shared face in full or at its rim only, pressed beside the
  // seam; the union model of each, and the press force against the fully bonded one's.
  std::printf("\n| cells per edge | seam pairs (full / rim) | make union [ms] (full / rim) | multizone press [ms] (full / rim) | "
              "rim press force / full |\n|---|---|---|---|---|\n");
  double last_rim = NAN;
  for (int cells : args.quick ? std::vector<int>{3} : std::vector<int>{4, 6, 8}) {
    std::vector<Zone> zones;
    for (int k = 0; k < 2; ++k) {
      TriangleMesh m = box_surface(Eigen::Vector3d::Constant(kSide), Eigen::Vector3i::Constant(cells));
      m.vertices.row(0).array() += k * kSide;
      FemOptions opt = linear_fem();
      opt.precision = GFPrecision::Float64;
      zones.push_back(Zone{std::make_shared<GFModel>(precompute_fem(m, on_plane_z(m, 0), kNu, opt)), kG,
                           Eigen::Isometry3d::Identity(), "cube " + std::to_string(k)});
    }
    const Seam full = find_seam(zones, 0, 1, 1e-9), rim = surface_only_seam(zones, full);
    double union_ms[2], press_ms[2], force[2];
    for (int r = 0; r < 2; ++r) {
      MultizoneSolver s(zones, {r ? rim : full});
      std::shared_ptr<const UnionModel> u;
      std::vector<double> t;
      for (int i = 0; i < union_reps; ++i)
        t.push_back(bench::time_seconds([&] { u = std::make_shared<const UnionModel>(build_union_model(s, kG)); }));
      union_ms[r] = 1e3 * bench::stats(t).median;
      // the top vertices of zone 1 within a quarter edge of x = 1.3 s, y = s / 2, pushed down
      std::vector<int> patch;
      const GFModel& m1 = *zones[1].model;
      for (int v : m1.free) {
        const Eigen::Vector3d x = m1.length_scale_m * m1.mesh.vertices.col(v);
        if (std::abs(x.z() - kSide) < 1e-12 && std::abs(x.x() - 1.3 * kSide) <= 0.25 * kSide &&
            std::abs(x.y() - 0.5 * kSide) <= 0.25 * kSide && x.x() > kSide + 1e-9)
          patch.push_back(v);
      }
      std::vector<ZoneLoad> loads(2);
      loads[1].prescribed = Eigen::Vector3d(0, 0, -1e-4).replicate(1, patch.size());
      std::vector<double> tp;
      MultizoneSolution sol;
      for (int i = 0; i < reps; ++i) {
        s.set_constraints({{}, {}});  // each press forms its Schur complement afresh
        tp.push_back(bench::time_seconds([&] {
          s.set_constraints({{}, patch});
          sol = s.solve(loads);
        }));
      }
      press_ms[r] = 1e3 * bench::stats(tp).median;
      force[r] = sol.zones[1].nodal_forces.rowwise().sum().z();
    }
    last_rim = force[1] / force[0];
    std::printf("| %d | %zu / %zu | %.3g / %.3g | %.3g / %.3g | %.4f |\n", cells, full.vertices_a.size(), rim.vertices_a.size(),
                union_ms[0], union_ms[1], press_ms[0], press_ms[1], last_rim);
  }
  std::printf("\nThe rim bond leaves the cap's interior free: fewer seam unknowns, a softer object (the last column "
              "is that error for a press beside the seam).\n");
  summary.set("multizone_surface_only_force_ratio", last_rim,
              "press force with the seam bonded at its rim only / fully bonded, finest cubes of the run");
  summary.set("multizone_fem_precompute_over_rebond", last_ratio,
              "FEM precompute of the whole chain / (seam refactorisation + union), largest chain of the run");
  summary.write();
  return 0;
}
