// BEM precompute of the reference-BVP Green's functions (thesis 6.1, Appendices A-B):
// boundary-only elastostatics with the Kelvin fundamental solution (eq. A.8) on the
// surface mesh itself, no volume mesh.
//
// Discretisation: linear, vertex-based triangle elements (displacement and traction
// interpolated by the hat functions phi_j), collocation at the vertices, giving
// H u = G p (eq. B.4). Regular integrals by Gauss rules chosen by distance / size, the
// nearly singular ones of close, non-adjacent elements by adaptive subdivision, the weakly
// singular g_ii by a Duffy transform, the strongly singular h_ii (with the free term
// c_i) by the rigid-body identity (eq. B.6). Mixed conditions: fixed vertices have
// u = 0 and unknown traction, free vertices given traction and unknown u, so the
// system A v = z (eq. B.5) has A = [H_:free, -G_:fixed], factored once by dense LU
// (LAPACK dgetrf through OpenBLAS, multithreaded).
//
// GF column (j, k) is the response to the traction field phi_j e_k (nodal traction
// value e_k at vertex j, zero at the other vertices). Its resultant is a_j e_k with
// a_j = int phi_j (eq. 2.5), the nodal force of the FEM columns, so the CMA treats
// both backends alike. Xi_up holds the nodal support tractions p_u. The body-force
// response (eq. 2.19) uses a particular solution of Navier's equation for a constant
// body force (u_p quadratic, A.2.2), leaving a homogeneous BVP with u = -u_p on the
// support and p = -p_p on the free surface. Fixed-vertex columns (options.fixed_columns)
// solve A x = -H_:fixed e_r for every support DOF r.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "deformable_gf/model/gf_model.h"
#include "deformable_gf/multires/hierarchical_basis.h"
#include "deformable_gf/precompute/column_plan.h"
#include "deformable_gf/precompute/thin_parts.h"

namespace deformable_gf {

struct BemOptions {
  GFPrecision precision = GFPrecision::Float32;  ///< GF storage
  int block_vertices = 32;                       ///< free vertices (x3 columns) solved together
  ColumnPlan columns;                            ///< subset / shard / resume / streaming
  bool fixed_columns = false;                    ///< also Xi_pu, Xi_uu (responses to support displacements)
  /// Hierarchical GFs computed directly (3.83-3.84), as FemOptions: with a hierarchy and a
  /// level l >= 0 only the level-l columns are solved, each for the traction of its hat.
  std::shared_ptr<const HierarchicalBasis> hierarchy;
  int hierarchical_level = -1;
  std::string source;                            ///< recorded in the provenance
  std::function<void(int done, int total)> progress;  ///< scalar columns done, after every block
};

struct BemReport {
  int gf_columns = 0;       ///< scalar columns solved in this run
  int resumed_columns = 0;  ///< scalar columns skipped as already done
  double assemble_seconds = 0, factor_seconds = 0, solve_seconds = 0;
  /// Force balance of each scalar column solved in this run (in solve order): the
  /// relative imbalance |F e_k + sum_u a_u p_u| / F between the load's resultant F e_k
  /// and the support reactions (support_imbalance, model/model_health.h), and the
  /// column's vertex. Zero up to rounding for an exact solution; BEM's discretisation
  /// error shows here.
  std::vector<double> force_imbalance;
  std::vector<int> force_imbalance_vertex;
  /// Vertices closer to the opposite side of a thin part than an element size, where
  /// the collocation system is close to degenerate and the imbalance grows (thin_parts.h).
  ThinPartCheck thin_parts;
};

/// The factored BEM system of one RBVP on the unit surface: what precompute_bem uses,
/// also usable for direct solves (verification). Holds A's LU factors (3n x 3n doubles).
class BemSolver {
 public:
  /// Assembles A (eq. B.5) on `unit` (nondimensional; see unit_surface) for the sorted
  /// fixed set, and factors it. Throws std::runtime_error if A is singular.
  /// `fields` (optional, 3n x m each): boundary data whose right-hand sides
  /// z = G_:free p - H_:fixed u (eq. B.4) are accumulated in the same assembly pass —
  /// `p` nodal tractions (read at free vertices), `u` nodal displacements (read at fixed
  /// vertices). solve_fields() then solves them.
  /// unit_support: after the m given fields, one more per support DOF (3|fixed|, in
  /// fixed order) with unit displacement there and zero elsewhere: the fixed-vertex
  /// columns, accumulated without a dense 3n x 3|fixed| `u`.
  struct Fields {
    Eigen::MatrixXd p, u;
    bool unit_support = false;
  };
  BemSolver(const TriangleMesh& unit, const std::vector<int>& fixed, double poisson_ratio,
            const Fields* fields = nullptr);

  /// Solution for the construction's fields (3n x m, vertex-major as solve()).
  Eigen::MatrixXd solve_fields() const;

  /// Solves for the nodal tractions `p` (3 x n; the columns of fixed vertices are
  /// ignored, G = 1). Returns 3 x n: displacement at free vertices, support traction at
  /// fixed vertices.
  Eigen::Matrix3Xd solve(const Eigen::Matrix3Xd& p) const;

  /// GF columns of the free vertices `vertices` (3n x 3|vertices|, vertex-major rows as
  /// in solve): column 3b + k answers the traction phi_{vertices[b]} e_k.
  Eigen::MatrixXd unit_columns(const std::vector<int>& vertices) const;

  /// Columns for combined tractions: column 3b + k answers sum_(j, w) in loads[b] of
  /// w phi_j e_k (free vertices j; a hierarchical GF's hat, 3.84).
  Eigen::MatrixXd load_columns(const std::vector<std::vector<std::pair<int, double>>>& loads) const;

  double assemble_seconds() const { return assemble_seconds_; }
  double factor_seconds() const { return factor_seconds_; }

 private:
  void solve_in_place(Eigen::MatrixXd& rhs) const;
  TriangleMesh unit_;
  std::vector<char> is_fixed_;
  double nu_;
  std::vector<std::vector<int>> star_;  // faces around each vertex (support of phi_j)
  Eigen::MatrixXd lu_, field_rhs_;
  std::vector<int> ipiv_;
  double assemble_seconds_ = 0, factor_seconds_ = 0;
};

/// Computes the GF model of the RBVP "vertices `fixed` held, rest free" for a surface
/// in metres, provenance.method = "bem". Throws std::invalid_argument for the same bad
/// input as precompute_fem (empty / out-of-range fixed set, open, non-manifold or
/// inverted surface, nu outside (-1, 0.5)) and std::runtime_error if LU finds A singular.
GFModel precompute_bem(const TriangleMesh& surface_m, const std::vector<int>& fixed,
                       double poisson_ratio, const BemOptions& options = {},
                       BemReport* report = nullptr);

}  // namespace deformable_gf
