#include "deformable_gf/precompute/fem_loads.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <unordered_set>

namespace deformable_gf {
namespace {

long long edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<long long>(a) << 32) | static_cast<unsigned>(b);
}

std::unordered_map<long long, int> midside_of_edge(const TetMesh& mesh) {
  std::unordered_map<long long, int> m;
  m.reserve(2 * static_cast<size_t>(mesh.midsides.cols()));
  for (Eigen::Index t = 0; t < mesh.midsides.cols(); ++t)
    for (int e = 0; e < 6; ++e)
      m.emplace(edge_key(mesh.tets(kTetEdges[e][0], t), mesh.tets(kTetEdges[e][1], t)), mesh.midsides(e, t));
  return m;
}

// Nodes of face f: corners 0..2, then (quadratic) midside nodes of edges (0,1), (1,2), (2,0).
int face_nodes(const TriangleMesh& s, const std::unordered_map<long long, int>& mid, int f, int node[6]) {
  for (int k = 0; k < 3; ++k) node[k] = s.faces(k, f);
  if (mid.empty()) return 3;
  for (int k = 0; k < 3; ++k) {
    const auto it = mid.find(edge_key(node[k], node[(k + 1) % 3]));
    if (it == mid.end())
      throw std::invalid_argument("surface edge (" + std::to_string(node[k]) + ", " + std::to_string(node[(k + 1) % 3]) +
                                  ") has no midside node in the quadratic tetrahedral mesh");
    node[3 + k] = it->second;
  }
  return 6;
}

// int N_a L_p dA / A over a triangle, for face node a (numbered as face_nodes) and corner p.
double hat_weight(int a, int p, bool quadratic) {
  if (!quadratic) return a == p ? 1.0 / 6 : 1.0 / 12;  // int L_a L_p dA / A
  if (a < 3) return a == p ? 1.0 / 30 : -1.0 / 60;
  const int e0 = a - 3, e1 = (a - 2) % 3;  // the edge's corners
  return (p == e0 || p == e1) ? 2.0 / 15 : 1.0 / 15;
}

double face_area(const TriangleMesh& s, int f) {
  const Eigen::Vector3d p0 = s.vertices.col(s.faces(0, f));
  return 0.5 * (s.vertices.col(s.faces(1, f)) - p0).cross(s.vertices.col(s.faces(2, f)) - p0).norm();
}

}  // namespace

std::vector<NodalWeights> hat_traction_loads(const TetMesh& mesh, const TriangleMesh& surface) {
  const int n = surface.num_vertices();
  std::vector<NodalWeights> loads(n);
  if (!mesh.quadratic()) {
    const Eigen::VectorXd a = vertex_areas(surface);
    for (int j = 0; j < n; ++j) loads[j] = {{j, a(j)}};
    return loads;
  }
  const auto mid = midside_of_edge(mesh);
  std::vector<std::unordered_map<int, double>> sum(n);
  int node[6];
  for (int f = 0; f < surface.num_faces(); ++f) {
    face_nodes(surface, mid, f, node);
    const double A = face_area(surface, f);
    for (int p = 0; p < 3; ++p)
      for (int a = 0; a < 6; ++a) sum[node[p]][node[a]] += A * hat_weight(a, p, true);
  }
  for (int j = 0; j < n; ++j) loads[j].assign(sum[j].begin(), sum[j].end());
  return loads;
}

Eigen::Matrix3Xd face_traction_loads(const TetMesh& mesh, const TriangleMesh& surface, const std::vector<int>& faces,
                                     const Eigen::Matrix3Xd& traction) {
  if (traction.cols() != surface.num_vertices())
    throw std::invalid_argument("face_traction_loads: " + std::to_string(traction.cols()) + " tractions for " +
                                std::to_string(surface.num_vertices()) + " vertices");
  const auto mid = midside_of_edge(mesh);
  Eigen::Matrix3Xd f = Eigen::Matrix3Xd::Zero(3, mesh.nodes.cols());
  int node[6];
  for (int face : faces) {
    const int count = face_nodes(surface, mid, face, node);
    const double A = face_area(surface, face);
    for (int p = 0; p < 3; ++p)
      for (int a = 0; a < count; ++a) f.col(node[a]) += A * hat_weight(a, p, mesh.quadratic()) * traction.col(node[p]);
  }
  return f;
}

SupportNodes support_nodes(const TetMesh& mesh, const std::vector<int>& fixed) {
  SupportNodes s;
  std::unordered_map<int, int> index;  // held vertex -> index into fixed
  for (size_t i = 0; i < fixed.size(); ++i) {
    index.emplace(fixed[i], static_cast<int>(i));
    s.nodes.push_back(fixed[i]);
    s.spread.push_back({{static_cast<int>(i), 1.0}});
  }
  std::unordered_set<int> seen;
  for (Eigen::Index t = 0; t < mesh.midsides.cols(); ++t)
    for (int e = 0; e < 6; ++e) {
      const auto a = index.find(mesh.tets(kTetEdges[e][0], t)), b = index.find(mesh.tets(kTetEdges[e][1], t));
      if (a == index.end() || b == index.end() || !seen.insert(mesh.midsides(e, t)).second) continue;
      s.nodes.push_back(mesh.midsides(e, t));
      s.spread.push_back({{a->second, 0.5}, {b->second, 0.5}});
    }
  return s;
}

int hold_nodes_inside(const TetMesh& mesh, const std::vector<int>& fixed,
                      const std::function<bool(const Eigen::Vector3d&)>& inside, SupportNodes& s) {
  const std::unordered_set<int> held(s.nodes.begin(), s.nodes.end());
  const int nf = static_cast<int>(fixed.size());
  std::vector<int> order(nf);
  std::vector<double> dist(nf);
  int added = 0;
  for (int a = mesh.num_surface_nodes; a < mesh.nodes.cols(); ++a) {
    const Eigen::Vector3d x = mesh.nodes.col(a);
    if (held.count(a) || !inside(x)) continue;
    for (int i = 0; i < nf; ++i) dist[i] = (mesh.nodes.col(fixed[i]) - x).squaredNorm();
    std::iota(order.begin(), order.end(), 0);
    // w = 1/k + X^T M^+ (x - c): X the vertices about their centroid c, M = X X^T
    Eigen::Matrix3Xd X;
    Eigen::Vector3d c;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    for (int k = std::min(8, nf);; k = std::min(2 * k, nf)) {
      // the k nearest, in order (only as many sorted as are used; ties by index)
      std::partial_sort(order.begin(), order.begin() + k, order.end(),
                        [&](int p, int q) { return dist[p] < dist[q] || (dist[p] == dist[q] && p < q); });
      X.resize(3, k);
      for (int i = 0; i < k; ++i) X.col(i) = mesh.nodes.col(fixed[order[i]]);
      c = X.rowwise().mean();
      X.colwise() -= c;
      es.compute(X * X.transpose());
      if (k == nf || es.eigenvalues()(0) > 1e-4 * es.eigenvalues()(2)) break;  // spans a volume
    }
    Eigen::Vector3d inv = Eigen::Vector3d::Zero();
    for (int e = 0; e < 3; ++e)
      if (es.eigenvalues()(e) > 1e-10 * es.eigenvalues()(2)) inv(e) = 1 / es.eigenvalues()(e);
    const Eigen::Vector3d y = es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose() * (x - c);
    NodalWeights spread;
    for (Eigen::Index i = 0; i < X.cols(); ++i) spread.emplace_back(order[i], 1.0 / X.cols() + X.col(i).dot(y));
    s.nodes.push_back(a);
    s.spread.push_back(std::move(spread));
    ++added;
  }
  return added;
}

}  // namespace deformable_gf
