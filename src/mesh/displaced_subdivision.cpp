#include "deformable_gf/mesh/displaced_subdivision.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "deformable_gf/mesh/mesh_defects.h"

namespace deformable_gf {

void project_along_normals(const SurfaceRayCaster& surface, const Eigen::Matrix3Xd& normals,
                           const Eigen::VectorXd& bounds, int first, int last, Eigen::Matrix3Xd& points,
                           ProjectionStats& stats) {
  for (int i = first; i < last; ++i) {
    const Eigen::Vector3d p = points.col(i), n = normals.col(i);
    const double b = bounds(i);
    if (!(b > 0) || n.squaredNorm() == 0) {
      ++stats.misses;
      continue;
    }
    // The nearest crossing in either direction along the normal (two Bullet ray tests).
    const std::optional<SurfaceHit> out = surface.first_hit(p, p + b * n);
    const std::optional<SurfaceHit> in = surface.first_hit(p, p - b * n);
    const SurfaceHit* hit = nullptr;
    if (out && (!in || out->fraction <= in->fraction)) hit = &*out;
    else if (in) hit = &*in;
    if (!hit) {
      // A ray that starts on the surface (e.g. a Loop point on a flat part) may not report
      // it: a point within 1e-9 of the diagonal of the surface is on it already.
      const double on = 1e-9 * surface.bounding_diagonal_m();
      if (surface.closest_point(p, on)) ++stats.hits;
      else ++stats.misses;
      continue;
    }
    stats.max_move = std::max(stats.max_move, hit->fraction * b);
    points.col(i) = hit->position_m;
    ++stats.hits;
  }
}

namespace {

Eigen::Vector3d face_normal(const Eigen::Matrix3Xd& p, const Eigen::Matrix3Xi& faces, int f) {
  return (p.col(faces(1, f)) - p.col(faces(0, f))).cross(p.col(faces(2, f)) - p.col(faces(0, f)));
}

}  // namespace

int revert_folds(const Eigen::Matrix3Xi& faces, int first_moved, const std::vector<Eigen::Matrix3Xd>& fallbacks,
                 Eigen::Matrix3Xd& points) {
  if (fallbacks.empty()) throw std::invalid_argument("revert_folds: no fallback positions");
  const double cos_limit = std::cos(kMaxFaceTurn);
  std::vector<int> stage(points.cols(), 0);  // 0: as given, k: fallbacks[k - 1]
  const int last = static_cast<int>(fallbacks.size());
  // Moves the face's displaced vertices one fallback further; false when none can move.
  auto fall_back = [&](int f) {
    bool any = false;
    for (int k = 0; k < 3; ++k) {
      const int v = faces(k, f);
      if (v < first_moved || stage[v] == last) continue;
      points.col(v) = fallbacks[stage[v]++].col(v);
      any = true;
    }
    return any;
  };
  for (bool changed = true; changed;) {
    changed = false;
    for (int f = 0; f < faces.cols(); ++f) {
      const Eigen::Vector3d a = face_normal(fallbacks[0], faces, f), b = face_normal(points, faces, f);
      if (b.dot(a) <= cos_limit * a.norm() * b.norm() && stage[faces(0, f)] + stage[faces(1, f)] + stage[faces(2, f)] == 0)
        changed |= fall_back(f);
    }
    if (changed) continue;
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
