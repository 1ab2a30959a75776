// One zone's response to nodal forces, in the object frame and SI units: the GFs of a
// zone are per unit nondimensional traction (column j: nodal force a_j e_k, eq. 2.5,
// 2.16), so a nodal force f [N] at vertex j is the traction R^T f / (G L^2 a_j) in the
// zone frame, and u [m] = L R Xi p. Seams balance nodal forces (Newton's third law,
// eq. 5.7, acts on forces: the two zones' nodal areas at a seam vertex differ).
#pragma once

#include <vector>

#include "deformable_gf/multizone/zone.h"

namespace deformable_gf {

/// Compliance block [m/N]: the displacements at `rows` (3|rows|) per unit nodal force at
/// `cols` (3|cols|), both vertex lists of free vertices with GF columns, object frame:
/// R (Xi_rows,cols D_a^-1 / (G L)) R^T blockwise, the zone's self-influence of eq. 5.3-5.4
/// in force form.
Eigen::MatrixXd zone_compliance(const Zone& zone, const std::vector<int>& rows, const std::vector<int>& cols);

/// Displacements [m] of every vertex of the zone (3 x n, object frame; fixed vertices
/// zero) and support forces [N] at its fixed vertices (3 x |fixed|, the force the support
/// exerts on the zone, object frame) under nodal forces `forces` [N] (object frame) at
/// `vertices` (free, with GF columns; a vertex may repeat, its forces add).
void zone_response(const Zone& zone, const std::vector<int>& vertices, const Eigen::Matrix3Xd& forces,
                   Eigen::Matrix3Xd& displacements, Eigen::Matrix3Xd& support_forces);

}  // namespace deformable_gf
