#include "deformable_gf/measured/point_mapping.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <stdexcept>

namespace deformable_gf {

std::vector<ObservedDisplacement> map_points_to_vertices(const SurfaceRayCaster& caster,
                                                         const Eigen::Matrix3Xd& points_m,
                                                         const PointMappingOptions& options) {
  if (!(options.max_distance_m > 0) || !(options.min_weight > 0))
    throw std::invalid_argument("point mapping: max distance and min weight must be positive");
  const TriangleMesh& mesh = caster.mesh_m();
  const int n = mesh.num_vertices();
  // samples: the offset of each point from its closest rest-surface point, on a triangle
  std::vector<Eigen::Triplet<double>> rows;  // (sample, vertex, barycentric weight)
  std::vector<Eigen::Vector3d> offsets;
  Eigen::VectorXd weight = Eigen::VectorXd::Zero(n);
  for (Eigen::Index k = 0; k < points_m.cols(); ++k) {
    const Eigen::Vector3d q = points_m.col(k);
    const auto sp = caster.closest_point(q, options.max_distance_m);
    if (!sp) continue;
    Eigen::Vector3d rest = Eigen::Vector3d::Zero();
    for (int c = 0; c < 3; ++c) rest += sp->bary(c) * mesh.vertices.col(mesh.faces(c, sp->triangle));
    const int s = static_cast<int>(offsets.size());
    offsets.push_back(q - rest);
    for (int c = 0; c < 3; ++c) {
      const int v = mesh.faces(c, sp->triangle);
      rows.emplace_back(s, v, sp->bary(c));
      weight(v) += sp->bary(c);
    }
  }
  std::vector<ObservedDisplacement> out;
  if (offsets.empty()) return out;
  // The vertex displacements whose linear interpolant over the triangles fits the
  // samples best (least squares; a weighted mean would flatten the peak under the
  // probe). Vertices with little weight are kept in the fit, lightly regularised
  // towards zero, and not reported.
  const int m = static_cast<int>(offsets.size());
  Eigen::SparseMatrix<double> A(m, n);
  A.setFromTriplets(rows.begin(), rows.end());
  Eigen::MatrixXd d(m, 3);
  for (int s = 0; s < m; ++s) d.row(s) = offsets[s].transpose();
  Eigen::SparseMatrix<double> N = A.transpose() * A;
  const double lambda = 1e-6 * N.diagonal().maxCoeff();
  for (int v = 0; v < n; ++v) N.coeffRef(v, v) += lambda;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(N);
  if (ldlt.info() != Eigen::Success) throw std::runtime_error("point mapping: the least-squares fit failed");
  const Eigen::MatrixXd u = ldlt.solve(A.transpose() * d);
  for (int v = 0; v < n; ++v)
    if (weight(v) >= options.min_weight) out.push_back({v, u.row(v).transpose()});
  return out;
}

}  // namespace deformable_gf
