#include "deformable_gf/mesh/triangle_mesh.h"

#include <Eigen/Geometry>
#include <map>
#include <sstream>
#include <utility>

namespace deformable_gf {

Eigen::VectorXd vertex_areas(const TriangleMesh& mesh) {
  Eigen::VectorXd a = Eigen::VectorXd::Zero(mesh.num_vertices());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d p0 = mesh.vertices.col(mesh.faces(0, f));
    const Eigen::Vector3d p1 = mesh.vertices.col(mesh.faces(1, f));
    const Eigen::Vector3d p2 = mesh.vertices.col(mesh.faces(2, f));
    const double third = 0.5 * (p1 - p0).cross(p2 - p0).norm() / 3.0;
    for (int k = 0; k < 3; ++k) a(mesh.faces(k, f)) += third;
  }
  return a;
}

Eigen::Matrix3Xd vertex_normals(const TriangleMesh& mesh) {
  Eigen::Matrix3Xd n = Eigen::Matrix3Xd::Zero(3, mesh.num_vertices());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d p0 = mesh.vertices.col(mesh.faces(0, f));
    const Eigen::Vector3d p1 = mesh.vertices.col(mesh.faces(1, f));
    const Eigen::Vector3d p2 = mesh.vertices.col(mesh.faces(2, f));
    const Eigen::Vector3d w = (p1 - p0).cross(p2 - p0);  // |w| = 2 * area
    for (int k = 0; k < 3; ++k) n.col(mesh.faces(k, f)) += w;
  }
  for (int v = 0; v < n.cols(); ++v) {
    const double len = n.col(v).norm();
    if (len > 0) n.col(v) /= len;
  }
  return n;
}

std::string check_closed_manifold(const TriangleMesh& mesh) {
  std::ostringstream msg;
  const int n = mesh.num_vertices();
  if (n < 4 || mesh.num_faces() < 4) {
    msg << "mesh too small to enclose a volume (" << n << " vertices, " << mesh.num_faces()
        << " faces)";
    return msg.str();
  }
  if (!mesh.vertices.allFinite()) return "mesh has non-finite vertex coordinates";
  // Directed edge -> count; a closed oriented manifold has every directed edge once
  // and its reverse once.
  std::map<std::pair<int, int>, int> directed;
  std::vector<int> used(n, 0);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.faces(k, f), b = mesh.faces((k + 1) % 3, f);
      if (a < 0 || a >= n) {
        msg << "face " << f << " refers to vertex " << a << " but the mesh has " << n
            << " vertices";
        return msg.str();
      }
      if (a == b) {
        msg << "degenerate face " << f << " repeats vertex " << a;
        return msg.str();
      }
      used[a] = 1;
      if (++directed[{a, b}] > 1) {
        msg << "non-manifold or inconsistently oriented mesh: directed edge (" << a << "," << b
            << ") is used by more than one face";
        return msg.str();
      }
    }
  }
  for (const auto& [e, count] : directed) {
    if (!directed.count({e.second, e.first})) {
      msg << "open mesh: edge (" << e.first << "," << e.second
          << ") has only one incident face (the surface has a hole or boundary)";
      return msg.str();
    }
  }
  for (int v = 0; v < n; ++v) {
    if (!used[v]) {
      msg << "vertex " << v << " is not used by any face";
      return msg.str();
    }
  }
  // Vertex-manifoldness: the faces around each vertex form a single fan.
  std::vector<std::map<int, int>> next_around(n);  // at vertex v: edge (v,a) -> b for face (v,a,b)
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      next_around[mesh.faces(k, f)][mesh.faces((k + 1) % 3, f)] = mesh.faces((k + 2) % 3, f);
  for (int v = 0; v < n; ++v) {
    const auto& ring = next_around[v];
    int start = ring.begin()->first, cur = start;
    size_t steps = 0;
    do {
      auto it = ring.find(cur);
      if (it == ring.end()) break;
      cur = it->second;
      ++steps;
    } while (cur != start && steps <= ring.size());
    if (steps != ring.size()) {
      msg << "non-manifold vertex " << v << ": its faces form more than one fan";
      return msg.str();
    }
  }
  if (enclosed_volume(mesh) <= 0) return "mesh is oriented inward (negative enclosed volume)";
  return {};
}

double enclosed_volume(const TriangleMesh& mesh) {
  double vol = 0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d p0 = mesh.vertices.col(mesh.faces(0, f));
    const Eigen::Vector3d p1 = mesh.vertices.col(mesh.faces(1, f));
    const Eigen::Vector3d p2 = mesh.vertices.col(mesh.faces(2, f));
    vol += p0.dot(p1.cross(p2)) / 6.0;
  }
  return vol;
}

void bounding_box(const TriangleMesh& mesh, Eigen::Vector3d& lo, Eigen::Vector3d& hi) {
  lo = mesh.vertices.rowwise().minCoeff();
  hi = mesh.vertices.rowwise().maxCoeff();
}

}  // namespace deformable_gf
