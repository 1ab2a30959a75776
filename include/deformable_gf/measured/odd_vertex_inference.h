// Green's function interpolation (thesis 6.2.3): the GF columns of an odd vertex k that
// was not pressed, from the two even vertices (k1, k2) of its parent edge. Far from k
// the response varies smoothly and is interpolated linearly, Xi_ik = (Xi_ik1 + Xi_ik2) / 2.
// The local responses (i = k and its one-ring) sit on the cusp of the displacement field
// under the load, where that is biased; there each parent's response is shifted so
// that its load point moves from k_p to k before averaging: Xi_ik takes parent p's
// response at the point x_kp + (x_i - x_k) (closest rest-surface point, barycentric
// interpolation of the column), its 3x3 block turned by the rotation taking the normal
// at k_p to the normal at k. So Xi_kk comes from (Xi_k1k1, Xi_k2k2), not (Xi_kk1, Xi_kk2).
// Responses are averaged per unit nodal force (divided by the parent's nodal area,
// multiplied by k's), since a GF column is the response to a unit traction, i.e. the
// nodal force a_j e (eq. 2.5).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "deformable_gf/mesh/loop_subdivision.h"

namespace deformable_gf {

enum class OddInference {
  Shifted,  ///< thesis 6.2.3: local responses shifted to the odd vertex before averaging
  Linear,   ///< plain linear interpolation of the parents' columns (every row)
};

/// The vertices infer_odd_columns will infer: every v with has_column[v] == 0,
/// free[v] != 0, level > 0 and both parents with columns or inferable themselves
/// (coarse levels first, so an inferred vertex can be a parent), in that order.
std::vector<int> inferable_vertices(const SubdivisionHierarchy& h, const std::vector<char>& free,
                                    const std::vector<char>& has_column);

/// Infers the columns of the inferable_vertices. `xi` is 3n x 3c over all vertices of
/// h.mesh: column block slot[j] holds vertex j's three columns (the response to a unit
/// traction at j; rows of support vertices zero), with a block for every vertex with a
/// column and every inferable one. `areas` are the nodal areas. Sets has_column of the
/// inferred vertices and returns them in the order inferred.
std::vector<int> infer_odd_columns(const SubdivisionHierarchy& h, const Eigen::VectorXd& areas,
                                   const std::vector<char>& free, OddInference mode, const std::vector<int>& slot,
                                   Eigen::MatrixXd& xi, std::vector<char>& has_column);

}  // namespace deformable_gf
