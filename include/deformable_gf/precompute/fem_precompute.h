// FEM precompute of the reference-BVP Green's functions (thesis 2.1.5-2.1.6):
// TetGen volume mesh -> linear-tetrahedron stiffness with G = 1 -> one sparse
// Cholesky factorisation (CHOLMOD) of the free-DOF block -> one solve per free
// surface vertex and direction. GF column (j, k) is the response to the nodal
// force a_j e_k, i.e. to a unit traction at vertex j (eq. 2.5, 2.16).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "deformable_gf/model/gf_model.h"
#include "deformable_gf/multires/hierarchical_basis.h"
#include <memory>
#include "deformable_gf/precompute/column_plan.h"
#include "deformable_gf/precompute/tet_mesh.h"
#include <Eigen/Sparse>

namespace deformable_gf {

/// The nondimensional FEM problem a model is computed from (kept for verification).
struct FemSetup {
  double length_scale_m = 1;  ///< L = largest bounding-box extent of the input [m]
  TetMesh tets;               ///< nodes in units of L; first nodes = surface vertices
  Eigen::SparseMatrix<double> K;  ///< stiffness with G = 1
  Eigen::VectorXd areas;      ///< surface nodal areas (units of L^2)
};

struct FemOptions {
  /// Volume-mesh quality / size. max_volume is in m^3 here: 0 (default) picks a regular
  /// tetrahedron on the mean surface edge length; negative: no size bound.
  TetOptions tet;
  GFPrecision precision = GFPrecision::Float32; ///< GF storage
  int block_columns = 96;                       ///< right-hand sides solved together (rounded to whole vertices)
  ColumnPlan columns;                           ///< subset / shard / resume / streaming (all columns in memory by default)
  bool fixed_columns = false;                   ///< also Xi_pu, Xi_uu (responses to support displacements)
  std::string source;                           ///< recorded in the provenance
  std::function<void(int done, int total)> progress;  ///< called after every block
  /// Hierarchical GFs computed directly (thesis 3.83-3.84, 6.1.3): with a hierarchy of the
  /// surface and a level l >= 0, only the level-l hierarchical columns are solved, each for
  /// the nodal forces a_j phi[l,k](x_j) e_d of its hat's support; the model then has
  /// column_level = l (multires/hierarchical_gf.h). A contactable subset keeps the level-l
  /// vertices inside it. -1: point GFs.
  std::shared_ptr<const HierarchicalBasis> hierarchy;
  int hierarchical_level = -1;
};

struct FemReport {
  int tet_nodes = 0, tets = 0, gf_columns = 0;
  int resumed_columns = 0;  ///< scalar columns skipped as already done (ColumnPlan::done)
  double mesh_seconds = 0, assemble_seconds = 0, factor_seconds = 0, solve_seconds = 0;
};

/// Checks the input and builds the nondimensional FemSetup (TetGen + assembly).
/// Throws std::invalid_argument naming the problem for an open/non-manifold mesh,
/// a Poisson's ratio outside (-1, 0.5), or (when `fixed` is given) a support that does
/// not hold every body (check_support_holds), before any meshing.
FemSetup prepare_fem(const TriangleMesh& surface_m, double poisson_ratio, const TetOptions& tet,
                     FemReport* report = nullptr, const std::vector<int>* fixed = nullptr);

/// Computes the GF model of the RBVP "vertices `fixed` held, rest free" for a surface
/// given in metres. Throws std::invalid_argument for an empty fixed region (thesis
/// 2.1.3: at least one displacement constraint), ids out of range, all vertices fixed,
/// or any problem prepare_fem reports. If `setup_out` is given it receives the FEM
/// problem used (for direct-solve verification).
GFModel precompute_fem(const TriangleMesh& surface_m, const std::vector<int>& fixed,
                       double poisson_ratio, const FemOptions& options = {},
                       FemReport* report = nullptr, FemSetup* setup_out = nullptr);

}  // namespace deformable_gf
