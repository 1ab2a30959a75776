// Node-based unilateral contact with rigid tools (thesis 5.3, D.3.2). Each surface
// vertex near a tool has a constraint direction, its outward rest normal n, and a gap
// delta along it (RigidTool::gap_along: negative when the rest position is inside the
// tool, and then the distance to leave the tool by moving along -n, never towards its
// far side). A vertex in contact is displaced to n.u = delta (frictionless: the normal
// component only, zero tangential traction; sticking: u = delta n + t, t the tangential
// displacement the vertex had when it came into contact (it sticks where it touched), or
// the normal component only for a vertex that would pull while stuck), a vertex out of
// contact must not reach the tool (n.u <= delta), and contact only pushes
// (lambda = -n.f >= 0). These are the complementarity conditions of a linear
// complementarity problem in the contact forces, whose matrix is the normal contact
// compliance (symmetric positive definite for FEM GFs, hence a P-matrix).
//
// The active set is found by principal pivoting on that LCP, with the CMA as the
// pivoting engine: each pivot adds or deletes constraints, i.e. a sequential
// capacitance update (thesis 2.3). Block pivots (every infeasible vertex at once) are
// taken while the number of infeasible vertices falls; after three passes without
// progress single least-index pivots (Murty's rule) follow, which terminate for
// P-matrices (Judice and Pires' hybrid). The solution depends continuously on the tool
// poses, so forces have no steps when vertices enter or leave contact.
#pragma once

#include <vector>

#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/contact/rigid_tool.h"
#include "deformable_gf/contact/vertex_broadphase.h"

namespace deformable_gf {

enum class ContactMode { Sticking, Frictionless };

struct ContactOptions {
  ContactMode mode = ContactMode::Frictionless;
  int max_passes = 30;                  ///< CMA solves (pivots) per call
  double penetration_tolerance = 1e-7;  ///< [m]: a gap violated by more than this is infeasible
  /// Vertices that may be constrained (e.g. those of the constraint level in force,
  /// thesis 3.6.2); empty: every free vertex with a GF column.
  std::vector<char> allowed;
  /// Bullet broadphase of the model's vertices; null: one is built for the call (keep one
  /// per model in a running loop).
  std::shared_ptr<const VertexBroadphase> broadphase;
};

struct ContactResult {
  std::vector<int> vertices;       ///< constrained vertices, in the solution's order
  std::vector<int> tool_of_vertex; ///< index into the tools, per constrained vertex
  std::vector<double> gaps;        ///< delta [m] of each constrained vertex (<= 0: inside the tool at rest)
  /// Per constrained vertex: constrained along its normal only. Every vertex when
  /// frictionless; sticking: a vertex that would pull while stuck slides instead.
  std::vector<char> sliding;
  /// Per constrained vertex: its tangential displacement t [m] (n.t = 0): where a stuck
  /// vertex is held, where a sliding one slid to (zero when frictionless). Pass it back
  /// with the vertices as the next call's warm start, so that a vertex stays where it stuck.
  std::vector<Eigen::Vector3d> stuck_tangential;
  ContactSolution solution;        ///< forces on the object, tractions, loads
  std::vector<Eigen::Vector3d> tool_force;   ///< [N] on each tool (the object's reaction), tool frame
  std::vector<Eigen::Vector3d> tool_torque;  ///< [N m] on each tool about its origin, tool frame
  int passes = 0;                  ///< CMA solves used
  int candidates = 0;              ///< vertices whose gap was tested
  /// Vertices that violate the complementarity conditions at the end (pulling, or
  /// penetrating by more than the tolerance); 0 iff converged.
  int infeasible = 0;
  bool converged = false;
  double max_depth = 0;            ///< largest -delta over the candidate vertices, in contact or not [m]
};

/// Solves contact of the model (at rest, in the object frame) with `tools` at their
/// poses, starting the pivoting from `warm_start` (last frame's vertices: temporal
/// coherence; the solver's inverse is updated, not refactored, when the set changes
/// little). Sticking: `warm_tangential` (empty, or one per warm_start vertex: the last
/// result's stuck_tangential) holds warm vertices where they stuck; a vertex that comes
/// into contact in the call sticks with the tangential displacement it has in the
/// solution that finds it penetrating (in sticking mode only the warm vertices start
/// active, so a vertex the tool reached since the last call is found so, with the last
/// frame's contact set, and sticks where it touched). Throws std::invalid_argument for an
/// empty pass budget, a wrong `allowed` or `warm_tangential` size or a broadphase of
/// another model; the solver's errors pass through.
ContactResult solve_unilateral_contact(CapacitanceSolver& solver, const std::vector<RigidTool>& tools,
                                       const ContactOptions& options, const std::vector<int>& warm_start = {},
                                       const std::vector<Eigen::Vector3d>& warm_tangential = {});

}  // namespace deformable_gf
