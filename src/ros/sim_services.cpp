// deformable_sim: services and diagnostics.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <tf2_eigen/tf2_eigen.h>

#include "sim_node.h"

namespace deformable_gf {

bool DeformableSimNode::on_load_model(LoadModel::Request& req, LoadModel::Response& res) {
  std::string err;
  res.success = false;
  if (req.path.empty()) {
    res.message = "load_model: empty path";
  } else if (zoned_) {
    res.message = "load_model: the node runs the zone file " + params_.zones_path + "; restart it to change models";
  } else if (load(req.path, err)) {
    res.success = true;
    res.message = "loaded " + req.path + " (" + sim_->model().provenance.source + ")";
    publish_topology();
    ROS_INFO("deformable_sim: %s", res.message.c_str());
  } else {
    res.message = "load_model failed, keeping " + (sim_->has_model() ? model_path_ : std::string("no model")) + ": " + err;
    ROS_ERROR("deformable_sim: %s", res.message.c_str());
  }
  res.vertex_count = sim_->has_model() ? sim_->model().num_vertices() : 0;
  return true;
}

bool DeformableSimNode::on_set_level(SetConstraintLevel::Request& req, SetConstraintLevel::Response& res) {
  if (!sim_->has_model()) {
    res.success = false;
    res.message = "no model loaded (call ~load_model)";
    return true;
  }
  res.finest_level = sim_->finest_level();
  try {
    sim_->set_constraint_level(req.level);  // in force from the next solve on (re-solved at the next contact tick)
    res.success = true;
    res.message = sim_->describe_level(sim_->requested_level());
  } catch (const std::invalid_argument& e) {
    res.success = false;
    res.message = e.what();
  }
  res.level = sim_->requested_level();
  return true;
}

bool DeformableSimNode::on_reset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  res.success = false;
  if (!sim_->has_model()) {
    res.message = "no model loaded (call ~load_model)";
    return true;
  }
  try {
    sim_->reset();  // no constraints, no warm start, empty buffer model, finest level
  } catch (const std::exception& e) {
    res.message = std::string("reset failed: ") + e.what();
    return true;
  }
  if (haptic_) haptic_->set_buffer(sim_->haptic_buffer());
  surface_dirty_ = true;
  res.success = true;
  res.message = "reset to the rest state at constraint level " + std::to_string(sim_->level());
  return true;
}

bool DeformableSimNode::on_get_stiffness(GetStiffness::Request& req, GetStiffness::Response& res) {
  res.success = false;
  if (!sim_->has_model()) {
    res.message = "no model loaded (call ~load_model)";
    return true;
  }
  try {
    const auto q = sim_->stiffness(Eigen::Vector3d(req.point.x, req.point.y, req.point.z));
    if (!q) {
      res.message = "get_stiffness: the point is farther from the surface than the object's size";
      return true;
    }
    res.surface_point = tf2::toMsg(q->surface_point);
    res.support_weight = q->support_weight;
    using RowMajor3d = Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>;  // the service's layout
    RowMajor3d(res.stiffness.data()) = q->stiffness;
    RowMajor3d(res.haptic_stiffness.data()) = q->haptic_stiffness;
    res.success = true;
    res.message = q->support_weight > 0 ? "stiffness at the surface point closest to the query (partly on the rigid support)"
                                        : "stiffness at the surface point closest to the query";
  } catch (const std::exception& e) {
    res.message = std::string("get_stiffness failed: ") + e.what();
  }
  return true;
}

void DeformableSimNode::publish_diagnostics() {
  diagnostic_msgs::DiagnosticArray arr;
  arr.header.stamp = ros::Time::now();
  diagnostic_msgs::DiagnosticStatus st;
  st.name = ros::this_node::getName() + ": simulation";
  st.hardware_id = model_path_;
  std::vector<bool> haptic_stale(params_.tools.size(), false);
  for (size_t t = 0; haptic_ && t < haptic_stale.size(); ++t) haptic_stale[t] = haptic_->stale(static_cast<int>(t));
  Diagnostics d = sim_->diagnostics(haptic_stale, params_.tool_problems);
  if (zoned_) zoned_->diagnostics(d, zone_tf_failures_);
  if (sim_->has_model()) {
    d.values.emplace_back("callback errors", std::to_string(callback_errors_));
    if (haptic_) haptic_->diagnostics(d.values, d.problems);
  }
  for (const auto& [key, value] : d.values) {
    diagnostic_msgs::KeyValue p;
    p.key = key;
    p.value = value;
    st.values.push_back(p);
  }
  st.level = !sim_->has_model() ? diagnostic_msgs::DiagnosticStatus::ERROR
             : d.problems.empty() ? diagnostic_msgs::DiagnosticStatus::OK
                                : diagnostic_msgs::DiagnosticStatus::WARN;
  st.message = d.problems.empty() ? "ok" : d.problems.front();
  arr.status.push_back(st);
  diag_pub_.publish(arr);
}

}  // namespace deformable_gf
