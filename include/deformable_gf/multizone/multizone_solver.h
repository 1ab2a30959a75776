// The multizone solve of thesis 5.1: traction seams (5.1.2), held seams of elastic
// kinematic chains (5.1.3) and rigid zones (5.1.5), combined with prescribed displacements
// on any zone (the CMA, 2.2.3-2.2.6).
//
// Zone k's interface response is u^k = û^k + C^k f^k (eq. 5.1-5.2 with the GF blocks of
// eq. 5.3-5.4 in force form, zone_response.h), û^k the displacement due to the zone's
// other loads (eq. 5.5). A traction seam pair j carries one unknown nodal force f_j: +f_j
// on zone b, -f_j on zone a (Newton's third law, eq. 5.7), and continuity u^a = u^b (eq.
// 5.6) gives its row: (C^a + C^b) f = û^a - û^b, eq. 5.8. A held seam pair (its vertices
// fixed in both zones' RBVPs) carries one unknown displacement d_j: zone a's seam vertex
// moves by d_j, zone b's by d_j - g_j (continuity of positions, eq. 5.13/5.15, g_j the gap
// the zones' poses open at the pair), and its row is Newton's third law on the two
// zones' support forces, F^a + F^b = 0 (eq. 5.14/5.16), each F = F̂ + K d + E f from the
// fixed-vertex columns (eq. 5.11-5.12). A constrained vertex of zone k carries one unknown
// nodal force with the row u^k = u_prescribed, the capacitance row of eq. 2.35-2.36 / 4.10.
// All form one system A x = r, A = sum_k P_k^T M^k P_k, P_k placing the unknowns (with
// their signs) on zone k's vertices and M^k the zone's response block (zone_block). For a
// chain of held seams A_ss is the block tridiagonal system of eq. 5.17-5.22.
//
// Each zone's blocks are taken in the frame of the root zone of its seam-connected group
// (R_root^T R_k in place of R_k: the frame transformations F of eq. 5.9-5.10), so A
// depends only on relative zone orientations: set_zone_poses refactors only when one
// changes. A_ss is factored (block-tridiagonal LU for a chain, dense LU otherwise) when
// the solver is built and when relative orientations change; a constraint set costs the Schur complement A_cc - A_cs A_ss^-1
// A_sc and its LU; a solve two LU back-substitutions.
//
// A zone's fixed vertices that are on no held seam are its own support, held by the body
// the zone rides on: zero displacement in the zone's frame, moving with its pose. A rigid
// zone has no unknowns: its seam points move with its pose, and are prescribed support
// displacements of the elastic zones bonded to it.
#pragma once

#include <Eigen/LU>
#include <vector>

#include "deformable_gf/multizone/seam_factor.h"
#include "deformable_gf/multizone/zone.h"

namespace deformable_gf {

struct MultizoneOptions {
  /// Seam vertex pairs must coincide in the object frame within this distance [m].
  double seam_tolerance_m = 1e-6;
};

/// What is given on one zone for a solve, object frame (a rigid zone: nothing).
struct ZoneLoad {
  Eigen::Matrix3Xd prescribed;     ///< displacements [m] of the zone's constrained vertices, in their order
  std::vector<int> traction_ids;   ///< free vertices with a traction (not constrained, not on a seam)
  Eigen::Matrix3Xd tractions;      ///< [Pa], column i for traction_ids[i]; nodal force a_i p_i (eq. 2.5)
};

struct ZoneSolution {
  /// [m] every vertex, from its rest position in the zone's current pose (own support
  /// zero, held seam vertices their seam displacement; a rigid zone: zero).
  Eigen::Matrix3Xd displacements;
  std::vector<int> constrained;     ///< the zone's constrained vertices
  Eigen::Matrix3Xd nodal_forces;    ///< [N] force the constraints exert on the zone at `constrained`
  std::vector<int> seam_vertices;   ///< the zone's seam vertices, seam by seam in pair order
  Eigen::Matrix3Xd seam_forces;     ///< [N] force the other zone exerts on this one at seam_vertices[i]
  /// [N] force the support exerts on the zone at its fixed vertices (model order; zero at
  /// held seam vertices, whose force is in seam_forces; empty for a rigid zone)
  Eigen::Matrix3Xd support_forces;
  /// [N], [N m] resultant of seam_forces and its moment about the zone's origin (its pose's
  /// translation), at the seam vertices' posed rest positions: for a rigid zone, the
  /// wrench its elastic neighbours exert on it (what a joint or wrist sensor would read).
  Eigen::Vector3d seam_force = Eigen::Vector3d::Zero(), seam_torque = Eigen::Vector3d::Zero();
};

struct MultizoneSolution {
  std::vector<ZoneSolution> zones;
  /// Per seam, column j: the nodal force zone_a exerts on zone_b at pair j [N] (zone_b
  /// exerts the opposite on zone_a).
  std::vector<Eigen::Matrix3Xd> seam_forces;
};

class MultizoneSolver {
 public:
  /// Checks the zones and seams and factors the seam system A_ss (eq. 5.8, 5.17-5.22). The
  /// poses given are the reference configuration, where every seam closes. Throws
  /// std::invalid_argument naming the zone, seam or vertex for: no zones, or only rigid ones; a null or invalid
  /// model (unless rigid), a model without dense GFs of every free vertex (wavelet-only,
  /// hierarchical columns or a contactable subset missing a seam vertex), a shear modulus
  /// that is not positive and finite, a pose that is not rigid, a rigid zone with a model
  /// or non-finite points; a seam with a zone index out of range or the same zone twice,
  /// lists of different or zero length, a vertex out of range, repeated, or whose partner
  /// is farther than the tolerance; a traction seam vertex fixed by the support, a pair
  /// already bonded through other pairs (the same pair in two seams; where three zones
  /// meet at a vertex, its third pair around the loop: a repeated continuity row), a
  /// traction seam on a rigid zone; a held seam between two rigid zones, on a zone without
  /// fixed-vertex columns, with a vertex free in its zone's RBVP or already on another
  /// held seam; and std::runtime_error if A_ss is numerically singular (e.g. a group of
  /// zones bonded by held seams with no support of their own).
  MultizoneSolver(std::vector<Zone> zones, std::vector<Seam> seams, const MultizoneOptions& options = {});

  /// Constrained vertices per zone (one list per zone, may be empty): their displacement is
  /// prescribed in solve(). Forms and factors the Schur complement of the seam block.
  /// Throws std::invalid_argument for a wrong number of lists, a list for a rigid zone, or
  /// a vertex out of range, fixed, repeated, without a GF column or on a seam, and std::runtime_error if the
  /// constrained system is numerically singular; then the previous set stays in force.
  void set_constraints(const std::vector<std::vector<int>>& constrained);

  /// Solves for the prescribed displacements and tractions, one ZoneLoad per zone (an
  /// empty vector: no tractions and no constraints). Throws std::invalid_argument on a
  /// wrong size, a load on a rigid zone, non-finite values, or a traction vertex that is fixed (a held seam's
  /// too), constrained, repeated or without a GF column. A traction at a traction seam vertex acts on its zone's
  /// side of the seam; the pair's seam force takes it up as it would on the other side.
  MultizoneSolution solve(const std::vector<ZoneLoad>& loads) const;

  /// Where responses() reads: the displacement [m] of zone `zone`'s vertex (a free vertex
  /// through its GFs, a fixed one its own motion: a held seam's displacement, else zero), or
  /// with `force` the force [N] its support (or a rigid neighbour, or the other side of a
  /// held seam) exerts on the zone at that fixed vertex. Object frame.
  struct ResponsePoint {
    int zone, vertex;
    bool force = false;
  };
  /// The linear response to many loads at once, with the current constraints ignored and
  /// without the poses' gaps: column c is the response at `at` (3 rows each) to the nodal
  /// force `forces.col(c)` [N, object frame] alone at zone `load_zone[c]`'s vertex
  /// `load_vertex[c]`, all seams bonded (eq. 5.8, 5.17-5.22). One seam solve for all loads
  /// and dense products: the GF columns of a bonded object at the cost of a few matrix
  /// multiplications. Throws std::invalid_argument for sizes that do not match, a load on a
  /// rigid zone or at a vertex a traction could not act on, a point out of range, a rigid
  /// zone's point, or a force asked at a free vertex.
  Eigen::MatrixXd responses(const std::vector<int>& load_zone, const std::vector<int>& load_vertex,
                            const Eigen::Matrix3Xd& forces, const std::vector<ResponsePoint>& at) const;

  /// Moves the zones (one pose per zone, object frame; rigid zones are driven this way).
  /// Refactors the seam system and the constraint set's Schur complement only when the
  /// orientation of a zone relative to the root of its seam-connected group changes (by
  /// more than 1e-12); otherwise only the gaps and frames of the next solve change.
  /// Returns whether it refactored. Throws std::invalid_argument for a wrong count or a
  /// pose that is not rigid, std::runtime_error if the new system is singular; then the
  /// previous poses stay in force.
  bool set_zone_poses(const std::vector<Eigen::Isometry3d>& poses);
  /// Refactorisations set_zone_poses has done (the construction's factorisation not counted).
  int refactorisations() const { return refactorisations_; }

  const std::vector<Zone>& zones() const { return zones_; }
  const std::vector<Seam>& seams() const { return seams_; }
  const std::vector<std::vector<int>>& constrained() const { return constrained_; }
  /// Scalar seam unknowns (3 per seam pair between elastic zones) and the reciprocal
  /// condition estimate of A_ss.
  Eigen::Index seam_unknowns() const { return n_seam_; }
  double seam_rcond() const { return seam_rcond_; }
  /// True when the seams form a chain (each coupled only to its neighbours in seam order)
  /// and A_ss is factored block-tridiagonally (SeamFactor).
  bool seam_chain() const { return chain_; }

  /// Where an unknown acts: vertex `vertex` of its zone, with `sign` (+1 or -1); a force
  /// at a free vertex, or (displacement) the motion of a fixed vertex.
  struct Incidence {
    int vertex;
    double sign;
    Eigen::Index unknown;
    bool displacement = false;
  };
  /// A known support displacement of an elastic zone's held seam vertex: `gap_sign` times
  /// the gap of pair `pair` of seam `seam` (side b of a held seam: -g; next to a rigid
  /// zone: the rigid motion).
  struct KnownMotion {
    int vertex, seam, pair;
    double gap_sign;
  };

 private:
  Eigen::MatrixXd assemble(const std::vector<std::vector<Incidence>>& rows,
                           const std::vector<std::vector<Incidence>>& cols, Eigen::Index nr, Eigen::Index nc) const;
  void check_seam(int s, std::vector<int>& bonded_parent, const std::vector<int>& node_id,
                  const MultizoneOptions& options);
  void set_frames();                         // asm_zones_ from zones_ and root_
  void factor_seams(SeamFactor& lu, double& rcond) const;
  MultizoneSolution respond(const std::vector<ZoneLoad>& loads, const std::vector<Eigen::Matrix3Xd>& ext,
                            const Eigen::VectorXd& f_c, const Eigen::VectorXd& x_s) const;
  Eigen::Vector3d gap(int seam, int pair) const;  // object frame, relative to the reference
  Eigen::Matrix3d to_root(int k) const;      // object frame -> zone k's assembly frame

  std::vector<Zone> zones_;
  std::vector<Seam> seams_;
  std::vector<Eigen::Isometry3d> reference_;  // the poses at construction: every seam closed
  std::vector<Zone> asm_zones_;               // poses R_root^T R_k: the assembly frame
  std::vector<int> root_;                     // per zone: root of its seam-connected group (-1: rigid)
  double sigma_ = 1;                          // [N/m] displacement-unknown scale (zone_block)
  double min_rcond_ = 1e-13;
  std::vector<std::vector<Incidence>> seam_inc_;     // per zone: seam unknowns acting on it
  std::vector<std::vector<KnownMotion>> known_;      // per zone: known seam motions
  std::vector<std::vector<char>> on_seam_;           // per zone, per vertex
  std::vector<Eigen::Index> seam_unknown_;           // per seam: first unknown (-1: on a rigid zone)
  Eigen::Index n_seam_ = 0;
  std::vector<Eigen::Index> seam_blocks_;           // scalar unknowns per seam with unknowns
  bool chain_ = false;
  SeamFactor seam_lu_;
  double seam_rcond_ = 1;
  int refactorisations_ = 0;
  // The current constraint set and its factors.
  std::vector<std::vector<int>> constrained_;
  std::vector<std::vector<Incidence>> contact_inc_;  // per zone: contact unknowns acting on it
  Eigen::Index n_contact_ = 0;
  Eigen::MatrixXd A_cs_, Y_;                          // Y = A_ss^-1 A_sc
  Eigen::PartialPivLU<Eigen::MatrixXd> schur_lu_;
};

}  // namespace deformable_gf
