// The multizone solve of thesis 5.1.2 for traction seams, combined with prescribed
// displacements on any zone (the CMA, 2.2.3-2.2.6).
//
// Zone k's interface response is u^k = û^k + C^k f^k (eq. 5.1-5.2 with the GF blocks of
// eq. 5.3-5.4 in force form, zone_response.h), û^k the displacement due to the zone's
// other loads (eq. 5.5). A seam pair j carries one unknown nodal force f_j: +f_j on zone b,
// -f_j on zone a (Newton's third law, eq. 5.7), and continuity u^a = u^b (eq. 5.6) gives
// its row: (C^a + C^b) f = û^a - û^b, eq. 5.8 (with several seams, the blocks of every
// zone a seam touches). A constrained vertex of zone k carries one unknown nodal force
// with the row u^k = u_prescribed, the capacitance row of eq. 2.35-2.36 / 4.10 (C = -Ξ_SS
// there; here +C^k_SS with the force on the zone as unknown). Both kinds form one system
//   [A_cc A_cs; A_sc A_ss] [f_c; f_s] = [u_c - û_c; -(û^a - û^b)],
// A = sum_k P_k^T C^k P_k, P_k placing the unknowns (with their signs) on zone k's
// vertices. The seam block A_ss depends only on the zones and their relative orientation:
// it is factored once (dense LU) when the solver is built; a constraint set costs the
// Schur complement A_cc - A_cs A_ss^-1 A_sc and its LU; a solve two LU back-substitutions.
#pragma once

#include <Eigen/LU>
#include <vector>

#include "deformable_gf/multizone/zone.h"

namespace deformable_gf {

struct MultizoneOptions {
  /// Seam vertex pairs must coincide in the object frame within this distance [m].
  double seam_tolerance_m = 1e-6;
};

/// What is given on one zone for a solve, object frame.
struct ZoneLoad {
  Eigen::Matrix3Xd prescribed;     ///< displacements [m] of the zone's constrained vertices, in their order
  std::vector<int> traction_ids;   ///< free vertices with a traction (not constrained, not on a seam)
  Eigen::Matrix3Xd tractions;      ///< [Pa], column i for traction_ids[i]; nodal force a_i p_i (eq. 2.5)
};

struct ZoneSolution {
  Eigen::Matrix3Xd displacements;   ///< [m] every vertex (fixed vertices zero)
  std::vector<int> constrained;     ///< the zone's constrained vertices
  Eigen::Matrix3Xd nodal_forces;    ///< [N] force the constraints exert on the zone at `constrained`
  std::vector<int> seam_vertices;   ///< the zone's seam vertices, seam by seam in pair order
  Eigen::Matrix3Xd seam_forces;     ///< [N] force the other zone exerts on this one at seam_vertices[i]
  Eigen::Matrix3Xd support_forces;  ///< [N] force the support exerts on the zone at its fixed vertices
};

struct MultizoneSolution {
  std::vector<ZoneSolution> zones;
  /// Per seam, column j: the nodal force zone_a exerts on zone_b at pair j [N] (zone_b
  /// exerts the opposite on zone_a).
  std::vector<Eigen::Matrix3Xd> seam_forces;
};

class MultizoneSolver {
 public:
  /// Checks the zones and seams and factors the seam system A_ss (eq. 5.8). Throws
  /// std::invalid_argument naming the zone, seam or vertex for: no zones; a null or invalid
  /// model, a model without dense GFs of every free vertex (wavelet-only, hierarchical
  /// columns or a contactable subset missing a seam vertex), a shear modulus that is not
  /// positive and finite, a pose that is not rigid; a seam with a zone index out of range
  /// or the same zone twice, lists of different or zero length, a vertex out of range,
  /// fixed by the support, repeated, or whose partner is farther than the tolerance; a pair
  /// whose two vertices are already bonded through other pairs (the same pair in two
  /// seams; where three zones meet at a vertex, its third pair around the loop: a repeated
  /// continuity row); and std::runtime_error if A_ss is numerically singular.
  MultizoneSolver(std::vector<Zone> zones, std::vector<Seam> seams, const MultizoneOptions& options = {});

  /// Constrained vertices per zone (one list per zone, may be empty): their displacement is
  /// prescribed in solve(). Forms and factors the Schur complement of the seam block.
  /// Throws std::invalid_argument for a wrong number of lists or a vertex out of range,
  /// fixed, repeated, without a GF column or on a seam, and std::runtime_error if the
  /// constrained system is numerically singular; then the previous set stays in force.
  void set_constraints(const std::vector<std::vector<int>>& constrained);

  /// Solves for the prescribed displacements and tractions, one ZoneLoad per zone (an
  /// empty vector: no tractions and no constraints). Throws std::invalid_argument on a
  /// wrong size, non-finite values, or a traction vertex that is fixed, constrained, on a
  /// seam, repeated or without a GF column.
  MultizoneSolution solve(const std::vector<ZoneLoad>& loads) const;

  const std::vector<Zone>& zones() const { return zones_; }
  const std::vector<Seam>& seams() const { return seams_; }
  const std::vector<std::vector<int>>& constrained() const { return constrained_; }
  /// Scalar seam unknowns (3 per seam pair) and the reciprocal condition estimate of A_ss.
  Eigen::Index seam_unknowns() const { return n_seam_; }
  double seam_rcond() const { return seam_rcond_; }

  /// Where an unknown acts: vertex `vertex` of its zone, with `sign` (+1 or -1).
  struct Incidence {
    int vertex;
    double sign;
    Eigen::Index unknown;
  };

 private:
  Eigen::MatrixXd assemble(const std::vector<std::vector<Incidence>>& rows,
                           const std::vector<std::vector<Incidence>>& cols, Eigen::Index nr, Eigen::Index nc) const;

  std::vector<Zone> zones_;
  std::vector<Seam> seams_;
  double min_rcond_ = 1e-13;
  std::vector<std::vector<Incidence>> seam_inc_;     // per zone: seam unknowns acting on it
  std::vector<std::vector<char>> on_seam_;           // per zone, per vertex
  Eigen::Index n_seam_ = 0;
  Eigen::PartialPivLU<Eigen::MatrixXd> seam_lu_;
  double seam_rcond_ = 1;
  // The current constraint set and its factors.
  std::vector<std::vector<int>> constrained_;
  std::vector<std::vector<Incidence>> contact_inc_;  // per zone: contact unknowns acting on it
  Eigen::Index n_contact_ = 0;
  Eigen::MatrixXd A_cs_, Y_;                          // Y = A_ss^-1 A_sc
  Eigen::PartialPivLU<Eigen::MatrixXd> schur_lu_;
};

}  // namespace deformable_gf
