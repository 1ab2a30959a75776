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

namespace {

// Connected components (vertices joined by edges); labels 0..count-1 by first vertex.
std::vector<int> components(const TriangleMesh& mesh, int& count) {
  std::vector<int> parent(mesh.num_vertices());
  for (int v = 0; v < mesh.num_vertices(); ++v) parent[v] = v;
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 1; k < 3; ++k) parent[find(mesh.faces(k, f))] = find(mesh.faces(0, f));
  std::vector<int> label(mesh.num_vertices(), -1), root_label(mesh.num_vertices(), -1);
  count = 0;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    int& l = root_label[find(v)];
    if (l < 0) l = count++;
    label[v] = l;
  }
  return label;
}

// The outward test of a closed mesh: every component's signed volume, taken about one of its
// own vertices (about the origin, a component far from it loses its volume to round-off).
// A negative total means an inward orientation only if no vertex lies far from the rest and
// no component is outward; those cases are named instead.
std::string orientation_problem(const TriangleMesh& mesh) {
  int n = 0;
  const std::vector<int> label = components(mesh, n);
  std::vector<int> anchor(n, -1), faces(n, 0);
  for (int v = mesh.num_vertices() - 1; v >= 0; --v) anchor[label[v]] = v;
  std::vector<double> volume(n, 0.0);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const int c = label[mesh.faces(0, f)];
    const Eigen::Vector3d o = mesh.vertices.col(anchor[c]);
    const Eigen::Vector3d p0 = mesh.vertices.col(mesh.faces(0, f)) - o, p1 = mesh.vertices.col(mesh.faces(1, f)) - o,
                          p2 = mesh.vertices.col(mesh.faces(2, f)) - o;
    volume[c] += p0.dot(p1.cross(p2)) / 6.0;
    ++faces[c];
  }
  double total = 0;
  for (double v : volume) total += v;
  if (total > 0) return {};
  std::ostringstream msg;
  const OutlierVertex out = farthest_outlier_vertex(mesh);
  if (out.vertex >= 0) {
    const Eigen::Vector3d x = mesh.vertices.col(out.vertex);
    msg << "vertex " << out.vertex << " at (" << x.x() << ", " << x.y() << ", " << x.z() << ") is an outlier: it lies " << out.distance << " from the bounding box of the other vertices, whose diagonal is "
        << out.rest_diagonal << "; its faces span the gap and make the enclosed volume negative (" << total
        << "); move it back onto the surface or remove it";
    return msg.str();
  }
  int inward = 0, worst = 0;
  for (int c = 0; c < n; ++c)
    if (volume[c] <= 0) ++inward, worst = volume[c] < volume[worst] ? c : worst;
  if (inward < n) {
    msg << inward << " of " << n << " connected components enclose negative volume (component of vertex "
        << anchor[worst] << ", " << faces[worst] << " faces, volume " << volume[worst]
        << ", outweighs the outward ones): reverse the faces of those components only";
    return msg.str();
  }
  return "mesh is oriented inward (negative enclosed volume)";
}

}  // namespace

OutlierVertex farthest_outlier_vertex(const TriangleMesh& mesh) {
  OutlierVertex best;
  const int n = mesh.num_vertices();
  if (n < 3) return best;
  // Per axis the two smallest and two largest coordinates: the box of all vertices but v.
  Eigen::Matrix<int, 3, 2> lo, hi;  // ids of the smallest two / largest two
  for (int a = 0; a < 3; ++a) {
    lo.row(a) << -1, -1;
    hi.row(a) << -1, -1;
    for (int v = 0; v < n; ++v) {
      const double x = mesh.vertices(a, v);
      if (lo(a, 0) < 0 || x < mesh.vertices(a, lo(a, 0))) lo(a, 1) = lo(a, 0), lo(a, 0) = v;
      else if (lo(a, 1) < 0 || x < mesh.vertices(a, lo(a, 1))) lo(a, 1) = v;
      if (hi(a, 0) < 0 || x > mesh.vertices(a, hi(a, 0))) hi(a, 1) = hi(a, 0), hi(a, 0) = v;
      else if (hi(a, 1) < 0 || x > mesh.vertices(a, hi(a, 1))) hi(a, 1) = v;
    }
  }
  // Only a vertex extreme on some axis can lie outside the others' box.
  for (int a = 0; a < 3; ++a)
    for (int v : {lo(a, 0), hi(a, 0)}) {
      Eigen::Vector3d bl, bh;
      for (int b = 0; b < 3; ++b) {
        bl(b) = mesh.vertices(b, lo(b, 0) == v ? lo(b, 1) : lo(b, 0));
        bh(b) = mesh.vertices(b, hi(b, 0) == v ? hi(b, 1) : hi(b, 0));
      }
      const Eigen::Vector3d x = mesh.vertices.col(v);
      const double gap = (x - x.cwiseMax(bl).cwiseMin(bh)).norm(), diagonal = (bh - bl).norm();
      if (gap > diagonal && gap > best.distance) best = {v, gap, diagonal};
    }
  return best;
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
  return orientation_problem(mesh);
}

double mean_edge_length(const TriangleMesh& mesh) {
  if (mesh.num_faces() == 0) return 0;
  double sum = 0;
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      sum += (mesh.vertices.col(mesh.faces(k, f)) - mesh.vertices.col(mesh.faces((k + 1) % 3, f))).norm();
  return sum / (3.0 * mesh.num_faces());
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
