#include "deformable_gf/precompute/rbvp_setup.h"

#include <algorithm>
#include <cmath>
#include <ctime>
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
  model.index_partition();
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
