// Skip what the scene does not need (benchmark suite), measured on the calls the node
// makes per frame, Simulation::step and Simulation::deformation(): a ball pressing and
// scraping the top (frictionless, constraints along the object's rest normals, as the
// node runs it), per frame
//   - with a mesh subscriber: the step (contact solve, penetration check, haptic buffer
//     model) + the incremental full-surface sum (2.20-2.21);
//   - also the plain full sum (eq. 2.15) of the same solution for reference;
//   - without subscribers: the step alone;
//   - with a region of interest (10% of the vertices, around the contact): the step of a
//     Simulation configured with it + its selective evaluation (eq. 2.39);
//   - with an unchanged contact set: the tool moved by 1e-6 of the object's size after
//     the frame's step, so the active set stays and the capacitance needs no update;
//   - nothing moved: the step finds no change and computes nothing.
// Medians [p25, p75] over the frames; ratios against the frame with a subscriber.
// Writes skip.csv.
//   usage: bench_skip [--quick] [--out DIR]
#include "bench_common.h"
#include "bench_scenes.h"
#include "bench_simulation.h"

using namespace deformable_gf;
using namespace deformable_gf::bench;

int main(int argc, char** argv) {
  const Args args = parse_args(argc, argv, "bench_skip [--quick] [--out DIR]");
  try {
    Csv csv(args, "skip", {"model", "vertices", "variant", "median_ms", "p25_ms", "p75_ms", "ratio"});
    const int level = args.quick ? 3 : 4, frames = args.quick ? 15 : 80;
    const FemScene sc = fem_scene(nodule(level).mesh, 0.4, GFPrecision::Float32);
    const GFModel& m = *sc.model;
    const Eigen::Vector3d hi = bounds(m).hi;
    const double size = bounds(m).size, r = 0.3 * size;
    SimulationConfig config = ball_simulation_config(m, r, 1e4);
    Simulation sim(config);
    sim.load_model(sc.model);
    // region of interest: the 10% of the vertices nearest the top
    config.region_of_interest = top_patch(m, m.num_vertices() / 10);
    Simulation roi_sim(config);
    roi_sim.load_model(sc.model);
    std::vector<double> t_solve, t_inc, t_full, t_roi, t_same, t_skip;
    long unchanged_updates = 0;
    auto solved = [](const StepResult& st) {
      if (!st.solved) throw std::logic_error("a moved tool was not solved");
    };
    for (int k = 0; k < frames; ++k) {
      const double a = static_cast<double>(k) / (frames - 1), t = 0.01 * k;
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() << (-0.1 + 0.2 * a) * size, 0.03 * size * std::sin(6.28 * a),
          hi.z() + r - (0.02 + 0.04 * std::sin(3.14 * a)) * size;
      sim.set_tool_pose(0, T, t);
      StepResult st;
      t_solve.push_back(time_seconds([&] { st = sim.step(t); }));
      solved(st);
      if (sim.contact().vertices.empty()) throw std::logic_error("frame " + std::to_string(k) + ": the ball touches nothing");
      Eigen::Matrix3Xd u;
      t_inc.push_back(time_seconds([&] { u = sim.deformation(); }));
      t_full.push_back(time_seconds([&] { u = sim.solver().displacements(sim.solution()); }));
      roi_sim.set_tool_pose(0, T, t);
      t_roi.push_back(time_seconds([&] {
        st = roi_sim.step(t);
        u = roi_sim.deformation();
      }));
      solved(st);
      // the same frame again with the tool moved by a hair: the active set is unchanged
      const auto before = sim.solver().inverse_counters();
      const std::vector<int> set = sim.contact().vertices;
      T.translation().x() += 1e-6 * size;
      sim.set_tool_pose(0, T, t);
      t_same.push_back(time_seconds([&] { st = sim.step(t); }));
      solved(st);
      const auto after = sim.solver().inverse_counters();
      if (sim.contact().vertices == set && after.additions == before.additions &&
          after.deletions == before.deletions && after.refactorizations == before.refactorizations)
        ++unchanged_updates;
      sim.deformation();
      // nothing moved: the step compares and returns
      t_skip.push_back(time_seconds([&] { st = sim.step(t); }));
      if (st.solved) throw std::logic_error("a step with nothing moved was solved");
    }
    auto add = [](std::vector<double> a, const std::vector<double>& b) {
      for (size_t i = 0; i < a.size(); ++i) a[i] += b[i];
      return a;
    };
    const Stats with_sub = stats(add(t_solve, t_inc));
    struct Row {
      const char* name;
      Stats st;
    };
    const std::vector<Row> rows{
        {"mesh subscriber: step + incremental full sum", with_sub},
        {"mesh subscriber, plain full sum (reference)", stats(add(t_solve, t_full))},
        {"no subscriber: step only", stats(t_solve)},
        {"region of interest (10% of vertices): step + selective sum", stats(t_roi)},
        {"unchanged contact set: step, no capacitance update", stats(t_same)},
        {"nothing moved: step skipped (no change)", stats(t_skip)},
    };
    std::printf("Per-frame cost on nodule L%d (%d vertices), %d frames of a frictionless ball pressing and scraping; "
                "%ld of %d re-solves with an unchanged set needed no capacitance update\n\n"
                "| variant | time per frame [ms] | ratio to the frame with a subscriber |\n|---|---|---|\n",
                level, m.num_vertices(), frames, unchanged_updates, frames);
    for (const Row& rw : rows) {
      csv.row({"nodule L" + std::to_string(level), num(m.num_vertices()), std::string("\"") + rw.name + "\"",
               num(rw.st.median * 1e3), num(rw.st.p25 * 1e3), num(rw.st.p75 * 1e3), num(rw.st.median / with_sub.median)});
      std::printf("| %s | %s | %.3g |\n", rw.name, fmt(rw.st, 1e3, "%.4f").c_str(), rw.st.median / with_sub.median);
    }
    if (unchanged_updates < frames / 2) {
      std::fprintf(stderr, "bench_skip: only %ld of %d re-solves kept the active set without an update\n",
                   unchanged_updates, frames);
      return 1;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_skip: %s\n", e.what());
    return 1;
  }
  return 0;
}
