// gf_precompute: closed surface mesh + fixed region + Poisson's ratio -> GF model file.
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <cstdio>
#include <iostream>

#include "cli_args.h"
#include "fixed_region_args.h"
#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/mesh/subdivision_connectivity.h"
#include "deformable_gf/mesh/mesh_io.h"
#include "deformable_gf/mesh/vertex_selection.h"
#include "deformable_gf/io/model_checkpoint.h"
#include "deformable_gf/io/model_file.h"
#include "deformable_gf/model/model_health.h"
#include "deformable_gf/precompute/bem_precompute.h"
#include "deformable_gf/precompute/fem_precompute.h"
#include "deformable_gf/precompute/rbvp_setup.h"

using namespace deformable_gf;

namespace {

// kUsage states the quadratic interior coarsening as a number
static_assert(kQuadraticInteriorCoarsening == 8, "update --max-volume in kUsage");

const char* kUsage = R"(usage: gf_precompute (--mesh FILE | --builtin nodule|icosphere) --output FILE [options]

Input
  --mesh FILE           closed triangle mesh (OBJ, PLY, STL, OFF, ... via assimp)
  --scale S             multiply mesh coordinates by S to get metres (default 1)
  --builtin NAME        nodule: Loop-subdivided octahedron, radius 5 cm (the default model)
                        icosphere: Loop-subdivided icosahedron, radius 5 cm
  --levels L            subdivision levels of a builtin (nodule: 3 -> 258 vertices;
                        icosphere: 3 -> 642, 4 -> 2562)
Fixed region (the support of the reference BVP; pick one; builtins default to the bottom)
  --fix-bottom F        vertices in the lowest fraction F of the extent along --axis
  --axis x|y|z          axis for --fix-bottom (default z)
  --fix-below nx,ny,nz,d   vertices with n.x <= d (metres)
  --fix-box x0,y0,z0,x1,y1,z1   vertices inside the box (metres)
  --fix-vertices FILE   text file of vertex ids
  --hold-interior       fem: also hold every tetrahedral node inside the region's volume
                        (the half-space, box or bottom slab; not --fix-vertices): a base
                        clamped through its thickness, not only on its surface
Contactable subset (thesis 2.1.6: GF columns only for vertices that can be touched)
  --contactable-box x0,y0,z0,x1,y1,z1   free vertices inside the box (metres)
  --contactable-below nx,ny,nz,d        free vertices with n.x <= d (metres)
  --contactable-vertices FILE           text file of vertex ids (fixed ones are an error)
Material and discretisation
  --method fem|bem      fem (default): TetGen + tetrahedra + CHOLMOD;
                        bem: Kelvin boundary elements on the surface, dense LAPACK LU
  --element linear|quadratic  fem tetrahedra: quadratic 10-node (default; TetGen -o2,
                        no locking in bending on thin parts) or linear 4-node (stiff on
                        thin parts at any interior density; fewer nodes, faster columns)
  --fem-columns auto|forward|schur|solves  how fem obtains the GF columns from the
                        factorised free stiffness: forward multiplies forward solves
                        restricted to their elimination-tree reach (the reads' kept in
                        memory, in float for float32), solves runs one sparse solve per column, schur forms the
                        dense inverse of the surface block's Schur complement (16 bytes
                        per surface DOF squared); forward and schur are refused above
                        half the available memory. auto (default): forward when the run
                        computes the whole column list (no --shard/--columns) and it has
                        at least a quarter as many columns as reads, and its reads fit;
                        else solves. Partial files resume and merge only with their method
  --poisson NU          Poisson's ratio, fixed in the model (default 0.4)
  --quality Q           TetGen radius-edge bound (default 1.5; fem only)
  --max-volume V        TetGen maximum tetrahedron volume in m^3 (default: a regular
                        tetrahedron on the mean surface edge, 8 times that for quadratic
                        tets; negative: no bound)
  --interior default|uniform|graded  fem interior sizing: uniform (the --max-volume
                        bound everywhere) or graded (TetGen sizing: the contactable
                        vertices' spacing at them, coarser with distance; needs a
                        contactable subset); default: graded for a surface of 4000 or
                        more vertices with a contactable subset of at most a quarter
                        of its free vertices and no --max-volume, else uniform
  --precision P         GF storage: float32 (default) or float64
  --block-vertices K    free vertices (3K columns) solved and checkpointed together
                        (default 32); with the factorization, the memory bound
Output
  --output FILE         model file to write (HDF5). Columns are checkpointed into it
                        block by block; rerunning the same command on a partial file
                        resumes it. An existing complete model there is replaced
                        once the new one is complete (computed in FILE.partial).
  --fixed-columns       also the responses to unit displacements of the fixed vertices
                        (moving supports; computed by the shard starting at 0)
  --hierarchical-level L  only the hierarchical GFs of constraint level L (thesis 3.83,
                        6.1.3): one solve per level-L free vertex and direction, for
                        the traction of its level-L hat; needs a subdivision hierarchy
                        (builtins, or a mesh with nested Loop ids); fem and bem
  --columns A:B         compute only the column vertices A..B-1 of the (contactable)
                        column list: a shard, joined with gf_merge OUT SHARD...
  --shard K/N           shard K (0-based) of N equal shares of the column list (for
                        mpirun / batch arrays: K = rank, N = number of ranks)
  --quiet               no progress bar or start-up lines (the final summary stays)
)";

// The builtins' default fixed region: the bottom 15% in z.
constexpr double kBuiltinFixedBottom = 0.15;

double peak_rss_mib() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_maxrss / 1024.0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    auto args = cli::parse(argc, argv, {"--quiet", "--help", "--fixed-columns", "--hold-interior"},
                           {"--mesh", "--scale", "--builtin", "--levels", "--fix-bottom", "--axis", "--fix-below",
                            "--fix-box", "--fix-vertices", "--method", "--contactable-box", "--contactable-below",
                            "--contactable-vertices", "--columns", "--shard", "--block-vertices", "--poisson",
                            "--quality", "--max-volume", "--precision", "--output", "--hierarchical-level",
                            "--element", "--interior", "--fem-columns"});
    if (args.count("--help") || argc == 1) {
      std::cout << kUsage;
      return args.count("--help") ? 0 : 2;
    }
    if (!args.positional.empty()) throw std::invalid_argument("unexpected argument '" + args.positional[0] + "'");
    if (!args.count("--output")) throw std::invalid_argument("--output FILE is required");
    if (args.count("--mesh") == args.count("--builtin"))
      throw std::invalid_argument("give exactly one of --mesh FILE or --builtin NAME");
    // The output itself is the checkpoint (ModelCheckpoint: resumed, replaced or refused).
    refuse_overwriting_inputs(args["--output"], {args.count("--mesh") ? args["--mesh"] : "",
                                                 args.count("--fix-vertices") ? args["--fix-vertices"] : "",
                                                 args.count("--contactable-vertices") ? args["--contactable-vertices"] : ""});
    cli::check_output_folder(args["--output"]);

    TriangleMesh mesh;
    std::vector<int> vertex_level;  // builtins: the Loop level of each vertex (constraint levels)
    std::shared_ptr<const HierarchicalBasis> hierarchy;  // for --hierarchical-level
    std::string source;
    std::vector<int> fixed;
    bool default_fixed = false;
    if (args.count("--mesh")) {
      const double scale = args.count("--scale") ? cli::to_double("--scale", args["--scale"]) : 1.0;
      if (!(scale > 0)) throw std::invalid_argument("--scale must be positive");
      mesh = read_mesh(args["--mesh"], scale);
      source = args["--mesh"];
      // A semi-regular input (gf_remesh, or any mesh with nested Loop ids) keeps its
      // levels: constraint levels, wavelets and hierarchical GFs need them.
      const SubdivisionHierarchy h = recover_subdivision_hierarchy(mesh);
      if (h.levels() > 0) vertex_level = h.vertex_level;
      if (h.levels() > 0) hierarchy = std::make_shared<const HierarchicalBasis>(h);
    } else {
      const std::string name = args["--builtin"];
      const int levels = args.count("--levels") ? cli::to_int("--levels", args["--levels"]) : 3;
      if (levels < 0 || levels > 6) throw std::invalid_argument("--levels must be in 0..6");
      if (name == "nodule") {
        const SubdivisionHierarchy h = nodule(levels);
        mesh = h.mesh;
        vertex_level = h.vertex_level;
        hierarchy = std::make_shared<const HierarchicalBasis>(h);
      } else if (name == "icosphere") {
        TriangleMesh c = icosahedron();
        c.vertices *= 0.05;
        const SubdivisionHierarchy h = loop_subdivide(c, levels);
        mesh = h.mesh;
        vertex_level = h.vertex_level;
        hierarchy = std::make_shared<const HierarchicalBasis>(h);
      } else {
        throw std::invalid_argument("unknown builtin '" + name + "' (use nodule or icosphere)");
      }
      source = "builtin:" + name + ":levels=" + std::to_string(levels);
      default_fixed = true;
    }

    bool fixed_given = false;
    fixed = cli::fixed_region(args, mesh, fixed_given);
    if (!fixed_given) {
      if (!default_fixed)
        throw std::invalid_argument("no fixed region: give --fix-bottom, --fix-below, --fix-box or --fix-vertices");
      fixed = select_bottom_fraction(mesh, 2, kBuiltinFixedBottom);
    }
    if (fixed.empty())
      throw std::invalid_argument("the fixed region selects no vertex: the reference problem needs at "
                                  "least one displacement-constrained vertex");

    GFPrecision precision = GFPrecision::Float32;
    if (args.count("--precision")) {
      if (args["--precision"] == "float64") precision = GFPrecision::Float64;
      else if (args["--precision"] != "float32")
        throw std::invalid_argument("--precision must be float32 or float64");
    }
    ColumnPlan plan;
    int contact_options = 0;
    for (const char* k : {"--contactable-box", "--contactable-below", "--contactable-vertices"})
      contact_options += static_cast<int>(args.count(k));
    if (contact_options > 1) throw std::invalid_argument("give only one contactable-region option");
    std::vector<int> contactable;
    if (args.count("--contactable-box")) {
      const Eigen::VectorXd b = cli::to_vector("--contactable-box", args["--contactable-box"], 6);
      contactable = select_in_box(mesh, b.head<3>(), b.tail<3>());
    } else if (args.count("--contactable-below")) {
      const Eigen::VectorXd p = cli::to_vector("--contactable-below", args["--contactable-below"], 4);
      contactable = select_below_plane(mesh, p.head<3>(), p(3));
    } else if (args.count("--contactable-vertices")) {
      plan.vertices = read_vertex_list(args["--contactable-vertices"], mesh.num_vertices());
      if (plan.vertices.empty()) throw std::invalid_argument("--contactable-vertices lists no vertex");
    }
    if (args.count("--contactable-box") || args.count("--contactable-below")) {
      // region options select geometry: drop the support's vertices from it
      std::sort(fixed.begin(), fixed.end());
      for (int v : contactable)
        if (!std::binary_search(fixed.begin(), fixed.end(), v)) plan.vertices.push_back(v);
      if (plan.vertices.empty()) throw std::invalid_argument("the contactable region selects no free vertex");
    }
    if (args.count("--columns") && args.count("--shard"))
      throw std::invalid_argument("give --columns A:B or --shard K/N, not both");
    if (args.count("--shard")) {
      const std::string c = args["--shard"];
      const size_t slash = c.find('/');
      if (slash == std::string::npos) throw std::invalid_argument("--shard takes K/N, got '" + c + "'");
      plan.shard = cli::to_int("--shard", c.substr(0, slash));
      plan.shards = cli::to_int("--shard", c.substr(slash + 1));
      if (plan.shards < 1) throw std::invalid_argument("--shard K/N needs N >= 1");
    }
    if (args.count("--columns")) {
      const std::string c = args["--columns"];
      const size_t colon = c.find(':');
      if (colon == std::string::npos) throw std::invalid_argument("--columns takes A:B, got '" + c + "'");
      plan.first = cli::to_int("--columns", c.substr(0, colon));
      plan.last = cli::to_int("--columns", c.substr(colon + 1));
    }
    const std::string output = args["--output"];
    // Known before the plan starts: the checkpoint reserves the fixed-vertex columns.
    const bool fixed_columns = args.count("--fixed-columns") && plan.first == 0 && plan.shard == 0;
    std::unique_ptr<ModelCheckpoint> checkpoint;
    int resumed = 0, range_total = 0;
    plan.start = [&](const GFModel& skeleton) {
      const int nc = static_cast<int>(skeleton.columns.empty() ? skeleton.free.size() : skeleton.columns.size());
      const auto [first, last] = column_range(plan, nc);
      GFModel with_levels = skeleton;  // a skeleton: no GF data to copy
      with_levels.vertex_level = vertex_level;
      if (!skeleton.column_level.empty()) with_levels.column_level = skeleton.column_level;
      checkpoint = std::make_unique<ModelCheckpoint>(output, with_levels, precision, first, last, fixed_columns);
      resumed = checkpoint->num_done();
      range_total = last - first;
      if (resumed > 0 && !args.count("--quiet"))
        std::fprintf(stderr, "gf_precompute: resuming %s: %d of %d column vertices already done\n", output.c_str(),
                     resumed, range_total);
    };
    plan.done = [&](int i) { return checkpoint->done(i); };
    plan.sink = [&](int first, const Eigen::MatrixXd& pp, const Eigen::MatrixXd& up) {
      checkpoint->write_block(first, pp, up);
    };
    const std::string method = args.count("--method") ? args["--method"] : "fem";
    if (method != "fem" && method != "bem") throw std::invalid_argument("--method must be fem or bem");
    if (method == "bem" && (args.count("--quality") || args.count("--max-volume") || args.count("--element") ||
                            args.count("--interior") || args.count("--fem-columns")))
      throw std::invalid_argument("--quality, --max-volume, --element, --interior and --fem-columns are fem options");
    FemOptions opt;
    opt.source = source;
    const double nu = args.count("--poisson") ? cli::to_double("--poisson", args["--poisson"]) : 0.4;
    if (args.count("--quality")) opt.tet.max_radius_edge_ratio = cli::to_double("--quality", args["--quality"]);
    if (args.count("--max-volume")) opt.tet.max_volume = cli::to_double("--max-volume", args["--max-volume"]);
    if (args.count("--element")) opt.element = parse_element_order(args["--element"]);
    if (args.count("--interior")) opt.interior = parse_interior_sizing(args["--interior"]);
    if (args.count("--fem-columns")) opt.column_method = parse_fem_column_method(args["--fem-columns"]);
    if (args.count("--hold-interior")) {
      if (method != "fem") throw std::invalid_argument("--hold-interior holds tetrahedral nodes: fem only");
      opt.hold_interior = fixed_given ? cli::fixed_region_volume(args, mesh) : bottom_fraction_volume(mesh, 2, kBuiltinFixedBottom);
    }
    opt.precision = precision;
    opt.columns = plan;
    opt.fixed_columns = fixed_columns;
    if (args.count("--hierarchical-level")) {
      const int finest = hierarchy ? hierarchy->levels() : 0;
      const int l = cli::to_int("--hierarchical-level", args["--hierarchical-level"]);
      if (l < 0) throw std::invalid_argument("--hierarchical-level must be a level 0.." + std::to_string(finest));
      if (!hierarchy)
        throw std::invalid_argument("--hierarchical-level needs a mesh with subdivision connectivity "
                                    "(nested Loop vertex ids): use gf_remesh first, or a builtin");
      if (l > finest)
        throw std::invalid_argument("--hierarchical-level " + std::to_string(l) +
                                    " is above the model's finest level " + std::to_string(finest));
      opt.hierarchy = hierarchy;
      opt.hierarchical_level = l;
    }
    const int block = args.count("--block-vertices") ? cli::to_int("--block-vertices", args["--block-vertices"]) : 32;
    if (block < 1) throw std::invalid_argument("--block-vertices must be >= 1");
    opt.block_columns = 3 * block;
    const bool quiet = args.count("--quiet") > 0;
    const auto t0 = std::chrono::steady_clock::now();
    if (!quiet) {
      opt.progress = [t0](int done, int total) {
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double frac = static_cast<double>(done) / total;
        const int width = 40, filled = static_cast<int>(frac * width);
        std::fprintf(stderr, "\r  GF columns [%s%s] %5.1f%%  %d/%d  elapsed %.1fs  ETA %.1fs",
                     std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(),
                     100 * frac, done, total, el, frac > 0 ? el * (1 - frac) / frac : 0.0);
        if (done == total) std::fprintf(stderr, "\n");
      };
      std::fprintf(stderr, "gf_precompute: %s: %d vertices, %zu fixed, nu = %g, method %s\n", source.c_str(),
                   mesh.num_vertices(), fixed.size(), nu, method.c_str());
    }
    {  // a stale partial output of another problem is refused now, not after meshing and factorising
      double L = 1;
      const TriangleMesh unit = unit_surface(mesh, &L);  // sets L: before model_skeleton reads it
      GFModel probe = model_skeleton(unit, L, nu, checked_fixed_set(fixed, mesh.num_vertices()));
      probe.provenance.method = method;
      // (Auto's column method is known only once the volume mesh is)
      if (method == "fem")
        probe.provenance.details = fem_discretisation(opt.element) + ":; " + column_method_description(opt.column_method) +
                                   held_interior_details(opt.hold_interior);
      probe.provenance.mesh_hash = mesh_hash(probe.mesh, probe.fixed);
      const std::string stale = partial_problem_mismatch(output, probe, precision);
      if (!stale.empty()) throw std::invalid_argument("cannot resume " + stale);
    }
    GFModel model;
    char timing[384], balance[256] = "";
    if (method == "fem") {
      FemReport rep;
      model = precompute_fem(mesh, fixed, nu, opt, &rep);
      const std::string held =
          opt.hold_interior ? " (" + std::to_string(rep.held_interior_nodes) + " held inside the region)" : "";
      const std::string dense =
          rep.dense_bytes > 0 ? " (dense store " + std::to_string(std::lround(rep.dense_bytes / (1 << 20))) + " MiB)" : "";
      std::snprintf(timing, sizeof(timing),
                    "%d tet nodes%s, %d tets; mesh %.2fs, assemble %.2fs, factor %.2fs, %d columns by %s %.2fs%s",
                    rep.tet_nodes, held.c_str(), rep.tets, rep.mesh_seconds, rep.assemble_seconds, rep.factor_seconds,
                    rep.gf_columns, rep.column_method.c_str(), rep.solve_seconds, dense.c_str());
      if (!rep.column_note.empty() && !quiet) std::fprintf(stderr, "gf_precompute: %s\n", rep.column_note.c_str());
      if (!rep.interior_note.empty() && !quiet) std::fprintf(stderr, "gf_precompute: %s\n", rep.interior_note.c_str());
      for (const std::string& w : rep.warnings) std::fprintf(stderr, "gf_precompute: warning: %s\n", w.c_str());
    } else {
      BemOptions bopt;
      bopt.precision = opt.precision;
      bopt.source = opt.source;
      bopt.progress = opt.progress;
      bopt.columns = plan;
      bopt.block_vertices = block;
      bopt.fixed_columns = opt.fixed_columns;
      bopt.hierarchy = opt.hierarchy;
      bopt.hierarchical_level = opt.hierarchical_level;
      BemReport rep;
      model = precompute_bem(mesh, fixed, nu, bopt, &rep);
      if (rep.thin_parts.vertices > 0)
        std::fprintf(stderr,
                     "gf_precompute: warning: %d vertices are closer to the opposite side of a thin part than "
                     "their element size (vertex %d: %.2g of it); BEM is close to degenerate there and its "
                     "columns need not balance: use --method fem or a surface finer than the thickness\n",
                     rep.thin_parts.vertices, rep.thin_parts.worst_vertex, rep.thin_parts.worst_ratio);
      std::snprintf(timing, sizeof(timing), "%d boundary elements; assemble %.2fs, LU %.2fs, %d solves %.2fs",
                    model.mesh.num_faces(), rep.assemble_seconds, rep.factor_seconds, rep.gf_columns,
                    rep.solve_seconds);
      if (!rep.force_imbalance.empty()) {
        const ImbalanceSummary b = summarize_imbalance(rep.force_imbalance);
        std::snprintf(balance, sizeof(balance),
                      "force balance: relative imbalance of the support reactions per unit load, median %.3g, "
                      "max %.3g (vertex %d), over the %zu columns solved\n",
                      b.median, b.max, rep.force_imbalance_vertex[b.worst], rep.force_imbalance.size());
      }
    }
    checkpoint->write_gravity(model.gravity_pp, model.gravity_up);
    checkpoint->write_fixed_columns(model);
    const bool complete = checkpoint->finish();
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("wrote %s (%s%s): %d vertices (%zu free, %zu fixed), %d of %d column vertices resumed, %s, "
                  "total %.2fs; peak memory %.0f MiB\n",
                  output.c_str(), method.c_str(), complete ? "" : ", partial: join the shards with gf_merge",
                  model.num_vertices(), model.free.size(), model.fixed.size(), resumed, range_total, timing, total,
                  peak_rss_mib());
    std::printf("%s", balance);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gf_precompute: error: %s\n", e.what());
    cli::exit_after_error();
  }
}
