// FEM precompute of the reference-BVP Green's functions (thesis 2.1.5-2.1.6):
// TetGen volume mesh -> linear or quadratic tetrahedron stiffness with G = 1 -> one
// sparse Cholesky factorisation (CHOLMOD) of the free-DOF block -> one solve per free
// surface vertex and direction. GF column (j, k) is the response to the unit traction
// hat phi_j e_k (eq. 2.5, 2.16): linear tets, the lumped nodal force a_j e_k at j;
// quadratic tets, its consistent nodal forces f_a = int N_a phi_j dA (fem_loads.h).
// Rows are the hat-weighted surface displacements u_i = int phi_i u dA / a_i, the read
// that is work-conjugate to those loads, so Xi D_a^-1 = D_a^-1 F^T K^-1 F D_a^-1 is
// symmetric for either order (Maxwell-Betti); for linear tets it is the nodal value.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "deformable_gf/mesh/vertex_selection.h"
#include "deformable_gf/model/gf_model.h"
#include "deformable_gf/multires/hierarchical_basis.h"
#include "deformable_gf/precompute/column_plan.h"
#include "deformable_gf/precompute/fem_loads.h"
#include "deformable_gf/precompute/free_dof_solver.h"
#include "deformable_gf/precompute/tet_mesh.h"
#include <Eigen/Sparse>

namespace deformable_gf {

/// The nondimensional FEM problem a model is computed from (kept for verification).
struct FemSetup {
  double length_scale_m = 1;  ///< L = largest bounding-box extent of the input [m]
  TetMesh tets;               ///< nodes in units of L; first nodes = surface vertices
  Eigen::SparseMatrix<double> K;  ///< stiffness with G = 1
  Eigen::VectorXd areas;      ///< surface nodal areas (units of L^2)
  std::vector<NodalWeights> hat_loads;  ///< nodal forces of each surface vertex's unit traction hat
};

/// Tetrahedron order of the FEM discretisation.
enum class ElementOrder { Linear, Quadratic };
const char* element_order_name(ElementOrder order);  ///< "linear" / "quadratic"
/// Parses "linear" / "quadratic"; throws std::invalid_argument naming the bad value.
ElementOrder parse_element_order(const std::string& name);
/// What a FEM model's provenance details start with, before their ':' ("linear
/// tetrahedra", "quadratic tetrahedra (10-node)"): partial files and shards of another
/// discretisation are refused by it (io/model_checkpoint.h).
std::string fem_discretisation(ElementOrder order);

enum class InteriorSizing { Default, Uniform, Graded };
/// "default", "uniform", "graded"; std::invalid_argument otherwise.
InteriorSizing parse_interior_sizing(const std::string& name);

/// What InteriorSizing::Default means for a surface of `surface_vertices` vertices with
/// `free_vertices` free and a contactable subset of `contactable` vertices (0: none):
/// graded when a subset is given, the surface has at least kGradedDefaultVertices and
/// the subset is at most a quarter of the free vertices; uniform otherwise. On large
/// surfaces the graded interior keeps the contactable compliance as close to a finer
/// mesh as the uniform one at a fraction of the nodes, time and memory; on small ones
/// (the 1,026-vertex nodule) it is several times less accurate (bench_interior_sizing).
/// Uniform and Graded are returned as given.
InteriorSizing resolve_interior_sizing(InteriorSizing asked, int surface_vertices, int free_vertices, int contactable);
constexpr int kGradedDefaultVertices = 4000;

/// The uniform interior bound FemOptions::tet.max_volume = 0 stands for with linear tets:
/// the volume of a regular tetrahedron on the mean surface edge, so the volume mesh is as
/// fine inside as on the surface (in the surface's units, cubed).
double default_max_volume(const TriangleMesh& surface);
/// Quadratic tets reach a given accuracy on a much coarser interior than linear ones
/// (bench_element_order), and their column cost is set by the surface's midside nodes, not
/// the interior: their default bound is this many times default_max_volume.
constexpr double kQuadraticInteriorCoarsening = 8;
/// The default bound for `order`: default_max_volume, times kQuadraticInteriorCoarsening
/// for quadratic tets.
double default_max_volume(const TriangleMesh& surface, ElementOrder order);

struct FemOptions {
  /// Volume-mesh quality / size. max_volume is in m^3 here: 0 (default) picks
  /// default_max_volume(surface, element); negative: no size bound.
  /// TetOptions::second_order is set from `element`.
  TetOptions tet;
  /// Quadratic (10-node, TetGen -o2) by default: linear (4-node) tets lock in bending, so
  /// thin features come out too stiff at any interior density (bench_element_order).
  ElementOrder element = ElementOrder::Quadratic;
  /// Interior sizing. Graded: TetGen's sizing function (TetOptions::surface_sizes from
  /// graded_interior_sizes) fine at the contactable vertices, coarser with distance from
  /// them, in place of the uniform bound; needs a contactable subset. Default: graded for
  /// a large surface with a small contactable subset, else uniform
  /// (resolve_interior_sizing; uniform whenever tet.max_volume is set); Uniform keeps a
  /// subset's columns equal to the full model's (the same volume mesh).
  InteriorSizing interior = InteriorSizing::Default;
  GFPrecision precision = GFPrecision::Float32; ///< GF storage
  int block_columns = 96;                       ///< right-hand sides solved together (rounded to whole vertices)
  ColumnPlan columns;                           ///< subset / shard / resume / streaming (all columns in memory by default)
  bool fixed_columns = false;                   ///< also Xi_pu, Xi_uu (responses to support displacements)
  /// How K_ff^-1 reaches the loads (free_dof_solver.h): column solves, the dense inverse
  /// of the surface block's Schur complement, or products of reach-restricted forward
  /// solves; Auto picks by choose_column_method (forward falls back to solves, with a
  /// column_note, when its reads do not fit in dense_memory_limit).
  FemColumnMethod column_method = FemColumnMethod::Auto;
  double dense_memory_limit = 0;  ///< bytes for the Schur and forward methods' dense blocks; 0: default_dense_memory_limit()
  /// The held region's volume (metres), to hold every tetrahedral node inside it as well,
  /// not only the fixed surface vertices (and their midside nodes): a base clamped through
  /// its thickness. Their reactions are spread to the fixed vertices (hold_nodes_inside);
  /// recorded in the provenance details (held_interior_details). None: surface holds only.
  std::optional<RegionVolume> hold_interior;
  /// The fixed vertices (surface ids, all in the fixed set) those reactions are spread
  /// over; empty: all of them. A zone's held seam vertices are fixed too (gf_zones), but
  /// the interior of the object's support must not hang on its seam.
  std::vector<int> hold_interior_on;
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

/// The provenance details clause of FemOptions::hold_interior ("; interior nodes held in
/// <volume>"), or empty: partial files and shards with another clause are refused.
std::string held_interior_details(const std::optional<RegionVolume>& volume);

/// The warning for FemOptions::hold_interior when the volume holds `held_nodes` = 0
/// tetrahedral nodes (a region thinner than the volume mesh there): it names the region
/// and says that only its surface vertices are held. Empty when `held_nodes` > 0.
std::string held_interior_warning(const RegionVolume& volume, int held_nodes);

struct FemReport {
  int tet_nodes = 0, tets = 0, gf_columns = 0;
  int held_interior_nodes = 0;  ///< nodes held by FemOptions::hold_interior
  std::vector<std::string> warnings;  ///< for the user (held_interior_warning), in order
  int resumed_columns = 0;  ///< scalar columns skipped as already done (ColumnPlan::done)
  /// factor: CHOLMOD ordering and factorisation; solve: all GF columns after it,
  /// including dense_seconds (Schur: the dense inverse of the surface block; forward:
  /// the reads' forward solves; 0 for solves)
  double mesh_seconds = 0, assemble_seconds = 0, factor_seconds = 0, solve_seconds = 0, dense_seconds = 0;
  /// Bytes of that dense work's store (FreeDofSolver::dense_bytes; forward: in float for
  /// a float32 model), 0 for solves.
  double dense_bytes = 0;
  std::string column_method;  ///< "schur", "solves" or "forward": the method used
  std::string column_note;    ///< why Auto chose solves (empty otherwise)
  /// Forward, every point GF in one run: each block's surface rows before its first read
  /// were mirrored from earlier blocks (Maxwell-Betti) instead of computed.
  bool mirrored = false;
  std::string interior_note;  ///< what InteriorSizing::Default chose, when it graded (empty otherwise)
  int kept_dofs = 0;          ///< free DOFs the loads and reads touch (free_dof_solver.h), for any method
  int reads = 0;              ///< rows of a column (free_dof_solver.h): 3 per free and per fixed vertex
};

/// Checks the input and builds the nondimensional FemSetup (TetGen + assembly), with
/// quadratic tets if tet.second_order.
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
