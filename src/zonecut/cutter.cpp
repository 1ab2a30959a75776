#include "cutter.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>

namespace deformable_gf::zonecut_detail {

std::string point_text(const Eigen::Vector3d& x) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "(%.6g, %.6g, %.6g)", x.x(), x.y(), x.z());
  return buf;
}

int Cutter::add_vertex(const Eigen::Vector3d& p, bool cap_interior) {
  x.push_back(p);
  interior.push_back(cap_interior);
  for (auto& s : side) s.push_back(0);
  return static_cast<int>(x.size()) - 1;
}

int Cutter::face_side(int k, int f) const {
  for (int v : faces[f])
    if (side[k][v] != 0) return side[k][v];
  return 0;
}

template <class PointOn>
void Cutter::split_face(const std::array<int, 3>& t, const std::vector<int>& s, PointOn&& point_on,
                        std::vector<std::array<int, 3>>& out) {
  std::vector<int> poly[2];  // [0]: negative side, [1]: positive side
  for (int i = 0; i < 3; ++i) {
    const int a = t[i], b = t[(i + 1) % 3];
    if (s[a] <= 0) poly[0].push_back(a);
    if (s[a] >= 0) poly[1].push_back(a);
    if (s[a] * s[b] < 0) {
      const int m = point_on(a, b);
      poly[0].push_back(m);
      poly[1].push_back(m);
    }
  }
  for (const auto& p : poly) {
    if (p.size() == 3) out.push_back({p[0], p[1], p[2]});
    else if (p.size() == 4) {  // the shorter diagonal
      if ((x[p[0]] - x[p[2]]).squaredNorm() <= (x[p[1]] - x[p[3]]).squaredNorm())
        out.push_back({p[0], p[1], p[2]}), out.push_back({p[0], p[2], p[3]});
      else
        out.push_back({p[1], p[2], p[3]}), out.push_back({p[1], p[3], p[0]});
    }
  }
}

void Cutter::split_plane(const CutPlane& plane, const std::string& name, double snap) {
  const int k = static_cast<int>(side.size());
  const Eigen::Vector3d n = plane.normal.normalized();
  cuts.push_back(CutInfo{name, true, plane.point, n, Eigen::Vector3d::Zero()});
  std::vector<double> d(x.size());
  side.emplace_back(x.size(), 0);
  // Vertices near the plane move onto it (no sliver next to the cut), except those of
  // faces lying wholly that near it (where the plane grazes the surface): snapped, such
  // a face would lie in the plane.
  std::vector<char> near(x.size());
  for (size_t v = 0; v < x.size(); ++v) {
    d[v] = n.dot(x[v] - plane.point);
    near[v] = std::abs(d[v]) < snap && d[v] != 0;
  }
  std::vector<char> keep(x.size(), 0);
  for (const auto& t : faces)
    if (near[t[0]] && near[t[1]] && near[t[2]]) keep[t[0]] = keep[t[1]] = keep[t[2]] = 1;
  std::vector<int>& s = side[k];
  for (size_t v = 0; v < x.size(); ++v) {
    if (near[v] && !keep[v]) {
      x[v] -= d[v] * n;
      d[v] = 0;
    }
    s[v] = (d[v] > 0) - (d[v] < 0);
  }
  std::map<Edge, int> crossing;
  auto point_on = [&](int a, int b) {
    const Edge e = undirected(a, b);
    auto it = crossing.find(e);
    if (it != crossing.end()) return it->second;
    const double t = d[e.first] / (d[e.first] - d[e.second]);
    const int m = add_vertex(x[e.first] + t * (x[e.second] - x[e.first]), false);
    for (int j = 0; j < k; ++j)  // strictly inside the edge: on the side of its ends off cut j
      side[j][m] = side[j][e.first] != 0 ? side[j][e.first] : side[j][e.second];
    return crossing[e] = m;
  };
  std::vector<std::array<int, 3>> out;
  for (size_t f = 0; f < faces.size(); ++f) {
    const auto& t = faces[f];
    int plus = 0, minus = 0;
    for (int v : t) plus += side[k][v] > 0, minus += side[k][v] < 0;
    if (plus == 0 && minus == 0)
      throw std::invalid_argument(name + " contains face " + std::to_string(f) + " of the mesh: move the plane off it");
    if (plus == 0 || minus == 0) out.push_back(t);
    else split_face(t, side[k], point_on, out);
  }
  faces = std::move(out);
}

void Cutter::split_groups(const std::vector<int>& label, const std::vector<std::string>& label_names) {
  // The cuts: one per pair of labels that meet along an edge.
  std::map<Edge, int> cut_of_pair;
  for (size_t f = 0; f < faces.size(); ++f) {
    const auto& t = faces[f];
    const std::set<int> labels{label[t[0]], label[t[1]], label[t[2]]};
    if (labels.size() == 3)
      throw std::invalid_argument("the boundaries of " + label_names[*labels.begin()] + ", " +
                                  label_names[*std::next(labels.begin())] + " and " + label_names[*labels.rbegin()] +
                                  " meet at face " + std::to_string(f) + " near " + point_text(x[t[0]]) +
                                  ": cut surfaces that meet inside the solid are not supported");
    for (int i = 0; i < 3; ++i) {
      const int la = label[t[i]], lb = label[t[(i + 1) % 3]];
      if (la != lb) cut_of_pair.emplace(undirected(la, lb), 0);
    }
  }
  const int k0 = static_cast<int>(side.size());
  std::vector<Edge> pairs;
  for (auto& [p, k] : cut_of_pair) {
    k = k0 + static_cast<int>(pairs.size());
    pairs.push_back(p);
    cuts.push_back(CutInfo{"the boundary between " + label_names[p.first] + " and " + label_names[p.second], false});
    side.emplace_back(x.size(), 0);
    for (size_t v = 0; v < label.size(); ++v) side[k][v] = label[v] == p.second ? 1 : -1;
  }
  std::map<Edge, int> crossing;
  auto point_on = [&](int a, int b) {
    const Edge e = undirected(a, b);
    auto it = crossing.find(e);
    if (it != crossing.end()) return it->second;
    const int m = add_vertex(0.5 * (x[a] + x[b]), false);
    const Edge p = undirected(label[a], label[b]);
    for (size_t j = 0; j < pairs.size(); ++j)  // on its own cut; else on the side of the label it touches
      side[k0 + j][m] = pairs[j] == p ? 0 : (label[a] == pairs[j].second || label[b] == pairs[j].second ? 1 : -1);
    CutInfo& c = cuts[cut_of_pair.at(p)];
    c.direction += label[a] == p.second ? x[a] - x[b] : x[b] - x[a];
    c.crossed_length += (x[a] - x[b]).norm();
    return crossing[e] = m;
  };
  std::vector<int> s(x.size());
  std::vector<std::array<int, 3>> out;
  for (const auto& t : faces) {
    const int low = std::min({label[t[0]], label[t[1]], label[t[2]]});
    if (label[t[0]] == label[t[1]] && label[t[1]] == label[t[2]]) {
      out.push_back(t);
      continue;
    }
    for (int v : t) s[v] = label[v] == low ? -1 : 1;
    split_face(t, s, point_on, out);
  }
  faces = std::move(out);
}

void fit_cap_plane(CutInfo& cut, const std::vector<Eigen::Vector3d>& ring) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : ring) c += p;
  c /= static_cast<double>(ring.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : ring) cov += (p - c) * (p - c).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3d n = eig.eigenvectors().col(0);  // the smallest spread
  if (n.dot(cut.direction) < 0) n = -n;
  // A cut through the solid crosses its cap: its edges run across it (for a plane cut of
  // a grid, about two thirds of their length along the normal).
  if (n.dot(cut.direction) < 0.25 * cut.crossed_length)
    throw std::invalid_argument(cut.name + " does not cut through the solid along one cap: the edges across it run "
                                "along the cap or in opposite directions (a patch of the surface rather than a part of "
                                "the solid, or a group in separate parts: give each part its own group)");
  cut.point = c;
  cut.normal = n;
}

}  // namespace deformable_gf::zonecut_detail
