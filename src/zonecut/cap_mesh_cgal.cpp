// Every CGAL operation of the zone cut in this one translation unit (compile time).
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <list>
#include <map>
#include <stdexcept>
#include <string>

#include "cap_mesh.h"

namespace deformable_gf {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Delaunay_mesh_vertex_base_2<K>;
using Fb = CGAL::Delaunay_mesh_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
// Crossing boundary segments are an error, not something to construct intersections for.
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::No_constraint_intersection_tag>;
using Criteria = CGAL::Delaunay_mesh_size_criteria_2<CDT>;
using Vertex = CDT::Vertex_handle;

// in_domain = odd nesting depth: flood fill from the infinite face, one level deeper
// across every constrained edge (CGAL's polygon-with-holes example).
void mark_domain(CDT& cdt) {
  std::map<CDT::Face_handle, int> depth;
  std::list<CDT::Edge> border;
  auto fill = [&](CDT::Face_handle start, int level) {
    std::list<CDT::Face_handle> queue{start};
    while (!queue.empty()) {
      const CDT::Face_handle f = queue.front();
      queue.pop_front();
      if (depth.count(f)) continue;
      depth[f] = level;
      for (int i = 0; i < 3; ++i) {
        const CDT::Face_handle n = f->neighbor(i);
        if (depth.count(n)) continue;
        if (cdt.is_constrained(CDT::Edge(f, i))) border.push_back(CDT::Edge(f, i));
        else queue.push_back(n);
      }
    }
  };
  fill(cdt.infinite_face(), 0);
  while (!border.empty()) {
    const CDT::Edge e = border.front();
    border.pop_front();
    const CDT::Face_handle n = e.first->neighbor(e.second);
    if (!depth.count(n)) fill(n, depth[e.first] + 1);
  }
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->set_in_domain(depth[f] % 2 == 1);
}

std::vector<Vertex> constrained_neighbours(const CDT& cdt, Vertex v) {
  std::vector<Vertex> out;
  CDT::Edge_circulator e = cdt.incident_edges(v), end = e;
  do {
    if (!cdt.is_infinite(*e) && cdt.is_constrained(*e)) {
      const Vertex a = e->first->vertex(CDT::ccw(e->second)), b = e->first->vertex(CDT::cw(e->second));
      out.push_back(a == v ? b : a);
    }
  } while (++e != end);
  return out;
}

}  // namespace

CapMesh mesh_cap(const std::vector<Eigen::Vector2d>& points, const std::vector<std::array<int, 2>>& segments,
                 double spacing) {
  CDT cdt;
  std::vector<Vertex> input;
  std::map<Vertex, int> id;
  for (const Eigen::Vector2d& p : points) {
    input.push_back(cdt.insert(K::Point_2(p.x(), p.y())));
    if (!id.emplace(input.back(), static_cast<int>(input.size()) - 1).second)
      throw std::invalid_argument("cross-section: two boundary points coincide");
  }
  try {
    for (const auto& s : segments) cdt.insert_constraint(input[s[0]], input[s[1]]);
  } catch (const CDT::Intersection_of_constraints_exception&) {
    throw std::invalid_argument("cross-section: its boundary crosses itself");
  }
  mark_domain(cdt);
  CGAL::refine_Delaunay_mesh_2(cdt, Criteria(0.125, spacing), true);

  CapMesh out;
  out.points = points;
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v)
    if (id.emplace(v, static_cast<int>(out.points.size())).second)
      out.points.emplace_back(v->point().x(), v->point().y());
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f)
    if (f->is_in_domain()) out.triangles.push_back({id[f->vertex(0)], id[f->vertex(1)], id[f->vertex(2)]});
  // Each input segment's chain of constrained edges: at its start, the neighbour most
  // nearly along the segment; after that, the only way on.
  const int n_input = static_cast<int>(points.size());
  for (const auto& s : segments) {
    std::vector<int> chain;
    const Eigen::Vector2d dir = (points[s[1]] - points[s[0]]).normalized();
    Vertex prev = input[s[0]], cur = Vertex();
    double best = -2;
    for (Vertex w : constrained_neighbours(cdt, prev)) {
      const double c = (out.points[id[w]] - points[s[0]]).normalized().dot(dir);
      if (c > best) best = c, cur = w;
    }
    while (cur != Vertex() && id[cur] >= n_input) {
      chain.push_back(id[cur]);
      Vertex next = Vertex();
      for (Vertex w : constrained_neighbours(cdt, cur))
        if (w != prev) next = w;
      prev = cur;
      cur = next;
    }
    if (cur == Vertex() || id[cur] != s[1])
      throw std::logic_error("cross-section: segment " + std::to_string(s[0]) + "-" + std::to_string(s[1]) +
                             " is not a chain of constrained edges after refinement");
    out.segment_points.push_back(chain);
  }
  return out;
}

bool self_intersects(const TriangleMesh& mesh) {
  using Point = K::Point_3;
  CGAL::Surface_mesh<Point> sm;
  std::vector<CGAL::Surface_mesh<Point>::Vertex_index> v;
  for (int i = 0; i < mesh.num_vertices(); ++i)
    v.push_back(sm.add_vertex(Point(mesh.vertices(0, i), mesh.vertices(1, i), mesh.vertices(2, i))));
  for (int f = 0; f < mesh.num_faces(); ++f)
    if (sm.add_face(v[mesh.faces(0, f)], v[mesh.faces(1, f)], v[mesh.faces(2, f)]) == sm.null_face())
      throw std::logic_error("self-intersection check: face " + std::to_string(f) + " is not manifold");
  return CGAL::Polygon_mesh_processing::does_self_intersect(sm);
}

}  // namespace deformable_gf
