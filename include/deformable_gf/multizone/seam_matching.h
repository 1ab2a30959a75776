// Finding seams: the coincident vertices of two surfaces (thesis 5.1.1 assumes conforming
// interface discretisations, |S12| = |S21| with the j-th nodes at the same point).
#pragma once

#include <string>
#include <vector>

#include "deformable_gf/multizone/zone.h"

namespace deformable_gf {

/// Vertex pairs of two surfaces given in one frame: vertices_a[j] of `a` and vertices_b[j]
/// of `b` lie within `tolerance` of each other (ordered by the vertex of `a`).
struct VertexMatch {
  std::vector<int> vertices_a, vertices_b;
};

/// Matches the coincident vertices of `a` and `b` (distance <= tolerance, same length unit
/// as the meshes). Throws std::invalid_argument naming the problem for a tolerance that is
/// not positive and finite, a vertex within tolerance of two vertices of the other mesh
/// (ambiguous), no coincident vertex at all, or a non-conforming seam: a vertex of one mesh
/// that lies on the other's surface (within tolerance of one of its triangles) without a
/// coincident vertex there, e.g. a T-junction or a differently refined interface.
/// Messages call the meshes `name_a` and `name_b`.
VertexMatch match_coincident_vertices(const TriangleMesh& a, const TriangleMesh& b, double tolerance,
                                      const std::string& name_a = "mesh a", const std::string& name_b = "mesh b");

/// The traction seam between zones[a] and zones[b]: their coincident vertices in the
/// object frame within `tolerance_m` metres (match_coincident_vertices). A pair fixed by
/// the support in both zones is left out (both sides are held, nothing to bond); a pair
/// fixed in one zone only is refused, naming the vertices, since a traction seam's
/// vertices are free in each zone's reference BVP (5.1.2).
Seam find_seam(const std::vector<Zone>& zones, int a, int b, double tolerance_m);

/// The held seam (5.1.3) between zones[a] and zones[b]: their coincident vertices in the
/// object frame within `tolerance_m`, every one fixed in both zones' RBVPs (a pair with a
/// free vertex is refused, naming it). A rigid zone's points are matched one by one to
/// the other zone's vertices (each to exactly one). The zones' own supports must not
/// touch the seam: their coincident vertices would be taken as seam vertices.
Seam find_held_seam(const std::vector<Zone>& zones, int a, int b, double tolerance_m);

/// Surface-only seam unknowns: the pairs of a traction seam on the object's outer surface
/// (the rim of the cut: a vertex of zone_a on a face of zone_a that has a vertex off the
/// seam). The cap's interior is left unbonded, free on both sides: a seam system of the
/// rim's size instead of the cap's, at the cost of the bond inside (the error is
/// bench_multizone's). Throws std::invalid_argument for a held seam (its interior would be
/// clamped by each zone's support), a zone index out of range or a rigid zone, and a seam
/// without a rim pair.
Seam surface_only_seam(const std::vector<Zone>& zones, const Seam& seam);

}  // namespace deformable_gf
