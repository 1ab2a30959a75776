// Model health: can a haptic loop render forces from this GF model without gaining
// energy? Three measurements on the compliance block of a contactable set S:
//
//   M = Xi_SS D_a^-1  (3s x 3s; column j divided by the nodal area of its vertex),
//
// the displacement per unit nodal force f = a p (eq. 2.5). It is the matrix whose
// principal submatrices CapacitanceSolver inverts for reciprocal models, and its
// symmetric part decides the work f^T u = f^T M f a contact does on the object.
//  (a) reciprocity (Maxwell-Betti): ||M - M^T||_F / ||M||_F, zero for an exact FEM
//      model up to the rounding of the stored GFs;
//  (b) the extreme eigenvalues of (M + M^T) / 2: a negative one means a load pattern of
//      negative compliance, rendered as energy gain (and a set S whose capacitance the
//      SPD path refuses). A principal submatrix's eigenvalues interlace the whole set's
//      (Cauchy), so a negative eigenvalue of any subset proves the set indefinite;
//  (c) force balance of the GF columns: a unit traction phi_j e_k has resultant a_j e_k,
//      and the support tractions of its column must carry it:
//        | a_j e_k + sum_{u fixed} a_u Xi_up(u, (j, k)) | / a_j   (per column)
//      exact for FEM (nodal reactions), discretisation error for BEM.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "deformable_gf/model/gf_model.h"

namespace deformable_gf {

struct HealthOptions {
  /// Contactable set (vertex ids, each a free vertex with a GF column). Empty: every
  /// vertex with a GF column (all free vertices, or the model's contactable subset).
  std::vector<int> vertices;
  /// Scalar size 3s up to which the whole block M is formed: reciprocity is then exact
  /// and the symmetric part gets a Cholesky certificate (LAPACK dpotrf). Above it (and
  /// its 8 (3s)^2 bytes), reciprocity is measured on `sample_rows` random rows.
  Eigen::Index exact_limit = 6000;
  /// Scalar size up to which every eigenvalue of the symmetric part is computed (LAPACK
  /// dsyevr, O((3s)^3)). Above it: the eigenvalues of the principal submatrix of a random
  /// subset of about this size (its smallest eigenvalue bounds the set's from above).
  Eigen::Index eigen_limit = 3000;
  Eigen::Index sample_rows = 300;  ///< scalar rows for sampled reciprocity
  unsigned seed = 1;               ///< of the random samples (reproducible reports)
  bool force_balance = true;       ///< measure (c)
  double asymmetry_warning = 1e-3; ///< relative asymmetry above this: a warning
  double imbalance_warning = 1e-2; ///< largest column imbalance above this: a warning
  /// Smallest eigenvalue below this fraction of the largest (but positive): a warning,
  /// ill-conditioned beyond what the GF storage resolves. 0: 16 unit roundoffs of the
  /// storage precision.
  double condition_warning = 0;
  /// Where the measurements read Xi_pp and Xi_up (scalar rows, columns, into a matrix of
  /// that size); unset: the model's dense blocks. A wavelet-only model has none: measure
  /// it through its solver's blocks (CapacitanceSolver::gf_pp() / gf_up(), gather_into).
  using Gather = std::function<void(const std::vector<Eigen::Index>&, const std::vector<Eigen::Index>&,
                                    Eigen::Ref<Eigen::MatrixXd>)>;
  Gather gather_pp, gather_up;
};

enum class HealthVerdict { Healthy, Warnings, Indefinite };

/// "healthy", "warnings", "indefinite".
const char* verdict_name(HealthVerdict v);

struct ModelHealth {
  int vertices = 0;           ///< |S|
  Eigen::Index size = 0;      ///< 3|S|, the scalar size of M
  // (a)
  /// GFModel::reciprocal(): the model declares M symmetric (its precompute's reciprocal_gf,
  /// point columns), so the capacitance takes the Cholesky path and reads one triangle.
  bool declared_reciprocal = false;
  double asymmetry = 0;             ///< ||M - M^T||_F / ||M||_F, over asymmetry_rows rows of M
  Eigen::Index asymmetry_rows = 0;  ///< == size: exact
  // (b)
  double eig_min = 0, eig_max = 0;  ///< extreme eigenvalues of the symmetric part ...
  Eigen::Index eig_size = 0;        ///< ... of the principal submatrix of this size (== size: the whole set)
  int negative_eigenvalues = 0;     ///< of that matrix
  enum class Certificate { NotAttempted, PositiveDefinite, NotPositiveDefinite };
  Certificate cholesky = Certificate::NotAttempted;  ///< Cholesky of the whole symmetric part
  // (c)
  bool has_force_balance = false;
  std::string force_balance_missing;  ///< why not measured
  int balance_columns = 0;            ///< scalar columns measured
  double imbalance_median = 0, imbalance_max = 0;
  int imbalance_worst_vertex = -1;    ///< vertex of the worst column
  HealthVerdict verdict = HealthVerdict::Healthy;
  std::vector<std::string> findings;  ///< one sentence per warning or indefiniteness, in order found
};

/// Measures (a)-(c) for `model`. Throws std::invalid_argument naming the vertex if the
/// set has a vertex that is not free or has no GF column, or repeats one, or is empty.
ModelHealth model_health(const GFModel& model, const HealthOptions& options = {});

/// Relative force imbalance of every GF column of the vertices `vertices` (empty: every
/// vertex with a column), in the order of (vertex, axis): eq. (c) above. Needs Xi_up.
std::vector<double> column_force_imbalance(const GFModel& model, const std::vector<int>& vertices = {},
                                           const HealthOptions::Gather& gather_up = {});

/// Relative imbalance of one column: |r e_axis + sum_u a_u up(3u..3u+2)| / r for a load of
/// resultant r e_axis and the column's support tractions `up` (3|fixed|, fixed order).
double support_imbalance(const GFModel& model, double resultant, int axis,
                         const Eigen::Ref<const Eigen::VectorXd>& up);

/// Median and largest of column_force_imbalance (both 0 for no columns).
struct ImbalanceSummary {
  double median = 0, max = 0;
  int worst = -1;  ///< position of the largest in the input
};
ImbalanceSummary summarize_imbalance(const std::vector<double>& imbalance);

/// Multi-line human-readable report (gf_info, the node's log), each line "key  value".
std::string health_report(const ModelHealth& h);

/// What the node does with a model whose compliance is indefinite (~indefinite_model).
enum class IndefinitePolicy { Refuse, Symmetrize };
/// "refuse" or "symmetrize" (also "symmetrise"); std::invalid_argument ("must be ...") otherwise.
IndefinitePolicy parse_indefinite_policy(const std::string& name);

/// The compliance block M = Xi_SS D_a^-1 of the set S (vertex ids; empty: every vertex
/// with a GF column), dense, 3|S| square, from the model's dense Xi_pp. Throws as
/// model_health does for a bad set.
Eigen::MatrixXd compliance_block(const GFModel& model, const std::vector<int>& vertices = {});

/// Ascending eigenvalues of the symmetric part of `a` (LAPACK dsyevr).
Eigen::VectorXd symmetric_part_eigenvalues(Eigen::MatrixXd a);

/// Whether the dense Cholesky factorisation (LAPACK dpotrf) of the symmetric `a` succeeds,
/// i.e. `a` is positive definite: the certificate model_health gives a whole set. Reads
/// the lower triangle and overwrites it with the factor (the strict upper one is kept).
bool cholesky_certifies(Eigen::MatrixXd& a);

/// What symmetrise_compliance did.
struct SymmetrisedCompliance {
  Eigen::Index size = 0;   ///< 3|S|
  int raised = 0;          ///< eigenvalues raised to lambda_plus
  double lambda_plus = 0;  ///< the smallest positive eigenvalue (above condition_warning lambda_max)
};

/// The nearest reciprocal, positive definite compliance on the contactable set S
/// (options.vertices): replaces the block Xi_SS of model.xi_pp by M~ D_a, where M~ is
/// the symmetric part of M = Xi_SS D_a^-1 with every eigenvalue below the smallest
/// positive one lambda_+ raised to it; the other rows of Xi_pp (displacements away
/// from S), Xi_up and the body-force response are kept. Throws std::runtime_error for a
/// wavelet model, a set above eigen_limit scalars or one without a positive eigenvalue.
SymmetrisedCompliance symmetrise_compliance(GFModel& model, const HealthOptions& options = {});

/// What check_model_health_for_rendering found and did.
struct RenderingCheck {
  HealthVerdict verdict = HealthVerdict::Healthy;  ///< before any symmetrising
  bool symmetrised = false;
  std::string report;  ///< health_report, plus what was symmetrised
};

/// Checks a model before forces are rendered from it (the node's load). Healthy or with
/// warnings: the model is unchanged. Indefinite and Refuse: throws std::runtime_error
/// with the report. Indefinite and Symmetrize: a dense model gets symmetrise_compliance,
/// which needs the whole set within eigen_limit (otherwise it throws as Refuse does); a
/// wavelet-only model is marked GFModel::render_symmetric_part (its solvers symmetrise
/// each gathered entry and certify every contact set by Cholesky). A wavelet model that
/// also holds its decompressed Xi throws: its two copies would disagree.
RenderingCheck check_model_health_for_rendering(GFModel& model, IndefinitePolicy policy,
                                                const HealthOptions& options = {});

}  // namespace deformable_gf
