// Checks and bookkeeping shared by the CMA solvers (dense and fast-summation): the vertex
// ids they are asked to constrain or load, the body-force parameter, the contact forces.
#pragma once

#include <string>
#include <vector>

#include "deformable_gf/capacitance/marks.h"
#include "deformable_gf/capacitance/principal_inverse.h"
#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/model/gf_model.h"

namespace deformable_gf {

/// Positions in `free` of `ids`, into `pos` (cleared first). Throws std::invalid_argument
/// naming the vertex (and `what`, e.g. "constrained") if one is out of range, fixed,
/// without a GF column, or already marked in `used` (one mark per vertex, set here).
void free_positions(const GFModel& m, const std::vector<int>& ids, const char* what, Marks& used,
                    std::vector<int>& pos);
std::vector<int> free_positions(const GFModel& m, const std::vector<int>& ids, const char* what, Marks& used);

/// `e` with the first 20 of the constrained vertex ids appended to its message, and the
/// vertices whose addition made the capacitance singular (`added`, if known).
SingularCapacitanceError with_vertices(const SingularCapacitanceError& e, const std::vector<int>& ids,
                                       const std::vector<int>& added = {});

/// The vertex of each constraint id (3f + k: axis k of free vertex f; 3|free| + f: the
/// normal of free vertex f), each vertex once.
std::vector<int> vertices_of(const GFModel& m, const std::vector<Eigen::Index>& constraint_ids);

/// The scalar GF columns of the traction vertices `ids` with `tractions` (3 x |ids|, Pa):
/// refuses a count mismatch, non-finite tractions, a vertex already marked in `used` (the
/// caller marks its displacement-constrained ones) and everything free_positions refuses.
std::vector<Eigen::Index> traction_columns(const GFModel& m, const std::vector<int>& ids,
                                           const Eigen::Matrix3Xd& tractions, Marks& used);

/// The nondimensional body force gamma = rho L / G g (eq. 2.19) after checking the
/// density, the acceleration and that the model has a body-force response.
Eigen::Vector3d body_force_parameter(const GFModel& m, double shear_modulus_pa, const Eigen::Vector3d& gravity_mps2,
                                     double density_kgm3);

/// Fills sol.nodal_forces (f_j = a_j L^2 p_j, eq. 2.5), sol.force (eq. 4.11) and sol.torque
/// about the model origin from sol.tractions at sol.constrained.
void add_contact_forces(const GFModel& m, ContactSolution& sol);

}  // namespace deformable_gf
