// gf_zones: one closed surface mesh + cutting planes or vertex groups + the object's
// support -> the zones' GF models and their zone file (thesis 5.1; docs/multizone.md).
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli_args.h"
#include "fixed_region_args.h"
#include "deformable_gf/mesh/mesh_io.h"
#include "deformable_gf/zonecut/zone_precompute.h"

using namespace deformable_gf;

namespace {

const char* kUsage = R"(usage: gf_zones --mesh FILE (--plane p,n | --group FILE) [...] <fixed region> --out DIR [options]

Cuts the closed surface along the planes and vertex-group boundaries into closed zones
(the two sides of a cut share one triangulation of the cross-section), precomputes each
zone (FEM or BEM) and writes DIR/zone<k>.h5 and the zone file DIR/zones.yaml.

Input
  --mesh FILE           closed triangle mesh (OBJ, PLY, STL, OFF, ... via assimp)
  --scale S             multiply mesh coordinates by S to get metres (default 1)
  --plane p,n           a cutting plane through point p (metres) with normal n; repeat
                        for more cuts (their cross-sections must not meet in the solid)
  --group FILE          a vertex group: ids of input-mesh vertices (as --fix-vertices);
                        repeat for more (disjoint) groups, numbered 0, 1, ... as given;
                        vertices in none are the rest.
                        Each boundary between two of them is cut at the midpoints of the
                        edges that cross it, its cap meshed on the boundary's best-fit
                        plane and lifted onto the boundary; boundaries must not meet
  --cap-spacing H       edge length of the cross-section triangles in metres (default:
                        the mean edge length of the surface)
Fixed region (the object's support, as gf_precompute; each zone holds the part on it)
  --fix-bottom F [--axis x|y|z], --fix-below nx,ny,nz,d, --fix-box x0,y0,z0,x1,y1,z1,
  --fix-vertices FILE (ids of the input mesh)
  --hold-interior       also hold every tetrahedral node inside the region's volume (each
                        zone's own, hung on its support); not with --fix-vertices
Seams
  --seam traction|held  traction (default): seam vertices free in each zone's reference
                        problem (every zone needs a support of its own); held: fixed,
                        with the fixed-vertex columns (a zone may hang on a held seam)
Material and discretisation (as gf_precompute)
  --method fem|bem      FEM on each zone's tetrahedral mesh (default), or BEM on its surface
  --poisson NU          Poisson's ratio (default 0.4)
  --element linear|quadratic, --quality Q, --max-volume V, --precision float32|float64
Zone file
  --frame NAME          tf2 frame the zones ride on (default "": the object frame)
  --shear-modulus G     [Pa] written for every zone (default: none, the reader's)
Output
  --out DIR             folder for the models and zones.yaml (created if missing)
  --quiet               no progress lines
)";

CutPlane parse_plane(const std::string& text) {
  const Eigen::VectorXd v = cli::to_vector("--plane", text, 6);
  CutPlane p;
  p.point = v.head<3>();
  p.normal = v.tail<3>();
  if (!(p.normal.norm() > 0)) throw std::invalid_argument("--plane " + text + ": the normal is zero");
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::vector<std::string> plane_args = cli::take_repeated(argc, argv, "--plane");
    const std::vector<std::string> group_args = cli::take_repeated(argc, argv, "--group");
    auto args = cli::parse(argc, argv, {"--quiet", "--help", "--hold-interior"},
                           {"--mesh", "--scale", "--cap-spacing", "--fix-bottom", "--axis", "--fix-below", "--fix-box",
                            "--fix-vertices", "--seam", "--method", "--poisson", "--element", "--quality", "--max-volume",
                            "--precision", "--frame", "--shear-modulus", "--out"});
    if (args.count("--help") || (argc == 1 && plane_args.empty() && group_args.empty())) {
      std::cout << kUsage;
      return args.count("--help") ? 0 : 2;
    }
    if (!args.positional.empty()) throw std::invalid_argument("unexpected argument '" + args.positional[0] + "'");
    if (!args.count("--mesh")) throw std::invalid_argument("--mesh FILE is required");
    if (!args.count("--out")) throw std::invalid_argument("--out DIR is required");
    if (plane_args.empty() && group_args.empty())
      throw std::invalid_argument("give at least one --plane px,py,pz,nx,ny,nz or --group FILE");
    std::vector<CutPlane> planes;
    for (const std::string& p : plane_args) planes.push_back(parse_plane(p));
    const std::string seam_name = args.count("--seam") ? args["--seam"] : "traction";
    if (seam_name != "traction" && seam_name != "held") throw std::invalid_argument("--seam must be traction or held");
    const SeamKind kind = seam_name == "held" ? SeamKind::Held : SeamKind::Traction;
    const double scale = args.count("--scale") ? cli::to_double("--scale", args["--scale"]) : 1.0;
    if (!(scale > 0)) throw std::invalid_argument("--scale must be positive");
    const double nu = args.count("--poisson") ? cli::to_double("--poisson", args["--poisson"]) : 0.4;
    const std::string method = args.count("--method") ? args["--method"] : "fem";
    if (method != "fem" && method != "bem") throw std::invalid_argument("--method must be fem or bem, got '" + method + "'");
    if (method == "bem")
      for (const char* o : {"--element", "--quality", "--max-volume", "--hold-interior"})
        if (args.count(o)) throw std::invalid_argument(std::string(o) + " is for the FEM precompute (tetrahedra); --method bem has none");
    double shear = 0;
    if (args.count("--shear-modulus")) {
      shear = cli::to_double("--shear-modulus", args["--shear-modulus"]);
      if (!(shear > 0)) throw std::invalid_argument("--shear-modulus must be positive");
    }
    FemOptions opt;
    opt.source = args["--mesh"];
    if (args.count("--quality")) opt.tet.max_radius_edge_ratio = cli::to_double("--quality", args["--quality"]);
    if (args.count("--max-volume")) opt.tet.max_volume = cli::to_double("--max-volume", args["--max-volume"]);
    if (args.count("--element")) opt.element = parse_element_order(args["--element"]);
    if (args.count("--precision")) {
      if (args["--precision"] == "float64") opt.precision = GFPrecision::Float64;
      else if (args["--precision"] != "float32") throw std::invalid_argument("--precision must be float32 or float64");
    }
    PlaneCutOptions cut_opt;
    if (args.count("--cap-spacing")) {
      cut_opt.cap_spacing = cli::to_double("--cap-spacing", args["--cap-spacing"]);
      if (!(cut_opt.cap_spacing > 0)) throw std::invalid_argument("--cap-spacing must be positive");
    }
    const std::string out = args["--out"];
    std::error_code ec;
    if (std::filesystem::exists(out, ec) && !std::filesystem::is_directory(out, ec))
      throw std::invalid_argument("--out " + out + " exists and is not a folder");
    std::vector<std::string> inputs = {args["--mesh"], args.count("--fix-vertices") ? args["--fix-vertices"] : ""};
    inputs.insert(inputs.end(), group_args.begin(), group_args.end());

    const TriangleMesh mesh = read_mesh(args["--mesh"], scale);
    std::vector<std::vector<int>> groups;
    for (size_t g = 0; g < group_args.size(); ++g) {
      try {
        groups.push_back(read_vertex_list(group_args[g], mesh.num_vertices()));
      } catch (const std::exception& e) {
        throw std::invalid_argument("--group " + group_args[g] + " (group " + std::to_string(g) + "): " + e.what());
      }
    }
    const ZoneCut cut = cut_zones(mesh, planes, groups, cut_opt);
    bool given = false;
    // Vertex ids name the input mesh (its ids are kept by the cut); regions select on the
    // cut surface, whose ring vertices lie on the input's surface too.
    const std::vector<int> support = cli::fixed_region(args, args.count("--fix-vertices") ? mesh : cut.surface, given);
    if (!given) throw std::invalid_argument("no fixed region: give --fix-bottom, --fix-below, --fix-box or --fix-vertices");
    if (args.count("--hold-interior")) opt.hold_interior = cli::fixed_region_volume(args, cut.surface);
    const ZoneProblems problems = zone_problems(cut, support, kind);
    std::filesystem::create_directories(out);
    check_zone_set_output(out, "zones.yaml", static_cast<int>(cut.zones.size()), inputs);
    const bool quiet = args.count("--quiet") > 0;
    if (!quiet)
      std::fprintf(stderr, "gf_zones: %s: %d vertices cut into %zu zones, %zu %s seams\n", args["--mesh"].c_str(),
                   mesh.num_vertices(), cut.zones.size(), problems.seams.size(), seam_name.c_str());
    std::vector<FemReport> reports;
    const auto progress = [&](int z, int n) {
      if (!quiet)
        std::fprintf(stderr, "  zone%d (%d of %d, %s): %d vertices, %zu fixed\n", z, z + 1, n, method.c_str(),
                     cut.zones[z].num_vertices(), problems.fixed[z].size());
    };
    BemOptions bem;
    bem.precision = opt.precision;
    const std::vector<Zone> zones = method == "bem" ? precompute_zones_bem(cut, problems, kind, nu, bem, progress)
                                                    : precompute_zones(cut, problems, kind, nu, opt, progress, nullptr, &reports);
    for (size_t z = 0; z < reports.size(); ++z) {
      if (opt.hold_interior && !quiet && reports[z].held_interior_nodes > 0)
        std::fprintf(stderr, "  zone%zu: %d tet nodes held inside the region\n", z, reports[z].held_interior_nodes);
      for (const std::string& w : reports[z].warnings) std::fprintf(stderr, "gf_zones: warning: zone%zu: %s\n", z, w.c_str());
    }
    const std::string yaml = write_zone_set(out, "zones.yaml", zones, problems.seams,
                                            args.count("--frame") ? args["--frame"] : "", shear, inputs);
    std::printf("  wrote %s and %zu zone models\n", yaml.c_str(), zones.size());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gf_zones: %s\n", e.what());
    cli::exit_after_error();
  }
}
