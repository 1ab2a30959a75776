// deformable_sim: the ROS face of the engine. Thin: parameters, conversions, threads;
// every computation is a call into the core libraries.
//
// Three paths, from fast to slow:
//  - haptic loop (HapticLoop, ~haptic_rate, 1 kHz): force on each tool from the local
//    buffer model only (thesis 4.1);
//  - contact solve (~contact_rate, or on every tool pose with ~solve_on_pose): tool
//    poses -> Bullet queries -> unilateral contact through the CMA with capacitance
//    updating (5.3, 2.3) -> wrenches, contact state, support wrench, a new buffer model;
//  - graphics (~publish_rate): the deformed surface, only while someone subscribes and
//    only for the region of interest (selective evaluation, eq. 2.39).
// Prescribed-displacement frames (~contacts, ContactConstraints) are the fourth input,
// for replaying recorded constraint sequences when no tools are configured.
#pragma once

#include <deformable_gf/ContactConstraints.h>
#include <deformable_gf/GetStiffness.h>
#include <deformable_gf/LoadModel.h>
#include <deformable_gf/SetConstraintLevel.h>
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/PoseStamped.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>

#include "deformable_gf/capacitance/cost_model.h"
#include "deformable_gf/cma/incremental_deformation.h"
#include "deformable_gf/contact/point_probe.h"
#include "deformable_gf/contact/unilateral_contact.h"
#include "deformable_gf/haptics/surface_stiffness.h"
#include "deformable_gf/model/model_health.h"
#include "deformable_gf/multires/hierarchical_solver.h"
#include "deformable_gf/realtime/haptic_loop.h"
#include "deformable_gf/realtime/loop_stats.h"
#include "tool_config.h"

namespace deformable_gf {

class DeformableSimNode {
 public:
  /// Reads the parameters and loads the model; throws std::invalid_argument naming a
  /// bad parameter. A model that cannot be loaded is reported and the node waits for
  /// ~load_model; a bad ~tools entry is reported and left out.
  DeformableSimNode(ros::NodeHandle& nh, ros::NodeHandle& pnh);
  ~DeformableSimNode();

 private:
  using Clock = std::chrono::steady_clock;
  static double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

  // Runs a callback's body; an exception is counted and reported (throttled), never
  // allowed to end the node.
  template <class F>
  void guarded(const char* what, F&& body) {
    try {
      body();
    } catch (const std::exception& e) {
      ++callback_errors_;
      ROS_ERROR_THROTTLE(1.0, "deformable_sim: %s failed: %s; keeping the last good state", what, e.what());
    }
  }

  // --- setup (sim_node.cpp)
  void read_parameters(ros::NodeHandle& pnh);
  void load_cost_model(const std::string& path);
  bool load(const std::string& path, std::string& err);
  void publish_topology();
  void start_tools(ros::NodeHandle& pnh);

  // --- contact (sim_contact.cpp; publishing in sim_publish.cpp)
  void on_pose(int tool, const geometry_msgs::PoseStamped::ConstPtr& msg);
  void on_point(int tool, const geometry_msgs::PointStamped::ConstPtr& msg);
  void accept_pose(int tool, const std_msgs::Header& header, Eigen::Isometry3d pose);
  bool to_object_frame(int tool, const std_msgs::Header& header, Eigen::Isometry3d& pose);
  std::string implausible(const Eigen::Isometry3d& pose);  // why a pose is refused, or ""
  std::vector<bool> fresh_tools(const std::vector<bool>& seen);  // seen and not stale (marks the stale ones)
  void hold_haptic_force();  // the last good force, constant, after a refused frame
  void broadcast_tool_frames(const std::vector<Eigen::Isometry3d>& poses, const std::vector<bool>& seen,
                             const ros::Time& stamp);
  void make_probes();  // one PointProbe per point tool, on the current model
  void update_probes(const std::vector<Eigen::Isometry3d>& poses, const std::vector<bool>& seen, HapticBuffer& b);
  void on_contact_timer();
  bool update_tf_poses();
  void solve_contact(const ros::Time& stamp);  // catches and reports; the last good state stays
  void solve_contact_unguarded(const ros::Time& stamp);
  void publish_solve_outputs(const ros::Time& stamp);
  void on_contacts(const ContactConstraints::ConstPtr& msg);
  double publish_surface();
  void publish_haptic(const HapticOutput& out);

  // --- services and diagnostics (sim_services.cpp)
  bool on_load_model(LoadModel::Request& req, LoadModel::Response& res);
  bool on_set_level(SetConstraintLevel::Request& req, SetConstraintLevel::Response& res);
  bool on_reset(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  bool on_get_stiffness(GetStiffness::Request& req, GetStiffness::Response& res);
  void publish_diagnostics();
  int finest_level() const;
  HapticBuffer empty_buffer() const;  // every tool out of contact
  std::vector<char> level_mask(int level) const;
  void use_level(int level);  // level_, solver_ and the contact mask of `level`

  ros::NodeHandle nh_, pnh_;
  // parameters
  std::string model_path_, frame_id_;
  IndefinitePolicy indefinite_policy_ = IndefinitePolicy::Refuse;  // ~indefinite_model
  double shear_modulus_ = 1e4, publish_rate_ = 30, density_ = 0;
  Eigen::Vector3d gravity_ = Eigen::Vector3d(0, 0, -9.81);
  double contact_rate_ = 100, haptic_rate_ = 1000, k_max_ = 0, tf_timeout_ = 0.5;
  double max_penetration_ = -1, probe_radius_ = 0.005, rigid_stiffness_ = 5000;
  int max_contact_vertices_ = 400;
  HapticRenderOptions haptic_options_;   // safety limits, blending, staleness of the haptic loop
  double max_extrapolation_param_ = 0;   // ~haptic_max_extrapolation; 0: the model's mean edge length
  bool broadcast_tool_frames_ = true;
  int blas_threads_ = 1;  // process-wide BLAS/LAPACK threads (capacitance/blas_threads.h)
  double max_update_seconds_ = 0;  // time budget of a capacitance update (graceful degradation, 3.6.2); 0: none
  bool solve_on_pose_ = false;
  ContactOptions contact_options_;
  std::vector<int> roi_;  // region of interest (vertex ids); empty: all

  // model and solver state (main thread only)
  CostModel cost_spd_, cost_general_;
  std::shared_ptr<const GFModel> model_;
  std::unique_ptr<HierarchicalSolver> hier_;  // one CMA per constraint level (thesis 3.6)
  CapacitanceSolver* solver_ = nullptr;        // the level in force: &hier_->solver(level_)
  ContactSolution solution_;
  IncrementalDeformation deformation_;
  std::shared_ptr<SurfaceStiffnessModel> stiffness_model_;  // built on the first get_stiffness or for point probes
  std::vector<std::unique_ptr<PointProbe>> probes_;  // per tool; null for rigid tools
  std::unique_ptr<SurfaceRayCaster> surface_rays_;   // Bullet queries on the rest surface (tool-depth check)
  uint32_t generation_ = 0;
  Eigen::Vector3d object_extent_m_ = Eigen::Vector3d::Zero();  // bounding-box extents of the model [m]
  int level_ = 0;                 // constraint level in force
  int requested_level_ = 0;       // the level asked for (set_constraint_level); lowered per frame over budget
  bool surface_dirty_ = true;
  ros::Time stamp_;

  // tools
  std::vector<ToolSpec> tools_;
  std::vector<std::string> tool_problems_;  // entries of ~tools left out, and why
  std::vector<RigidTool> parts_;  // every convex piece, posed in the object frame
  std::vector<int> part_tool_;    // tool of each piece
  std::vector<Eigen::Isometry3d> tool_pose_;  // tool-to-object, last good
  std::vector<bool> tool_seen_;
  std::vector<ros::Time> tool_stamp_;
  std::vector<Clock::time_point> tool_received_;  // arrival of the last accepted pose (staleness)
  std::vector<bool> tool_stale_;                  // stale at the last solve
  HapticBuffer last_good_buffer_;                 // of the last accepted solve
  uint64_t buffer_id_ = 0;
  double mean_edge_m_ = 0;                        // the model's mean edge length [m]
  Eigen::Vector3d object_centre_m_ = Eigen::Vector3d::Zero();  // bounding-box centre [m] (pose_mutex_)
  double object_size_m_ = 0;                                   // bounding-box diagonal [m] (pose_mutex_)
  bool poses_changed_ = false;
  std::vector<int> warm_start_;
  ContactResult contact_;
  std::vector<Eigen::Vector3d> tool_force_, tool_torque_;  // last solve, tool frame
  std::vector<Eigen::Vector3d> solve_origins_;             // tool origins of the last solve, object frame
  std::unique_ptr<HapticLoop> haptic_;
  std::mutex pose_mutex_;  // tool_pose_ etc. between the pose thread and the main thread
  ros::CallbackQueue pose_queue_;
  std::unique_ptr<ros::AsyncSpinner> pose_spinner_;
  tf2_ros::Buffer tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_broadcaster_;
  ros::Time last_tf_stamp_;

  // measurements and what was skipped
  LoopStats solve_stats_{1024}, graphics_stats_{1024};
  long solves_ = 0, solves_skipped_unchanged_ = 0, refactor_skipped_ = 0, deformation_skipped_ = 0;
  long deformations_ = 0, rejected_ = 0, budget_exceeded_ = 0;
  long contact_solves_ = 0, unconverged_ = 0;
  std::atomic<long> refused_poses_{0}, callback_errors_{0};  // also counted on the pose thread
  double last_solve_seconds_ = 0, last_update_seconds_ = 0;

  ros::Publisher wrench_pub_, stats_pub_, surface_pub_, marker_pub_, topology_pub_, mesh_pub_;
  ros::Publisher contact_state_pub_, support_pub_, diag_pub_;
  std::vector<ros::Publisher> tool_wrench_pub_;
  std::vector<ros::Subscriber> pose_subs_;
  ros::Subscriber contacts_sub_;
  ros::ServiceServer load_srv_, level_srv_, reset_srv_, stiffness_srv_;
  ros::Timer surface_timer_, contact_timer_, diag_timer_;
};

}  // namespace deformable_gf
