// deformable_sim: services and diagnostics.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <tf2_eigen/tf2_eigen.h>

#include <sstream>

#include "sim_node.h"

namespace deformable_gf {

bool DeformableSimNode::on_load_model(LoadModel::Request& req, LoadModel::Response& res) {
  std::string err;
  res.success = false;
  if (req.path.empty()) {
    res.message = "load_model: empty path";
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
  const int finest = sim_->finest_level();
  res.finest_level = finest;
  try {
    sim_->set_constraint_level(req.level);  // in force from the next solve on (re-solved at the next contact tick)
    const int l = sim_->requested_level();
    res.success = true;
    res.message = "constraint level " + std::to_string(l) + " of 0.." + std::to_string(finest) +
                  (l < finest ? ": hierarchical constraints (thesis 3.4)" : ": point constraints");
  } catch (const std::invalid_argument& e) {
    res.success = false;
    res.message = std::string(e.what()) + (req.level < -1 ? " (levels are 0.." + std::to_string(finest) + ", -1: finest)" : "");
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
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        res.stiffness[3 * r + c] = q->stiffness(r, c);
        res.haptic_stiffness[3 * r + c] = q->haptic_stiffness(r, c);
      }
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
  Diagnostics d = sim_->diagnostics(haptic_stale);
  auto& kv = d.values;
  auto num = [](double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  };
  if (sim_->has_model()) {
    const LoopStats::Summary ss = solve_stats_.summary(), gs = graphics_stats_.summary();
    kv.emplace_back("contact solve rate [Hz]", num(ss.rate_hz));
    kv.emplace_back("contact solve p50 [ms]", num(1e3 * ss.p50));
    kv.emplace_back("contact solve p99 [ms]", num(1e3 * ss.p99));
    kv.emplace_back("skipped: global deformation (no mesh subscriber)", std::to_string(deformation_skipped_));
    kv.emplace_back("graphics (deformation) rate [Hz]", num(gs.rate_hz));
    kv.emplace_back("deformation p50 [ms]", num(1e3 * gs.p50));
    kv.emplace_back("deformation p99 [ms]", num(1e3 * gs.p99));
    kv.emplace_back("callback errors", std::to_string(callback_errors_));
    if (haptic_) haptic_->diagnostics(kv, d.problems);
  }
  std::vector<std::string> problems = d.problems;  // "no model loaded" first
  for (size_t i = 0; i < params_.tool_problems.size(); ++i)
    problems.insert(problems.begin() + (sim_->has_model() ? i : i + 1), "tool left out: " + params_.tool_problems[i]);
  for (const auto& [key, value] : kv) {
    diagnostic_msgs::KeyValue p;
    p.key = key;
    p.value = value;
    st.values.push_back(p);
  }
  st.level = !sim_->has_model() ? diagnostic_msgs::DiagnosticStatus::ERROR
             : problems.empty() ? diagnostic_msgs::DiagnosticStatus::OK
                                : diagnostic_msgs::DiagnosticStatus::WARN;
  st.message = problems.empty() ? "ok" : problems.front();
  arr.status.push_back(st);
  diag_pub_.publish(arr);
}

}  // namespace deformable_gf
