// A multizone object (thesis 5.1) as one GF model of its outer surface, so that every
// consumer of a GF model (the CMA and its updating, unilateral contact with tools, the
// haptic buffer, the Simulation and the node) runs on it unchanged.
//
// The union's vertices are the zones' vertices with every seam pair merged (continuity,
// eq. 5.6 / 5.13, makes them one point); the faces the zones share at a seam (each zone's
// cap of the cut) are inside the union and left out, and seam vertices on no remaining
// face with them. Column j of the union's GFs is the multizone solution (the condensed
// seam system, eq. 5.8, 5.17-5.22) for the nodal force a_j e_k at union vertex j, a_j the
// union's own nodal area (eq. 2.5), read at every union vertex: the GF of eq. 2.16 of the
// bonded object, per unit traction in units of a reference shear modulus. Loads may act
// at traction seam vertices (a force at a merged pair may be put on either zone: the
// seam force takes up the difference). Vertices of held seams between elastic zones have
// no column (their load would enter the support-force balance, eq. 5.14): the union is a
// contactable subset without them.
//
// The union is taken at the solver's current zone poses: its rest surface is every
// zone's surface at its pose plus the displacement the poses' gaps cause (an elastic
// chain with a turned joint, 5.1.3), so contact is measured from that configuration and
// the union's GFs hold its relative orientations. A change of a relative orientation
// needs a new union (MultizoneSolver::set_zone_poses says when).
#pragma once

#include <memory>
#include <utility>
#include <vector>

#include "deformable_gf/multizone/multizone_solver.h"

namespace deformable_gf {

struct UnionModel {
  std::shared_ptr<const GFModel> model;  ///< object frame; length scale of the first elastic zone
  /// [Pa]: the union's GFs are nondimensional with this G; solve it with this shear modulus
  double shear_modulus_pa = 0;
  /// Per union vertex, the zone vertices it stands for, (zone, vertex), lowest zone first
  std::vector<std::vector<std::pair<int, int>>> sources;
  /// Per zone, per zone vertex: its union vertex, or -1 (inside the union); empty for a rigid zone
  std::vector<std::vector<int>> union_vertex;
  /// [m] displacement of every union vertex in the configuration the union is taken at,
  /// from the zones' reference poses (zero at the reference; included in the rest surface)
  Eigen::Matrix3Xd base_displacement;
};

/// The union of the solver's zones at their current poses, with GFs in units of
/// `shear_modulus_pa` (the zones keep their own moduli: this only fixes the unit).
/// All columns from one MultizoneSolver::responses call. The solver's constraint
/// set is not used (a copy without constraints solves). Throws std::invalid_argument for
/// a shear modulus that is not positive and finite, and for zones whose union has no
/// vertex with a column.
UnionModel build_union_model(const MultizoneSolver& solver, double shear_modulus_pa);

/// The multizone loads of union nodal forces: force [N, object frame] `forces.col(i)` at
/// union vertex `vertices[i]`, put as a traction on its first source zone's vertex. Throws
/// std::invalid_argument for a vertex out of range or without a column, or a size mismatch.
std::vector<ZoneLoad> union_loads(const UnionModel& u, const MultizoneSolver& solver, const std::vector<int>& vertices,
                                  const Eigen::Matrix3Xd& forces);

}  // namespace deformable_gf
