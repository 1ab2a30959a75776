// Surface loads and supports of a FEM problem, for linear and quadratic tetrahedra
// alike: the consistent nodal forces of tractions linear over each surface triangle,
// and the nodes a held set of surface vertices holds.
#pragma once

#include <functional>
#include <utility>
#include <vector>

#include "deformable_gf/mesh/triangle_mesh.h"
#include "deformable_gf/precompute/tet_mesh.h"

namespace deformable_gf {

/// (node, weight) pairs.
using NodalWeights = std::vector<std::pair<int, double>>;

/// Per surface vertex j of `surface` (TetMesh's first nodes): the nodal forces of the
/// unit traction hat phi_j (1 at j, 0 at the other vertices, linear on each triangle).
/// Linear tets: the lumped force a_j at j alone (a_j = vertex_areas, thesis eq. 2.5).
/// Quadratic tets: the consistent forces f_a = int N_a phi_j dA over the 6-node triangles
/// (per triangle of area A: A/30 at j, -A/60 at its other corners, 2A/15 at the midside
/// nodes of j's edges, A/15 at the opposite one). Both sum to a_j.
/// Throws std::invalid_argument if a face edge has no midside node.
std::vector<NodalWeights> hat_traction_loads(const TetMesh& mesh, const TriangleMesh& surface);

/// Consistent nodal forces (3 x N) of the traction given at the vertices of `surface`
/// (3 x n, linear over each face) on the faces `faces`: exact for both element orders
/// (linear tets: int N_a p dA with the 3-node triangle).
Eigen::Matrix3Xd face_traction_loads(const TetMesh& mesh, const TriangleMesh& surface, const std::vector<int>& faces,
                                     const Eigen::Matrix3Xd& traction);

/// The nodes held by holding the surface vertices `fixed`: the vertices, then (quadratic
/// tets) the midside node of every tetrahedron edge whose two ends are held, so that
/// the support is the same set as with linear tets. spread[k] lists (index into `fixed`,
/// weight) of nodes[k]: (k, 1) for a vertex, both ends with 1/2 for a midside node. A
/// unit displacement of fixed vertex i moves node k by its weight (the hat, interpolated),
/// and spreading nodal reactions by the same weights keeps their resultant and moment.
struct SupportNodes {
  std::vector<int> nodes;
  std::vector<NodalWeights> spread;
};
SupportNodes support_nodes(const TetMesh& mesh, const std::vector<int>& fixed);

/// Adds to `s` every node that is not a surface vertex, not held yet, and `inside` (given
/// its position): the interior nodes of a held volume (quadratic tets: with the midside
/// nodes there). Each is spread over the fixed vertices nearest to it (the 8 nearest, more
/// until they span a volume) with the least-norm affine weights: sum w = 1 and
/// sum w x_i = x, so a reaction's resultant is kept exactly and its moment too (where no
/// volume can be spanned, as for a flat fixed set, x is replaced by its projection onto
/// their plane: the resultant is still kept). Moving the fixed vertices affinely (a rigid
/// support motion) moves the node with them. Returns the number of nodes added.
int hold_nodes_inside(const TetMesh& mesh, const std::vector<int>& fixed,
                      const std::function<bool(const Eigen::Vector3d&)>& inside, SupportNodes& s);

}  // namespace deformable_gf
