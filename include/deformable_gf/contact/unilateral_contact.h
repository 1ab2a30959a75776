// Node-based unilateral contact with rigid tools (thesis 5.3, D.3.2): surface
// vertices that penetrate a tool become displacement-constrained onto its surface
// (sticking: the whole displacement; frictionless: the normal displacement only, with
// zero tangential traction), vertices the tool would pull are released, and the
// active set is iterated to consistency within a bounded number of passes.
#pragma once

#include <vector>

#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/contact/rigid_tool.h"
#include "deformable_gf/contact/vertex_broadphase.h"

namespace deformable_gf {

enum class ContactMode { Sticking, Frictionless };

struct ContactOptions {
  ContactMode mode = ContactMode::Frictionless;
  int max_passes = 10;             ///< active-set iterations per call
  double penetration_tolerance = 1e-7;  ///< [m]: deeper than this counts as penetrating
  /// Frictionless only: constrain each vertex along the object's own rest normal instead
  /// of the tool's normal. The constraint directions then depend on the active set alone,
  /// so a moving tool with an unchanged active set needs no capacitance update.
  bool object_normals = false;
  /// Vertices that may be constrained (e.g. those of the constraint level in force,
  /// thesis 3.6.2); empty: every free vertex.
  std::vector<char> allowed;
  /// Bullet broadphase of the model's vertices; null: one is built for the call (keep one
  /// per model in a running loop).
  std::shared_ptr<const VertexBroadphase> broadphase;
};

struct ContactResult {
  std::vector<int> vertices;       ///< constrained vertices, in the solution's order
  std::vector<int> tool_of_vertex; ///< index into the tools, per constrained vertex
  ContactSolution solution;        ///< forces on the object, tractions, loads
  std::vector<Eigen::Vector3d> tool_force;   ///< [N] on each tool (the object's reaction), tool frame
  std::vector<Eigen::Vector3d> tool_torque;  ///< [N m] on each tool about its origin, tool frame
  int passes = 0;
  bool converged = false;          ///< the last pass changed nothing
};

/// Solves contact of the model (at rest, in the object frame) with `tools` at their
/// poses, starting from `warm_start` (last frame's vertices: temporal coherence; the
/// solver's inverse is updated, not refactored, when the set changes little).
/// Throws std::invalid_argument for an empty pass budget.
ContactResult solve_unilateral_contact(CapacitanceSolver& solver, const std::vector<RigidTool>& tools,
                                       const ContactOptions& options, const std::vector<int>& warm_start = {});

}  // namespace deformable_gf
