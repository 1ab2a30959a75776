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

#include <cmath>
#include <cstdlib>
#include <fstream>

#include "deformable_gf/capacitance/blas_threads.h"
#include "ros_conversions.h"

namespace deformable_gf {
namespace {

// The embedded default model: installed in the package's share directory; in a devel
// space, where the package path is the source tree, the build's output.
std::string default_model_path() {
  const std::string share = ros::package::getPath("deformable_gf");
  const std::string installed = share + "/models/nodule.h5";
  if (!share.empty() && std::ifstream(installed).good()) return installed;
  return DGF_DEFAULT_MODEL;
}

double positive(ros::NodeHandle& pnh, const char* name, double fallback, bool allow_zero, const char* unit) {
  double v;
  pnh.param(name, v, fallback);
  if (!std::isfinite(v) || v < 0 || (!allow_zero && v == 0))
    throw std::invalid_argument(std::string("parameter ~") + name + " must be " + (allow_zero ? ">= 0" : "> 0") +
                                " " + unit + ", got " + std::to_string(v));
  return v;
}

}  // namespace

SimulationConfig DeformableSimNode::read_parameters(ros::NodeHandle& pnh) {
  SimulationConfig c;
  pnh.param<std::string>("model_path", model_path_, "");
  if (model_path_.empty()) model_path_ = default_model_path();
  pnh.param<std::string>("frame_id", frame_id_, "deformable_object");
  publish_rate_ = positive(pnh, "publish_rate", 30.0, true, "Hz (0: publish every solve)");
  contact_rate_ = positive(pnh, "contact_rate", 100.0, false, "Hz");
  haptic_rate_ = positive(pnh, "haptic_rate", 1000.0, true, "Hz (0: no haptic loop)");
  tf_timeout_ = positive(pnh, "tf_timeout", 0.5, false, "s");
  // what stands between the contact force and a hand (docs/ros_api.md, "Safety")
  haptic_options_.safety.max_force = positive(pnh, "haptic_max_force", 3.0, false, "N");
  haptic_options_.safety.max_force_rate = positive(pnh, "haptic_max_force_rate", 200.0, false, "N/s");
  pnh.param("haptic_passivity", haptic_options_.safety.passivity, true);
  max_extrapolation_param_ = positive(pnh, "haptic_max_extrapolation", 0.0, true, "m (0: the model's mean edge length)");
  haptic_options_.blend_time = positive(pnh, "haptic_blend_time", 0.005, true, "s");
  haptic_options_.pose_timeout = positive(pnh, "pose_timeout", 0.1, false, "s");
  haptic_options_.stale_fade_time = positive(pnh, "stale_fade_time", 0.05, true, "s");
  pnh.param("broadcast_tool_frames", broadcast_tool_frames_, true);
  pnh.param("blas_threads", blas_threads_, 1);
  if (blas_threads_ < 1) throw std::invalid_argument("parameter ~blas_threads must be >= 1, got " + std::to_string(blas_threads_));
  pnh.param("solve_on_pose", solve_on_pose_, false);

  // the simulation's own parameters: checked by SimulationConfig::validate
  pnh.param("shear_modulus", c.shear_modulus, c.shear_modulus);
  pnh.param("density", c.density, c.density);
  std::vector<double> g;
  pnh.param("gravity", g, std::vector<double>{0.0, 0.0, -9.81});
  if (g.size() != 3) throw std::invalid_argument("parameter ~gravity must be a list of 3 numbers [m/s^2]");
  c.gravity << g[0], g[1], g[2];
  pnh.param("haptic_max_stiffness", c.haptic_max_stiffness, 0.0);
  pnh.param("max_penetration", c.max_penetration, 0.0);
  pnh.param("probe_radius", c.probe_radius, c.probe_radius);
  pnh.param("rigid_stiffness", c.rigid_stiffness, c.rigid_stiffness);
  pnh.param("max_contact_vertices", c.max_contact_vertices, c.max_contact_vertices);
  pnh.param("max_update_seconds", c.max_update_seconds, 0.0);
  std::string mode;
  pnh.param<std::string>("contact_mode", mode, "frictionless");
  if (mode == "frictionless") c.contact_mode = ContactMode::Frictionless;
  else if (mode == "sticking") c.contact_mode = ContactMode::Sticking;
  else throw std::invalid_argument("parameter ~contact_mode must be 'frictionless' or 'sticking', got '" + mode + "'");
  pnh.param("max_passes", c.max_passes, 30);
  pnh.param("region_of_interest", c.region_of_interest, std::vector<int>{});
  // Deterministic replay (~solve_on_pose) never drops a tool on wall time; the haptic
  // loop still fades a stale tool's force.
  c.pose_timeout = solve_on_pose_ ? 0.0 : haptic_options_.pose_timeout;

  XmlRpc::XmlRpcValue list;
  pnh.getParam("tools", list);
  std::string urdf;
  pnh.param<std::string>("tool_description", urdf, "");
  UrdfToolOptions uopt;
  std::string mesh_mode;
  pnh.param<std::string>("mesh_collision", mesh_mode, "auto");
  if (mesh_mode == "hull") uopt.mesh = MeshCollision::ConvexHull;
  else if (mesh_mode == "decompose") uopt.mesh = MeshCollision::Decompose;
  else if (mesh_mode == "auto") uopt.mesh = MeshCollision::Auto;
  else throw std::invalid_argument("parameter ~mesh_collision must be hull, decompose or auto, got '" + mesh_mode + "'");
  tools_ = parse_tools(list, urdf, uopt, tool_problems_);
  for (const std::string& p : tool_problems_) ROS_ERROR("deformable_sim: tool left out: %s", p.c_str());
  for (const ToolSpec& t : tools_) c.tools.push_back(t.tool);
  std::string indefinite;
  pnh.param<std::string>("indefinite_model", indefinite, "refuse");
  pnh.param("decompress_wavelet_models", c.decompress_wavelet, false);
  try {
    c.indefinite_model = parse_indefinite_policy(indefinite);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("parameter ~indefinite_model ") + e.what());
  }
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("parameter ~") + e.what());
  }
  return c;
}

DeformableSimNode::DeformableSimNode(ros::NodeHandle& nh, ros::NodeHandle& pnh) : nh_(nh), pnh_(pnh) {
  SimulationConfig config = read_parameters(pnh);
  // Before the cost model is calibrated: it must time the updates as they will run.
  if (set_blas_threads(blas_threads_) < 0)
    ROS_INFO("deformable_sim: the BLAS in use has no thread control; ~blas_threads has no effect");
  const char* ros_home = std::getenv("ROS_HOME");
  const char* home = std::getenv("HOME");
  const std::string dir = ros_home ? ros_home : std::string(home ? home : "/tmp") + "/.ros";
  std::string cost_path;
  pnh.param<std::string>("cost_model_file", cost_path, dir + "/deformable_gf_cost_model");
  // update-vs-refactor decisions (thesis 2.3.7): calibrated on this machine once
  const std::string warning = config.load_cost_models(cost_path);
  if (!warning.empty()) ROS_WARN("deformable_sim: %s", warning.c_str());
  sim_ = std::make_unique<Simulation>(std::move(config));
  std::string err;
  if (!load(model_path_, err))  // keep running: ~load_model can bring one
    ROS_ERROR("deformable_sim: no model loaded (%s); waiting for ~load_model", err.c_str());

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
  start_tools(pnh);
  if (publish_rate_ > 0)
    surface_timer_ = nh_.createTimer(ros::Duration(1.0 / publish_rate_), [this](const ros::TimerEvent&) {
      guarded("publishing the surface", [this] { if (surface_dirty_) publish_surface(); });
    });
  diag_timer_ = nh_.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) {
    guarded("publishing diagnostics", [this] { publish_diagnostics(); });
  });
  ROS_INFO("deformable_sim: model %s (%d vertices, %zu fixed), G = %g Pa, frame '%s', %zu tool(s), haptic %g Hz",
           model_path_.c_str(), sim_->has_model() ? sim_->model().num_vertices() : 0,
           sim_->has_model() ? sim_->model().fixed.size() : 0, sim_->config().shear_modulus, frame_id_.c_str(),
           tools_.size(), tools_.empty() ? 0.0 : haptic_rate_);
}

DeformableSimNode::~DeformableSimNode() {
  if (haptic_) haptic_->stop();
  if (pose_spinner_) pose_spinner_->stop();
}

// Loads and swaps in a model; on failure nothing changes and `err` says why.
bool DeformableSimNode::load(const std::string& path, std::string& err) {
  try {
    const std::string warning = sim_->load_model(path);
    if (!warning.empty()) ROS_WARN("deformable_sim: %s", warning.c_str());
  } catch (const std::exception& e) {
    err = e.what();
    return false;
  }
  model_path_ = path;
  surface_dirty_ = true;
  if (haptic_) haptic_->set_buffer(sim_->haptic_buffer());  // no stale forces from the old model
  return true;
}

void DeformableSimNode::publish_topology() {
  if (!sim_->has_model()) return;
  SurfaceTopology t = topology_msg(sim_->model(), model_path_, sim_->generation());
  t.header.stamp = ros::Time::now();
  t.header.frame_id = frame_id_;
  topology_pub_.publish(t);
  mesh_pub_.publish(shape_mesh(sim_->model()));
}

void DeformableSimNode::start_tools(ros::NodeHandle& pnh) {
  if (tools_.empty()) return;
  const size_t nt = tools_.size();
  tf_stamp_.assign(nt, ros::Time());
  // The buffer model is trusted within a mesh spacing of its linearisation point.
  haptic_options_.max_extrapolation = max_extrapolation_param_ > 0 ? max_extrapolation_param_
                                      : sim_->mean_edge_m() > 0    ? sim_->mean_edge_m()
                                                                   : 0.002;
  if (haptic_rate_ > 0)
    haptic_ = std::make_unique<HapticLoop>(haptic_rate_, haptic_options_, [this](const HapticOutput& o) { publish_haptic(o); });
  if (broadcast_tool_frames_) tf_broadcaster_ = std::make_unique<tf2_ros::TransformBroadcaster>();
  for (size_t t = 0; t < nt; ++t)
    tool_wrench_pub_.push_back(pnh_.advertise<geometry_msgs::WrenchStamped>(tools_[t].tool.name + "/wrench", 100));
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(tf_buffer_, nh_);
  // Pose topics: in deterministic mode on the main queue (each pose is solved in
  // order); otherwise on their own thread so that a slow solve never delays the haptic
  // loop's view of the device.
  ros::NodeHandle pose_nh(nh_);
  if (!solve_on_pose_) pose_nh.setCallbackQueue(&pose_queue_);
  for (size_t t = 0; t < nt; ++t) {
    const int ti = static_cast<int>(t);
    if (!tools_[t].point_topic.empty())
      pose_subs_.push_back(pose_nh.subscribe<geometry_msgs::PointStamped>(
          tools_[t].point_topic, 100,
          [this, ti](const geometry_msgs::PointStamped::ConstPtr& m) {
            Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
            pose.translation() << m->point.x, m->point.y, m->point.z;
            accept_pose(ti, m->header, pose);
          },
          ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay()));
    if (tools_[t].pose_topic.empty()) continue;
    pose_subs_.push_back(pose_nh.subscribe<geometry_msgs::PoseStamped>(
        tools_[t].pose_topic, 100,
        [this, ti](const geometry_msgs::PoseStamped::ConstPtr& m) {
          Eigen::Isometry3d pose;
          if (pose_from_msg(m->pose, pose)) accept_pose(ti, m->header, pose);
          else refuse_pose(ti, "pose on " + tools_[ti].pose_topic + " has NaN/Inf or a quaternion whose norm is not 1 within 1e-3");
        },
        ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay()));
  }
  if (!solve_on_pose_) {
    pose_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &pose_queue_);
    pose_spinner_->start();
  }
  contact_timer_ = nh_.createTimer(ros::Duration(1.0 / contact_rate_), [this](const ros::TimerEvent&) {
    guarded("the contact tick", [this] { on_contact_timer(); });
  });
  if (haptic_) {
    haptic_->set_buffer(sim_->empty_buffer());
    haptic_->start();
  }
  for (const ToolSpec& t : tools_)
    ROS_INFO("deformable_sim: tool '%s' (%s), frame '%s', pose from %s", t.tool.name.c_str(),
             t.tool.point ? "point probe" : (std::to_string(t.tool.parts.size()) + " convex piece(s)").c_str(),
             t.frame.c_str(), !t.pose_topic.empty() ? t.pose_topic.c_str() : !t.point_topic.empty() ? t.point_topic.c_str() : "tf2");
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
