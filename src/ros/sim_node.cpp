// deformable_sim: parameters, model loading, publishers and threads.
#include "sim_node.h"

#include <deformable_gf/ContactState.h>
#include <deformable_gf/DeformedSurface.h>
#include <deformable_gf/SolveStats.h>
#include <deformable_gf/SurfaceTopology.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/WrenchStamped.h>
#include <ros/package.h>
#include <shape_msgs/Mesh.h>
#include <visualization_msgs/Marker.h>

#include <cstdlib>

#include "deformable_gf/capacitance/blas_threads.h"
#include "ros_conversions.h"

namespace deformable_gf {

DeformableSimNode::DeformableSimNode(ros::NodeHandle& nh, ros::NodeHandle& pnh) : nh_(nh), pnh_(pnh) {
  XmlRpc::XmlRpcValue all;
  ros::param::get(pnh.getNamespace(), all);
  // package:// URIs of URDF meshes through rospack, as robot_state_publisher and RViz resolve them
  params_ = read_node_parameters(yaml_from_xmlrpc(all), package_resolver(ros::package::getPath));
  for (const std::string& p : params_.tool_problems) ROS_ERROR("deformable_sim: tool left out: %s", p.c_str());
  for (const std::string& p : params_.unknown) ROS_WARN("deformable_sim: parameter ~%s is not one of the node's; ignored", p.c_str());
  // models://: the default model's folder, where the build puts the examples' zones too
  resolve_model_paths(params_, default_model_file(ros::package::getPath("deformable_gf"), DGF_DEFAULT_MODEL));
  model_path_ = params_.model_path;
  // Before the cost model is calibrated: it must time the updates as they will run.
  if (set_blas_threads(params_.blas_threads) < 0)
    ROS_INFO("deformable_sim: the BLAS in use has no thread control; ~blas_threads has no effect");
  // update-vs-refactor decisions (thesis 2.3.7): calibrated on this machine once
  SimulationConfig config = params_.simulation;
  const std::string warning = config.load_cost_models(cost_model_path(params_, std::getenv("ROS_HOME"), std::getenv("HOME")));
  if (!warning.empty()) ROS_WARN("deformable_sim: %s", warning.c_str());
  sim_ = std::make_unique<Simulation>(std::move(config));
  poses_ = std::make_unique<ToolPoses>(*sim_, params_.tools, params_.frame_id, params_.tf_timeout);
  if (!params_.zones_path.empty()) {
    model_path_ = params_.zones_path;
    start_zones();  // a bad zone file ends the node; missing frames are retried
  } else if (const ServiceReply r = load(model_path_); !r.success) {  // keep running: ~load_model can bring one
    ROS_ERROR("deformable_sim: %s; waiting for ~load_model", r.message.c_str());
  }

  // One answer per input frame: a burst of ~contacts frames (a bag played fast) must not
  // overflow the queues of a slower subscriber and lose answers.
  wrench_pub_ = pnh_.advertise<geometry_msgs::WrenchStamped>("wrench", 100);
  stats_pub_ = pnh_.advertise<SolveStats>("solve_stats", 100);
  // A new subscriber gets the current surface at the next graphics tick.
  auto resend = [this](const ros::SingleSubscriberPublisher&) { surface_dirty_ = true; };
  surface_pub_ = pnh_.advertise<DeformedSurface>("deformed_mesh", 2, resend);
  marker_pub_ = pnh_.advertise<visualization_msgs::Marker>("surface_marker", 2, resend);
  topology_pub_ = pnh_.advertise<SurfaceTopology>("surface_topology", 1, /*latch=*/true);
  mesh_pub_ = pnh_.advertise<shape_msgs::Mesh>("mesh", 1, /*latch=*/true);
  contact_state_pub_ = pnh_.advertise<ContactState>("contact_state", 100);
  support_pub_ = pnh_.advertise<geometry_msgs::WrenchStamped>("support_wrench", 100);
  diag_pub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
  publish_topology();

  contacts_sub_ = pnh_.subscribe<ContactConstraints>(
      "contacts", 100, [this](const ContactConstraints::ConstPtr& m) { guarded("a contacts message", [&] { on_contacts(m); }); },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  load_srv_ = pnh_.advertiseService("load_model", &DeformableSimNode::on_load_model, this);
  level_srv_ = pnh_.advertiseService("set_constraint_level", &DeformableSimNode::on_set_level, this);
  reset_srv_ = pnh_.advertiseService("reset", &DeformableSimNode::on_reset, this);
  stiffness_srv_ = pnh_.advertiseService("get_stiffness", &DeformableSimNode::on_get_stiffness, this);
  start_tools();
  if (params_.publish_rate > 0)
    surface_timer_ = nh_.createTimer(ros::Duration(1.0 / params_.publish_rate), [this](const ros::TimerEvent&) {
      guarded("publishing the surface", [this] { if (surface_dirty_) publish_surface(); });
    });
  diag_timer_ = nh_.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) {
    guarded("publishing diagnostics", [this] { publish_diagnostics(); });
  });
  ROS_INFO("deformable_sim: model %s (%d vertices, %zu fixed), G = %g Pa, frame '%s', %zu tool(s), haptic %g Hz",
           model_path_.c_str(), sim_->has_model() ? sim_->model().num_vertices() : 0,
           sim_->has_model() ? sim_->model().fixed.size() : 0, sim_->config().shear_modulus, params_.frame_id.c_str(),
           params_.tools.size(), params_.tools.empty() ? 0.0 : params_.haptic_rate);
}

DeformableSimNode::~DeformableSimNode() {
  if (haptic_) haptic_->stop();
  if (pose_spinner_) pose_spinner_->stop();
}

// Loads and swaps in a model (load_model_reply); on failure nothing changes.
ServiceReply DeformableSimNode::load(const std::string& path) {
  std::string warning;
  const ServiceReply r = load_model_reply(*sim_, path, zoned_ ? params_.zones_path : "", warning);
  if (!warning.empty()) ROS_WARN("deformable_sim: %s", warning.c_str());
  if (!r.success) return r;
  model_path_ = path;
  model_changed();
  return r;
}

// A new model in force: the haptic loop gets its buffer and its extrapolation clamp
// (about its mean edge) together, so no stale force is rendered.
void DeformableSimNode::model_changed() {
  surface_dirty_ = true;
  if (haptic_) haptic_->set_model(sim_->haptic_buffer(), sim_->haptic_extrapolation_m(params_.max_extrapolation));
}

void DeformableSimNode::publish_topology() {
  if (!sim_->has_model()) return;
  SurfaceTopology t = topology_msg(sim_->model(), model_path_, sim_->generation());
  t.header.stamp = ros::Time::now();
  t.header.frame_id = params_.frame_id;
  topology_pub_.publish(t);
  mesh_pub_.publish(shape_mesh(sim_->model()));
}

void DeformableSimNode::start_tools() {
  if (params_.tools.empty()) return;
  const size_t nt = params_.tools.size();
  // the extrapolation clamp of the model in use, or the default one before a model is loaded
  params_.haptic.max_extrapolation = sim_->haptic_extrapolation_m(params_.max_extrapolation);
  if (params_.haptic_rate > 0)
    haptic_ = std::make_unique<HapticLoop>(params_.haptic_rate, params_.haptic, [this](const HapticOutput& o) { publish_haptic(o); });
  poses_->set_haptic(haptic_.get());
  if (params_.broadcast_tool_frames) tf_broadcaster_ = std::make_unique<tf2_ros::TransformBroadcaster>();
  for (size_t t = 0; t < nt; ++t)
    tool_wrench_pub_.push_back(pnh_.advertise<geometry_msgs::WrenchStamped>(params_.tools[t].tool.name + "/wrench", 100));
  if (!tf_listener_) tf_listener_ = std::make_unique<tf2_ros::TransformListener>(tf_buffer_, nh_);
  // Pose topics: in deterministic mode on the main queue (each pose is solved in
  // order); otherwise on their own thread so that a slow solve never delays the haptic
  // loop's view of the device.
  ros::NodeHandle pose_nh(nh_);
  if (!params_.solve_on_pose) pose_nh.setCallbackQueue(&pose_queue_);
  for (size_t t = 0; t < nt; ++t) {
    const int ti = static_cast<int>(t);
    if (!params_.tools[t].point_topic.empty())
      pose_subs_.push_back(pose_nh.subscribe<geometry_msgs::PointStamped>(
          params_.tools[t].point_topic, 100,
          [this, ti](const geometry_msgs::PointStamped::ConstPtr& m) {
            Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
            pose.translation() << m->point.x, m->point.y, m->point.z;
            accept_pose(ti, m->header, pose);
          },
          ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay()));
    if (params_.tools[t].pose_topic.empty()) continue;
    pose_subs_.push_back(pose_nh.subscribe<geometry_msgs::PoseStamped>(
        params_.tools[t].pose_topic, 100,
        [this, ti](const geometry_msgs::PoseStamped::ConstPtr& m) {
          if (const auto pose = pose_from_msg(m->pose)) accept_pose(ti, m->header, *pose);
          else refuse_pose(ti, "pose on " + params_.tools[ti].pose_topic + " has NaN/Inf or a quaternion whose norm is not 1 within 1e-3");
        },
        ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay()));
  }
  if (!params_.solve_on_pose) {
    pose_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &pose_queue_);
    pose_spinner_->start();
  }
  contact_timer_ = nh_.createTimer(ros::Duration(1.0 / params_.contact_rate), [this](const ros::TimerEvent&) {
    guarded("the contact tick", [this] { on_contact_timer(); });
  });
  if (haptic_) {
    haptic_->set_buffer(sim_->empty_buffer());
    haptic_->start();
  }
  for (const ToolSpec& t : params_.tools) ROS_INFO("deformable_sim: %s", describe(t).c_str());
}

}  // namespace deformable_gf

int main(int argc, char** argv) {
  ros::init(argc, argv, "deformable_sim");
  ros::NodeHandle nh, pnh("~");
  try {
    deformable_gf::DeformableSimNode node(nh, pnh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("deformable_sim: %s", e.what());
    return 1;
  }
  return 0;
}
