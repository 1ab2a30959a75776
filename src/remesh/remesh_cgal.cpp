// Every CGAL operation of gf_remesh, in this one translation unit (compile time): exact
// geometric checks, hole filling, decimation, Hausdorff distance. Eigen-only interface in
// deformable_gf/remesh/mesh_defects.h.
#ifndef CGAL_EIGEN3_ENABLED
#define CGAL_EIGEN3_ENABLED  // fairing of filled holes solves with Eigen's SparseLU
#endif
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/distance.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/shape_predicates.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Bounded_normal_change_filter.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>
#include <stdexcept>
#include <string>
#include <vector>

#include "deformable_gf/remesh/mesh_defects.h"

namespace deformable_gf {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
namespace PMP = CGAL::Polygon_mesh_processing;
namespace SMS = CGAL::Surface_mesh_simplification;

Mesh to_cgal(const TriangleMesh& m) {
  Mesh sm;
  std::vector<Mesh::Vertex_index> vs(m.num_vertices());
  for (int v = 0; v < m.num_vertices(); ++v)
    vs[v] = sm.add_vertex(Point(m.vertices(0, v), m.vertices(1, v), m.vertices(2, v)));
  for (int f = 0; f < m.num_faces(); ++f)
    if (sm.add_face(vs[m.faces(0, f)], vs[m.faces(1, f)], vs[m.faces(2, f)]) == Mesh::null_face())
      throw std::invalid_argument("face " + std::to_string(f) +
                                  " makes the mesh non-manifold or inconsistently oriented");
  return sm;
}

TriangleMesh from_cgal(Mesh& sm) {
  sm.collect_garbage();  // compacts indices, keeping the order of the survivors
  TriangleMesh m;
  m.vertices.resize(3, sm.number_of_vertices());
  for (Mesh::Vertex_index v : sm.vertices()) {
    const Point& p = sm.point(v);
    m.vertices.col(v.idx()) << p.x(), p.y(), p.z();
  }
  m.faces.resize(3, sm.number_of_faces());
  for (Mesh::Face_index f : sm.faces()) {
    int k = 0;
    for (Mesh::Vertex_index v : CGAL::vertices_around_face(sm.halfedge(f), sm)) m.faces(k++, f.idx()) = v.idx();
  }
  return m;
}

}  // namespace

int count_degenerate_faces(const TriangleMesh& mesh) {
  const Mesh sm = to_cgal(mesh);
  int n = 0;
  for (Mesh::Face_index f : sm.faces()) n += PMP::is_degenerate_triangle_face(f, sm);
  return n;
}

std::vector<std::pair<int, int>> self_intersecting_faces(const TriangleMesh& mesh) {
  const Mesh sm = to_cgal(mesh);
  std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> pairs;
  PMP::self_intersections(sm, std::back_inserter(pairs));
  std::vector<std::pair<int, int>> out;
  for (const auto& [a, b] : pairs) out.emplace_back(static_cast<int>(a.idx()), static_cast<int>(b.idx()));
  return out;  // faces were added in order, so CGAL's face indices are the mesh's
}

TriangleMesh fill_holes(const TriangleMesh& mesh, int& holes, int& faces_added) {
  Mesh sm = to_cgal(mesh);
  std::vector<Mesh::Halfedge_index> cycles;
  PMP::extract_boundary_cycles(sm, std::back_inserter(cycles));
  holes = 0;
  faces_added = 0;
  for (Mesh::Halfedge_index h : cycles) {
    int edges = 0;
    for (Mesh::Halfedge_index e : CGAL::halfedges_around_face(h, sm)) {
      (void)e;
      ++edges;
    }
    std::vector<Mesh::Face_index> new_faces;
    std::vector<Mesh::Vertex_index> new_vertices;
    PMP::triangulate_refine_and_fair_hole(sm, h, std::back_inserter(new_faces), std::back_inserter(new_vertices));
    if (new_faces.empty())
      throw std::runtime_error("hole " + std::to_string(holes + 1) + " of " + std::to_string(cycles.size()) +
                               " (" + std::to_string(edges) + " boundary edges) could not be filled");
    ++holes;
    faces_added += static_cast<int>(new_faces.size());
  }
  return from_cgal(sm);
}

TriangleMesh decimate(const TriangleMesh& mesh, int target_faces) {
  Mesh sm = to_cgal(mesh);
  if (static_cast<int>(sm.number_of_faces()) <= target_faces) return from_cgal(sm);
  // A closed triangle mesh has E = 3F/2; the predicate stops once E < threshold, so F <= target.
  SMS::Count_stop_predicate<Mesh> stop(3 * static_cast<std::size_t>(target_faces) / 2 + 1);
  SMS::GarlandHeckbert_plane_policies<Mesh, Kernel> quadrics(sm);
  SMS::Bounded_normal_change_filter<> filter;
  SMS::edge_collapse(sm, stop,
                     CGAL::parameters::get_cost(quadrics.get_cost())
                         .get_placement(quadrics.get_placement())
                         .filter(filter));
  return from_cgal(sm);
}

double hausdorff_one_sided(const TriangleMesh& a, const TriangleMesh& b, double error_bound) {
  const Mesh sa = to_cgal(a), sb = to_cgal(b);
  return PMP::bounded_error_Hausdorff_distance<CGAL::Sequential_tag>(sa, sb, error_bound);
}

}  // namespace deformable_gf

