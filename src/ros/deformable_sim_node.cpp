// deformable_sim: the ROS face of the CMA. Thin: parse, convert, call core, publish.
//
// Contact forces are solved for every ContactConstraints message (haptic path:
// O(s^3) factor only when the constrained set changes, then O(s^2)); the full
// deformed surface (O(n s)) is summed only at publish_rate and only while someone
// subscribes to it (graphics path).
#include <deformable_gf/LoadModel.h>
#include <deformable_gf/SolveStats.h>
#include <geometry_msgs/WrenchStamped.h>
#include <ros/ros.h>

#include <chrono>
#include <cstdlib>
#include <memory>

#include "deformable_gf/cma/incremental_deformation.h"
#include "deformable_gf/model/model_file.h"
#include "ros_conversions.h"

namespace deformable_gf {

class DeformableSimNode {
 public:
  explicit DeformableSimNode(ros::NodeHandle& nh, ros::NodeHandle& pnh) : nh_(nh) {
    pnh.param<std::string>("model_path", model_path_, "");
    pnh.param<std::string>("frame_id", frame_id_, "deformable_object");
    pnh.param("shear_modulus", shear_modulus_, 1.0e4);
    pnh.param("publish_rate", publish_rate_, 30.0);
    pnh.param("density", density_, 0.0);
    std::vector<double> g;
    pnh.param("gravity", g, std::vector<double>{0.0, 0.0, -9.81});
    if (g.size() != 3) throw std::invalid_argument("parameter ~gravity must be a list of 3 numbers [m/s^2]");
    gravity_ << g[0], g[1], g[2];
    if (model_path_.empty()) model_path_ = DGF_DEFAULT_MODEL;
    if (!(shear_modulus_ > 0) || !std::isfinite(shear_modulus_))
      throw std::invalid_argument("parameter ~shear_modulus must be a positive number of pascals, got " +
                                  std::to_string(shear_modulus_));
    if (!(publish_rate_ >= 0) || !std::isfinite(publish_rate_))
      throw std::invalid_argument("parameter ~publish_rate must be >= 0 Hz (0: publish every solve), got " +
                                  std::to_string(publish_rate_));
    // Cost model for update-vs-refactor decisions (thesis 2.3.7): calibrated on this
    // machine once, then reused from the file.
    std::string cost_path;
    const char* ros_home = std::getenv("ROS_HOME");
    const char* home = std::getenv("HOME");
    const std::string dir = ros_home ? ros_home : std::string(home ? home : "/tmp") + "/.ros";
    pnh.param<std::string>("cost_model_file", cost_path, dir + "/deformable_gf_cost_model");
    load_cost_model(cost_path);
    std::string err;
    if (!load(model_path_, err)) throw std::runtime_error(err);

    wrench_pub_ = nh_.advertise<geometry_msgs::WrenchStamped>("wrench", 10);
    stats_pub_ = nh_.advertise<SolveStats>("solve_stats", 10);
    surface_pub_ = nh_.advertise<DeformedSurface>("deformed_surface", 2);
    marker_pub_ = nh_.advertise<visualization_msgs::Marker>("surface_marker", 2);
    topology_pub_ = nh_.advertise<SurfaceTopology>("surface_topology", 1, /*latch=*/true);
    publish_topology();
    contacts_sub_ = nh_.subscribe("contacts", 100, &DeformableSimNode::on_contacts, this,
                                  ros::TransportHints().tcpNoDelay());
    load_srv_ = nh_.advertiseService("load_model", &DeformableSimNode::on_load_model, this);
    if (publish_rate_ > 0)
      timer_ = nh_.createTimer(ros::Duration(1.0 / publish_rate_), [this](const ros::TimerEvent&) {
        if (surface_dirty_) publish_surface();
      });
    ROS_INFO("deformable_sim: model %s (%d vertices, %zu fixed), G = %g Pa, frame '%s'",
             model_path_.c_str(), model_->num_vertices(), model_->fixed.size(), shear_modulus_,
             frame_id_.c_str());
  }

 private:
  using Clock = std::chrono::steady_clock;
  static double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

  void load_cost_model(const std::string& path) {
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
  bool load(const std::string& path, std::string& err) {
    try {
      auto model = std::make_shared<const GFModel>(load_model(path));
      auto solver = std::make_unique<CapacitanceSolver>(model, shear_modulus_);
      solver->set_gravity(gravity_, density_);  // density 0: gravity off
      solver->set_cost_model(model->reciprocal() ? cost_spd_ : cost_general_);
      ContactSolution rest = solver->solve(Eigen::Matrix3Xd(3, 0));
      model_ = std::move(model);
      solver_ = std::move(solver);
      solution_ = std::move(rest);
      deformation_.reset();
      model_path_ = path;
      ++generation_;
      surface_dirty_ = true;
      return true;
    } catch (const std::exception& e) {
      err = e.what();
      return false;
    }
  }

  void publish_topology() {
    SurfaceTopology t = topology_msg(*model_, model_path_, generation_);
    t.header.stamp = ros::Time::now();
    t.header.frame_id = frame_id_;
    topology_pub_.publish(t);
  }

  void on_contacts(const ContactConstraints::ConstPtr& msg) {
    ContactInput in;
    std::string err = contacts_from_msg(*msg, model_->num_vertices(), in);
    // Without a transform the displacements would be misread in another frame.
    if (err.empty() && !msg->header.frame_id.empty() && msg->header.frame_id != frame_id_)
      err = "contacts message in frame '" + msg->header.frame_id + "', but the object frame is '" + frame_id_ +
            "' (send it in the object frame or leave frame_id empty)";
    if (!err.empty()) {
      ROS_ERROR("deformable_sim: rejected %s; keeping the last good state", err.c_str());
      return;
    }
    SolveStats stats;
    try {
      auto t0 = Clock::now();
      stats.refactored = in.constrained != solver_->constrained();
      if (stats.refactored) solver_->set_constraints(in.constrained);
      stats.factor_seconds = since(t0);
      t0 = Clock::now();
      solution_ = solver_->solve(in.displacements, in.traction_ids, in.tractions);
      stats.force_seconds = since(t0);
    } catch (const std::exception& e) {
      ROS_ERROR("deformable_sim: rejected contacts message: %s; keeping the last good state", e.what());
      return;
    }
    stamp_ = msg->header.stamp.isZero() ? ros::Time::now() : msg->header.stamp;
    geometry_msgs::WrenchStamped w;
    w.header.stamp = stamp_;
    w.header.frame_id = frame_id_;
    w.wrench = wrench_msg(solution_);
    wrench_pub_.publish(w);
    surface_dirty_ = true;
    if (publish_rate_ <= 0) stats.deformation_seconds = publish_surface();
    stats.header = w.header;
    stats.model_generation = generation_;
    stats.constrained_vertices = static_cast<uint32_t>(in.constrained.size());
    stats.capacitance_rcond = solver_->capacitance_rcond();
    stats.wrench = w.wrench;
    stats_pub_.publish(stats);
  }

  // Sums the full deformation only if someone listens; returns its time (0 if skipped).
  double publish_surface() {
    const bool want_surface = surface_pub_.getNumSubscribers() > 0;
    const bool want_marker = marker_pub_.getNumSubscribers() > 0;
    if (!want_surface && !want_marker) return 0.0;
    const auto t0 = Clock::now();
    // Only the GF columns whose loads changed since the last publish are summed (eq. 2.21).
    const Eigen::Matrix3Xd& u = deformation_.update(*solver_, solution_);
    DeformedSurface s;
    fill_positions(*model_, u, s.positions);
    s.deformation_seconds = since(t0);
    s.header.stamp = stamp_.isZero() ? ros::Time::now() : stamp_;
    s.header.frame_id = frame_id_;
    s.model_generation = generation_;
    if (want_surface) surface_pub_.publish(s);
    if (want_marker) {
      visualization_msgs::Marker m;
      m.header = s.header;
      fill_marker(*model_, s.positions, m);
      marker_pub_.publish(m);
    }
    surface_dirty_ = false;
    return s.deformation_seconds;
  }

  bool on_load_model(LoadModel::Request& req, LoadModel::Response& res) {
    std::string err;
    if (req.path.empty()) {
      res.success = false;
      res.message = "load_model: empty path";
    } else if (load(req.path, err)) {
      res.success = true;
      res.message = "loaded " + req.path + " (" + model_->provenance.source + ")";
      publish_topology();
      ROS_INFO("deformable_sim: %s", res.message.c_str());
    } else {
      res.success = false;
      res.message = "load_model failed, keeping " + model_path_ + ": " + err;
      ROS_ERROR("deformable_sim: %s", res.message.c_str());
    }
    res.vertex_count = model_->num_vertices();
    return true;
  }

  ros::NodeHandle nh_;
  std::string model_path_, frame_id_;
  double shear_modulus_ = 1e4, publish_rate_ = 30, density_ = 0;
  Eigen::Vector3d gravity_ = Eigen::Vector3d(0, 0, -9.81);
  CostModel cost_spd_, cost_general_;
  std::shared_ptr<const GFModel> model_;
  std::unique_ptr<CapacitanceSolver> solver_;
  ContactSolution solution_;
  IncrementalDeformation deformation_;
  uint32_t generation_ = 0;
  bool surface_dirty_ = true;
  ros::Time stamp_;
  ros::Publisher wrench_pub_, stats_pub_, surface_pub_, marker_pub_, topology_pub_;
  ros::Subscriber contacts_sub_;
  ros::ServiceServer load_srv_;
  ros::Timer timer_;
};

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
