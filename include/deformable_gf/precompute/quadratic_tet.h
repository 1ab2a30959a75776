// Quadratic (10-node) tetrahedra for isotropic linear elasticity: the stiffness, whose
// integrand B^T D B is of degree 2 on a straight-sided element and so is integrated
// exactly by the 4-point Gauss rule, and consistent nodal loads of a body force.
#pragma once

#include <Eigen/Sparse>

#include "deformable_gf/precompute/tet_mesh.h"

namespace deformable_gf {

/// Global stiffness (3N x 3N, node i has DOFs 3i..3i+2) of a quadratic TetMesh.
/// Throws std::invalid_argument for a linear mesh, std::runtime_error for a degenerate
/// tetrahedron.
Eigen::SparseMatrix<double> assemble_quadratic_stiffness(const TetMesh& mesh, double G, double nu);

/// The integral of each node's shape function over the volume, i.e. the consistent nodal
/// load of a unit body force: V/4 per corner of a linear tet; -V/20 per corner and V/5
/// per midside node of a quadratic one.
Eigen::VectorXd nodal_volume_loads(const TetMesh& mesh);

}  // namespace deformable_gf
