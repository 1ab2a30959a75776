// The local buffer model a haptic loop renders between contact solves (thesis 4.1):
// after each unilateral-contact solve, the force on every tool is linearised about the
// tools' current positions with the rigid-translation stiffness of their contact
// patches (eq. 4.14-4.16 from the maintained C^-1),
//   f_t(p) = f_t0 - sum_t' K_tt' (p_t' - p_t'0),
// and rendered at haptic rate in O(tools^2) with no allocation. Torque about the tool's
// current origin likewise, with torque-stiffness blocks; lever arms are from the rest
// contact points (linear theory, like the solve). A tool whose force would
// turn adhesive is released (unilateral), and each block is clamped to k_max (eq. 4.35).
#pragma once

#include <Eigen/Core>
#include <array>

#include "deformable_gf/contact/unilateral_contact.h"

namespace deformable_gf {

constexpr int kMaxHapticTools = 8;

struct HapticToolState {
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();     ///< tool origin at the solve [m], object frame
  Eigen::Vector3d f0 = Eigen::Vector3d::Zero();     ///< force on the tool at the solve [N], object frame
  Eigen::Vector3d tau0 = Eigen::Vector3d::Zero();   ///< torque on the tool about p0 [N m], object frame
  bool in_contact = false;
};

/// Plain data (copyable into a seqlock): the state of every tool and the coupling blocks.
struct HapticBuffer {
  int num_tools = 0;
  std::array<HapticToolState, kMaxHapticTools> tool{};
  /// K[t * kMaxHapticTools + t']: force on the OBJECT through tool t per unit translation of tool t' [N/m]
  std::array<Eigen::Matrix3d, kMaxHapticTools * kMaxHapticTools> K{};
  /// KT[t * kMaxHapticTools + t']: torque on the OBJECT through tool t about p_t0 per unit translation of tool t' [N]
  std::array<Eigen::Matrix3d, kMaxHapticTools * kMaxHapticTools> KT{};
  uint64_t solve_id = 0;  ///< increments with every rebuild
};

/// Builds the buffer from the solver's current constraint set and its solution
/// `contact`: `tool_of_vertex` gives the tool of each constrained vertex (-1: none) and
/// `tool_origins` the tools' origins [m, object frame] at the solve (the linearisation
/// point). k_max > 0 clamps each block's spectral norm (eq. 4.35); k_max = 0 leaves
/// them. Throws std::invalid_argument for more than kMaxHapticTools tools, a size
/// mismatch, a tool index out of range, or a negative/non-finite k_max.
HapticBuffer make_haptic_buffer(const CapacitanceSolver& solver, const ContactSolution& contact,
                                const std::vector<int>& tool_of_vertex,
                                const std::vector<Eigen::Vector3d>& tool_origins, double k_max = 0);

/// The same for a unilateral-contact result whose tools are `tools`.
HapticBuffer make_haptic_buffer(const CapacitanceSolver& solver, const ContactResult& contact,
                                const std::vector<RigidTool>& tools, double k_max = 0);

/// Force and torque on each tool (object frame, torque about the tool's current origin)
/// at tool origins `p` (num_tools entries). No allocation; realtime-safe.
void render_haptic_buffer(const HapticBuffer& buffer, const Eigen::Vector3d* p, Eigen::Vector3d* force,
                          Eigen::Vector3d* torque);

}  // namespace deformable_gf
