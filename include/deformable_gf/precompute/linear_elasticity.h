// Linear-tetrahedron isotropic linear elasticity: stiffness assembly, element
// stresses and direct Dirichlet/Neumann solves (CHOLMOD through Eigen).
#pragma once

#include <Eigen/Sparse>
#include <vector>

#include "deformable_gf/precompute/tet_mesh.h"

namespace deformable_gf {

/// 6x6 isotropic elasticity matrix, Voigt order (xx, yy, zz, xy, yz, zx) with
/// engineering shear strains, for shear modulus G and Poisson's ratio nu.
Eigen::Matrix<double, 6, 6> isotropic_elasticity(double G, double nu);

/// Strain-displacement matrix B (6 x 3n) from the shape-function gradients (3 x n) at a
/// point, Voigt order as isotropic_elasticity.
template <int Nodes>
void strain_matrix_from_gradients(const Eigen::Matrix<double, 3, Nodes>& grad, Eigen::Matrix<double, 6, 3 * Nodes>& B) {
  B.setZero();
  for (int a = 0; a < Nodes; ++a) {
    const double bx = grad(0, a), by = grad(1, a), bz = grad(2, a);
    B(0, 3 * a) = bx;
    B(1, 3 * a + 1) = by;
    B(2, 3 * a + 2) = bz;
    B(3, 3 * a) = by; B(3, 3 * a + 1) = bx;
    B(4, 3 * a + 1) = bz; B(4, 3 * a + 2) = by;
    B(5, 3 * a) = bz; B(5, 3 * a + 2) = bx;
  }
}

/// Strain-displacement matrix B (6x12) and volume of tetrahedron t.
void tet_strain_matrix(const TetMesh& mesh, int t, Eigen::Matrix<double, 6, 12>& B, double& volume);

/// Global stiffness K (3N x 3N, node i has DOFs 3i..3i+2), from K_e = V B^T D B.
/// Throws std::runtime_error if a tetrahedron is degenerate.
Eigen::SparseMatrix<double> assemble_stiffness(const TetMesh& mesh, double G, double nu);

/// Stress (Voigt) of every tetrahedron for nodal displacements u (3 x N).
Eigen::Matrix<double, 6, Eigen::Dynamic> tet_stresses(const TetMesh& mesh, double G, double nu,
                                                      const Eigen::Matrix3Xd& u);

/// Solves K u = f with u prescribed on the nodes `dirichlet` (values: 3 x |dirichlet|)
/// and nodal forces f (3 x N) on all other nodes, by a fresh sparse Cholesky
/// factorisation. Returns u (3 x N); if `reactions` is given, it receives the nodal
/// forces (K u)_i at the Dirichlet nodes (3 x |dirichlet|).
Eigen::Matrix3Xd solve_dirichlet(const Eigen::SparseMatrix<double>& K, const std::vector<int>& dirichlet,
                                 const Eigen::Matrix3Xd& values, const Eigen::Matrix3Xd& forces,
                                 Eigen::Matrix3Xd* reactions = nullptr);

/// Splits the 3N DOFs into those of `dirichlet` nodes and the rest. `dof_to_free`
/// maps a DOF to its index among free DOFs, or -1.
void partition_dofs(int num_nodes, const std::vector<int>& dirichlet, std::vector<int>& free_dofs,
                    std::vector<int>& fixed_dofs, std::vector<int>& dof_to_free);

}  // namespace deformable_gf
