// Cutting one closed surface along planes or vertex-group boundaries into closed zone
// surfaces (thesis 5.1.1: zones with conforming interfaces). The two zones on either side
// of a cut share one triangulation of the cross-section (the cap, with interior points), each with its own
// orientation, so that every seam vertex of one zone coincides exactly with one of the
// other's: the seam bonds the whole interface, not only its boundary ring.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "deformable_gf/mesh/triangle_mesh.h"
#include "deformable_gf/multizone/zone.h"

namespace deformable_gf {

/// The plane n . (x - point) = 0; the side n . (x - point) > 0 is its positive side.
struct CutPlane {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
};

struct PlaneCutOptions {
  /// Target edge length of the cap triangles [mesh units]; 0: the mean edge length of the
  /// input surface.
  double cap_spacing = 0;
  /// Vertices closer to a plane than this fraction of the mean edge length are moved onto
  /// it, so that the cut makes no sliver triangles (not those of a face lying wholly that
  /// close: it would end up in the plane).
  double snap_fraction = 0.05;
};

struct ZoneCut {
  /// The input surface with the cut's boundary-ring vertices added: the input's vertices
  /// first, with their ids (those snapped onto a plane moved there), then the new ones;
  /// faces split along the rings. A closed surface of the input's shape, with no caps.
  TriangleMesh surface;
  /// The closed zone surfaces: surface faces of one side of the cuts plus the caps.
  std::vector<TriangleMesh> zones;
  /// Per zone, per zone vertex: its id in `surface`, or -1 for a cap's interior vertex.
  /// Zone vertices are ordered by their id in `surface`, cap interior vertices last.
  std::vector<std::vector<int>> surface_vertex;
  /// One seam per pair of zones that share a cap: every cap vertex (ring and interior),
  /// zone_a < zone_b, pairs ordered by zone_a's vertex; kind Traction.
  std::vector<Seam> seams;
};

/// Cuts the closed surface `mesh` along `planes`. Zones are the connected pieces of the
/// surface between the cuts; a plane may cut the solid into several pieces (each
/// cross-section loop bonds its own two zones) and several planes may cut it, as long as
/// their cross-sections do not meet inside the solid. Throws std::invalid_argument naming
/// the plane and the problem for: a mesh that is not closed and manifold
/// (check_closed_manifold), a plane with a zero or non-finite normal, a plane that does
/// not cut the mesh (misses it, or only touches it), a face lying in a plane, a surface
/// touching a plane at a vertex of its cut (more than two cut edges there), two planes
/// whose cuts meet, and a zone surface that does not come out closed and manifold.
ZoneCut cut_by_planes(const TriangleMesh& mesh, const std::vector<CutPlane>& planes,
                      const PlaneCutOptions& options = {});

/// Cuts the closed surface `mesh` along `planes` and along the boundaries of vertex
/// `groups` (disjoint sets of the mesh's vertex ids; vertices in no group are "the rest").
/// Each boundary between two labels (a group and the rest, or two groups) is cut at the
/// midpoints of the edges joining them; its cap is meshed on the boundary's best-fit plane
/// and lifted off it (harmonic heights), so a boundary that is a graph over that plane
/// needs no planarity. The zones are the connected pieces, as with planes. Throws
/// std::invalid_argument as cut_by_planes, and naming the group for: an empty group, a
/// group holding every vertex, a vertex out of range or in two groups, boundaries of
/// three labels that meet at a face, a boundary that crosses itself seen along its mean
/// normal, and a lifted cap that passes through the surface.
ZoneCut cut_zones(const TriangleMesh& mesh, const std::vector<CutPlane>& planes,
                  const std::vector<std::vector<int>>& groups, const PlaneCutOptions& options = {});

}  // namespace deformable_gf
