#include "deformable_gf/remesh/displaced_subdivision.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <stdexcept>
#include <vector>

#include "deformable_gf/remesh/mesh_defects.h"

namespace deformable_gf {

void project_along_normals(const SurfaceRayCaster& surface, const Eigen::Matrix3Xd& normals,
                           const Eigen::VectorXd& bounds, int first, int last, Eigen::Matrix3Xd& points,
                           ProjectionStats& stats) {
  const double round_off = 1e-9 * surface.bounding_diagonal_m();
  for (int i = first; i < last; ++i) {
    const Eigen::Vector3d p = points.col(i), n = normals.col(i);
    const double b = bounds(i);
    if (!(b > 0) || n.squaredNorm() == 0) {
      ++stats.misses;
      continue;
    }
    // The closest surface point (Bullet sphere test) is the reference: every crossing of
    // the normal is at least as far. A ray started on the surface does not report that
    // crossing (Bullet skips t = 0), so on a part thinner than the bound its first hit is
    // the far side; likewise a ray that misses the near sheet (at a sharp edge) reaches
    // another one.
    const std::optional<SurfacePoint> near = surface.closest_point(p, b);
    if (!near) {
      ++stats.misses;  // no surface within the bound
      continue;
    }
    const Eigen::Vector3d c = surface_position(surface.mesh_m(), *near);
    const double d = (c - p).norm();
    // The nearest crossing in either direction along the normal (two Bullet ray tests).
    const std::optional<SurfaceHit> out = surface.first_hit(p, p + b * n);
    const std::optional<SurfaceHit> in = surface.first_hit(p, p - b * n);
    const SurfaceHit* hit = nullptr;
    if (out && (!in || out->fraction <= in->fraction)) hit = &*out;
    else if (in) hit = &*in;
    // The crossing along the normal is kept when it is the near sheet seen at up to 60
    // degrees from its normal (at most twice the closest distance); otherwise the
    // closest point is taken.
    Eigen::Vector3d target = c;
    if (d <= round_off) target = p;  // on the surface already
    else if (hit && hit->fraction * b <= kMaxRayToNearest * d + round_off) target = hit->position_m;
    else ++stats.nearest;
    stats.max_move = std::max(stats.max_move, (target - p).norm());
    points.col(i) = target;
    ++stats.hits;
  }
}

namespace {

Eigen::Vector3d face_normal(const Eigen::Matrix3Xd& p, const Eigen::Matrix3Xi& faces, int f) {
  return (p.col(faces(1, f)) - p.col(faces(0, f))).cross(p.col(faces(2, f)) - p.col(faces(0, f)));
}

// Pairs of faces sharing an edge (closed manifold: two per edge).
std::vector<std::array<int, 2>> edge_neighbours(const Eigen::Matrix3Xi& faces) {
  std::map<std::pair<int, int>, int> first;
  std::vector<std::array<int, 2>> pairs;
  for (int f = 0; f < faces.cols(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = faces(k, f), b = faces((k + 1) % 3, f);
      const auto [it, inserted] = first.emplace(std::make_pair(std::min(a, b), std::max(a, b)), f);
      if (!inserted) pairs.push_back({it->second, f});
    }
  return pairs;
}

// Whether two faces sharing an edge have (nearly) closed onto each other: a fin.
bool is_fin(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return a.dot(b) < -std::cos(kMinDihedral) * a.norm() * b.norm();
}

}  // namespace

int revert_folds(const Eigen::Matrix3Xi& faces, int first_moved, const std::vector<Eigen::Matrix3Xd>& fallbacks,
                 Eigen::Matrix3Xd& points) {
  if (fallbacks.empty()) throw std::invalid_argument("revert_folds: no fallback positions");
  const double cos_limit = std::cos(kMaxFaceTurn);
  std::vector<int> stage(points.cols(), 0);  // 0: as given, k: fallbacks[k - 1]
  const int last = static_cast<int>(fallbacks.size());
  // Moves the face's displaced vertices one fallback further; false when none can move.
  // A vertex moves at most one fallback per pass (it may be in several offending faces).
  std::vector<char> moved(points.cols(), 0);
  auto fall_back = [&](int f) {
    bool any = false;
    for (int k = 0; k < 3; ++k) {
      const int v = faces(k, f);
      if (v < first_moved || stage[v] == last || moved[v]) continue;
      points.col(v) = fallbacks[stage[v]++].col(v);
      moved[v] = 1;
      any = true;
    }
    return any;
  };
  const std::vector<std::array<int, 2>> neighbours = edge_neighbours(faces);
  for (bool changed = true; changed;) {
    changed = false;
    std::fill(moved.begin(), moved.end(), 0);
    // Faces turn at most kMaxFaceTurn per level, so over several levels neighbours can fold
    // onto each other; a fin that the last fallback does not have is undone.
    for (const auto& [f, g] : neighbours)
      if (is_fin(face_normal(points, faces, f), face_normal(points, faces, g)) &&
          !is_fin(face_normal(fallbacks.back(), faces, f), face_normal(fallbacks.back(), faces, g))) {
        changed |= fall_back(f);
        changed |= fall_back(g);
      }
    for (int f = 0; f < faces.cols(); ++f) {
      const Eigen::Vector3d a = face_normal(fallbacks.back(), faces, f), b = face_normal(points, faces, f);
      // a face turned too far from its place in the last fallback, or collapsed to a sliver
      // (whose computed normal is round-off)
      if (b.dot(a) <= cos_limit * a.norm() * b.norm() || b.norm() <= kMinAreaRatio * a.norm())
        changed |= fall_back(f);
    }
    if (changed) continue;
    std::fill(moved.begin(), moved.end(), 0);
    TriangleMesh m;
    m.vertices = points;
    m.faces = faces;
    for (const auto& [f, g] : self_intersecting_faces(m)) {
      changed |= fall_back(f);
      changed |= fall_back(g);
    }
  }
  return static_cast<int>(std::count_if(stage.begin(), stage.end(), [](int s) { return s > 0; }));
}

SubdivisionHierarchy displaced_loop_subdivide(const TriangleMesh& base, int levels, const SurfaceRayCaster& surface,
                                              double max_move, ProjectionStats& stats) {
  SubdivisionHierarchy h = loop_subdivide(base, levels);  // connectivity and hierarchy; validates base
  TriangleMesh current = base;
  for (int l = 0; l < levels; ++l) {
    // One Loop step of the displaced level-l mesh predicts the odd vertices of level l+1.
    const SubdivisionHierarchy step = loop_subdivide(current, 1);
    if (step.level_faces[1].cols() != h.level_faces[l + 1].cols() || step.level_faces[1] != h.level_faces[l + 1])
      throw std::logic_error("displaced_loop_subdivide: Loop connectivity of level " + std::to_string(l + 1) +
                             " differs between the one-step and the multi-step subdivision");
    const int n_even = h.level_vertex_count[l], n_all = h.level_vertex_count[l + 1];
    Eigen::Matrix3Xd points = step.mesh.vertices;
    // Subdivision-surface normal: the vertex normal of the Loop-refined mesh (even vertices
    // at their Loop-smoothed positions), taken before the even vertices are reset.
    const Eigen::Matrix3Xd normals = vertex_normals(step.mesh);
    points.leftCols(n_even) = current.vertices;  // even vertices stay where their level put them
    Eigen::VectorXd bounds = Eigen::VectorXd::Zero(n_all);
    Eigen::Matrix3Xd midpoints = points;  // last resort: the planar 1-to-4 split of level l
    for (int v = n_even; v < n_all; ++v) {
      const std::array<int, 2>& e = h.parent_edge[v];
      bounds(v) = std::min(max_move, (current.vertices.col(e[0]) - current.vertices.col(e[1])).norm());
      midpoints.col(v) = 0.5 * (current.vertices.col(e[0]) + current.vertices.col(e[1]));
    }
    const Eigen::Matrix3Xd predicted = points;
    project_along_normals(surface, normals, bounds, n_even, n_all, points, stats);
    stats.reverted += revert_folds(h.level_faces[l + 1], n_even, {predicted, midpoints}, points);
    current.vertices = std::move(points);
    current.faces = h.level_faces[l + 1];
  }
  h.mesh.vertices = current.vertices;
  return h;
}

}  // namespace deformable_gf
