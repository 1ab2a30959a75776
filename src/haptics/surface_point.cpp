#include "deformable_gf/haptics/surface_point.h"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace deformable_gf {

void check_surface_point(const TriangleMesh& mesh, const SurfacePoint& p, const char* what) {
  if (p.triangle < 0 || p.triangle >= mesh.num_faces())
    throw std::invalid_argument(std::string(what) + ": triangle id " + std::to_string(p.triangle) +
                                " is out of range [0, " + std::to_string(mesh.num_faces()) + ")");
  if (!p.bary.allFinite())
    throw std::invalid_argument(std::string(what) + ": barycentric coordinates are not finite");
  if (p.bary.minCoeff() < -1e-9 || std::abs(p.bary.sum() - 1.0) > 1e-9)
    throw std::invalid_argument(std::string(what) + ": barycentric coordinates (" +
                                std::to_string(p.bary(0)) + ", " + std::to_string(p.bary(1)) + ", " +
                                std::to_string(p.bary(2)) + ") are not >= 0 with sum 1");
}

Eigen::Vector3d surface_position(const TriangleMesh& mesh, const SurfacePoint& p) {
  const auto f = mesh.faces.col(p.triangle);
  return p.bary(0) * mesh.vertices.col(f(0)) + p.bary(1) * mesh.vertices.col(f(1)) +
         p.bary(2) * mesh.vertices.col(f(2));
}

Eigen::Vector3d face_normal(const TriangleMesh& mesh, int t) {
  const auto f = mesh.faces.col(t);
  const Eigen::Vector3d a = mesh.vertices.col(f(0));
  return (mesh.vertices.col(f(1)) - a).cross(mesh.vertices.col(f(2)) - a).normalized();
}

// Ericson, Real-Time Collision Detection, 5.1.5: Voronoi regions of the triangle.
Eigen::Vector3d closest_point_barycentric(const TriangleMesh& mesh, int t, const Eigen::Vector3d& p) {
  const auto f = mesh.faces.col(t);
  const Eigen::Vector3d a = mesh.vertices.col(f(0)), b = mesh.vertices.col(f(1)), c = mesh.vertices.col(f(2));
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {1 - v - w, v, w};
}

SurfacePoint closest_surface_point(const TriangleMesh& mesh, const Eigen::Vector3d& x) {
  if (!x.allFinite()) throw std::invalid_argument("closest_surface_point: query point is not finite");
  if (mesh.num_faces() == 0) throw std::invalid_argument("closest_surface_point: mesh has no triangles");
  SurfacePoint best;
  double best_d = std::numeric_limits<double>::infinity();
  for (int t = 0; t < mesh.num_faces(); ++t) {
    SurfacePoint p{t, closest_point_barycentric(mesh, t, x)};
    const double d = (surface_position(mesh, p) - x).squaredNorm();
    if (d < best_d) best_d = d, best = p;
  }
  return best;
}

std::vector<std::vector<int>> vertex_triangles(const TriangleMesh& mesh) {
  std::vector<std::vector<int>> inc(mesh.num_vertices());
  for (int t = 0; t < mesh.num_faces(); ++t)
    for (int k = 0; k < 3; ++k) inc[mesh.faces(k, t)].push_back(t);
  return inc;
}

SurfacePoint walk_closest_point(const TriangleMesh& mesh, const std::vector<std::vector<int>>& incident,
                                int start, const Eigen::Vector3d& x) {
  if (start < 0 || start >= mesh.num_faces())
    throw std::invalid_argument("walk_closest_point: start triangle " + std::to_string(start) +
                                " is out of range [0, " + std::to_string(mesh.num_faces()) + ")");
  if (!x.allFinite()) throw std::invalid_argument("walk_closest_point: query point is not finite");
  if (static_cast<int>(incident.size()) != mesh.num_vertices())
    throw std::invalid_argument("walk_closest_point: incidence lists do not match the mesh");
  SurfacePoint best{start, closest_point_barycentric(mesh, start, x)};
  double best_d = (surface_position(mesh, best) - x).squaredNorm();
  // Each step strictly decreases the distance, so the walk ends; the bound is a guard.
  for (int step = 0; step < mesh.num_faces(); ++step) {
    const SurfacePoint here = best;
    for (int k = 0; k < 3; ++k)
      for (int t : incident[mesh.faces(k, here.triangle)]) {
        SurfacePoint p{t, closest_point_barycentric(mesh, t, x)};
        const double d = (surface_position(mesh, p) - x).squaredNorm();
        if (d < best_d * (1 - 1e-12) - 1e-300) best_d = d, best = p;
      }
    if (best.triangle == here.triangle) break;
  }
  return best;
}

}  // namespace deformable_gf
