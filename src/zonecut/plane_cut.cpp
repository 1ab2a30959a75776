// The cut: split the faces at every vertex-group boundary, then along each plane (one
// shared vertex per crossed edge; cutter.h), find the cut edges (both ends on the cut,
// the two faces on opposite sides), group the faces into zones across the other edges,
// mesh each cross-section once (cap_mesh.h; a group boundary's cap lifted off its fitted
// plane) and give its triangles to the zones on either side, with opposite orientations.
#include "deformable_gf/zonecut/plane_cut.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>

#include "cap_mesh.h"
#include "cutter.h"

namespace deformable_gf {
namespace {

using namespace zonecut_detail;

std::string plane_label(int k) { return "plane " + std::to_string(k); }

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int a) { return parent[a] == a ? a : parent[a] = find(parent[a]); }
  void join(int a, int b) { parent[find(a)] = find(b); }
};

// Per input vertex: 0 for the rest, g + 1 in group g; the labels' names.
std::vector<int> group_labels(int num_vertices, const std::vector<std::vector<int>>& groups,
                              std::vector<std::string>& names) {
  std::vector<int> label(num_vertices, 0);
  names = {"the rest"};
  for (size_t g = 0; g < groups.size(); ++g) {
    names.push_back("group " + std::to_string(g));
    if (groups[g].empty()) throw std::invalid_argument(names.back() + " is empty");
    for (int v : groups[g]) {
      if (v < 0 || v >= num_vertices)
        throw std::invalid_argument(names.back() + ": vertex " + std::to_string(v) + " is not a vertex of the mesh (it has " +
                                    std::to_string(num_vertices) + ")");
      if (label[v] != 0 && label[v] != static_cast<int>(g) + 1)
        throw std::invalid_argument("vertex " + std::to_string(v) + " is in " + names[label[v]] + " and in " + names.back() +
                                    ": groups must not overlap");
      label[v] = static_cast<int>(g) + 1;
    }
    if (static_cast<int>(groups[g].size()) >= num_vertices)
      throw std::invalid_argument(names.back() + " holds every vertex: it cuts nothing");
  }
  return label;
}

}  // namespace

namespace {

// A cap region: cap triangles connected across non-boundary edges, between two zones.
struct Region {
  std::vector<std::array<int, 3>> triangles;  // counter-clockwise about the plane normal
  int minus = -1, plus = -1;                  // zones on the negative and positive side
  int plane = -1;
};

}  // namespace

ZoneCut cut_by_planes(const TriangleMesh& mesh, const std::vector<CutPlane>& planes, const PlaneCutOptions& options) {
  if (planes.empty()) throw std::invalid_argument("no cutting plane given");
  return cut_zones(mesh, planes, {}, options);
}

ZoneCut cut_zones(const TriangleMesh& mesh, const std::vector<CutPlane>& planes,
                  const std::vector<std::vector<int>>& groups, const PlaneCutOptions& options) {
  const std::string bad = check_closed_manifold(mesh);
  if (!bad.empty()) throw std::invalid_argument("the mesh to cut is not a closed manifold surface: " + bad);
  if (planes.empty() && groups.empty()) throw std::invalid_argument("no cutting plane and no vertex group given");
  for (size_t k = 0; k < planes.size(); ++k)
    if (!planes[k].point.allFinite() || !planes[k].normal.allFinite() || !(planes[k].normal.norm() > 0))
      throw std::invalid_argument(plane_label(static_cast<int>(k)) + ": its point and normal must be finite, the normal non-zero");
  const double h = mean_edge_length(mesh);
  const double spacing = options.cap_spacing > 0 ? options.cap_spacing : h;

  Cutter c;
  for (int v = 0; v < mesh.num_vertices(); ++v) c.add_vertex(mesh.vertices.col(v), false);
  for (int f = 0; f < mesh.num_faces(); ++f) c.faces.push_back({mesh.faces(0, f), mesh.faces(1, f), mesh.faces(2, f)});
  // Groups first: their cuts lie at edge midpoints of the input, which plane cuts move.
  if (!groups.empty()) {
    std::vector<std::string> names;
    c.split_groups(group_labels(mesh.num_vertices(), groups, names), names);
  }
  for (size_t k = 0; k < planes.size(); ++k) c.split_plane(planes[k], plane_label(static_cast<int>(k)), options.snap_fraction * h);
  const int K = static_cast<int>(c.cuts.size());
  if (K == 0) throw std::invalid_argument("no vertex group has a boundary on the mesh: the groups cut nothing");

  // Edges and the faces on either side (a -> b in faces_of[{a, b}].first's order).
  std::map<Edge, std::pair<int, int>> faces_of;
  for (int f = 0; f < static_cast<int>(c.faces.size()); ++f)
    for (int i = 0; i < 3; ++i) {
      const int a = c.faces[f][i], b = c.faces[f][(i + 1) % 3];
      auto& slot = faces_of.emplace(undirected(a, b), std::make_pair(-1, -1)).first->second;
      (a < b ? slot.first : slot.second) = f;
    }
  std::vector<int> cut_plane_of_vertex(c.x.size(), -1);
  std::vector<std::vector<Edge>> cuts(K);
  std::map<Edge, int> cut_edge_plane;
  for (const auto& [e, fs] : faces_of)
    for (int k = 0; k < K; ++k) {
      if (c.side[k][e.first] != 0 || c.side[k][e.second] != 0) continue;
      if (c.face_side(k, fs.first) * c.face_side(k, fs.second) >= 0) continue;
      cuts[k].push_back(e);
      cut_edge_plane[e] = k;
      for (int v : {e.first, e.second}) {
        if (cut_plane_of_vertex[v] >= 0 && cut_plane_of_vertex[v] != k)
          throw std::invalid_argument("the cuts of " + c.cuts[cut_plane_of_vertex[v]].name + " and " + c.cuts[k].name +
                                      " meet at " + point_text(c.x[v]) +
                                      ": cross-sections that meet inside the solid are not supported");
        cut_plane_of_vertex[v] = k;
      }
    }
  for (int k = 0; k < K; ++k) {
    if (cuts[k].empty())
      throw std::invalid_argument(c.cuts[k].name + " does not cut the mesh (it misses the surface or only touches it)");
    std::map<int, int> degree;
    for (const Edge& e : cuts[k]) ++degree[e.first], ++degree[e.second];
    for (const auto& [v, n] : degree)
      if (n != 2)
        throw std::invalid_argument(c.cuts[k].name + ": the surface touches the plane at " + point_text(c.x[v]) + " (" +
                                    std::to_string(n) + " cut edges meet there): move the plane");
  }

  // Zones: faces connected across edges that are not cut.
  const int nf = static_cast<int>(c.faces.size());
  UnionFind uf(nf);
  for (const auto& [e, fs] : faces_of)
    if (!cut_edge_plane.count(e)) uf.join(fs.first, fs.second);
  std::vector<int> zone_of_face(nf, -1);
  std::map<int, int> zone_of_root;
  for (int f = 0; f < nf; ++f)
    zone_of_face[f] = zone_of_root.emplace(uf.find(f), static_cast<int>(zone_of_root.size())).first->second;
  // Pieces that one cap region bounds on the same side are one zone (the outer and inner
  // walls of a hollow part, bonded by an annular cap).
  UnionFind pieces(static_cast<int>(zone_of_root.size()));

  // Caps: one triangulation per cross-section, split into regions between two zones.
  std::vector<Region> regions;
  std::map<Edge, std::vector<int>> inserted;  // cut edge (a < b) -> points added on it, from a to b
  for (int k = 0; k < K; ++k) {
    CutInfo& info = c.cuts[k];
    if (!info.planar) {
      std::vector<Eigen::Vector3d> ring;
      for (const Edge& e : cuts[k]) ring.push_back(c.x[e.first]), ring.push_back(c.x[e.second]);
      fit_cap_plane(info, ring);
    }
    const Eigen::Vector3d n = info.normal;
    const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
    std::map<int, int> local;
    std::vector<int> global;
    std::vector<Eigen::Vector2d> pts;
    std::vector<std::array<int, 2>> segs;
    for (const Edge& e : cuts[k]) {
      std::array<int, 2> s{};
      for (int i = 0; i < 2; ++i) {
        const int v = i == 0 ? e.first : e.second;
        auto it = local.find(v);
        if (it == local.end()) {
          it = local.emplace(v, static_cast<int>(pts.size())).first;
          global.push_back(v);
          const Eigen::Vector3d r = c.x[v] - info.point;
          pts.emplace_back(r.dot(e1), r.dot(e2));
        }
        s[i] = it->second;
      }
      segs.push_back(s);
    }
    CapMesh cap;
    try {
      cap = mesh_cap(pts, segs, spacing);
    } catch (const std::invalid_argument& ex) {
      throw std::invalid_argument(info.name + ": " + ex.what() +
                                  (info.planar ? "" : " (seen along the boundary's mean normal: it is too far from flat for "
                                                      "one cap; cut there with a plane, move the boundary, or give each part of a group in "
                                                      "two parts its own group)"));
    }
    std::vector<char> on_boundary(cap.points.size(), 0);
    for (const auto& chain : cap.segment_points)
      for (int p : chain) on_boundary[p] = 1;
    // A group cut's ring is not flat: its cap's points are lifted off the fitted plane,
    // the ring's own heights kept and the rest harmonic.
    // where a point the refinement put on segment s lies along it (0 at its start, 1 at its end)
    const auto along = [&](size_t s, int p) {
      return (cap.points[p] - pts[segs[s][0]]).norm() / (pts[segs[s][1]] - pts[segs[s][0]]).norm();
    };
    std::vector<double> lift(cap.points.size(), 0.0);
    if (!info.planar) {
      std::vector<char> known(cap.points.size(), 0);
      for (size_t p = 0; p < pts.size(); ++p) known[p] = 1, lift[p] = n.dot(c.x[global[p]] - info.point);
      for (size_t s = 0; s < segs.size(); ++s)
        for (int p : cap.segment_points[s]) {
          const double t = along(s, p);
          known[p] = 1, lift[p] = (1 - t) * lift[segs[s][0]] + t * lift[segs[s][1]];
        }
      lift = harmonic_heights(cap, known, lift);
    }
    for (size_t p = pts.size(); p < cap.points.size(); ++p)
      global.push_back(c.add_vertex(info.point + cap.points[p].x() * e1 + cap.points[p].y() * e2 + lift[p] * n, !on_boundary[p]));
    // Boundary sub-edges -> their cut edge; points on a cut edge placed on the 3D edge.
    std::map<Edge, Edge> boundary;
    for (size_t s = 0; s < segs.size(); ++s) {
      const int a = global[segs[s][0]], b = global[segs[s][1]];
      std::vector<int> chain{a};
      for (int p : cap.segment_points[s]) {
        c.x[global[p]] = c.x[a] + along(s, p) * (c.x[b] - c.x[a]);
        chain.push_back(global[p]);
      }
      chain.push_back(b);
      for (size_t i = 0; i + 1 < chain.size(); ++i) boundary[undirected(chain[i], chain[i + 1])] = undirected(a, b);
      std::vector<int> between(chain.begin() + 1, chain.end() - 1);
      if (a > b) std::reverse(between.begin(), between.end());
      if (!between.empty()) inserted[undirected(a, b)] = between;
    }
    // Regions: cap triangles connected across edges off the boundary.
    const int nt = static_cast<int>(cap.triangles.size());
    UnionFind tuf(nt);
    std::map<Edge, int> first_triangle;
    for (int t = 0; t < nt; ++t)
      for (int i = 0; i < 3; ++i) {
        const Edge e = undirected(global[cap.triangles[t][i]], global[cap.triangles[t][(i + 1) % 3]]);
        if (boundary.count(e)) continue;
        auto [it, fresh] = first_triangle.emplace(e, t);
        if (!fresh) tuf.join(t, it->second);
      }
    std::map<int, int> region_of_root;
    for (int t = 0; t < nt; ++t) {
      const auto [it, fresh] = region_of_root.emplace(tuf.find(t), static_cast<int>(regions.size()));
      if (fresh) regions.push_back(Region{{}, -1, -1, k});
      Region& r = regions[it->second];
      std::array<int, 3> g{global[cap.triangles[t][0]], global[cap.triangles[t][1]], global[cap.triangles[t][2]]};
      r.triangles.push_back(g);
      for (int i = 0; i < 3; ++i) {
        const auto b = boundary.find(undirected(g[i], g[(i + 1) % 3]));
        if (b == boundary.end()) continue;
        const auto& fs = faces_of.at(b->second);
        int minus = zone_of_face[fs.first], plus = zone_of_face[fs.second];
        if (c.face_side(k, fs.first) > 0) std::swap(minus, plus);
        if (r.minus < 0) r.minus = minus, r.plus = plus;
        pieces.join(r.minus, minus);
        pieces.join(r.plus, plus);
      }
    }
  }
  std::map<int, int> zone_of_piece;
  for (int f = 0; f < nf; ++f)
    zone_of_face[f] = zone_of_piece.emplace(pieces.find(zone_of_face[f]), static_cast<int>(zone_of_piece.size())).first->second;
  const int nz = static_cast<int>(zone_of_piece.size());
  for (Region& r : regions) {
    if (r.minus < 0) throw std::logic_error(c.cuts[r.plane].name + ": a cap region has no boundary");
    r.minus = zone_of_piece.at(pieces.find(r.minus));
    r.plus = zone_of_piece.at(pieces.find(r.plus));
    if (r.minus == r.plus)
      throw std::invalid_argument(c.cuts[r.plane].name + ": the cut does not separate the solid (the same zone is on both "
                                                         "sides of its cross-section near " +
                                  point_text(c.x[r.triangles[0][0]]) + ")");
  }

  // The surface faces on cut edges with added points, split at them.
  std::vector<std::array<int, 3>> faces;
  std::vector<int> face_zone;
  for (int f = 0; f < nf; ++f) {
    std::array<int, 3> t = c.faces[f];
    std::vector<int> between;
    int rot = 0;
    for (; rot < 3; ++rot) {
      const auto it = inserted.find(undirected(t[rot], t[(rot + 1) % 3]));
      if (it == inserted.end()) continue;
      between = it->second;
      if (t[rot] > t[(rot + 1) % 3]) std::reverse(between.begin(), between.end());
      break;
    }
    if (between.empty()) {
      faces.push_back(t);
      face_zone.push_back(zone_of_face[f]);
      continue;
    }
    const int a = t[rot], b = t[(rot + 1) % 3], apex = t[(rot + 2) % 3];
    std::vector<int> chain{a};
    chain.insert(chain.end(), between.begin(), between.end());
    chain.push_back(b);
    for (size_t i = 0; i + 1 < chain.size(); ++i) {
      faces.push_back({chain[i], chain[i + 1], apex});
      face_zone.push_back(zone_of_face[f]);
    }
  }

  // Surface ids: vertices on the surface in their order (the input's first), then caps'.
  ZoneCut out;
  std::vector<int> surface_id(c.x.size(), -1);
  int ns = 0;
  for (size_t v = 0; v < c.x.size(); ++v)
    if (!c.interior[v]) surface_id[v] = ns++;
  out.surface.vertices.resize(3, ns);
  for (size_t v = 0; v < c.x.size(); ++v)
    if (surface_id[v] >= 0) out.surface.vertices.col(surface_id[v]) = c.x[v];
  out.surface.faces.resize(3, faces.size());
  for (size_t f = 0; f < faces.size(); ++f)
    for (int i = 0; i < 3; ++i) out.surface.faces(i, f) = surface_id[faces[f][i]];

  // Zone surfaces.
  std::vector<std::vector<std::array<int, 3>>> zone_faces(nz);
  for (size_t f = 0; f < faces.size(); ++f) zone_faces[face_zone[f]].push_back(faces[f]);
  for (const Region& r : regions)
    for (const auto& t : r.triangles) {
      zone_faces[r.minus].push_back(t);                 // the negative side's outward normal is +n
      zone_faces[r.plus].push_back({t[0], t[2], t[1]});  // the positive side's is -n
    }
  std::vector<std::map<int, int>> local(nz);
  out.zones.resize(nz);
  out.surface_vertex.resize(nz);
  for (int z = 0; z < nz; ++z) {
    std::vector<int> used;
    for (const auto& t : zone_faces[z]) used.insert(used.end(), t.begin(), t.end());
    std::sort(used.begin(), used.end(), [&](int a, int b) {
      return std::make_pair(c.interior[a] != 0, a) < std::make_pair(c.interior[b] != 0, b);
    });
    used.erase(std::unique(used.begin(), used.end()), used.end());
    TriangleMesh& m = out.zones[z];
    m.vertices.resize(3, used.size());
    for (size_t i = 0; i < used.size(); ++i) {
      local[z][used[i]] = static_cast<int>(i);
      m.vertices.col(i) = c.x[used[i]];
      out.surface_vertex[z].push_back(surface_id[used[i]]);
    }
    m.faces.resize(3, zone_faces[z].size());
    for (size_t f = 0; f < zone_faces[z].size(); ++f)
      for (int i = 0; i < 3; ++i) m.faces(i, f) = local[z].at(zone_faces[z][f][i]);
    const std::string why = check_closed_manifold(m);
    if (!why.empty()) throw std::invalid_argument("zone " + std::to_string(z) + " of the cut is not closed and manifold: " + why);
  }
  // A lifted cap may pass through the surface where a group's boundary is far from flat
  // (a plane's cap cannot: it lies in the cross-section).
  std::vector<char> lifted(nz, 0);
  for (const Region& r : regions)
    if (!c.cuts[r.plane].planar) lifted[r.minus] = lifted[r.plus] = 1;
  for (int z = 0; z < nz; ++z)
    if (lifted[z] && self_intersects(out.zones[z])) {
      std::string names;
      for (const Region& r : regions)
        if (!c.cuts[r.plane].planar && (r.minus == z || r.plus == z) && names.find(c.cuts[r.plane].name) == std::string::npos)
          names += (names.empty() ? "" : "; ") + c.cuts[r.plane].name;
      throw std::invalid_argument("zone " + std::to_string(z) + ": the cap of " + names +
                                  " passes through the surface (the boundary is too far from flat for one cap): cut "
                                  "there with a plane, or move the boundary");
    }

  // Seams: every cap vertex, once per pair of zones.
  std::map<Edge, std::vector<int>> cap_vertices;  // (zone_a < zone_b) -> global ids
  for (const Region& r : regions) {
    auto& vs = cap_vertices[undirected(r.minus, r.plus)];
    for (const auto& t : r.triangles) vs.insert(vs.end(), t.begin(), t.end());
  }
  for (auto& [zones, vs] : cap_vertices) {
    Seam s;
    s.zone_a = zones.first;
    s.zone_b = zones.second;
    std::vector<std::pair<int, int>> pairs;
    for (int v : vs) pairs.emplace_back(local[zones.first].at(v), local[zones.second].at(v));
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    for (const auto& [a, b] : pairs) s.vertices_a.push_back(a), s.vertices_b.push_back(b);
    out.seams.push_back(s);
  }
  return out;
}

}  // namespace deformable_gf
