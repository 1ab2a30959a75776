// deformable_sim: parameters, model loading, publishers and threads.
#include "sim_node.h"

#include "deformable_gf/capacitance/blas_threads.h"
#include "deformable_gf/mesh/subdivision_connectivity.h"

#include <deformable_gf/ContactState.h>
#include <deformable_gf/DeformedSurface.h>
#include <deformable_gf/SolveStats.h>
#include <deformable_gf/SurfaceTopology.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/WrenchStamped.h>
#include <shape_msgs/Mesh.h>
#include <visualization_msgs/Marker.h>

#include <ros/package.h>

#include <cstdlib>
#include <fstream>

#include "deformable_gf/model/model_file.h"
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

void DeformableSimNode::read_parameters(ros::NodeHandle& pnh) {
  pnh.param<std::string>("model_path", model_path_, "");
  if (model_path_.empty()) model_path_ = default_model_path();
  pnh.param<std::string>("frame_id", frame_id_, "deformable_object");
  shear_modulus_ = positive(pnh, "shear_modulus", 1.0e4, false, "Pa");
  publish_rate_ = positive(pnh, "publish_rate", 30.0, true, "Hz (0: publish every solve)");
  density_ = positive(pnh, "density", 0.0, true, "kg/m^3");
  std::vector<double> g;
  pnh.param("gravity", g, std::vector<double>{0.0, 0.0, -9.81});
  if (g.size() != 3) throw std::invalid_argument("parameter ~gravity must be a list of 3 numbers [m/s^2]");
  gravity_ << g[0], g[1], g[2];
  contact_rate_ = positive(pnh, "contact_rate", 100.0, false, "Hz");
  haptic_rate_ = positive(pnh, "haptic_rate", 1000.0, true, "Hz (0: no haptic loop)");
  k_max_ = positive(pnh, "haptic_max_stiffness", 0.0, true, "N/m (0: no clamp)");
  tf_timeout_ = positive(pnh, "tf_timeout", 0.5, false, "s");
  max_penetration_ = positive(pnh, "max_penetration", 0.0, true, "m (0: a quarter of the object size)");
  probe_radius_ = positive(pnh, "probe_radius", 0.005, false, "m");
  rigid_stiffness_ = positive(pnh, "rigid_stiffness", 5000.0, false, "N/m");
  pnh.param("max_contact_vertices", max_contact_vertices_, 400);
  if (max_contact_vertices_ < 1) throw std::invalid_argument("parameter ~max_contact_vertices must be >= 1");
  pnh.param("max_update_seconds", max_update_seconds_, 0.0);
  if (!(std::isfinite(max_update_seconds_) && max_update_seconds_ >= 0))
    throw std::invalid_argument("parameter ~max_update_seconds must be a finite number of seconds >= 0");
  pnh.param("solve_on_pose", solve_on_pose_, false);
  std::string mode;
  pnh.param<std::string>("contact_mode", mode, "frictionless");
  if (mode == "frictionless") contact_options_.mode = ContactMode::Frictionless;
  else if (mode == "sticking") contact_options_.mode = ContactMode::Sticking;
  else throw std::invalid_argument("parameter ~contact_mode must be 'frictionless' or 'sticking', got '" + mode + "'");
  pnh.param("max_passes", contact_options_.max_passes, 30);
  if (contact_options_.max_passes < 1) throw std::invalid_argument("parameter ~max_passes must be >= 1");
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
  std::string indefinite;
  pnh.param<std::string>("indefinite_model", indefinite, "refuse");
  try {
    indefinite_policy_ = parse_indefinite_policy(indefinite);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("parameter ~indefinite_model ") + e.what());
  }
  std::vector<int> roi;
  pnh.param("region_of_interest", roi, std::vector<int>{});
  roi_ = roi;
}

DeformableSimNode::DeformableSimNode(ros::NodeHandle& nh, ros::NodeHandle& pnh) : nh_(nh), pnh_(pnh) {
  read_parameters(pnh);
  // Before the cost model is calibrated: it must time the updates as they will run.
  if (set_blas_threads(blas_threads_) < 0)
    ROS_INFO("deformable_sim: the BLAS in use has no thread control; ~blas_threads has no effect");
  // Cost model for update-vs-refactor decisions (thesis 2.3.7): calibrated on this
  // machine once, then reused from the file.
  const char* ros_home = std::getenv("ROS_HOME");
  const char* home = std::getenv("HOME");
  const std::string dir = ros_home ? ros_home : std::string(home ? home : "/tmp") + "/.ros";
  std::string cost_path;
  pnh.param<std::string>("cost_model_file", cost_path, dir + "/deformable_gf_cost_model");
  load_cost_model(cost_path);
  for (int v : roi_)
    if (v < 0) throw std::invalid_argument("parameter ~region_of_interest has a negative vertex id");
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
      "contacts", 100,
      [this](const ContactConstraints::ConstPtr& m) {
        guarded("a contacts message", [&] { on_contacts(m); });
      },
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
           model_path_.c_str(), model_ ? model_->num_vertices() : 0, model_ ? model_->fixed.size() : 0,
           shear_modulus_, frame_id_.c_str(), tools_.size(), tools_.empty() ? 0.0 : haptic_rate_);
}

DeformableSimNode::~DeformableSimNode() {
  if (haptic_) haptic_->stop();
  if (pose_spinner_) pose_spinner_->stop();
}

void DeformableSimNode::load_cost_model(const std::string& path) {
  for (bool spd : {true, false}) {
    CostModel& cm = spd ? cost_spd_ : cost_general_;
    const std::string file = path + (spd ? ".spd" : ".general");
    try {
      cm = CostModel::load(file, spd);
    } catch (const std::exception&) {
      cm = CostModel::calibrate(spd);
      try {
        cm.save(file, spd);
      } catch (const std::exception& e) {
        ROS_WARN("deformable_sim: %s (the calibration is redone at the next start)", e.what());
      }
    }
  }
}

// Loads and swaps in a model; on failure nothing changes and `err` says why.
bool DeformableSimNode::load(const std::string& path, std::string& err) {
  try {
    GFModel loaded = load_model(path);
    // Forces are rendered from this compliance: an indefinite one is refused or symmetrised
    // (~indefinite_model) before anything uses it (model/model_health.h).
    const RenderingCheck health = check_model_health_for_rendering(loaded, indefinite_policy_);
    if (health.verdict != HealthVerdict::Healthy) ROS_WARN("deformable_sim: %s:\n%s", path.c_str(), health.report.c_str());
    auto model = std::make_shared<const GFModel>(std::move(loaded));
    // Constraint levels (thesis 3.4-3.6): a model of hierarchical columns has its one level;
    // a point-GF model with nested subdivision ids has levels 0..L, built from it by (3.79).
    std::unique_ptr<HierarchicalSolver> hier;
    if (!model->column_level.empty()) {
      hier = std::make_unique<HierarchicalSolver>(model, shear_modulus_);
    } else {
      int levels = model->vertex_level.empty() ? 0 : *std::max_element(model->vertex_level.begin(), model->vertex_level.end());
      std::shared_ptr<const HierarchicalBasis> basis;
      if (levels > 0) {
        try {
          const SubdivisionHierarchy h = recover_subdivision_hierarchy(model->mesh, levels);
          const int skip = h.levels() - levels;  // the file's level 0 may itself be subdivided
          std::vector<int> counts(h.level_vertex_count.begin() + skip, h.level_vertex_count.end());
          std::vector<std::array<int, 2>> parents = h.parent_edge;
          for (int v = 0; v < counts[0]; ++v) parents[v] = {-1, -1};
          basis = std::make_shared<const HierarchicalBasis>(counts, parents);
          for (int v = 0; v < model->num_vertices(); ++v)
            if (basis->vertex_level(v) != model->vertex_level[v])
              throw std::invalid_argument("the recovered level of vertex " + std::to_string(v) + " differs from the file's");
        } catch (const std::exception& e) {
          ROS_WARN("deformable_sim: the model's subdivision hierarchy cannot be recovered (%s); one constraint level", e.what());
        }
      }
      if (!basis)
        basis = std::make_shared<const HierarchicalBasis>(std::vector<int>{model->num_vertices()},
                                                          std::vector<std::array<int, 2>>(model->num_vertices(), {-1, -1}));
      hier = std::make_unique<HierarchicalSolver>(model, basis, shear_modulus_);
    }
    hier->set_gravity(gravity_, density_);  // density 0: gravity off
    hier->set_cost_models(cost_spd_, cost_general_);
    for (int l : hier->levels()) hier->solver(l);  // build every level now, not in a contact frame
    CapacitanceSolver* solver = &hier->solver(hier->finest_level());
    ContactSolution rest = solver->solve(Eigen::Matrix3Xd(3, 0));
    for (int v : roi_)
      if (v >= model->num_vertices())
        throw std::invalid_argument("the region of interest has vertex " + std::to_string(v) + " but the model has " +
                                    std::to_string(model->num_vertices()) + " vertices");
    model_ = std::move(model);
    hier_ = std::move(hier);
    solver_ = solver;
    solution_ = std::move(rest);
    deformation_.reset();
    stiffness_model_.reset();
    warm_start_.clear();
    contact_ = ContactResult();
    model_path_ = path;
    requested_level_ = finest_level();
    use_level(requested_level_);
    contact_options_.broadphase = std::make_shared<const VertexBroadphase>(*model_);
    surface_rays_ = std::make_unique<SurfaceRayCaster>(model_->mesh, model_->length_scale_m);
    object_extent_m_ = model_->length_scale_m *
        (model_->mesh.vertices.rowwise().maxCoeff() - model_->mesh.vertices.rowwise().minCoeff());
    double edges = 0;
    for (int f = 0; f < model_->mesh.num_faces(); ++f)
      for (int k = 0; k < 3; ++k)
        edges += (model_->mesh.vertices.col(model_->mesh.faces(k, f)) - model_->mesh.vertices.col(model_->mesh.faces((k + 1) % 3, f))).norm();
    mean_edge_m_ = model_->length_scale_m * edges / (3.0 * model_->mesh.num_faces());
    {
      std::lock_guard<std::mutex> lock(pose_mutex_);
      object_centre_m_ = model_->length_scale_m * 0.5 *
                         (model_->mesh.vertices.rowwise().maxCoeff() + model_->mesh.vertices.rowwise().minCoeff());
      object_size_m_ = object_extent_m_.norm();
    }
    make_probes();
    ++generation_;
    surface_dirty_ = true;
    { std::lock_guard<std::mutex> lock(pose_mutex_); poses_changed_ = true; }
    if (haptic_) haptic_->set_buffer(empty_buffer());  // no stale forces from the old model
    return true;
  } catch (const std::exception& e) {
    err = e.what();
    return false;
  }
}

void DeformableSimNode::publish_topology() {
  if (!model_) return;
  SurfaceTopology t = topology_msg(*model_, model_path_, generation_);
  t.header.stamp = ros::Time::now();
  t.header.frame_id = frame_id_;
  topology_pub_.publish(t);
  mesh_pub_.publish(shape_mesh(*model_));
}

void DeformableSimNode::start_tools(ros::NodeHandle& pnh) {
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
  if (tools_.empty()) return;
  if (static_cast<int>(tools_.size()) > kMaxHapticTools)
    throw std::invalid_argument("~tools: at most " + std::to_string(kMaxHapticTools) + " tools");
  const size_t nt = tools_.size();
  tool_pose_.assign(nt, Eigen::Isometry3d::Identity());
  tool_seen_.assign(nt, false);
  tool_stamp_.assign(nt, ros::Time());
  tool_received_.assign(nt, Clock::time_point());
  tool_stale_.assign(nt, false);
  tool_force_.assign(nt, Eigen::Vector3d::Zero());
  tool_torque_.assign(nt, Eigen::Vector3d::Zero());
  for (size_t t = 0; t < nt; ++t)
    for (const ToolPart& p : tools_[t].parts) {
      parts_.push_back(p.shape);
      part_tool_.push_back(static_cast<int>(t));
    }
  // The buffer model is trusted within a mesh spacing of its linearisation point.
  haptic_options_.max_extrapolation = max_extrapolation_param_ > 0 ? max_extrapolation_param_
                                      : mean_edge_m_ > 0           ? mean_edge_m_
                                                                   : 0.002;
  if (haptic_rate_ > 0)
    haptic_ = std::make_unique<HapticLoop>(haptic_rate_, haptic_options_, [this](const HapticOutput& o) { publish_haptic(o); });
  last_good_buffer_ = empty_buffer();
  if (broadcast_tool_frames_) tf_broadcaster_ = std::make_unique<tf2_ros::TransformBroadcaster>();
  for (size_t t = 0; t < nt; ++t)
    tool_wrench_pub_.push_back(pnh_.advertise<geometry_msgs::WrenchStamped>(tools_[t].name + "/wrench", 100));
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(tf_buffer_, nh_);
  // Pose topics: in deterministic mode on the main queue (each pose is solved in
  // order); otherwise on their own thread so that a slow solve never delays the haptic
  // loop's view of the device.
  ros::NodeHandle pose_nh(nh_);
  if (!solve_on_pose_) pose_nh.setCallbackQueue(&pose_queue_);
  make_probes();
  for (size_t t = 0; t < nt; ++t) {
    const int ti = static_cast<int>(t);
    if (!tools_[t].point_topic.empty())
      pose_subs_.push_back(pose_nh.subscribe<geometry_msgs::PointStamped>(
          tools_[t].point_topic, 100, [this, ti](const geometry_msgs::PointStamped::ConstPtr& m) { on_point(ti, m); },
          ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay()));
    if (tools_[t].pose_topic.empty()) continue;
    pose_subs_.push_back(pose_nh.subscribe<geometry_msgs::PoseStamped>(
        tools_[t].pose_topic, 100, [this, ti](const geometry_msgs::PoseStamped::ConstPtr& m) { on_pose(ti, m); },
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
    haptic_->set_buffer(empty_buffer());
    haptic_->start();
  }
  for (const ToolSpec& t : tools_)
    ROS_INFO("deformable_sim: tool '%s' (%s), frame '%s', pose from %s", t.name.c_str(),
             t.point ? "point probe" : (std::to_string(t.parts.size()) + " convex piece(s)").c_str(), t.frame.c_str(),
             !t.pose_topic.empty() ? t.pose_topic.c_str() : !t.point_topic.empty() ? t.point_topic.c_str() : "tf2");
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
