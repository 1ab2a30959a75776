// Skip what the scene does not need (benchmark suite), measured on the core calls the
// node makes per frame (through Simulation::step and deformation()): a ball pressing and
// scraping the top (frictionless, constraints along the object's rest normals, as the
// node runs it), per frame
//   - with a mesh subscriber: contact solve + the incremental full-surface sum (2.20-2.21);
//   - also the plain full sum (eq. 2.15) for reference;
//   - without subscribers: the contact solve alone;
//   - with a region of interest (10% of the vertices, around the contact): contact solve +
//     selective evaluation (eq. 2.39);
//   - with an unchanged contact set: the tool moved by 1e-6 of the object's size after
//     the frame's solve, so the active set stays and the capacitance needs no update;
//   - nothing moved: the node skips the solve (its cost is the pose comparison only).
// Medians [p25, p75] over the frames; ratios against the frame with a subscriber.
// Writes skip.csv.
//   usage: bench_skip [--quick] [--out DIR]
#include "bench_common.h"
#include "bench_scenes.h"
#include "deformable_gf/cma/incremental_deformation.h"
#include "deformable_gf/contact/unilateral_contact.h"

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
    CapacitanceSolver cma(sc.model, 1e4);
    ContactOptions opt = loop_contact_options(m, ContactMode::Frictionless);
    std::vector<RigidTool> tools{RigidTool::sphere(r)};
    // region of interest: the 10% of the vertices nearest the top
    const std::vector<int> roi = top_patch(m, m.num_vertices() / 10);
    IncrementalDeformation incremental;
    std::vector<double> t_solve, t_inc, t_full, t_roi, t_same, t_skip;
    std::vector<int> warm;
    long unchanged_updates = 0;
    for (int k = 0; k < frames; ++k) {
      const double a = static_cast<double>(k) / (frames - 1);
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() << (-0.1 + 0.2 * a) * size, 0.03 * size * std::sin(6.28 * a),
          hi.z() + r - (0.02 + 0.04 * std::sin(3.14 * a)) * size;
      tools[0].set_pose(T);
      ContactResult res;
      t_solve.push_back(time_seconds([&] { res = solve_unilateral_contact(cma, tools, opt, warm); }));
      warm = res.vertices;
      Eigen::Matrix3Xd u;
      t_inc.push_back(time_seconds([&] { u = incremental.update(cma, res.solution); }));
      t_full.push_back(time_seconds([&] { u = cma.displacements(res.solution); }));
      t_roi.push_back(time_seconds([&] { u = cma.displacements(res.solution, roi); }));
      // the same frame again with the tool moved by a hair: the active set is unchanged
      const auto before = cma.inverse_counters();
      T.translation().x() += 1e-6 * size;
      tools[0].set_pose(T);
      ContactResult again;
      t_same.push_back(time_seconds([&] { again = solve_unilateral_contact(cma, tools, opt, warm); }));
      const auto after = cma.inverse_counters();
      if (again.vertices == res.vertices && after.additions == before.additions &&
          after.deletions == before.deletions && after.refactorizations == before.refactorizations)
        ++unchanged_updates;
      warm = again.vertices;
      incremental.update(cma, again.solution);
      // nothing moved: skipped (an unchanged transform is compared, Simulation::step sees no change)
      const Eigen::Isometry3d last = T;
      bool moved = true;
      t_skip.push_back(time_seconds([&] { moved = !tools[0].pose().isApprox(last, 1e-15); }));
      if (moved) throw std::logic_error("pose comparison failed");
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
        {"mesh subscriber: contact solve + incremental full sum", with_sub},
        {"mesh subscriber, plain full sum (reference)", stats(add(t_solve, t_full))},
        {"no subscriber: contact solve only", stats(t_solve)},
        {"region of interest (10% of vertices): solve + selective sum", stats(add(t_solve, t_roi))},
        {"unchanged contact set: contact solve, no capacitance update", stats(t_same)},
        {"nothing moved: skipped (pose comparison)", stats(t_skip)},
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
