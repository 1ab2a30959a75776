#include "deformable_gf/multizone/seam_matching.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <stdexcept>
#include <unsupported/Eigen/BVH>

#include "deformable_gf/haptics/surface_point.h"

namespace deformable_gf {

namespace {

using Box = Eigen::AlignedBox3d;
using Tree = Eigen::KdBVH<double, 3, int>;

std::string point(const Eigen::Vector3d& x) {
  return "(" + std::to_string(x.x()) + ", " + std::to_string(x.y()) + ", " + std::to_string(x.z()) + ")";
}

// Objects of a KdBVH whose boxes meet `query`.
struct BoxQuery {
  Box query;
  std::vector<int> hits;
  bool intersectVolume(const Box& box) const { return box.intersects(query); }
  bool intersectObject(int i) {
    hits.push_back(i);
    return false;  // keep going
  }
};

std::vector<int> hits(const Tree& tree, const Box& query) {
  BoxQuery q{query, {}};
  Eigen::BVIntersect(tree, q);
  return q.hits;
}

Tree vertex_tree(const TriangleMesh& m) {
  std::vector<int> ids(m.num_vertices());
  std::vector<Box> boxes(m.num_vertices());
  for (int v = 0; v < m.num_vertices(); ++v) ids[v] = v, boxes[v] = Box(m.vertices.col(v), m.vertices.col(v));
  return Tree(ids.begin(), ids.end(), boxes.begin(), boxes.end());
}

Tree face_tree(const TriangleMesh& m, double tolerance) {
  std::vector<int> ids(m.num_faces());
  std::vector<Box> boxes(m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f) {
    ids[f] = f;
    boxes[f] = Box(m.vertices.col(m.faces(0, f)));
    boxes[f].extend(m.vertices.col(m.faces(1, f))).extend(m.vertices.col(m.faces(2, f)));
    boxes[f].min().array() -= tolerance;
    boxes[f].max().array() += tolerance;
  }
  return Tree(ids.begin(), ids.end(), boxes.begin(), boxes.end());
}

// Vertices of `a` without a partner must not lie on the surface of `b`.
void check_conforming(const TriangleMesh& a, const std::vector<int>& partner, const TriangleMesh& b, double tolerance,
                      const std::string& name_a, const std::string& name_b) {
  const Tree faces = face_tree(b, tolerance);
  for (int v = 0; v < a.num_vertices(); ++v) {
    if (partner[v] >= 0) continue;
    const Eigen::Vector3d x = a.vertices.col(v);
    for (int f : hits(faces, Box(x, x))) {
      const Eigen::Vector3d w = closest_point_barycentric(b, f, x);
      const Eigen::Vector3d c = w(0) * b.vertices.col(b.faces(0, f)) + w(1) * b.vertices.col(b.faces(1, f)) +
                                w(2) * b.vertices.col(b.faces(2, f));
      if ((c - x).norm() <= tolerance)
        throw std::invalid_argument("non-conforming seam: vertex " + std::to_string(v) + " of " + name_a + " at " +
                                    point(x) + " lies on face " + std::to_string(f) + " of " + name_b +
                                    " but matches none of its vertices");
    }
  }
}

}  // namespace

VertexMatch match_coincident_vertices(const TriangleMesh& a, const TriangleMesh& b, double tolerance,
                                      const std::string& name_a, const std::string& name_b) {
  if (!(std::isfinite(tolerance) && tolerance > 0))
    throw std::invalid_argument("seam matching: tolerance " + std::to_string(tolerance) + " is not positive and finite");
  const Tree tree_b = vertex_tree(b);
  std::vector<int> partner_a(a.num_vertices(), -1), partner_b(b.num_vertices(), -1);
  VertexMatch out;
  for (int v = 0; v < a.num_vertices(); ++v) {
    const Eigen::Vector3d x = a.vertices.col(v);
    std::vector<int> near;
    for (int w : hits(tree_b, Box(x.array() - tolerance, x.array() + tolerance)))
      if ((b.vertices.col(w) - x).norm() <= tolerance) near.push_back(w);
    if (near.empty()) continue;
    if (near.size() > 1)
      throw std::invalid_argument("seam matching: vertex " + std::to_string(v) + " of " + name_a + " at " + point(x) +
                                  " is within the tolerance of vertices " + std::to_string(near[0]) + " and " +
                                  std::to_string(near[1]) + " of " + name_b + " (tolerance too large?)");
    const int w = near[0];
    if (partner_b[w] >= 0)
      throw std::invalid_argument("seam matching: vertex " + std::to_string(w) + " of " + name_b +
                                  " is within the tolerance of vertices " + std::to_string(partner_b[w]) + " and " +
                                  std::to_string(v) + " of " + name_a + " (tolerance too large?)");
    partner_a[v] = w;
    partner_b[w] = v;
    out.vertices_a.push_back(v);
    out.vertices_b.push_back(w);
  }
  if (out.vertices_a.empty())
    throw std::invalid_argument("seam matching: " + name_a + " and " + name_b + " share no vertex within " +
                                std::to_string(tolerance));
  check_conforming(a, partner_a, b, tolerance, name_a, name_b);
  check_conforming(b, partner_b, a, tolerance, name_b, name_a);
  return out;
}

namespace {

void check_zone_pair(const std::vector<Zone>& zones, int a, int b, const std::string& who) {
  const int nz = static_cast<int>(zones.size());
  if (a < 0 || a >= nz || b < 0 || b >= nz || a == b)
    throw std::invalid_argument(who + ": zones " + std::to_string(a) + " and " + std::to_string(b) +
                                " are not two distinct zones of " + std::to_string(nz));
}

}  // namespace

Seam find_seam(const std::vector<Zone>& zones, int a, int b, double tolerance_m) {
  check_zone_pair(zones, a, b, "find_seam");
  for (int k : {a, b})
    if (!zones[k].model) throw std::invalid_argument("find_seam: " + zone_label(zones[k], k) + " has no model");
  const GFModel& ma = *zones[a].model;
  const GFModel& mb = *zones[b].model;
  const VertexMatch m = match_coincident_vertices(zone_surface_m(zones[a]), zone_surface_m(zones[b]), tolerance_m,
                                                  zone_label(zones[a], a), zone_label(zones[b], b));
  Seam s;
  s.zone_a = a;
  s.zone_b = b;
  for (size_t j = 0; j < m.vertices_a.size(); ++j) {
    const int va = m.vertices_a[j], vb = m.vertices_b[j];
    const bool fa = !ma.is_free(va), fb = !mb.is_free(vb);
    if (fa && fb) continue;  // held on both sides
    if (fa || fb)
      throw std::invalid_argument("find_seam: vertex " + std::to_string(va) + " of " + zone_label(zones[a], a) +
                                  " and vertex " + std::to_string(vb) + " of " + zone_label(zones[b], b) +
                                  " coincide but only the " + (fa ? "first" : "second") +
                                  " is fixed by its support: a traction seam needs both free (or both fixed)");
    s.vertices_a.push_back(va);
    s.vertices_b.push_back(vb);
  }
  if (s.vertices_a.empty())
    throw std::invalid_argument("find_seam: every coincident vertex of " + zone_label(zones[a], a) + " and " +
                                zone_label(zones[b], b) + " is fixed on both sides: nothing to bond");
  return s;
}

namespace {

// Each rigid point of `r` to the one vertex of `e` within tolerance (object frame).
VertexMatch match_rigid_points(const Zone& r, const std::string& rname, const Zone& e, const std::string& ename,
                               double tol) {
  const TriangleMesh pr = zone_surface_m(r), pe = zone_surface_m(e);
  VertexMatch out;
  for (int i = 0; i < pr.num_vertices(); ++i) {
    int hit = -1;
    for (int v = 0; v < pe.num_vertices(); ++v)
      if ((pe.vertices.col(v) - pr.vertices.col(i)).norm() <= tol) {
        if (hit >= 0)
          throw std::invalid_argument("find_held_seam: point " + std::to_string(i) + " of " + rname +
                                      " is within tolerance of vertices " + std::to_string(hit) + " and " +
                                      std::to_string(v) + " of " + ename + " (ambiguous)");
        hit = v;
      }
    if (hit < 0)
      throw std::invalid_argument("find_held_seam: point " + std::to_string(i) + " of " + rname + " has no vertex of " +
                                  ename + " within " + std::to_string(tol) + " m");
    out.vertices_a.push_back(i);
    out.vertices_b.push_back(hit);
  }
  return out;
}

}  // namespace

Seam find_held_seam(const std::vector<Zone>& zones, int a, int b, double tolerance_m) {
  check_zone_pair(zones, a, b, "find_held_seam");
  for (int k : {a, b})
    if (!zones[k].model && !is_rigid(zones[k]))
      throw std::invalid_argument("find_held_seam: " + zone_label(zones[k], k) + " has neither a model nor rigid points");
  if (is_rigid(zones[a]) && is_rigid(zones[b]))
    throw std::invalid_argument("find_held_seam: " + zone_label(zones[a], a) + " and " + zone_label(zones[b], b) +
                                " are both rigid");
  const std::string na = zone_label(zones[a], a), nb = zone_label(zones[b], b);
  VertexMatch m;
  if (is_rigid(zones[a])) {
    m = match_rigid_points(zones[a], na, zones[b], nb, tolerance_m);
  } else if (is_rigid(zones[b])) {
    const VertexMatch r = match_rigid_points(zones[b], nb, zones[a], na, tolerance_m);
    m.vertices_a = r.vertices_b;
    m.vertices_b = r.vertices_a;
  } else {
    m = match_coincident_vertices(zone_surface_m(zones[a]), zone_surface_m(zones[b]), tolerance_m, na, nb);
  }
  for (size_t j = 0; j < m.vertices_a.size(); ++j)
    for (int side = 0; side < 2; ++side) {
      const Zone& z = zones[side ? b : a];
      const int v = side ? m.vertices_b[j] : m.vertices_a[j];
      if (z.model && z.model->is_free(v))
        throw std::invalid_argument("find_held_seam: vertex " + std::to_string(m.vertices_a[j]) + " of " + na +
                                    " and vertex " + std::to_string(m.vertices_b[j]) + " of " + nb + " coincide but " +
                                    "vertex " + std::to_string(v) + " is free in " + (side ? nb : na) +
                                    "'s RBVP: a held seam needs both fixed");
    }
  Seam s{a, b, m.vertices_a, m.vertices_b, SeamKind::Held};
  return s;
}

Seam surface_only_seam(const std::vector<Zone>& zones, const Seam& seam) {
  check_zone_pair(zones, seam.zone_a, seam.zone_b, "surface_only_seam");
  if (seam.kind != SeamKind::Traction)
    throw std::invalid_argument("surface_only_seam: a held seam's interior vertices would be clamped by each zone's "
                                "support; only traction seams can be bonded at their rim alone");
  const Zone &za = zones[seam.zone_a], &zb = zones[seam.zone_b];
  if (!za.model || !zb.model) throw std::invalid_argument("surface_only_seam: a seam on a rigid zone is a held seam");
  // A cap face of zone a is one zone b has too (the same three points): the rim is where
  // the seam's vertices meet the other faces.
  const double grid = 1e-9 * za.model->length_scale_m;
  auto keys = [&](const Zone& z) {
    const TriangleMesh m = zone_surface_m(z);
    std::vector<std::array<long long, 9>> out(m.num_faces());
    for (int f = 0; f < m.num_faces(); ++f) {
      std::array<std::array<long long, 3>, 3> c;
      for (int i = 0; i < 3; ++i)
        for (int d = 0; d < 3; ++d) c[i][d] = std::llround(m.vertices(d, m.faces(i, f)) / grid);
      std::sort(c.begin(), c.end());
      for (int i = 0; i < 9; ++i) out[f][i] = c[i / 3][i % 3];
    }
    return out;
  };
  const std::vector<std::array<long long, 9>> ka = keys(za), kb = keys(zb);
  const std::set<std::array<long long, 9>> caps(kb.begin(), kb.end());
  const GFModel& m = *za.model;
  std::vector<char> rim(m.num_vertices(), 0);
  for (int f = 0; f < m.mesh.num_faces(); ++f)
    if (!caps.count(ka[f]))
      for (int i = 0; i < 3; ++i) rim[m.mesh.faces(i, f)] = 1;
  Seam out = seam;
  out.vertices_a.clear();
  out.vertices_b.clear();
  for (size_t j = 0; j < seam.vertices_a.size(); ++j) {
    const int v = seam.vertices_a[j];
    if (v < 0 || v >= m.num_vertices()) throw std::invalid_argument("surface_only_seam: vertex " + std::to_string(v) + " out of range");
    if (rim[v]) out.vertices_a.push_back(v), out.vertices_b.push_back(seam.vertices_b[j]);
  }
  if (out.vertices_a.empty())
    throw std::invalid_argument("surface_only_seam: no pair of the seam between " + zone_label(za, seam.zone_a) + " and " +
                                zone_label(zb, seam.zone_b) + " is on the outer surface");
  return out;
}

}  // namespace deformable_gf
