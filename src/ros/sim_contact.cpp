// deformable_sim: tool poses through tf2, the contact tick, prescribed-displacement frames.
#include <deformable_gf/SolveStats.h>
#include <tf2_eigen/tf2_eigen.h>

#include "ros_conversions.h"
#include "sim_node.h"

namespace deformable_gf {

void DeformableSimNode::refuse_pose(int t, const std::string& why) {
  sim_->count_refused_pose();  // reported with the simulation's own refusals
  ROS_WARN_THROTTLE(1.0, "deformable_sim: tool '%s': %s; keeping its last good pose", params_.tools[t].tool.name.c_str(), why.c_str());
}

// Into the object frame through tf2 at the message's stamp; a stamp just ahead of the
// newest transform (a frame driven at 100-1000 Hz, a pose that arrived first) takes the
// newest transform if it is within ~tf_timeout of the stamp. Stale transforms are refused.
bool DeformableSimNode::to_object_frame(int t, const std_msgs::Header& header, Eigen::Isometry3d& pose) {
  const std::string& frame = header.frame_id;
  if (in_object_frame(frame, params_.frame_id)) return true;
  geometry_msgs::TransformStamped T;
  try {
    try {
      T = tf_buffer_.lookupTransform(params_.frame_id, frame, header.stamp, ros::Duration(0));
    } catch (const tf2::ExtrapolationException&) {
      T = tf_buffer_.lookupTransform(params_.frame_id, frame, ros::Time(0));
      const std::string why = poses_->newest_transform_refusal(frame, header.stamp.toSec(), T.header.stamp.toSec());
      if (!why.empty()) {
        refuse_pose(t, why);
        return false;
      }
    }
  } catch (const tf2::TransformException& e) {
    refuse_pose(t, "no transform " + frame + " -> " + params_.frame_id + " (" + e.what() + ")");
    return false;
  }
  pose = tf2::transformToEigen(T) * pose;
  return true;
}

void DeformableSimNode::accept_pose(int t, const std_msgs::Header& header, Eigen::Isometry3d pose) {
  try {
    if (!to_object_frame(t, header, pose)) return;
    try {
      poses_->set(t, pose, now_s());
    } catch (const std::invalid_argument& e) {  // counted by the simulation
      ROS_WARN_THROTTLE(1.0, "deformable_sim: %s; keeping its last good pose", e.what());
      return;
    }
    if (params_.solve_on_pose) solve_contact(header.stamp.isZero() ? ros::Time::now() : header.stamp);
  } catch (const std::exception& e) {  // nothing a message carries may end the node
    ++callback_errors_;
    ROS_ERROR_THROTTLE(1.0, "deformable_sim: tool '%s': pose not used: %s", params_.tools[t].tool.name.c_str(), e.what());
  }
}

void DeformableSimNode::update_tf_poses() {
  for (int t = 0; t < static_cast<int>(params_.tools.size()); ++t) {
    if (!params_.tools[t].from_tf()) continue;
    const char* name = params_.tools[t].tool.name.c_str();
    geometry_msgs::TransformStamped T;
    try {
      T = tf_buffer_.lookupTransform(params_.frame_id, params_.tools[t].frame, ros::Time(0));
    } catch (const tf2::TransformException& e) {
      ROS_WARN_THROTTLE(2.0, "deformable_sim: tool '%s': no transform %s -> %s yet (%s)", name, params_.tools[t].frame.c_str(),
                        params_.frame_id.c_str(), e.what());
      continue;
    }
    try {
      const std::string why =
          poses_->apply_transform(t, tf2::transformToEigen(T), T.header.stamp.toSec(), ros::Time::now().toSec(), now_s());
      if (!why.empty()) ROS_WARN_THROTTLE(2.0, "deformable_sim: tool '%s': %s; keeping its last good pose", name, why.c_str());
    } catch (const std::invalid_argument& e) {
      ROS_WARN_THROTTLE(2.0, "deformable_sim: %s; keeping its last good pose", e.what());
    }
  }
}

void DeformableSimNode::on_contact_timer() {
  try {
    update_tf_poses();
  } catch (const std::exception& e) {
    ++callback_errors_;
    ROS_ERROR_THROTTLE(1.0, "deformable_sim: tool poses not updated: %s", e.what());
  }
  solve_contact(ros::Time::now());
  // every tick, moved or not: a display transforms the 1 kHz wrenches at their stamps
  broadcast_tool_frames(ros::Time::now());
}

void DeformableSimNode::broadcast_tool_frames(const ros::Time& stamp) {
  // one transform per stamp: listeners warn about repeated stamps (a paused sim clock)
  if (!tf_broadcaster_ || stamp == last_tf_stamp_) return;
  last_tf_stamp_ = stamp;
  std::vector<geometry_msgs::TransformStamped> out;
  for (int t : poses_->frames_to_broadcast()) {
    geometry_msgs::TransformStamped T = tf2::eigenToTransform(sim_->tool_pose(t));
    T.header.stamp = stamp;
    T.header.frame_id = params_.frame_id;
    T.child_frame_id = params_.tools[t].frame;
    out.push_back(T);
  }
  if (!out.empty()) tf_broadcaster_->sendTransform(out);
}

void DeformableSimNode::solve_contact(const ros::Time& stamp) {
  if (!sim_->has_model()) {
    ROS_WARN_THROTTLE(5.0, "deformable_sim: no model loaded; tool poses are not solved (call ~load_model)");
    return;
  }
  StepResult r;
  try {
    r = sim_->step(now_s());
  } catch (const std::exception& e) {
    ROS_WARN_THROTTLE(1.0, "deformable_sim: contact frame not used: %s; keeping the last good state and force", e.what());
    if (haptic_) haptic_->set_buffer(sim_->haptic_buffer());  // the last good force, held
    return;
  }
  for (const std::string& w : r.warnings) ROS_WARN_THROTTLE(1.0, "deformable_sim: %s", w.c_str());
  if (!r.solved) return;
  if (haptic_) haptic_->set_buffer(sim_->haptic_buffer());
  stamp_ = stamp;
  surface_dirty_ = true;
  publish_solve_outputs(stamp);
  if (params_.publish_rate <= 0) publish_surface();
}

void DeformableSimNode::on_contacts(const ContactConstraints::ConstPtr& msg) {
  if (!sim_->has_model()) {
    ROS_WARN_THROTTLE(5.0, "deformable_sim: no model loaded; contacts message ignored (call ~load_model)");
    return;
  }
  ContactInput in;
  std::string err = contacts_from_msg(*msg, in);
  // Without a transform the displacements would be misread in another frame.
  if (err.empty() && !in_object_frame(msg->header.frame_id, params_.frame_id))
    err = "contacts message in frame '" + msg->header.frame_id + "', but the object frame is '" + params_.frame_id +
          "' (send it in the object frame or leave frame_id empty)";
  if (!err.empty()) {
    sim_->count_rejected_input();
    ROS_ERROR_THROTTLE(1.0, "deformable_sim: rejected %s; keeping the last good state", err.c_str());
    return;
  }
  PrescribedResult p;
  try {
    p = sim_->set_prescribed_contacts(in.constrained, in.displacements, in.traction_ids, in.tractions);
  } catch (const std::exception& e) {  // counted by the simulation
    ROS_ERROR_THROTTLE(1.0, "deformable_sim: rejected contacts message: %s; keeping the last good state", e.what());
    return;
  }
  stamp_ = msg->header.stamp.isZero() ? ros::Time::now() : msg->header.stamp;
  publish_solve_outputs(stamp_);
  surface_dirty_ = true;
  SolveStats stats;
  if (params_.publish_rate <= 0) stats.deformation_seconds = publish_surface();
  stats.header.stamp = stamp_;
  stats.header.frame_id = params_.frame_id;
  stats.model_generation = p.model_generation;
  stats.constraint_level = p.level;
  stats.predicted_update_seconds = p.predicted_update_seconds;
  stats.refactored = p.refactored;
  stats.factor_seconds = p.factor_seconds;
  stats.force_seconds = p.force_seconds;
  stats.constrained_vertices = static_cast<uint32_t>(p.constrained_vertices);
  stats.capacitance_rcond = p.capacitance_rcond;
  stats.wrench = wrench_msg(p.wrench.force, p.wrench.torque);
  stats_pub_.publish(stats);
}

}  // namespace deformable_gf
