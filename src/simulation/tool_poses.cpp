#include "deformable_gf/simulation/tool_poses.h"

#include <cmath>
#include <cstdio>
#include <utility>

namespace deformable_gf {

bool in_object_frame(const std::string& frame, const std::string& object_frame) {
  return frame.empty() || frame == object_frame;
}

std::optional<Eigen::Isometry3d> pose_from_quaternion(const Eigen::Vector3d& t, Eigen::Quaterniond q) {
  if (!t.allFinite() || !q.coeffs().allFinite()) return std::nullopt;
  if (!(std::abs(q.norm() - 1.0) <= 1e-3)) return std::nullopt;
  q.normalize();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = q.toRotationMatrix();
  pose.translation() = t;
  return pose;
}

ToolPoses::ToolPoses(Simulation& sim, std::vector<ToolSpec> tools, std::string object_frame, double tf_timeout)
    : sim_(sim), tools_(std::move(tools)), object_frame_(std::move(object_frame)), tf_timeout_(tf_timeout),
      applied_stamp_(tools_.size(), -1.0) {}

void ToolPoses::set(int tool, const Eigen::Isometry3d& pose, double time) {
  sim_.set_tool_pose(tool, pose, time);
  if (haptic_) haptic_->set_pose(tool, ToolPose{pose.translation(), pose.linear(), true});
}

std::string ToolPoses::newest_transform_refusal(const std::string& frame, double pose_stamp, double transform_stamp) const {
  const double gap = std::abs(pose_stamp - transform_stamp);
  if (transform_stamp == 0 || pose_stamp == 0 || !(gap > tf_timeout_)) return "";
  return "the newest transform " + frame + " -> " + object_frame_ + " is " + std::to_string(gap) +
         " s from the pose's stamp (> ~tf_timeout)";
}

std::string ToolPoses::apply_transform(int tool, const Eigen::Isometry3d& pose, double stamp, double now, double time) {
  const ToolSpec& spec = tools_.at(tool);
  const double age = now - stamp;
  if (stamp != 0 && age > tf_timeout_) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.2f", age);
    return "transform " + spec.frame + " -> " + object_frame_ + " is " + buf + " s old (> ~tf_timeout)";
  }
  // a fresh transform keeps the tool alive even when it does not move
  if (applied_stamp_[tool] != stamp || !sim_.refresh_tool_if_at(tool, pose, time)) sim_.set_tool_pose(tool, pose, time);
  applied_stamp_[tool] = stamp;
  if (haptic_) haptic_->set_pose(tool, ToolPose{pose.translation(), pose.linear(), true});
  return "";
}

std::vector<int> ToolPoses::frames_to_broadcast() const {
  std::vector<int> out;
  for (int t = 0; t < static_cast<int>(tools_.size()); ++t)
    if (sim_.tool_seen(t) && !sim_.tool_stale(t) && !tools_[t].from_tf() && tools_[t].frame != object_frame_)
      out.push_back(t);
  return out;
}

}  // namespace deformable_gf
