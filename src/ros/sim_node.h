// deformable_sim: the ROS face of Simulation (include/deformable_gf/simulation). An
// adapter: parameters -> NodeParameters, messages -> calls, results -> messages,
// threads, timers and tf2.
//
// Three paths, from fast to slow:
//  - haptic loop (HapticLoop, ~haptic_rate, 1 kHz): force on each tool from the local
//    buffer model only (thesis 4.1);
//  - contact solve (~contact_rate, or on every tool pose with ~solve_on_pose):
//    Simulation::step -> wrenches, contact state, support wrench, a new buffer model;
//  - graphics (~publish_rate): the deformed surface, only while someone subscribes.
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

#include "deformable_gf/realtime/haptic_loop.h"
#include "deformable_gf/simulation/node_parameters.h"
#include "deformable_gf/simulation/node_replies.h"
#include "deformable_gf/simulation/simulation.h"
#include "deformable_gf/simulation/tool_poses.h"
#include "deformable_gf/simulation/zoned_object.h"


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
  static double now_s() { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); }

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
  ServiceReply load(const std::string& path);
  void model_changed();
  void publish_topology();
  void start_tools();

  // --- a multizone object, ~zones (sim_zones.cpp)
  void start_zones();
  void update_zones();
  void publish_seam_wrenches(const ros::Time& stamp);

  // --- contact (sim_contact.cpp; publishing in sim_publish.cpp)
  void accept_pose(int tool, const std_msgs::Header& header, Eigen::Isometry3d pose);
  bool to_object_frame(int tool, const std_msgs::Header& header, Eigen::Isometry3d& pose);
  void broadcast_tool_frames(const ros::Time& stamp);
  void on_contact_timer();
  void update_tf_poses();
  void solve_contact(const ros::Time& stamp);  // catches and reports; the last good state stays
  void publish_solve_outputs(const ros::Time& stamp);
  void on_contacts(const ContactConstraints::ConstPtr& msg);
  double publish_surface();
  void publish_haptic(const HapticOutput& out);
  void refuse_pose(int tool, const std::string& why);

  // --- services and diagnostics (sim_services.cpp)
  bool on_load_model(LoadModel::Request& req, LoadModel::Response& res);
  bool on_set_level(SetConstraintLevel::Request& req, SetConstraintLevel::Response& res);
  bool on_reset(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  bool on_get_stiffness(GetStiffness::Request& req, GetStiffness::Response& res);
  void publish_diagnostics();

  ros::NodeHandle nh_, pnh_;
  NodeParameters params_;    // read once at start (simulation/node_parameters.h)
  std::string model_path_;   // of the model in force (or the last one tried)
  std::unique_ptr<Simulation> sim_;  // main thread, but for its pose calls
  std::unique_ptr<ToolPoses> poses_;    // the tools' poses into sim_ and the haptic loop
  std::unique_ptr<ZonedObject> zoned_;  // ~zones: the object sim_ runs on the union of
  std::vector<ros::Publisher> seam_pubs_;  // per seam, then per zone: ZonedObject::carrier_names
  bool surface_dirty_ = true;
  ros::Time stamp_;
  std::unique_ptr<HapticLoop> haptic_;
  ros::CallbackQueue pose_queue_;
  std::unique_ptr<ros::AsyncSpinner> pose_spinner_;
  tf2_ros::Buffer tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_broadcaster_;
  ros::Time last_tf_stamp_;

  // refused inputs, solve and deformation times: counted by the simulation
  std::atomic<long> callback_errors_{0};  // also counted on the pose thread

  ros::Publisher wrench_pub_, stats_pub_, surface_pub_, marker_pub_, topology_pub_, mesh_pub_;
  ros::Publisher contact_state_pub_, support_pub_, diag_pub_;
  std::vector<ros::Publisher> tool_wrench_pub_;
  std::vector<ros::Subscriber> pose_subs_;
  ros::Subscriber contacts_sub_;
  ros::ServiceServer load_srv_, level_srv_, reset_srv_, stiffness_srv_;
  ros::Timer surface_timer_, contact_timer_, diag_timer_, zone_timer_;
};

}  // namespace deformable_gf
