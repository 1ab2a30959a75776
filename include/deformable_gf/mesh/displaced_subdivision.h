// Displaced Loop subdivision onto a given surface (thesis 3.2.6; normal meshes [GVSS00] and
// displaced subdivision surfaces [LMH00]): level by level, the odd vertices created by one
// Loop step are moved along the subdivision-surface normal onto the target surface, where
// a Bullet ray test (SurfaceRayCaster) finds it; the even vertices keep the positions they
// were given on their own level, so every level interpolates the target surface.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "deformable_gf/contact/surface_ray_caster.h"
#include "deformable_gf/mesh/loop_subdivision.h"

namespace deformable_gf {

struct ProjectionStats {
  int hits = 0;          ///< vertices moved onto the surface
  int misses = 0;        ///< vertices with no crossing within their bound (left where they were)
  double max_move = 0;   ///< largest distance moved
  int reverted = 0;      ///< hits taken back because a face would have folded (see revert_folds)
};

/// Largest turn of a face normal that displacing its vertices may cause (60 degrees).
constexpr double kMaxFaceTurn = M_PI / 3;

/// Fold guard: every face whose normal turned by more than kMaxFaceTurn between
/// fallbacks[0] (the Loop prediction) and the displaced `points`, and every face that
/// intersects another (CGAL exact test), has its displaced vertices (ids >= first_moved) moved
/// to their next fallback position (fallbacks[0], then fallbacks[1], ...), repeatedly until
/// neither happens or every such vertex is at its last fallback. Returns the number of
/// vertices no longer at their given position. Throws std::invalid_argument without fallbacks.
int revert_folds(const Eigen::Matrix3Xi& faces, int first_moved, const std::vector<Eigen::Matrix3Xd>& fallbacks,
                 Eigen::Matrix3Xd& points);

/// Moves points [first, last) of `points` to the nearest crossing of the surface along
/// +normals or -normals within bounds(i) (Bullet ray tests, in the caster's units with
/// length scale 1). Zero normals or bounds count as misses. Accumulates into `stats`.
void project_along_normals(const SurfaceRayCaster& surface, const Eigen::Matrix3Xd& normals,
                           const Eigen::VectorXd& bounds, int first, int last, Eigen::Matrix3Xd& points,
                           ProjectionStats& stats);

/// `levels` steps of displaced Loop subdivision of the closed manifold `base` onto `surface`
/// (whose caster must have length scale 1, i.e. the same units as `base`). An odd vertex is
/// moved at most min(max_move, its parent edge's length). The connectivity, vertex order and
/// hierarchy are exactly those of loop_subdivide(base, levels); only the positions differ.
/// Folds are undone by revert_folds with the Loop prediction, then the parent edge's midpoint,
/// as fallbacks. `stats` gets the counts over all odd vertices.
SubdivisionHierarchy displaced_loop_subdivide(const TriangleMesh& base, int levels, const SurfaceRayCaster& surface,
                                              double max_move, ProjectionStats& stats);

}  // namespace deformable_gf
