// The Green's-function model of one reference boundary-value problem (RBVP,
// thesis 2.2.1): immutable after loading and shared by every solver state.
//
// Units (thesis 2.2.5, footnote 9): everything inside is nondimensional. Lengths
// are in units of `length_scale_m` metres, tractions in units of the shear
// modulus G (the GFs are computed with G = 1). Physical quantities follow as
//   x [m] = L x^,   p [Pa] = G p^,   a [m^2] = L^2 a^,   f [N] = G L^2 f^.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "deformable_gf/mesh/triangle_mesh.h"
#include "deformable_gf/model/gf_matrix.h"

namespace deformable_gf {

struct WaveletGF;  // multires/wavelet_gf.h

/// Where a model came from (written to and read from the model file).
struct Provenance {
  std::string method;        ///< "fem"
  std::string mesh_hash;     ///< SHA-256 of the nondimensional mesh and the RBVP partition
  std::string tool_version;  ///< deformable_gf version that wrote the model
  std::string created_utc;   ///< ISO 8601
  std::string source;        ///< input mesh file or built-in name
  std::string details;       ///< free text, e.g. the tetrahedral mesh size
  int format_version = 0;    ///< layout version of the file it was read from (0: not read)
};

/// How the GF columns of a vertex of a measured model were obtained (thesis 6.2).
enum class MeasuredColumnOrigin {
  Probed = 0,         ///< pressed in three independent directions: all three columns estimated
  ProbedPartial = 1,  ///< pressed in fewer directions: only the response to those (the rest zero)
  Inferred = 2,       ///< odd vertex not pressed: inferred from its parent edge (6.2.3)
};

struct GFModel;
/// Derives GFModel's vertex indices (free_index, fixed_index, column_mask) from its
/// partition (fixed, free, columns), checking nothing else: for pipelines that fill the GF
/// blocks through those indices (precompute, file readers). Ids outside the mesh are
/// skipped; build_model's validation names them.
void derive_indices(GFModel& draft);

struct GFModel {
  TriangleMesh mesh;         ///< rest surface, nondimensional
  double length_scale_m = 1; ///< L: metres per model length unit
  double poisson_ratio = 0;  ///< nu, fixed at precompute time

  std::vector<int> fixed;    ///< Lambda_u^0: vertices held by the support (sorted)
  std::vector<int> free;     ///< Lambda_p^0: free (traction) vertices (sorted)
  /// vertex id -> position in `free`, or -1 (derived: derive_indices, build_model)
  const std::vector<int>& free_index() const { return free_index_; }
  /// vertex id -> position in `fixed`, or -1 (derived)
  const std::vector<int>& fixed_index() const { return fixed_index_; }
  Eigen::VectorXd areas;     ///< nodal areas a_j (eq. 2.5), nondimensional
  /// Subdivision level at which each vertex appears (Loop hierarchy, thesis 3.1): the
  /// constraint levels of the node's set_constraint_level. Empty: a single level.
  std::vector<int> vertex_level;

  /// Free vertices whose GF columns were computed (sorted; thesis 2.1.6: only the nodes
  /// that may carry nonzero or changing boundary values). Empty: every free vertex. The
  /// other free vertices' columns of Xi_pp / Xi_up are absent from the file and from
  /// memory (GFMatrix::with_columns: they read as zero); asking the CMA to constrain or
  /// load such a vertex is an error.
  std::vector<int> columns;
  /// vertex id -> has a GF column (derived)
  const std::vector<char>& column_mask() const { return column_mask_; }
  /// Hierarchical GF columns (thesis 3.5, 3.88-3.89; multires/hierarchical_gf.h): per
  /// vertex, the constraint level l of its column, which is then the hierarchical GF
  /// Xi_[l,k] (the response to the traction field phi[l,k], a hat of level l) instead of
  /// the point GF; -1: no column. `areas` of such a vertex is the hierarchical area
  /// sum_j a_j phi[l,k](x_j), so that f = a p still gives its nodal force. Empty: every
  /// column is a finest-level (point) GF.
  std::vector<int> column_level;

  /// Xi_pp: 3|free| x 3|free|. Block (i, j) = displacement at free[i] due to a unit
  /// traction at free[j] (nodal force a_j e_k), eq. 2.16.
  GFMatrix xi_pp;
  /// Xi_up: 3|fixed| x 3|free|. Block (i, j) = support traction at fixed[i] due to a
  /// unit traction at free[j]; the reaction half of the same GF columns.
  GFMatrix xi_up;

  /// Body-force responses (thesis eq. 2.19, 2.38: the precomputed A0^-1 B for gravity),
  /// one column per direction of a unit nondimensional body force gamma = rho g L / G.
  /// gravity_pp: 3|free| x 3 free-vertex displacements; gravity_up: 3|fixed| x 3
  /// support tractions. Empty when the model has no body-force response.
  Eigen::MatrixXd gravity_pp, gravity_up;
  bool has_gravity() const { return gravity_pp.cols() == 3; }

  /// Fixed-vertex columns (moving supports): xi_pu, 3|free| x 3|fixed|, column (i, k) =
  /// free-vertex displacements when fixed[i] is displaced by e_k (the other fixed
  /// vertices held, zero traction elsewhere); xi_uu, 3|fixed| x 3|fixed|, the support
  /// tractions of the same solve. Empty unless precomputed (gf_precompute --fixed-columns).
  GFMatrix xi_pu, xi_uu;
  bool has_fixed_columns() const { return xi_pu.cols() > 0; }

  /// Wavelet GFs (thesis 3.2; model files with gf_columns "wavelet", gf_compress): when set, Xi_pp and
  /// Xi_up hold their decompressed values W^-1 ~Xi and FastSummationSolver sums them in
  /// the wavelet domain. Null for dense models. A wavelet-only model (attach_wavelet_gf,
  /// load_model without decompression) has empty Xi_pp / Xi_up: only solvers over its
  /// wavelet GFs read it (make_solver).
  std::shared_ptr<const WaveletGF> wavelet;

  /// Measured models (thesis 6.2; method "measured", measured/measured_model.h): per
  /// stored GF column (3 per column vertex, x y z, in column_positions() order) the
  /// standard uncertainty of its estimated entries (RMS over the rows estimated from
  /// observations, model units; -1: unknown, no redundant press), and per column vertex
  /// its MeasuredColumnOrigin (as int).
  /// Both empty for computed models; both set for measured ones.
  Eigen::VectorXd column_uncertainty;
  std::vector<int> column_origin;
  bool measured() const { return !column_origin.empty(); }

  Provenance provenance;

  int num_vertices() const { return mesh.num_vertices(); }
  /// True when Xi_pp D_a^-1 is symmetric positive definite (Maxwell-Betti: FEM GFs,
  /// where Xi_ij = (K^-1)_ij a_j); false for BEM or measured GFs.
  /// Thresholded wavelet GFs are not reciprocal, nor are hierarchical columns
  /// (column_level): Xi_[l,k] rows are point values.
  bool reciprocal() const { return reciprocal_gf && !wavelet && column_level.empty(); }
  /// Set by the precompute that made the GFs: true when they satisfy Maxwell-Betti
  /// reciprocity exactly (FEM), false for BEM and measured GFs. Model files store it
  /// (format 7, root attribute reciprocal_gf; older files: true for method "fem").
  bool reciprocal_gf = false;
  /// Set at load by the health check (model_health.h, IndefinitePolicy::Symmetrize) on a
  /// wavelet-only model whose compressed compliance is indefinite; not stored in files.
  /// Its solvers then solve with the symmetric part of Xi_pp D_a^-1 (make_solver), on the
  /// Cholesky path, whose pivots certify each contact set's capacitance positive
  /// definite; a set that is not is softened (CapacitanceSolver::definiteness_softening).
  bool render_symmetric_part = false;
  bool is_free(int v) const {
    return v >= 0 && v < static_cast<int>(free_index_.size()) && free_index_[v] >= 0;  // underived: none
  }
  bool has_column(int v) const { return is_free(v) && column_mask_[v]; }
  /// Positions in `free` (ascending) of the vertices with a GF column: every position,
  /// or a contactable subset's.
  std::vector<int> column_positions() const;

  /// Consistency of sizes, partition, the derived indices (free_index, fixed_index,
  /// column_mask against fixed, free and columns), areas and finiteness; empty string if
  /// valid, otherwise the first problem found. Every solver refuses a model that fails it.
  std::string validate() const;

 private:
  // Derived from fixed/free/columns only by derive_indices: a model edited after that
  // fails validate(), which every solver runs.
  std::vector<int> free_index_, fixed_index_;
  std::vector<char> column_mask_;
  friend void derive_indices(GFModel& draft);
};

/// The one way to finish a model: derives the indices, validates every field
/// (GFModel::validate) and throws std::invalid_argument("invalid GF model: <problem>")
/// if anything is wrong. load_model and the hierarchical-column and measured-model
/// builders return through it; a precompute's streamed result is finished by its loading.
GFModel build_model(GFModel draft);
/// build_model, shared and immutable: the model every solver state holds.
std::shared_ptr<const GFModel> share_model(GFModel draft);

/// SHA-256 (hex) over mesh vertices, faces and the fixed set: identifies the geometry
/// and support a model was computed for.
std::string mesh_hash(const TriangleMesh& mesh, const std::vector<int>& fixed);

/// The version string of this build of deformable_gf.
const char* tool_version();

}  // namespace deformable_gf
