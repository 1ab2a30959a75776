// deformable_sim: services and diagnostics.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <tf2_eigen/tf2_eigen.h>

#include "sim_node.h"

namespace deformable_gf {

bool DeformableSimNode::on_load_model(LoadModel::Request& req, LoadModel::Response& res) {
  const ServiceReply r = load(req.path);
  res.success = r.success;
  res.message = r.message;
  res.vertex_count = sim_->has_model() ? sim_->model().num_vertices() : 0;
  if (!r.success) {
    ROS_ERROR("deformable_sim: %s", r.message.c_str());
    return true;
  }
  publish_topology();
  ROS_INFO("deformable_sim: %s", r.message.c_str());
  return true;
}

bool DeformableSimNode::on_set_level(SetConstraintLevel::Request& req, SetConstraintLevel::Response& res) {
  const ServiceReply r = set_level_reply(*sim_, req.level);  // in force from the next solve (re-solved at the next contact tick)
  res.success = r.success;
  res.message = r.message;
  if (!sim_->has_model()) return true;
  res.finest_level = sim_->finest_level();
  res.level = sim_->requested_level();
  return true;
}

bool DeformableSimNode::on_reset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  const ServiceReply r = reset_reply(*sim_);
  res.success = r.success;
  res.message = r.message;
  if (!r.success) return true;
  if (haptic_) haptic_->set_buffer(sim_->haptic_buffer());
  surface_dirty_ = true;
  return true;
}

bool DeformableSimNode::on_get_stiffness(GetStiffness::Request& req, GetStiffness::Response& res) {
  StiffnessQuery q;
  const ServiceReply r = stiffness_reply(*sim_, Eigen::Vector3d(req.point.x, req.point.y, req.point.z), q);
  res.success = r.success;
  res.message = r.message;
  if (!r.success) return true;
  res.surface_point = tf2::toMsg(q.surface_point);
  res.support_weight = q.support_weight;
  using RowMajor3d = Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>;  // the service's layout
  RowMajor3d(res.stiffness.data()) = q.stiffness;
  RowMajor3d(res.haptic_stiffness.data()) = q.haptic_stiffness;
  return true;
}

void DeformableSimNode::publish_diagnostics() {
  const NodeStatus s = node_status(*sim_, haptic_.get(), zoned_.get(), params_.tool_problems, callback_errors_);
  diagnostic_msgs::DiagnosticStatus st;
  st.name = ros::this_node::getName() + ": simulation";
  st.hardware_id = model_path_;
  for (const auto& [key, value] : s.diagnostics.values) {
    st.values.emplace_back();
    st.values.back().key = key;
    st.values.back().value = value;
  }
  st.level = s.level == StatusLevel::Error ? diagnostic_msgs::DiagnosticStatus::ERROR
             : s.level == StatusLevel::Warn ? diagnostic_msgs::DiagnosticStatus::WARN
                                            : diagnostic_msgs::DiagnosticStatus::OK;
  st.message = s.message;
  diagnostic_msgs::DiagnosticArray arr;
  arr.header.stamp = ros::Time::now();
  arr.status.push_back(st);
  diag_pub_.publish(arr);
}

}  // namespace deformable_gf
