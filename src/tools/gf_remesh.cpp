// gf_remesh: an arbitrary closed triangle mesh (a scan, a CAD export) -> a semi-regular mesh
// of L Loop levels with nested vertex ids, fitted to the input (thesis 3.2.6). Thin: parses
// options, calls remesh() (deformable_gf/remesh/remesh.h), writes the OFF and the report.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_args.h"
#include "deformable_gf/mesh/mesh_io.h"
#include "deformable_gf/mesh/off_file.h"
#include "deformable_gf/remesh/remesh.h"
#include "deformable_gf/precompute/rbvp_setup.h"
#include "deformable_gf/precompute/tet_mesh.h"

using namespace deformable_gf;

namespace {

const char* kUsage =
    "usage: gf_remesh INPUT OUTPUT.off [options]\n"
    "  INPUT                 closed triangle mesh: .off, or anything assimp reads (.obj .ply .stl ...)\n"
    "  --base-faces N        face count of the decimated base mesh (default 640)\n"
    "  --levels L            Loop subdivision levels (default 3)\n"
    "  --fill-holes          fill open boundaries (default)\n"
    "  --no-fill-holes       refuse open input instead\n"
    "  --no-project-base     leave the base vertices where decimation put them\n"
    "  --max-displacement R  bound on a vertex's move along its normal, relative to the\n"
    "                        bounding-box diagonal (default 0.05)\n"
    "  --scale S             multiply input coordinates by S (default 1)\n"
    "  --report FILE.yaml    also write the report (vertex counts, misses, Hausdorff distance) there\n"
    "  --base-output FILE    also write the base mesh (level 0) as OFF\n"
    "  --max-hausdorff R     refuse an output farther than R of the bounding-box diagonal from\n"
    "                        the input (two-sided Hausdorff distance; default 0.05)\n"
    "  --max-output-faces N  refuse, before any work, an output of more than N faces\n"
    "                        (base faces x 4^levels; default 1000000)\n"
    "  --allow-self-intersections  write the output even if the fitted mesh self-intersects\n"
    "                        (CGAL's exact test, or TetGen's check that gf_precompute applies)\n"
    "Outputs are written atomically, never over the input or a GF model file.\n"
    "The output OFF keeps the nested vertex order of Loop subdivision (level l = ids [0, n_l))\n"
    "and carries the report as comments.\n";

// The outputs are OFF: the only format here that keeps the nested vertex ids (read_mesh
// reads .off in file order) and the report comments.
void require_off(const std::string& what, const std::string& path) {
  const size_t dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".off")
    throw std::invalid_argument(what + " '" + path + "': extension '" + ext +
                                "' is not supported; supported: .off (convert afterwards if you need another format)");
}

void print_summary(const std::string& in, const RemeshOptions& o, const RemeshReport& rep) {
  std::printf("gf_remesh: %s: %d vertices, %d faces", in.c_str(), rep.input_vertices, rep.input_faces);
  if (rep.holes_filled) std::printf("; %d holes filled (%d boundary edges, %d faces added)", rep.holes_filled,
                                    rep.hole_boundary_edges, rep.hole_faces_added);
  std::printf("\n  base mesh %d vertices, %d faces; %d levels -> %d vertices, %d faces\n", rep.base_vertices,
              rep.base_faces, o.levels, rep.output_vertices, rep.output_faces);
  std::printf("  displaced onto the input: %d vertices (%d of them to the closest surface point), %d without "
              "surface within the bound (kept at the subdivision position), %d put back by the fold guard; "
              "largest move %.4g\n", rep.displaced_vertices, rep.closest_point_moves, rep.misses, rep.reverted,
              rep.max_move);
  std::printf("  Hausdorff distance %.4g (%.3g%% of the bounding-box diagonal %.4g; gate %.3g%%); output->input "
              "%.4g, input->output %.4g\n", rep.hausdorff, 100 * rep.hausdorff_relative(), rep.bbox_diagonal,
              100 * o.max_hausdorff, rep.hausdorff_output_to_input, rep.hausdorff_input_to_output);
  std::printf("  self-intersecting face pairs in the output: %d; %.2f s\n", rep.output_self_intersections,
              rep.seconds);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    auto args = cli::parse(argc, argv, {"--fill-holes", "--no-fill-holes", "--no-project-base",
                                        "--allow-self-intersections", "--help"},
                           {"--base-faces", "--levels", "--max-displacement", "--max-hausdorff", "--max-output-faces",
                            "--scale", "--report", "--base-output"});
    const std::vector<std::string>& pos = args.positional;
    if (args.count("--help") || pos.size() != 2) {
      std::fprintf(stderr, "%s", kUsage);
      return 2;
    }
    // Every output checked before the work: not the input, not each other, never a model.
    std::vector<std::string> outputs = {pos[1]};
    require_off("output", pos[1]);
    if (args.count("--base-output")) {
      require_off("--base-output", args["--base-output"]);
      outputs.push_back(args["--base-output"]);
    }
    if (args.count("--report")) outputs.push_back(args["--report"]);
    for (size_t i = 0; i < outputs.size(); ++i) {
      std::vector<std::string> others = {pos[0]};
      others.insert(others.end(), outputs.begin(), outputs.begin() + i);
      cli::check_output(outputs[i], others, false);
      for (size_t j = 0; j < i; ++j)
        if (outputs[i] == outputs[j]) throw std::invalid_argument("'" + outputs[i] + "' is named as two outputs");
    }
    if (args.count("--fill-holes") && args.count("--no-fill-holes"))
      throw std::invalid_argument("--fill-holes and --no-fill-holes contradict each other");
    RemeshOptions o;
    if (args.count("--base-faces")) o.base_faces = cli::to_int("--base-faces", args["--base-faces"]);
    if (args.count("--levels")) o.levels = cli::to_int("--levels", args["--levels"]);
    if (args.count("--max-displacement")) o.max_displacement = cli::to_double("--max-displacement", args["--max-displacement"]);
    if (args.count("--max-hausdorff")) o.max_hausdorff = cli::to_double("--max-hausdorff", args["--max-hausdorff"]);
    if (args.count("--max-output-faces"))
      o.max_output_faces = cli::to_int("--max-output-faces", args["--max-output-faces"]);
    o.allow_self_intersections = args.count("--allow-self-intersections") > 0;
    o.fill_holes = !args.count("--no-fill-holes");
    o.project_base = !args.count("--no-project-base");
    const double scale = args.count("--scale") ? cli::to_double("--scale", args["--scale"]) : 1.0;
    if (!(scale > 0)) throw std::invalid_argument("option --scale must be positive");

    const std::string& in = pos[0];
    const TriangleMesh mesh = read_mesh(in, scale);
    RemeshResult r;
    try {
      r = remesh(mesh, o);
    } catch (const RemeshRefused& e) {
      print_summary(in, o, e.result.report);
      throw std::runtime_error(std::string(e.what()) + "; nothing written");
    }
    const RemeshReport& rep = r.report;
    print_summary(in, o, rep);
    // CGAL's exact test passes faces that nearly touch; TetGen's, which gf_precompute applies
    // to the unit-size surface before meshing, refuses them (measured: the bunny on a 104-face
    // base with 4 levels).
    const std::string tetgen = find_self_intersections(unit_surface(r.hierarchy.mesh, nullptr));
    std::printf("  TetGen's self-intersection check (the one gf_precompute applies): %s\n",
                tetgen.empty() ? "passed" : tetgen.c_str());
    if (!tetgen.empty() && !o.allow_self_intersections)
      throw std::runtime_error("TetGen's check finds the fitted mesh self-intersecting (" + tetgen +
                               "), so gf_precompute would refuse it" + self_intersection_remedies(o) +
                               " (or --allow-self-intersections); nothing written");
    const std::string tetgen_yaml = "tetgen_self_intersection_check: " + std::string(tetgen.empty() ? "passed" : "failed");
    std::vector<std::string> comments = {"semi-regular mesh by gf_remesh from " + in + ": Loop levels 0.." +
                                         std::to_string(o.levels) + ", nested vertex ids"};
    std::string level_counts = "level_vertex_count:";
    for (int n : r.hierarchy.level_vertex_count) level_counts += " " + std::to_string(n);
    comments.push_back(level_counts);
    std::istringstream yaml(rep.to_yaml());
    for (std::string line; std::getline(yaml, line);) comments.push_back(line);
    comments.push_back(tetgen_yaml);
    write_off(pos[1], r.hierarchy.mesh, comments);
    if (args.count("--base-output")) write_off(args["--base-output"], r.base, {"gf_remesh base mesh of " + in});
    if (args.count("--report")) {
      write_atomically(args["--report"], [&](const std::string& tmp) {
        std::ofstream f(tmp);
        f << "input: " << in << "\nlevels: " << o.levels << "\n" << rep.to_yaml() << tetgen_yaml << "\n";
        f.close();
        if (!f) throw std::runtime_error("cannot write report file '" + args["--report"] + "' (disk full?)");
      });
    }
    std::printf("  wrote %s\n", pos[1].c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gf_remesh: %s\n", e.what());
    cli::exit_after_error();
  }
}
