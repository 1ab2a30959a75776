#include "deformable_gf/precompute/rbvp_setup.h"

#include <algorithm>
#include <cmath>
#include <ctime>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <stdexcept>

#include "deformable_gf/precompute/tet_mesh.h"

namespace deformable_gf {

std::vector<int> checked_fixed_set(const std::vector<int>& fixed_in, int n) {
  std::vector<int> fixed = fixed_in;
  std::sort(fixed.begin(), fixed.end());
  fixed.erase(std::unique(fixed.begin(), fixed.end()), fixed.end());
  if (fixed.empty())
    throw std::invalid_argument("the fixed region is empty: the reference problem needs at least "
                                "one displacement-constrained vertex (thesis 2.1.3)");
  for (int v : fixed)
    if (v < 0 || v >= n)
      throw std::invalid_argument("fixed vertex id " + std::to_string(v) + " is out of range [0, " +
                                  std::to_string(n) + ")");
  if (static_cast<int>(fixed.size()) == n)
    throw std::invalid_argument("every vertex is fixed: there are no free vertices to compute GFs for");
  return fixed;
}

void check_support_holds(const TriangleMesh& surface, const std::vector<int>& fixed) {
  const int n = surface.num_vertices();
  // connected components over the faces (union-find)
  std::vector<int> parent(n);
  for (int v = 0; v < n; ++v) parent[v] = v;
  auto find = [&](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (int f = 0; f < surface.num_faces(); ++f)
    for (int k = 1; k < 3; ++k) parent[find(surface.faces(k, f))] = find(surface.faces(0, f));
  std::vector<double> volume(n, 0.0);  // signed volume per component root
  std::vector<int> size(n, 0);
  for (int f = 0; f < surface.num_faces(); ++f) {
    // about a vertex of the component itself: a far part keeps its sign under round-off
    const int r = find(surface.faces(0, f));
    const Eigen::Vector3d o = surface.vertices.col(r);
    const Eigen::Vector3d a = surface.vertices.col(surface.faces(0, f)) - o,
                          b = surface.vertices.col(surface.faces(1, f)) - o,
                          c = surface.vertices.col(surface.faces(2, f)) - o;
    volume[r] += a.dot(b.cross(c)) / 6.0;
  }
  std::vector<std::vector<int>> held(n);
  for (int v = 0; v < n; ++v) ++size[find(v)];
  for (int v : fixed)
    if (v >= 0 && v < n) held[find(v)].push_back(v);
  double extent = (surface.vertices.rowwise().maxCoeff() - surface.vertices.rowwise().minCoeff()).maxCoeff();
  for (int r = 0; r < n; ++r) {
    if (find(r) != r || size[r] < 3 || !(volume[r] > 0)) continue;  // not a body (cavity wall, stray vertex)
    const std::string which = "the part of " + std::to_string(size[r]) + " vertices containing vertex " + std::to_string(r);
    const std::vector<int>& h = held[r];
    if (h.empty())
      throw std::invalid_argument("the fixed region does not hold " + which +
                                  ": it would float; fix some of its vertices");
    Eigen::Matrix3Xd x(3, h.size());
    for (size_t k = 0; k < h.size(); ++k) x.col(k) = surface.vertices.col(h[k]);
    x = x.colwise() - x.rowwise().mean();
    const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::Matrix3Xd>(x).singularValues();
    if (!(sv(1) > 1e-6 * extent))
      throw std::invalid_argument("the fixed region holds " + which + " only at " +
                                  (h.size() == 1 ? "one vertex" : sv(0) > 1e-6 * extent ? "vertices on one line" : "one point") +
                                  ": it can rotate about it; fix vertices that span an area");
  }
}

void check_precompute_input(const TriangleMesh& surface_m, double nu) {
  if (!(nu > -1.0 && nu < 0.5))
    throw std::invalid_argument("Poisson's ratio must lie in (-1, 0.5), got " + std::to_string(nu));
  const std::string problem = check_closed_manifold(surface_m);
  if (problem.find("oriented inward") != std::string::npos)
    throw std::invalid_argument("surface mesh is inverted (" + problem +
                                "): refused; reverse the vertex order of every face so that the "
                                "normals point outwards");
  if (problem.find("outlier") != std::string::npos || problem.find("connected components") != std::string::npos)
    throw std::invalid_argument("surface mesh refused: " + problem);  // closed, but misplaced or mixed orientation
  if (!problem.empty())
    throw std::invalid_argument("surface mesh is not closed and manifold: " + problem);
  // TetGen's test has absolute tolerances: run it on the surface TetGen will mesh (the unit
  // one), so that its verdict does not depend on the mesh's units (gf_remesh runs the same).
  const std::string crossing = find_self_intersections(unit_surface(surface_m, nullptr));
  if (!crossing.empty()) throw std::invalid_argument("surface mesh self-intersects: " + crossing);
}

TriangleMesh unit_surface(const TriangleMesh& surface_m, double* length_scale_m) {
  Eigen::Vector3d lo, hi;
  bounding_box(surface_m, lo, hi);
  const double L = (hi - lo).maxCoeff();
  TriangleMesh unit = surface_m;
  unit.vertices /= L;  // origin kept
  // Symmetric surfaces have many cospherical points, where Delaunay decisions flip on
  // round-off; 2^-36 ~ 1.5e-11 of the object size is far below any modelling scale.
  const double grid = std::ldexp(1.0, 36);
  unit.vertices = (unit.vertices * grid).array().round() / grid;
  if (length_scale_m) *length_scale_m = L;
  return unit;
}

GFModel model_skeleton(const TriangleMesh& unit_mesh, double L, double nu, const std::vector<int>& fixed) {
  GFModel model;
  model.mesh = unit_mesh;
  model.length_scale_m = L;
  model.poisson_ratio = nu;
  model.fixed = fixed;
  for (int v = 0, k = 0; v < unit_mesh.num_vertices(); ++v) {
    if (k < static_cast<int>(fixed.size()) && fixed[k] == v) ++k;
    else model.free.push_back(v);
  }
  derive_indices(model);
  model.areas = vertex_areas(unit_mesh);
  return model;
}

void stamp_provenance(GFModel& model, const std::string& method, const std::string& source,
                      const std::string& details) {
  char buf[32];
  const std::time_t t = std::time(nullptr);
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  model.provenance.method = method;
  model.provenance.mesh_hash = mesh_hash(model.mesh, model.fixed);
  model.provenance.tool_version = tool_version();
  model.provenance.created_utc = buf;
  model.provenance.source = source;
  model.provenance.details = details;
}

}  // namespace deformable_gf
