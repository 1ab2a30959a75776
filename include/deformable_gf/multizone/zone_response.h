// One zone's response to nodal forces, in the object frame and SI units: the GFs of a
// zone are per unit nondimensional traction (column j: nodal force a_j e_k, eq. 2.5,
// 2.16), so a nodal force f [N] at vertex j is the traction R^T f / (G L^2 a_j) in the
// zone frame, and u [m] = L R Xi p. Seams balance nodal forces (Newton's third law,
// eq. 5.7, acts on forces: the two zones' nodal areas at a seam vertex differ).
// Held seams (5.1.3) use the fixed-vertex columns: Xi_pu (free displacement per unit
// support displacement, u [m] = R Xi_pu R^T d [m]) and Xi_uu (support traction per unit
// nondimensional support displacement: force [N] = G L a_i R Xi_uu R^T d [m]).
#pragma once

#include <vector>

#include "deformable_gf/multizone/zone.h"

namespace deformable_gf {

/// Compliance block [m/N]: the displacements at `rows` (3|rows|) per unit nodal force at
/// `cols` (3|cols|), both vertex lists of free vertices with GF columns, object frame:
/// R (Xi_rows,cols D_a^-1 / (G L)) R^T blockwise, the zone's self-influence of eq. 5.3-5.4
/// in force form.
Eigen::MatrixXd zone_compliance(const Zone& zone, const std::vector<int>& rows, const std::vector<int>& cols);

/// Where a zone input acts: a nodal force at a free vertex, or a displacement of a fixed
/// vertex (a held seam's support displacement).
struct ZoneInput {
  int vertex;
  bool displacement;
};

/// The zone's response block, object frame: rows and cols are inputs; a force input's row
/// is its vertex's displacement, a displacement input's row the support force [N] there.
/// Blocks (force, force) C [m/N] as zone_compliance, (force, displacement) Xi_pu [m/m],
/// (displacement, force) the support force per nodal force [N/N] (Xi_up a_i / a_j),
/// (displacement, displacement) the support stiffness [N/m] (G L a_i Xi_uu). Rows of
/// force inputs are multiplied by `sigma` and columns of displacement inputs divided by
/// it, so that every block is dimensionless for sigma ~ the zone's nodal stiffness.
Eigen::MatrixXd zone_block(const Zone& zone, const std::vector<ZoneInput>& rows, const std::vector<ZoneInput>& cols,
                           double sigma);

/// Displacements [m] of every vertex of the zone (3 x n, object frame; fixed vertices
/// zero, or their support displacement) and support forces [N] at its fixed vertices
/// (3 x |fixed|, the force the support exerts on the zone, object frame) under nodal
/// forces `forces` [N] (object frame) at `vertices` (free, with GF columns; a vertex may
/// repeat, its forces add) and, if given, the support displacements [m] of every fixed
/// vertex (3 x |fixed|, object frame; needs the fixed-vertex columns).
void zone_response(const Zone& zone, const std::vector<int>& vertices, const Eigen::Matrix3Xd& forces,
                   Eigen::Matrix3Xd& displacements, Eigen::Matrix3Xd& support_forces,
                   const Eigen::Matrix3Xd* support_displacements = nullptr);

}  // namespace deformable_gf
