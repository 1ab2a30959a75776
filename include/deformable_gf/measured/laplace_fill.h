// Scattered displacement data reconstruction (thesis 6.2.2): the entries of a measured
// GF column at vertices never observed are filled by solving Laplace's equation over
// the unobserved vertices, with the observed ones (and the support, zero displacement)
// as Dirichlet data.
//
// The Laplacian is the uniform graph Laplacian of the mesh edges (every neighbour
// weight 1). Its weights are non-negative, so the fill obeys the discrete maximum
// principle (no value beyond the surrounding data), which cotangent weights lose on
// obtuse triangles; on the semi-regular meshes of gf_remesh the two differ little.
#pragma once

#include <Eigen/Core>
#include <Eigen/Sparse>
#include <vector>

#include "deformable_gf/mesh/triangle_mesh.h"

namespace deformable_gf {

/// The uniform graph Laplacian L = D - A of the mesh's edges (n x n, symmetric).
Eigen::SparseMatrix<double> uniform_laplacian(const TriangleMesh& mesh);

/// Fills the rows of `values` (n x c: one row per vertex, any number of columns) whose
/// `known` flag is 0 with the harmonic interpolant of the known rows: L_UU x_U = -L_UK x_K
/// (Eigen's sparse LDL^T). Returns the number of unknown vertices in components of the
/// mesh with no known vertex: those are set to zero.
int laplace_fill(const Eigen::SparseMatrix<double>& laplacian, const std::vector<char>& known,
                 Eigen::Ref<Eigen::MatrixXd> values);

}  // namespace deformable_gf
