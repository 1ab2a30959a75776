// gf_probe_plan: semi-regular mesh (or model) + constraint level + held region -> the
// presses a robot makes to measure the level's GFs (thesis 6.2.1), as YAML.
#include <cstdio>
#include <iostream>

#include "cli_args.h"
#include "fixed_region_args.h"
#include "deformable_gf/io/model_file.h"
#include "deformable_gf/measured/probe_plan.h"
#include "deformable_gf/mesh/mesh_io.h"
#include "deformable_gf/mesh/subdivision_connectivity.h"

using namespace deformable_gf;

namespace {

const char* kUsage = R"(usage: gf_probe_plan (--mesh FILE | --model FILE) --level L (--depth D | --force F) --output FILE [options]

Input
  --mesh FILE           semi-regular mesh with subdivision connectivity (OFF from gf_remesh)
  --scale S             multiply mesh coordinates by S to get metres (default 1)
  --model FILE          GF model file: its mesh, length scale and (by default) its fixed region
  --level L             constraint level whose vertices are pressed (0 = coarsest)
Held region (the support; pick one; a model's fixed region is the default)
  --fix-bottom F        vertices in the lowest fraction F of the extent along --axis
  --axis x|y|z          axis for --fix-bottom (default z)
  --fix-below nx,ny,nz,d   vertices with n.x <= d (metres)
  --fix-box x0,y0,z0,x1,y1,z1   vertices inside the box (metres)
  --fix-vertices FILE   text file of vertex ids
Press
  --depth D             press each vertex D metres along its inward normal
  --force F             press each vertex with F newtons along its inward normal
  --directions 1|3      presses per vertex: along the inward normal, or also two tilted by --tilt
                        towards perpendicular tangents, so the forces span 3-space (default 1)
  --tilt RAD            tilt of the extra directions (default 0.3)
Robot time (printed only)
  --seconds-per-press S  time one press takes (approach, press, release)
  --speed V             the probe's travel speed between presses, m/s
Output
  --output FILE         the plan (YAML, docs/file_format.md "Probe plans"); the presses in an
                        order that keeps the robot's travel short (nearest neighbour + 2-opt)
)";

}  // namespace

int main(int argc, char** argv) {
  try {
    std::vector<std::string> options{"--mesh",  "--scale",      "--model", "--level", "--depth", "--force",
                                     "--output", "--directions", "--tilt", "--seconds-per-press", "--speed"};
    for (const auto& o : cli::fixed_region_options()) options.push_back(o);
    auto args = cli::parse(argc, argv, {"--help"}, options);
    if (args.count("--help") || argc == 1) {
      std::cout << kUsage;
      return args.count("--help") ? 0 : 2;
    }
    if (!args.positional.empty()) throw std::invalid_argument("unexpected argument '" + args.positional[0] + "'");
    if (!args.count("--output")) throw std::invalid_argument("--output FILE is required");
    if (args.count("--mesh") == args.count("--model"))
      throw std::invalid_argument("give exactly one of --mesh FILE or --model FILE");
    if (!args.count("--level")) throw std::invalid_argument("--level L is required");
    if (args.count("--depth") == args.count("--force"))
      throw std::invalid_argument("give exactly one of --depth D (metres) or --force F (newtons)");
    if (args.count("--model") && args.count("--scale")) throw std::invalid_argument("--scale is for --mesh only");
    const std::string input = args.count("--mesh") ? args["--mesh"] : args["--model"];
    cli::check_output(args["--output"], {input, args.count("--fix-vertices") ? args["--fix-vertices"] : ""}, false);
    const int level = cli::to_int("--level", args["--level"]);
    PressSpec press;
    press.kind = args.count("--depth") ? PressSpec::Kind::Depth : PressSpec::Kind::Force;
    press.value = args.count("--depth") ? cli::to_double("--depth", args["--depth"]) : cli::to_double("--force", args["--force"]);

    TriangleMesh mesh;
    double scale = 1;
    std::vector<int> held;
    if (args.count("--mesh")) {
      scale = args.count("--scale") ? cli::to_double("--scale", args["--scale"]) : 1.0;
      if (!(scale > 0)) throw std::invalid_argument("--scale must be positive");
      mesh = read_mesh(args["--mesh"], 1.0);
    } else {
      const GFModel model = load_model(args["--model"]);
      mesh = model.mesh;
      scale = model.length_scale_m;
      held = model.fixed;
    }
    // The region options are in metres; the selection runs on the mesh in metres.
    TriangleMesh mesh_m = mesh;
    mesh_m.vertices *= scale;
    bool given = false;
    std::vector<int> selected = cli::fixed_region(args, mesh_m, given);
    if (given) held = selected;
    else if (args.count("--mesh"))
      throw std::invalid_argument("no held region: give --fix-bottom, --fix-below, --fix-box or --fix-vertices");
    const SubdivisionHierarchy h = recover_subdivision_hierarchy(mesh, level);
    const int directions = args.count("--directions") ? cli::to_int("--directions", args["--directions"]) : 1;
    const double tilt = args.count("--tilt") ? cli::to_double("--tilt", args["--tilt"]) : 0.3;
    if (args.count("--tilt") && directions != 3) throw std::invalid_argument("--tilt needs --directions 3");
    if (args.count("--seconds-per-press") != args.count("--speed"))
      throw std::invalid_argument("give both --seconds-per-press and --speed, or neither");
    const double per_press = args.count("--speed") ? cli::to_double("--seconds-per-press", args["--seconds-per-press"]) : 1;
    const double speed = args.count("--speed") ? cli::to_double("--speed", args["--speed"]) : 1;
    if (!(per_press > 0) || !(speed > 0)) throw std::invalid_argument("--seconds-per-press and --speed must be positive");
    const ProbePlan plan = plan_probes(h, scale, level, held, press, directions, tilt);
    write_probe_plan(args["--output"], plan, input);
    std::printf("gf_probe_plan: level %d: %zu presses (%d level vertices, %zu held vertices in the mesh); "
                "travel %.6g m in plan order, %.6g m in vertex order\n",
                level, plan.probes.size(), h.level_vertex_count[level], plan.held.size(), plan.tour_length_m,
                plan.input_order_length_m);
    if (args.count("--speed"))
      std::printf("gf_probe_plan: robot time %.6g s (%zu presses x %g s + %.6g m at %g m/s)\n",
                  plan.probes.size() * per_press + plan.tour_length_m / speed, plan.probes.size(), per_press,
                  plan.tour_length_m, speed);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gf_probe_plan: error: %s\n", e.what());
    cli::exit_after_error();
  }
}
