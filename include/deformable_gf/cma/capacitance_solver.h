// Capacitance matrix algorithm (CMA), thesis 2.2.3-2.2.6 and 4.1.1.
//
// Switching the free vertices S from traction to prescribed displacement turns the
// reference BVP into a new one whose solution follows from the precomputed GFs and
// the s x s (3s x 3s scalar) capacitance matrix C = -E^T Xi E (eq. 2.36):
//   v = v0 + (E + Xi E) C^-1 E^T v0                                (eq. 2.35)
// On S this reduces to the contact tractions p_S = C^-1 E^T v0 (eq. 4.4), and with
// only displacement constraints p_S = -C^-1 u_S (eq. 4.10), force f = a_S^T p_S
// (eq. 4.11). Displacements anywhere are the superposition u = Xi_:L p_L over all
// loaded free vertices L = S u T (eq. 2.15), computed in full or selectively (2.39).
//
// One solver is one mutable state over an immutable, shared GFModel: a haptic loop
// and a graphics loop each own their own solver.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <stdexcept>
#include <vector>

#include "deformable_gf/capacitance/inverse_cache.h"
#include "deformable_gf/capacitance/marks.h"
#include "deformable_gf/capacitance/principal_inverse.h"
#include "deformable_gf/cma/gf_columns.h"
#include "deformable_gf/model/gf_model.h"

namespace deformable_gf {

/// A prescribed displacement of the support and its precomputed response (fixed-vertex
/// columns): u_m [m] at the fixed vertices, pp the nondimensional free-vertex
/// displacements Xi_pu u / L, up the nondimensional support tractions Xi_uu u / L.
struct SupportMotion {
  Eigen::Matrix3Xd u_m;
  Eigen::VectorXd pp, up;
};

/// Result of one CMA solve, in SI units.
struct ContactSolution {
  std::vector<int> constrained;  ///< S (vertex ids), in the order given
  Eigen::Matrix3Xd tractions;    ///< p_S [Pa], column i belongs to constrained[i]
  Eigen::Matrix3Xd nodal_forces; ///< f_j = a_j p_j [N] (eq. 2.5)
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   ///< sum of f_j: force the contacts exert on the object [N]
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  ///< sum of x_j x f_j about the model origin [N m]

  // Nondimensional loads on free-vertex columns (S then T) for the deformation sum,
  // and the nondimensional body force gamma = rho g L / G in force for this solve.
  std::vector<Eigen::Index> load_columns;
  Eigen::VectorXd loads;
  Eigen::Vector3d body_force = Eigen::Vector3d::Zero();
  std::shared_ptr<const SupportMotion> support;  ///< support motion in force for this solve, or null
};

/// The one solver of every model kind: the CMA over whatever GFColumns hold the model's
/// GFs (dense here; wavelet GFs through FastSummationSolver, multires/; one per level in
/// HierarchicalSolver). make_solver (multires/solver_factory.h) picks the right one.
class CapacitanceSolver {
 public:
  /// Over the model's dense Xi_pp and Xi_up. `shear_modulus_pa` scales the unit-G GFs to
  /// the material at run time (footnote 9). Throws std::invalid_argument if it is not a
  /// positive finite number, the model is invalid, or the model holds its GFs only in
  /// wavelet form (then use make_solver or FastSummationSolver).
  CapacitanceSolver(std::shared_ptr<const GFModel> model, double shear_modulus_pa);
  /// Over given GF blocks (Xi_pp: 3|free| x 3|free|, Xi_up: 3|fixed| x 3|free|), e.g.
  /// wavelet GFs. Throws std::invalid_argument for null or wrongly sized blocks.
  CapacitanceSolver(std::shared_ptr<const GFModel> model, double shear_modulus_pa, std::unique_ptr<GFColumns> pp,
                    std::unique_ptr<GFColumns> up);
  virtual ~CapacitanceSolver() = default;

  /// Switches the vertices S to prescribed displacement (eq. 2.36, C = -Xi_SS) and keeps
  /// C^-1 explicitly. A change from the previous S updates the inverse sequentially
  /// (thesis 2.3, see PrincipalInverse) unless refactoring is predicted cheaper. For
  /// reciprocal (FEM) models the SPD matrix Xi_SS D_a^-1 is inverted by Cholesky
  /// (C^-1 = -D_a^-1 (Xi_SS D_a^-1)^-1); otherwise Xi_SS by LU. Throws
  /// std::invalid_argument naming the offending id if a vertex is out of range, fixed by
  /// the support, repeated, or has no GF column (outside a contactable subset), and SingularCapacitanceError (naming the vertices) if C is
  /// numerically singular. On throw the previous constraint set and inverse stay in force.
  void set_constraints(const std::vector<int>& S);

  /// Mixed conditions (2.1.3): as above for the whole-vertex set S, plus vertices
  /// S_normal whose displacement is prescribed only along their normal (columns of
  /// `normals`, any length > 0), with zero tangential traction: frictionless contact.
  /// The CMA then switches one scalar degree of freedom per such vertex, in its own
  /// direction; updating and caching work on these scalar constraints too (a changed
  /// normal is a new constraint).
  void set_constraints(const std::vector<int>& S, const std::vector<int>& S_normal, const Eigen::Matrix3Xd& normals);

  CapacitanceSolver(const CapacitanceSolver&) = delete;  // the inverse's lookup refers to this object
  CapacitanceSolver& operator=(const CapacitanceSolver&) = delete;

  const std::vector<int>& constrained() const { return S_; }

  /// Solves the current BVP type for prescribed displacements u_S [m] (3 x s, columns in
  /// the order of constrained()) and optional tractions [Pa] at other free vertices.
  /// Cost O(s^2 + s |T|). Throws std::invalid_argument on wrong sizes, non-finite
  /// values, or a traction vertex that is fixed, constrained or repeated.
  ContactSolution solve(const Eigen::Matrix3Xd& u_S, const std::vector<int>& traction_ids = {},
                        const Eigen::Matrix3Xd& tractions = Eigen::Matrix3Xd()) const;

  /// As above with normal displacements [m] `u_normal` for the S_normal vertices. The
  /// solution lists S then S_normal; a normal vertex's traction is lambda n.
  ContactSolution solve(const Eigen::Matrix3Xd& u_S, const Eigen::VectorXd& u_normal,
                        const std::vector<int>& traction_ids, const Eigen::Matrix3Xd& tractions) const;

  /// Capacitance inverse cache (thesis 2.3.8): `max_bytes` 0 disables it. On by default
  /// with 64 MiB and a nursery of 8 sets.
  void set_inverse_cache(size_t max_bytes, size_t nursery_entries = 8);
  const InverseCache* inverse_cache() const { return cache_.get(); }

  /// Cost model that chooses between updating, starting from a cached inverse, and
  /// refactoring (CostModel::calibrate measures one on this machine).
  void set_cost_model(const CostModel& cost) { inv_.set_cost_model(cost); }

  /// Turns gravity on (density > 0) or off (density == 0) for the following solves:
  /// the body force rho g enters v0 through the precomputed response (eq. 2.38).
  /// `gravity_mps2` is in the object frame. Throws std::invalid_argument for a negative
  /// or non-finite density or gravity, or if density > 0 and the model has no
  /// body-force response (models from gf_precompute before format version 2).
  void set_gravity(const Eigen::Vector3d& gravity_mps2, double density_kgm3);

  /// Moves the support for the following solves (a nonzero boundary value on Lambda_u^0,
  /// thesis 2.1.6): `u_fixed_m` [m] is 3 x |fixed|, column i for fixed[i]; all zero
  /// restores the reference support. It enters v0 (eq. 2.37) through the fixed-vertex
  /// columns Xi_pu and the support tractions through Xi_uu. Throws std::invalid_argument
  /// for a wrong size, non-finite values, or a model without fixed-vertex columns
  /// (gf_precompute --fixed-columns).
  void set_support_displacement(const Eigen::Matrix3Xd& u_fixed_m);

  /// Contact stiffness of the current constraint set from the explicit C^-1 (eq. 4.11,
  /// K_S = -a_S^T C^-1, generalised to mixed conditions): 3 x (3|S| + |S_normal|) [N/m],
  /// force = K [u_S stacked; u_normal]. O(s^2), no factorisation.
  Eigen::MatrixXd contact_stiffness() const;

  /// Rigid-translation stiffness of groups of constrained vertices (e.g. one group per
  /// tool; the multi-patch coupling of eq. 4.14-4.16, from the maintained C^-1 in O(s^2)):
  /// a 3g x 3g matrix whose block (t, t') is the force on the object through the
  /// constraints of group t per unit translation of every vertex of group t' [N/m]
  /// (a whole vertex moves by delta, a normal-only vertex by n.delta). `group` gives the
  /// group of each vertex of the solution's order (constrained() then the normal-only
  /// ones); -1 leaves a vertex out. Throws std::invalid_argument on a size mismatch or a
  /// group outside [-1, groups). With `lever` (3 x vertices, same order), the blocks are
  /// torque stiffnesses instead: sum over group t of lever_i x (force through i) per unit
  /// translation of group t' [N m/m].
  Eigen::MatrixXd translation_stiffness(const std::vector<int>& group, int groups,
                                        const Eigen::Matrix3Xd& lever = Eigen::Matrix3Xd()) const;

  /// Displacements [m] of every vertex (3 x n; fixed vertices are zero), O(n s).
  Eigen::Matrix3Xd displacements(const ContactSolution& sol) const;

  /// Displacements [m] of the vertices D only (selective evaluation, eq. 2.39).
  Eigen::Matrix3Xd displacements(const ContactSolution& sol, const std::vector<int>& D) const;

  /// Support tractions [Pa] at the fixed vertices (3 x |fixed|), from Xi_up.
  Eigen::Matrix3Xd support_tractions(const ContactSolution& sol) const;

  /// Reciprocal condition estimate 1 / (|M|_1 |M^-1|_1) of the inverted matrix (1 if S is
  /// empty). Computed when asked, O(s^2) (not on the update path).
  double capacitance_rcond() const;
  /// Drift residual of the explicit inverse after the last update, and update counters.
  double inverse_residual() const { return inv_.last_residual(); }
  const PrincipalInverse::Counters& inverse_counters() const { return inv_.counters(); }

  const GFModel& model() const { return *model_; }
  const std::shared_ptr<const GFModel>& model_ptr() const { return model_; }
  double shear_modulus() const { return G_; }
  /// The GF blocks this solver sums (for deformation sums outside it, e.g.
  /// IncrementalDeformation). Not thread-safe: a solver and its blocks belong to one thread.
  const GFColumns& gf_pp() const { return *pp_; }
  const GFColumns& gf_up() const { return *up_; }
  /// True when the SPD (Cholesky) path is used: a reciprocal model whose stored GFs keep
  /// their symmetry, or a GF block that imposes it (GFColumns::imposes_symmetry).
  bool symmetric_path() const { return spd_; }

  /// Definiteness softening of a GF block that imposes symmetry (a compression rendered
  /// from its symmetric part): delta >= 0, the fraction by which every constrained
  /// scalar's own compliance (the capacitance's diagonal) is raised. It starts at 0. When
  /// a contact set's capacitance is not positive definite, delta is raised to the least
  /// value that makes that set's Jacobi-scaled capacitance reach kSofteningTarget, and
  /// kept for every later set: the stored GFs are unchanged, and only sets that need it
  /// are softened. Raising refactorises and empties the inverse cache. Sets above
  /// kSofteningLimit scalars (its exact eigen-solve is too slow for a contact frame) are
  /// refused instead, as on every other path.
  double definiteness_softening() const { return softening_; }
  long softening_raises() const { return softening_raises_; }
  static constexpr double kSofteningTarget = 1e-3;
  static constexpr Eigen::Index kSofteningLimit = 1500;

 protected:
  GFColumns& gf_pp_mutable() { return *pp_; }

 private:
  void set_constraint_ids(const std::vector<Eigen::Index>& cols, const std::vector<int>& S,
                          const std::vector<int>& S_normal);
  void set_constraint_ids_once(const std::vector<Eigen::Index>& cols, const std::vector<int>& S,
                               const std::vector<int>& S_normal);
  bool raise_softening_for(const std::vector<Eigen::Index>& cols);
  void capacitance_block(const std::vector<Eigen::Index>& r, const std::vector<Eigen::Index>& c,
                         Eigen::Ref<Eigen::MatrixXd> out) const;

  std::shared_ptr<const GFModel> model_;
  double G_;
  std::unique_ptr<GFColumns> pp_, up_;  // before inv_, whose options read them
  bool spd_ = false;
  double softening_ = 0;
  long softening_raises_ = 0;
  std::vector<int> S_, S_normal_;
  std::vector<Eigen::Vector3d> normal_;  // direction of each free vertex's normal constraint id
  std::vector<Eigen::Index> S_cols_;  // constraint ids of S then S_normal (see the .cpp)
  PrincipalInverse inv_;
  std::unique_ptr<InverseCache> cache_ = std::make_unique<InverseCache>();
  std::vector<Eigen::Index> perm_;    // S_cols_[k] sits at inv_ position perm_[k]
  mutable double rcond_ = 1.0;
  mutable bool rcond_valid_ = true;
  // Workspaces of the update path, sized once: set_constraints then does no work
  // proportional to the number of vertices (a haptic loop calls it on every contact change).
  Marks marks_;                       // vertices named in this call
  mutable Marks solve_marks_;         // vertices named in solve() (one solver per thread)
  std::vector<int> pos_, npos_;
  std::vector<Eigen::Index> cols_, stale_;
  std::vector<Eigen::Vector3d> unit_;
  mutable std::vector<Eigen::Index> r3_, c3_;
  mutable Eigen::MatrixXd g_;
  Eigen::Vector3d gamma_ = Eigen::Vector3d::Zero();  // rho g L / G
  std::shared_ptr<const SupportMotion> support_;     // null: reference support
};

}  // namespace deformable_gf
