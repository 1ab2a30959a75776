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
  int hits = 0;          ///< vertices moved onto the surface (or found on it)
  int nearest = 0;       ///< of these, moved to the closest surface point: no crossing along the
                         ///< normal within kMaxRayToNearest times the closest distance
  int misses = 0;        ///< vertices with no surface within their bound (left where they were)
  double max_move = 0;   ///< largest distance moved
  int reverted = 0;      ///< hits taken back because a face would have folded (see revert_folds)
};

/// Largest turn of a face normal, from its parent face's, that displacing its vertices may
/// cause (60 degrees).
constexpr double kMaxFaceTurn = M_PI / 3;

/// A displaced face with less than this fraction of its area in the last fallback has
/// collapsed (its normal is round-off): the fold guard treats it as folded.
constexpr double kMinAreaRatio = 1e-3;

/// Two faces sharing an edge at a dihedral angle below this (10 degrees) have folded onto
/// each other (a fin), unless they already do so in the last fallback.
constexpr double kMinDihedral = M_PI / 18;

/// A crossing along the normal is taken only when at most this many times as far as the
/// closest surface point (the near sheet seen at up to 60 degrees from its normal); a farther
/// one is another sheet, e.g. the far side of a part thinner than the bound.
constexpr double kMaxRayToNearest = 2;

/// Fold guard: every face whose normal is turned by more than kMaxFaceTurn from its normal
/// in the last fallback (for a level, the planar split of the level before: its parent
/// face's normal) or that has collapsed (area below kMinAreaRatio of it there), both faces
/// of every fin (kMinDihedral) the last fallback does not have, and every face that
/// intersects another (CGAL exact test) have their displaced vertices (ids >= first_moved)
/// moved to their next fallback position (fallbacks[0], then fallbacks[1], ...), repeatedly
/// until none is left or every such vertex is at its last fallback. Returns the number of
/// vertices no longer at their given position. Throws std::invalid_argument without
/// fallbacks. What can remain are faces whose displaced vertices are all at the last
/// fallback (or that have none): with a sound last fallback (the planar split of a sound
/// level; the decimated base), only round-off-level touching of faces.
int revert_folds(const Eigen::Matrix3Xi& faces, int first_moved, const std::vector<Eigen::Matrix3Xd>& fallbacks,
                 Eigen::Matrix3Xd& points);

/// Moves points [first, last) of `points` onto the surface (in the caster's units, length
/// scale 1): to the nearest crossing along +normals or -normals (Bullet ray tests) when it is
/// within kMaxRayToNearest times the distance to the closest surface point (Bullet sphere
/// test within bounds(i)), else to that closest point; a point on the surface (within 1e-9
/// of the diagonal) stays. No surface within bounds(i), a zero normal or bound: a miss, the
/// point stays. Accumulates into `stats`.
void project_along_normals(const SurfaceRayCaster& surface, const Eigen::Matrix3Xd& normals,
                           const Eigen::VectorXd& bounds, int first, int last, Eigen::Matrix3Xd& points,
                           ProjectionStats& stats);

/// `levels` steps of displaced Loop subdivision of the closed manifold `base` onto `surface`
/// (whose caster must have length scale 1, i.e. the same units as `base`). An odd vertex is
/// moved at most min(max_move, its parent edge's length). The connectivity, vertex order and
/// hierarchy are exactly those of loop_subdivide(base, levels); only the positions differ.
/// Folds are undone by revert_folds with the Loop prediction, then the parent edge's midpoint,
/// as fallbacks: a face whose odd vertices are all at midpoints is a quarter of a level-l face,
/// so an intersection-free base gives intersection-free levels (CGAL's exact test). `stats`
/// gets the counts over all odd vertices.
SubdivisionHierarchy displaced_loop_subdivide(const TriangleMesh& base, int levels, const SurfaceRayCaster& surface,
                                              double max_move, ProjectionStats& stats);

}  // namespace deformable_gf
