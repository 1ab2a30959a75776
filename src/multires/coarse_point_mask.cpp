#include "deformable_gf/multires/coarse_point_mask.h"

#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

namespace deformable_gf {

CoarseBarycentric coarse_barycentric(const HierarchicalBasis& basis, const TriangleMesh& mesh, int triangle,
                                     const Eigen::Vector3d& b, int level) {
  if (basis.vertex_count(basis.levels()) != mesh.num_vertices())
    throw std::invalid_argument("coarse point mask: the hierarchy has " +
                                std::to_string(basis.vertex_count(basis.levels())) + " vertices, the mesh " +
                                std::to_string(mesh.num_vertices()));
  if (level < 0 || level > basis.levels())
    throw std::invalid_argument("coarse point mask: constraint level " + std::to_string(level) +
                                " is above the model's finest level " + std::to_string(basis.levels()));
  if (triangle < 0 || triangle >= mesh.num_faces())
    throw std::invalid_argument("coarse point mask: triangle " + std::to_string(triangle) + " is out of range [0, " +
                                std::to_string(mesh.num_faces()) + ")");
  if (!b.allFinite() || (b.array() < -1e-12).any() || std::abs(b.sum() - 1) > 1e-9)
    throw std::invalid_argument("coarse point mask: barycentric coordinates must be finite, >= 0 and sum to 1");
  // rows of phi_l for the three corners: the level-l functions nonzero there
  const Eigen::SparseMatrix<double, Eigen::RowMajor> rows = basis.basis(level).middleRows(0, mesh.num_vertices());
  std::map<int, double> w;
  for (int i = 0; i < 3; ++i)
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(rows, mesh.faces(i, triangle)); it; ++it)
      w[static_cast<int>(it.col())] += b(i) * it.value();
  CoarseBarycentric out;
  std::vector<double> ws;
  for (const auto& [k, val] : w)
    if (val > 1e-15) {
      out.vertices.push_back(k);
      ws.push_back(val);
    }
  out.weights = Eigen::Map<const Eigen::VectorXd>(ws.data(), ws.size());
  return out;
}

namespace {

// The mask of a point with coarse coordinates c; empty when its whole patch is held.
PressureMask mask_of(const GFModel& m, const CoarseBarycentric& c) {
  PressureMask mask;
  double total = 0;
  std::vector<double> w;
  for (size_t i = 0; i < c.vertices.size(); ++i)
    if (m.is_free(c.vertices[i])) {
      mask.vertices.push_back(c.vertices[i]);
      w.push_back(c.weights(i));
      total += c.weights(i);
    }
  const double L2 = m.length_scale_m * m.length_scale_m;
  mask.density.resize(w.size());
  for (size_t i = 0; i < w.size(); ++i) mask.density(i) = w[i] / total / (m.areas(mask.vertices[i]) * L2);
  return mask;
}

}  // namespace

PressureMask coarse_point_mask(const GFModel& m, const HierarchicalBasis& basis, int triangle,
                               const Eigen::Vector3d& b, int level) {
  PressureMask mask = mask_of(m, coarse_barycentric(basis, m.mesh, triangle, b, level));
  if (mask.vertices.empty())
    throw std::invalid_argument("coarse point mask: the level-" + std::to_string(level) + " patch of triangle " +
                                std::to_string(triangle) + " has only fixed vertices");
  return mask;
}

std::vector<PressureMask> coarse_vertex_masks(const GFModel& m, const HierarchicalBasis& basis, int level) {
  const int n = m.num_vertices();
  // one triangle and corner per vertex
  std::vector<std::pair<int, int>> corner(n, {-1, -1});
  for (int t = 0; t < m.mesh.num_faces(); ++t)
    for (int k = 0; k < 3; ++k)
      if (corner[m.mesh.faces(k, t)].first < 0) corner[m.mesh.faces(k, t)] = {t, k};
  std::vector<PressureMask> masks(n);
  for (int v : m.free) {
    if (corner[v].first < 0) throw std::invalid_argument("coarse_vertex_masks: vertex " + std::to_string(v) + " is on no triangle");
    // empty where the whole patch is held
    masks[v] = mask_of(m, coarse_barycentric(basis, m.mesh, corner[v].first, Eigen::Vector3d::Unit(corner[v].second), level));
  }
  return masks;
}

}  // namespace deformable_gf
