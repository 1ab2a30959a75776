#include "deformable_gf/precompute/thin_parts.h"

#include <Eigen/Geometry>
#include <vector>

#include "deformable_gf/haptics/surface_point.h"

namespace deformable_gf {

ThinPartCheck under_resolved_thin_parts(const TriangleMesh& mesh) {
  const int n = mesh.num_vertices(), nf = mesh.num_faces();
  const Eigen::Matrix3Xd vn = vertex_normals(mesh);
  std::vector<double> edge_sum(n, 0);
  std::vector<int> edge_count(n, 0);
  Eigen::Matrix3Xd fn(3, nf), lo(3, nf), hi(3, nf);  // face normals and bounding boxes
  for (int f = 0; f < nf; ++f) {
    Eigen::Matrix3d q;
    for (int a = 0; a < 3; ++a) q.col(a) = mesh.vertices.col(mesh.faces(a, f));
    fn.col(f) = (q.col(1) - q.col(0)).cross(q.col(2) - q.col(0)).normalized();
    lo.col(f) = q.rowwise().minCoeff();
    hi.col(f) = q.rowwise().maxCoeff();
    for (int a = 0; a < 3; ++a) {  // each edge is seen from its two faces: both ends count it twice
      const double len = (q.col((a + 1) % 3) - q.col(a)).norm();
      for (int v : {mesh.faces(a, f), mesh.faces((a + 1) % 3, f)}) edge_sum[v] += len, ++edge_count[v];
    }
  }
  ThinPartCheck out;
  for (int v = 0; v < n; ++v) {
    const Eigen::Vector3d x = mesh.vertices.col(v);
    const double size = edge_sum[v] / std::max(edge_count[v], 1);
    double thickness = std::numeric_limits<double>::infinity();
    for (int f = 0; f < nf; ++f) {
      if (fn.col(f).dot(vn.col(v)) > -0.5) continue;
      if (mesh.faces(0, f) == v || mesh.faces(1, f) == v || mesh.faces(2, f) == v) continue;
      // a box test first: only faces nearer than one size and the thickness found so far
      const double reach = std::min(thickness, size);
      if (((lo.col(f) - x).array() > reach).any() || ((x - hi.col(f)).array() > reach).any()) continue;
      const Eigen::Vector3d b = closest_point_barycentric(mesh, f, x);
      const Eigen::Vector3d y = b(0) * mesh.vertices.col(mesh.faces(0, f)) + b(1) * mesh.vertices.col(mesh.faces(1, f)) +
                                b(2) * mesh.vertices.col(mesh.faces(2, f));
      if ((y - x).dot(vn.col(v)) >= 0) continue;
      thickness = std::min(thickness, (y - x).norm());
    }
    const double ratio = thickness / size;
    if (ratio < 1) ++out.vertices;
    if (ratio < out.worst_ratio) out.worst_ratio = ratio, out.worst_vertex = v;
  }
  return out;
}

}  // namespace deformable_gf
