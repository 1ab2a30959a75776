// One simulation of a GF model with its tools, ROS-free: tool poses (or prescribed
// displacements) in; unilateral contact through the CMA with capacitance updating
// (thesis 5.3, 2.3) at the constraint level in force, with graceful degradation (3.6.2);
// wrenches, contact state, the haptic buffer model (4.1), the support wrench and the
// deformation (incremental 2.20-2.21 or selective 2.39) out.
//
// Threads: set_tool_pose / refresh_tool / check_pose may be called from one other thread
// (a pose source) while step() runs; everything else from one thread.
// A refused input or a failed solve throws std::invalid_argument (or the solver's
// error) and leaves the last good state in force.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "deformable_gf/cma/incremental_deformation.h"
#include "deformable_gf/contact/haptic_buffer.h"
#include "deformable_gf/contact/point_probe.h"
#include "deformable_gf/haptics/surface_stiffness.h"
#include "deformable_gf/multires/hierarchical_solver.h"
#include "deformable_gf/realtime/loop_stats.h"
#include "deformable_gf/simulation/simulation_config.h"

namespace deformable_gf {

/// What one contact step produced.
struct StepResult {
  bool solved = false;  ///< false: nothing changed since the last step, nothing computed
  int level = 0;        ///< constraint level in force
  std::vector<Eigen::Vector3d> tool_force, tool_torque;                ///< on each tool [N, N m], tool frame, about its origin
  std::vector<Eigen::Vector3d> tool_force_object, tool_torque_object;  ///< the same in the object frame
  std::vector<Eigen::Vector3d> tool_origins;  ///< [m] object frame: the buffer model's linearisation point
  std::vector<std::string> warnings;          ///< degradation, unconverged active set, tools gone stale
  double seconds = 0;                         ///< wall time of the contact solve
};

/// A force [N] and a torque [N m].
struct Wrench {
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
};

/// What a force/torque sensor under the support reads: the force the object exerts on
/// it and its torque about the model origin.
using SupportWrench = Wrench;

/// Result of a prescribed-displacement frame: everything a per-frame report of the
/// capacitance solve carries.
struct PrescribedResult {
  unsigned model_generation = 0;         ///< of the model solved on
  int level = 0;
  bool refactored = false;               ///< the constraint set changed
  double predicted_update_seconds = 0;   ///< cost model (2.3.7) at the level in force
  double factor_seconds = 0, force_seconds = 0;
  int constrained_vertices = 0;          ///< kept on the level in force
  double capacitance_rcond = 0;          ///< reciprocal condition estimate of C after the frame
  Wrench wrench;                         ///< total contact force on the object, torque about the model origin
};

/// The stiffness at the surface point closest to a query (4.33, 4.35).
struct StiffnessQuery {
  Eigen::Vector3d surface_point = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Matrix3d stiffness = Eigen::Matrix3d::Zero(), haptic_stiffness = Eigen::Matrix3d::Zero();  ///< [N/m]
  double support_weight = 0;  ///< barycentric weight of fixed vertices (0: fully elastic)
};

/// The last contact solve as a remote device driver needs it to render at its own rate
/// from the local buffer model (4.1): per tool its wrench and linearisation point, per
/// constrained vertex its tool and nodal force, and the stiffnesses of eq. 4.11 and
/// 4.14-4.16. Object frame, SI units.
struct ContactReport {
  int level = 0;
  bool frictionless = true, converged = true;
  int passes = 0;
  std::vector<std::string> tool_names;
  std::vector<Eigen::Vector3d> tool_origins, tool_force, tool_torque;  ///< wrench on each tool, about its origin
  std::vector<int> vertex_ids, vertex_tool;  ///< constrained vertices (solution order) and each one's tool
  Eigen::Matrix3Xd vertex_forces;            ///< nodal force at each [N]
  Eigen::MatrixXd contact_stiffness;         ///< K_S = -a_S^T C^-1 (eq. 4.11): 3 x columns [N/m]; empty out of contact
  Eigen::MatrixXd tool_stiffness;            ///< tools' translation stiffness, 3T x 3T [N/m] (4.14-4.16); empty without tools
};

struct SimulationCounters {
  long solves = 0, solves_skipped_unchanged = 0, refactor_skipped = 0, deformations = 0;
  long rejected = 0, budget_exceeded = 0, contact_solves = 0, unconverged = 0, refused_poses = 0;
  long deformations_skipped = 0;  ///< deformations the caller did not need (count_skipped_deformation)
  double last_solve_seconds = 0, last_update_seconds = 0, last_deformation_seconds = 0;
};

/// Named values for a diagnostics display, and the problems among them (none: ok).
struct Diagnostics {
  std::vector<std::pair<std::string, std::string>> values;
  std::vector<std::string> problems;
};

class Simulation {
 public:
  /// Throws std::invalid_argument for an invalid configuration (SimulationConfig::validate).
  explicit Simulation(SimulationConfig config);
  ~Simulation();

  /// Loads a model file (or takes `model`) and makes it the one in force, at its finest
  /// constraint level, at rest. On throw the previous model and state stay. Returns a
  /// warning ("" if none), e.g. when the subdivision hierarchy cannot be recovered.
  std::string load_model(const std::string& path);
  std::string load_model(std::shared_ptr<const GFModel> model, const std::string& path = "");
  bool has_model() const { return model_ != nullptr; }
  const GFModel& model() const;
  std::shared_ptr<const GFModel> model_ptr() const { return model_; }
  const std::string& model_path() const { return model_path_; }
  unsigned generation() const { return generation_; }  ///< increments with every load
  const SimulationConfig& config() const { return config_; }

  /// Why `pose` (tool to object) is refused, or "": not finite, or farther than 1000
  /// object sizes from the object (a unit or frame error).
  std::string check_pose(const Eigen::Isometry3d& pose) const;
  /// The pose of tool `tool` (tool to object) that arrived at `time` [s, the clock of
  /// step()]. Throws std::invalid_argument (counted as refused) for a bad tool index or a
  /// pose check_pose refuses; the last good pose stays.
  void set_tool_pose(int tool, const Eigen::Isometry3d& pose, double time);
  /// The tool's pose is still current at `time` (an unchanged transform): it stays fresh.
  void refresh_tool(int tool, double time);
  /// refresh_tool if the tool has a pose and it is `pose` (within 1e-15, relative): a
  /// re-read of an unmoved pose keeps the tool fresh without a new solve. Returns whether
  /// it did; otherwise nothing changes.
  bool refresh_tool_if_at(int tool, const Eigen::Isometry3d& pose, double time);
  bool tool_seen(int tool) const;
  bool tool_stale(int tool) const;  ///< at the last step
  Eigen::Isometry3d tool_pose(int tool) const;

  /// The contact solve for the tools' current poses at `now` [s]: tools without a pose
  /// since config.pose_timeout leave the contact. Without a change since the last step
  /// nothing is computed (solved = false). Throws std::logic_error without a model, and
  /// std::invalid_argument for a tool deeper than max_penetration or more contact vertices
  /// than max_contact_vertices at level 0; then haptic_buffer() holds the last good force
  /// with zero stiffness and every other output is the last good one.
  StepResult step(double now);

  /// Prescribed displacements u (3 x |S|, [m]) at vertices S and tractions [Pa] at
  /// others, solved now at the requested level or coarser within max_update_seconds
  /// (3.6.2; a coarser level keeps the constraints at its own nodes). Refused with
  /// std::invalid_argument while tools are configured, for ids out of range, non-finite
  /// values, a displacement larger than the object or a traction above 1000 G; the
  /// solver's errors pass through.
  PrescribedResult set_prescribed_contacts(const std::vector<int>& S, const Eigen::Matrix3Xd& u,
                                           const std::vector<int>& traction_ids = {},
                                           const Eigen::Matrix3Xd& tractions = Eigen::Matrix3Xd());

  /// Requested constraint level (-1: finest), in force from the next step on. Throws
  /// std::invalid_argument naming the level (and, below -1, the levels there are).
  void set_constraint_level(int level);
  /// "constraint level l of 0..L: " and what level l constrains (hierarchical
  /// constraints below the finest level L, thesis 3.4; point constraints at L).
  std::string describe_level(int level) const;
  int level() const { return level_; }
  int requested_level() const { return requested_level_; }
  int finest_level() const;
  /// Back to the rest state: no constraints, no warm start, probes released, finest level.
  void reset();

  const ContactSolution& solution() const { return solution_; }
  const ContactResult& contact() const { return contact_; }  ///< of the last tool step (tool_of_vertex per tool)
  const CapacitanceSolver& solver() const { return *solver_; }  ///< of the level in force
  const std::vector<Eigen::Vector3d>& tool_force() const { return tool_force_; }    ///< last good, tool frame
  const std::vector<Eigen::Vector3d>& tool_torque() const { return tool_torque_; }  ///< last good, tool frame
  const std::vector<Eigen::Vector3d>& solve_origins() const { return solve_origins_; }
  /// The last good wrench on `tool` (tool frame, as tool_force/tool_torque) scaled so that
  /// |force| <= max_force [N], the torque by the same factor (the same contact, weaker):
  /// what a device may be sent per solve when no haptic loop filters the force. Throws
  /// std::invalid_argument for a bad tool index or a max_force that is not positive.
  Wrench limited_tool_wrench(int tool, double max_force) const;
  const HapticBuffer& haptic_buffer() const { return buffer_; }
  HapticBuffer empty_buffer() const;  ///< every tool out of contact
  SupportWrench support_wrench() const;
  ContactReport contact_report() const;
  /// Displacements [m] of every vertex (3 x n): incremental (2.21) without a region of
  /// interest, else selective (2.39) with zeros outside it; point probes' loads (4.34)
  /// superposed. Timed (counters().last_deformation_seconds, diagnostics()).
  Eigen::Matrix3Xd deformation();
  /// The deformed positions x = L x^ + u [m] of every vertex (3 x n), u = deformation().
  Eigen::Matrix3Xd deformed_positions();
  /// A deformation the caller skipped (nobody displays it), counted for diagnostics().
  void count_skipped_deformation() { ++counters_.deformations_skipped; }
  /// The stiffness at the surface point closest to x [m], if one is within the object's size.
  std::optional<StiffnessQuery> stiffness(const Eigen::Vector3d& x);

  double mean_edge_m() const { return mean_edge_m_; }
  /// How far from its linearisation point the haptic buffer model is evaluated [m]: the
  /// `requested` distance if positive, else the buffer model is trusted within a mesh
  /// spacing (mean_edge_m), 2 mm before a model is loaded.
  double haptic_extrapolation_m(double requested = 0) const;
  Eigen::Vector3d object_extent_m() const { return extent_m_; }
  SimulationCounters counters() const;
  /// Counters, constraint level, the capacitance inverse's counters, each tool's pose
  /// state, and the rate and p50/p99 time of the contact solves (step and prescribed
  /// frames) and of the deformations over their last 1024, as named values; a tool also
  /// counts as stale where `stale_elsewhere[t]` (e.g. the haptic loop's own pose timeout),
  /// and a stale tool is a problem. `tools_left_out` (tools the caller's configuration
  /// could not make, and why) come first among the problems, after "no model loaded".
  Diagnostics diagnostics(const std::vector<bool>& stale_elsewhere = {},
                          const std::vector<std::string>& tools_left_out = {}) const;
  /// Inputs the caller refused before they reached the simulation (a malformed message,
  /// a missing transform), counted with its own; count_refused_pose from any thread.
  void count_rejected_input() { ++counters_.rejected; }
  void count_refused_pose();

 private:
  void use_level(int level);
  void check_tool(int tool) const;
  void make_probes();
  void update_probes(const std::vector<Eigen::Isometry3d>& poses, const std::vector<bool>& fresh, HapticBuffer& b);
  void hold_haptic_force();
  const SurfaceStiffnessModel& stiffness_model();

  SimulationConfig config_;
  std::vector<RigidTool> parts_;   // every convex piece
  std::vector<int> part_tool_;     // tool of each piece
  std::vector<Eigen::Isometry3d> part_to_link_;

  std::shared_ptr<const GFModel> model_;
  std::string model_path_;
  unsigned generation_ = 0;
  std::unique_ptr<HierarchicalSolver> hier_;  // one CMA per constraint level (3.6)
  CapacitanceSolver* solver_ = nullptr;       // the level in force
  ContactOptions contact_options_;
  ContactSolution solution_;
  ContactResult contact_;
  std::vector<int> warm_start_;
  std::vector<Eigen::Vector3d> warm_tangential_;  ///< the stuck vertices' tangential displacements, per warm_start_ vertex
  IncrementalDeformation deformation_;
  std::shared_ptr<const HierarchicalBasis> basis_;  // constraint levels of the mesh (coarse point masks)
  std::shared_ptr<SurfaceStiffnessModel> stiffness_model_;  // of stiffness_level_
  int stiffness_level_ = -1, probe_level_ = -1;
  std::vector<std::unique_ptr<PointProbe>> probes_;
  std::unique_ptr<SurfaceRayCaster> surface_rays_;
  int level_ = 0, requested_level_ = 0;
  // definiteness softening raises already reported, and of which solver
  const CapacitanceSolver* softening_solver_ = nullptr;
  long softening_raises_seen_ = 0;
  double mean_edge_m_ = 0;
  Eigen::Vector3d extent_m_ = Eigen::Vector3d::Zero();

  // tool poses (pose_mutex_: written by the pose thread)
  mutable std::mutex pose_mutex_;
  std::vector<Eigen::Isometry3d> tool_pose_;
  std::vector<bool> tool_seen_, tool_stale_;
  std::vector<double> tool_time_;
  bool poses_changed_ = true;
  Eigen::Vector3d centre_m_ = Eigen::Vector3d::Zero();
  double size_m_ = 0;
  long refused_ = 0;

  std::vector<Eigen::Vector3d> tool_force_, tool_torque_, solve_origins_;
  HapticBuffer buffer_;
  uint64_t buffer_id_ = 0;
  SimulationCounters counters_;
  // wall times [s, steady clock] of solves and deformations (summary() sorts: mutable)
  mutable LoopStats solve_times_{1024}, deformation_times_{1024};
};

}  // namespace deformable_gf
