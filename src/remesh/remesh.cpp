// The gf_remesh pipeline (thesis 3.2.6): validate, fill holes, decimate, displaced Loop subdivision,
// Hausdorff distance.
#include "deformable_gf/remesh/remesh.h"

#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "deformable_gf/remesh/displaced_subdivision.h"
#include "deformable_gf/remesh/mesh_defects.h"

namespace deformable_gf {
namespace {

std::string plural(int n, const std::string& what) {
  if (n == 1) return "1 " + what;
  return std::to_string(n) + " " + (what == "vertex" ? std::string("vertices") : what + "s");
}

void check_options(const RemeshOptions& o) {
  if (o.base_faces < 4)
    throw std::invalid_argument("remesh: base_faces must be at least 4 (a tetrahedron), got " +
                                std::to_string(o.base_faces));
  if (o.levels < 0 || o.levels > 8)
    throw std::invalid_argument("remesh: levels must be in [0, 8], got " + std::to_string(o.levels));
  if (!(o.max_displacement > 0 && o.max_displacement <= 1))
    throw std::invalid_argument("remesh: max_displacement must be in (0, 1] (relative to the bounding-box "
                                "diagonal), got " + std::to_string(o.max_displacement));
  if (!(o.hausdorff_error > 0 && o.hausdorff_error < 0.1))
    throw std::invalid_argument("remesh: hausdorff_error must be in (0, 0.1), got " +
                                std::to_string(o.hausdorff_error));
  if (!(o.max_hausdorff > 0 && o.max_hausdorff <= 1))
    throw std::invalid_argument("remesh: max_hausdorff must be in (0, 1] (relative to the bounding-box diagonal), got " +
                                std::to_string(o.max_hausdorff));
  if (o.max_output_faces < 4)
    throw std::invalid_argument("remesh: max_output_faces must be at least 4, got " + std::to_string(o.max_output_faces));
  // F_L = 4^L F_0 with F_0 <= base_faces: the size is known before any work. Time and memory
  // grow with it (the fold guard's and the Hausdorff distance's CGAL passes over all faces).
  const long long faces = static_cast<long long>(o.base_faces) << (2 * o.levels);
  if (faces > o.max_output_faces)
    throw std::invalid_argument("remesh: the output would have up to " + std::to_string(faces) + " faces (" +
                                std::to_string(o.base_faces) + " base faces x 4^" + std::to_string(o.levels) +
                                "), more than max_output_faces " + std::to_string(o.max_output_faces) +
                                "; lower --levels or --base-faces, or raise --max-output-faces if that size is meant");
}

// Refuses input the remesher cannot fit: everything but holes (those are handled by the caller).
TopologyDefects check_input(const TriangleMesh& in) {
  if (in.num_faces() == 0) throw std::invalid_argument("remesh: the input mesh has no triangles");
  if (!in.vertices.allFinite()) throw std::invalid_argument("remesh: the input mesh has non-finite coordinates");
  const TopologyDefects d = topology_defects(in);
  if (d.repeated_index_faces > 0)
    throw std::invalid_argument("remesh: the input has " + plural(d.repeated_index_faces, "face") +
                                " naming one vertex twice (degenerate faces)");
  if (d.non_manifold_edges > 0 || d.non_manifold_vertices > 0)
    throw std::invalid_argument("remesh: the input is non-manifold: " +
                                plural(d.non_manifold_edges, "edge") + " with more than two faces, " +
                                plural(d.non_manifold_vertices, "vertex") +
                                " whose faces do not form one fan; repair the mesh first");
  if (d.misoriented_edges > 0)
    throw std::invalid_argument("remesh: the input is not consistently oriented: " +
                                plural(d.misoriented_edges, "edge") + " used twice in the same direction");
  return d;
}

void check_geometry(const TriangleMesh& m, const std::string& what, const std::string& hint) {
  const int degenerate = count_degenerate_faces(m);
  if (degenerate > 0)
    throw std::invalid_argument("remesh: " + what + " has " + plural(degenerate, "degenerate (zero-area) face") + hint);
  const int crossings = count_self_intersections(m);
  if (crossings == 0) return;
  std::string cause;
  const OutlierVertex out = farthest_outlier_vertex(m);
  if (out.vertex >= 0)
    cause = "; vertex " + std::to_string(out.vertex) + " is an outlier (" + std::to_string(out.distance) +
            " from the bounding box of the others, whose diagonal is " + std::to_string(out.rest_diagonal) +
            "): its faces span the gap; move it back onto the surface or remove it";
  throw std::invalid_argument("remesh: " + what + " self-intersects (" + plural(crossings, "pair") +
                              " of intersecting faces)" + cause + hint);
}

std::string percent(double fraction) {
  std::ostringstream s;
  s.precision(3);
  s << 100 * fraction << "%";
  return s.str();
}

std::string hausdorff_remedies(const RemeshOptions& o) {
  return "; try a larger --base-faces (now " + std::to_string(o.base_faces) +
         ": the base mesh's resolution bounds the fit), or raise --max-hausdorff if that error is acceptable";
}

TriangleMesh flipped(TriangleMesh m) {
  m.faces.row(1).swap(m.faces.row(2));
  return m;
}

}  // namespace

std::string self_intersection_remedies(const RemeshOptions& o) {
  // What is left after the fold guard is round-off-level touching where faces meet at small
  // angles; it depends on the base mesh, not on the projection options.
  return "; try another --base-faces (now " + std::to_string(o.base_faces) + ")";
}

long long loop_vertex_count(long long v0, long long e0, int levels) {
  long long p = 1;
  for (int l = 0; l < levels; ++l) p *= 4;
  return v0 + e0 * (p - 1) / 3;
}

RemeshResult remesh(const TriangleMesh& input, const RemeshOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  check_options(o);
  RemeshResult r;
  RemeshReport& rep = r.report;
  rep.input_vertices = input.num_vertices();
  rep.input_faces = input.num_faces();
  const TopologyDefects d = check_input(input);
  rep.unreferenced_vertices_dropped = d.unreferenced_vertices;
  r.surface = drop_unreferenced_vertices(input);
  check_geometry(r.surface, "the input", "");

  if (d.boundary_edges > 0) {
    if (!o.fill_holes)
      throw std::invalid_argument("remesh: the input is open: " + plural(d.holes, "hole") + " with " +
                                  plural(d.boundary_edges, "boundary edge") +
                                  " in all; fill them (gf_remesh --fill-holes) or close the mesh first");
    rep.hole_boundary_edges = d.boundary_edges;
    r.surface = fill_holes(r.surface, rep.holes_filled, rep.hole_faces_added);
    check_geometry(r.surface, "the input with its holes filled", "");
  }
  std::string problem = check_closed_manifold(r.surface);
  if (problem.find("oriented inward") != std::string::npos) {  // not an outlier's negative volume
    r.surface = flipped(r.surface);
    rep.orientation_flipped = true;
    problem = check_closed_manifold(r.surface);
  }
  if (!problem.empty()) throw std::invalid_argument("remesh: the input is not a closed surface: " + problem);

  const std::string hint = "; try a larger base_faces (--base-faces), now " + std::to_string(o.base_faces);
  TriangleMesh base = decimate(r.surface, o.base_faces);
  problem = check_closed_manifold(base);
  if (!problem.empty())
    throw std::invalid_argument("remesh: the decimated base mesh is not closed and manifold (" + problem + ")" + hint);
  check_geometry(base, "the decimated base mesh (" + plural(base.num_faces(), "face") + ")", hint);

  const SurfaceRayCaster caster(r.surface, 1.0);
  rep.bbox_diagonal = caster.bounding_diagonal_m();
  const double max_move = o.max_displacement * rep.bbox_diagonal;
  ProjectionStats stats;
  if (o.project_base) {
    // Base vertices move along their normals by at most half their mean incident edge length.
    Eigen::VectorXd length = Eigen::VectorXd::Zero(base.num_vertices()), count = length;
    for (int f = 0; f < base.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int a = base.faces(k, f), b = base.faces((k + 1) % 3, f);
        const double e = (base.vertices.col(a) - base.vertices.col(b)).norm();
        length(a) += e, length(b) += e, count(a) += 1, count(b) += 1;
      }
    const Eigen::VectorXd bounds = (0.5 * length.cwiseQuotient(count)).cwiseMin(max_move);
    Eigen::Matrix3Xd points = base.vertices;
    project_along_normals(caster, vertex_normals(base), bounds, 0, base.num_vertices(), points, stats);
    // The decimated positions passed check_geometry: as the fold guard's fallback they keep
    // the base free of intersections, which every level then inherits (see revert_folds).
    stats.reverted += revert_folds(base.faces, 0, {base.vertices}, points);
    base.vertices = points;
  }
  r.base = base;
  rep.base_vertices = base.num_vertices();
  rep.base_faces = base.num_faces();
  r.hierarchy = displaced_loop_subdivide(base, o.levels, caster, max_move, stats);
  const TriangleMesh& out = r.hierarchy.mesh;
  rep.output_vertices = out.num_vertices();
  rep.output_faces = out.num_faces();
  rep.displaced_vertices = stats.hits - stats.reverted;
  rep.closest_point_moves = stats.nearest;
  rep.reverted = stats.reverted;
  rep.misses = stats.misses;
  rep.max_move = stats.max_move;
  rep.output_self_intersections = count_self_intersections(out);
  const double err = o.hausdorff_error * rep.bbox_diagonal;
  rep.hausdorff_output_to_input = hausdorff_one_sided(out, r.surface, err);
  rep.hausdorff_input_to_output = hausdorff_one_sided(r.surface, out, err);
  rep.hausdorff = std::max(rep.hausdorff_output_to_input, rep.hausdorff_input_to_output);
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::string refusal;  // built before r is moved into the exception
  if (rep.output_self_intersections > 0 && !o.allow_self_intersections)
    refusal = "remesh: the fitted mesh self-intersects (" + plural(rep.output_self_intersections, "pair") +
              " of intersecting faces left after the fold guard)" + self_intersection_remedies(o);
  else if (rep.hausdorff_relative() > o.max_hausdorff)
    refusal = "remesh: the fitted mesh is " + percent(rep.hausdorff_relative()) +
              " of the bounding-box diagonal from the input (Hausdorff distance " + std::to_string(rep.hausdorff) +
              "), more than max_hausdorff " + percent(o.max_hausdorff) + hausdorff_remedies(o);
  if (!refusal.empty()) throw RemeshRefused(refusal, std::move(r));
  return r;
}

std::string RemeshReport::to_yaml() const {
  std::ostringstream s;
  s.precision(6);
  s << "input_vertices: " << input_vertices << "\ninput_faces: " << input_faces
    << "\nunreferenced_vertices_dropped: " << unreferenced_vertices_dropped << "\nholes_filled: " << holes_filled
    << "\nhole_boundary_edges: " << hole_boundary_edges << "\nhole_faces_added: " << hole_faces_added
    << "\norientation_flipped: " << (orientation_flipped ? "true" : "false") << "\nbase_vertices: " << base_vertices
    << "\nbase_faces: " << base_faces << "\noutput_vertices: " << output_vertices
    << "\noutput_faces: " << output_faces << "\ndisplaced_vertices: " << displaced_vertices
    << "\nclosest_point_moves: " << closest_point_moves << "\nmisses: " << misses << "\nreverted: " << reverted << "\nmax_move: " << max_move
    << "\noutput_self_intersections: " << output_self_intersections << "\nbbox_diagonal: " << bbox_diagonal
    << "\nhausdorff: " << hausdorff << "\nhausdorff_relative: " << hausdorff_relative()
    << "\nhausdorff_output_to_input: " << hausdorff_output_to_input
    << "\nhausdorff_input_to_output: " << hausdorff_input_to_output << "\nseconds: " << seconds << "\n";
  return s.str();
}

}  // namespace deformable_gf
