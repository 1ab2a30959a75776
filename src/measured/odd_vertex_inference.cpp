#include "deformable_gf/measured/odd_vertex_inference.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <memory>
#include <numeric>
#include <set>
#include <stdexcept>

#include "deformable_gf/contact/surface_ray_caster.h"

namespace deformable_gf {

namespace {

// Rotation taking unit vector a to unit vector b (Rodrigues; identity for a == b).
Eigen::Matrix3d rotation_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return Eigen::Quaterniond::FromTwoVectors(a, b).toRotationMatrix();
}

std::vector<std::set<int>> one_rings(const TriangleMesh& mesh) {
  std::vector<std::set<int>> ring(mesh.num_vertices());
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) {
      ring[mesh.faces(c, f)].insert(mesh.faces((c + 1) % 3, f));
      ring[mesh.faces((c + 1) % 3, f)].insert(mesh.faces(c, f));
    }
  return ring;
}

}  // namespace

std::vector<int> inferable_vertices(const SubdivisionHierarchy& h, const std::vector<char>& free,
                                    const std::vector<char>& has_column) {
  const int n = h.mesh.num_vertices();
  if (static_cast<int>(free.size()) != n || static_cast<int>(has_column.size()) != n ||
      static_cast<int>(h.vertex_level.size()) != n)
    throw std::invalid_argument("inferable_vertices: sizes do not match the mesh");
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return h.vertex_level[a] < h.vertex_level[b]; });
  std::vector<char> col = has_column;
  std::vector<int> out;
  for (int k : order) {
    if (col[k] || !free[k] || h.vertex_level[k] == 0) continue;
    const auto [k1, k2] = h.parent_edge[k];
    if (!col[k1] || !col[k2]) continue;
    col[k] = 1;
    out.push_back(k);
  }
  return out;
}

std::vector<int> infer_odd_columns(const SubdivisionHierarchy& h, const Eigen::VectorXd& areas,
                                   const std::vector<char>& free, OddInference mode, const std::vector<int>& slot,
                                   Eigen::MatrixXd& xi, std::vector<char>& has_column) {
  const TriangleMesh& mesh = h.mesh;
  const int n = mesh.num_vertices();
  const std::vector<int> order = inferable_vertices(h, free, has_column);
  if (xi.rows() != 3 * n || areas.size() != n || static_cast<int>(slot.size()) != n)
    throw std::invalid_argument("infer_odd_columns: sizes do not match the mesh");
  for (int v = 0; v < n; ++v)
    if (slot[v] >= 0 && 3 * slot[v] + 3 > xi.cols()) throw std::invalid_argument("infer_odd_columns: a slot outside xi");
  for (int v : order)
    if (slot[v] < 0) throw std::invalid_argument("infer_odd_columns: no column block for inferable vertex " + std::to_string(v));
  const auto ring = one_rings(mesh);
  const Eigen::Matrix3Xd normals = vertex_normals(mesh);
  std::unique_ptr<SurfaceRayCaster> caster;  // model units (length scale 1)
  if (mode == OddInference::Shifted) caster = std::make_unique<SurfaceRayCaster>(mesh, 1.0);
  std::vector<int> inferred;
  for (int k : order) {
    const auto [k1, k2] = h.parent_edge[k];
    const int parents[2] = {k1, k2};
    // linear interpolation per unit nodal force, every row
    Eigen::MatrixXd col = Eigen::MatrixXd::Zero(3 * n, 3);
    for (int p : parents) col += 0.5 * areas(k) / areas(p) * xi.middleCols<3>(3 * slot[p]);
    if (mode == OddInference::Shifted) {
      std::vector<int> local(ring[k].begin(), ring[k].end());
      local.push_back(k);
      // a shifted point lies within its offset |x_i - x_k| of the surface
      double search = 0;
      for (int i : local) search = std::max(search, 2 * (mesh.vertices.col(i) - mesh.vertices.col(k)).norm());
      for (int i : local) {
        if (!free[i]) continue;
        Eigen::Matrix3d b = Eigen::Matrix3d::Zero();
        for (int p : parents) {
          const Eigen::Vector3d y = mesh.vertices.col(p) + mesh.vertices.col(i) - mesh.vertices.col(k);
          auto sp = caster->closest_point(y, search);
          if (!sp) sp = caster->closest_point(y, caster->bounding_diagonal_m());
          if (!sp) throw std::runtime_error("odd-vertex inference: no surface point near a shifted vertex");
          Eigen::Matrix3d v = Eigen::Matrix3d::Zero();
          for (int c = 0; c < 3; ++c)
            v += sp->bary(c) * xi.block<3, 3>(3 * mesh.faces(c, sp->triangle), 3 * slot[p]);
          const Eigen::Matrix3d R = rotation_between(normals.col(p), normals.col(k));
          b += 0.5 * areas(k) / areas(p) * R * v * R.transpose();
        }
        col.middleRows<3>(3 * i) = b;
      }
    }
    xi.middleCols<3>(3 * slot[k]) = col;
    has_column[k] = 1;
    inferred.push_back(k);
  }
  return inferred;
}

}  // namespace deformable_gf
