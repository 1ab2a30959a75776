// deformable_sim: what a solve publishes (wrenches, contact state, support wrench),
// the graphics path (deformed surface) and the haptic loop's publisher.
#include <deformable_gf/ContactState.h>
#include <deformable_gf/DeformedSurface.h>
#include <geometry_msgs/WrenchStamped.h>
#include <tf2_eigen/tf2_eigen.h>
#include <visualization_msgs/Marker.h>

#include <algorithm>

#include "ros_conversions.h"
#include "sim_node.h"

namespace deformable_gf {

void DeformableSimNode::publish_solve_outputs(const ros::Time& stamp) {
  const ContactSolution& sol = sim_->solution();
  const std::vector<Eigen::Vector3d>& force = sim_->tool_force();
  const std::vector<Eigen::Vector3d>& torque = sim_->tool_torque();
  geometry_msgs::WrenchStamped w;
  w.header.stamp = stamp;
  w.header.frame_id = params_.frame_id;
  w.wrench = wrench_msg(sol);
  wrench_pub_.publish(w);
  if (!haptic_)  // without a haptic loop every solve gives each tool its wrench, within the force limit
    for (size_t t = 0; t < params_.tools.size(); ++t) {
      geometry_msgs::WrenchStamped tw;
      tw.header.stamp = stamp;
      tw.header.frame_id = params_.tools[t].frame;
      const double n = force[t].norm(), fmax = params_.haptic.safety.max_force;
      const double s = n > fmax ? fmax / n : 1.0;
      tw.wrench = wrench_msg(s * force[t], s * torque[t]);
      tool_wrench_pub_[t].publish(tw);
    }
  if (support_pub_.getNumSubscribers() > 0) {
    const SupportWrench s = sim_->support_wrench();
    geometry_msgs::WrenchStamped sw;
    sw.header = w.header;
    sw.wrench = wrench_msg(s.force, s.torque);
    support_pub_.publish(sw);
  }
  if (contact_state_pub_.getNumSubscribers() == 0) return;
  const ContactResult& contact = sim_->contact();
  ContactState cs;
  cs.header = w.header;
  cs.model_generation = sim_->generation();
  cs.constraint_level = sim_->level();
  cs.frictionless = sim_->config().contact_mode == ContactMode::Frictionless;
  cs.passes = contact.passes;
  cs.converged = contact.converged;
  const std::vector<Eigen::Vector3d>& origins = sim_->solve_origins();
  for (size_t t = 0; t < params_.tools.size(); ++t) {
    cs.tool_names.push_back(params_.tools[t].tool.name);
    // the pose the contact was solved for: the buffer model's linearisation point
    cs.tool_origins.push_back(tf2::toMsg(t < origins.size() ? origins[t] : Eigen::Vector3d::Zero()));
    cs.tool_wrenches.push_back(wrench_msg(force[t], torque[t]));
  }
  for (size_t i = 0; i < sol.constrained.size(); ++i) {
    cs.vertex_ids.push_back(sol.constrained[i]);
    cs.vertex_tool.push_back(i < contact.tool_of_vertex.size() ? std::max(0, contact.tool_of_vertex[i]) : 0);
    cs.vertex_forces.emplace_back();
    tf2::toMsg(Eigen::Vector3d(sol.nodal_forces.col(i)), cs.vertex_forces.back());
  }
  if (!sol.constrained.empty()) {
    const Eigen::MatrixXd K = sim_->solver().contact_stiffness();
    cs.stiffness_cols = static_cast<uint32_t>(K.cols());
    for (Eigen::Index r = 0; r < 3; ++r)
      for (Eigen::Index c = 0; c < K.cols(); ++c) cs.contact_stiffness.push_back(K(r, c));
    if (!params_.tools.empty() && contact.tool_of_vertex.size() == sol.constrained.size()) {
      const Eigen::MatrixXd KT = sim_->solver().translation_stiffness(contact.tool_of_vertex, static_cast<int>(params_.tools.size()));
      for (Eigen::Index r = 0; r < KT.rows(); ++r)
        for (Eigen::Index c = 0; c < KT.cols(); ++c) cs.tool_stiffness.push_back(KT(r, c));
    }
  }
  contact_state_pub_.publish(cs);
}

// Sums the deformation only if someone listens (and only for the region of interest);
// returns its time (0 if skipped).
double DeformableSimNode::publish_surface() {
  if (!sim_->has_model()) return 0.0;
  const bool want_surface = surface_pub_.getNumSubscribers() > 0;
  const bool want_marker = marker_pub_.getNumSubscribers() > 0;
  if (!want_surface && !want_marker) {
    ++deformation_skipped_;
    return 0.0;
  }
  const auto t0 = Clock::now();
  const GFModel& model = sim_->model();
  const std::vector<int>& roi = sim_->config().region_of_interest;
  std::vector<geometry_msgs::Point> all;
  fill_positions(model, sim_->deformation(), all);
  DeformedSurface s;
  if (roi.empty()) {
    s.positions = all;
  } else {
    s.vertex_ids.assign(roi.begin(), roi.end());
    for (int v : roi) s.positions.push_back(all[v]);
  }
  s.deformation_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  s.header.stamp = stamp_.isZero() ? ros::Time::now() : stamp_;
  s.header.frame_id = params_.frame_id;
  s.model_generation = sim_->generation();
  if (want_surface) surface_pub_.publish(s);
  if (want_marker) {
    visualization_msgs::Marker m;
    m.header = s.header;
    fill_marker(model, all, m);
    marker_pub_.publish(m);
  }
  graphics_stats_.record(std::chrono::duration<double>(t0.time_since_epoch()).count(), s.deformation_seconds);
  surface_dirty_ = false;
  return s.deformation_seconds;
}

void DeformableSimNode::publish_haptic(const HapticOutput& out) {
  const ros::Time stamp = ros::Time::isSimTime() ? ros::Time::now()
                                                 : ros::Time().fromNSec(static_cast<uint64_t>(out.wall_ns));
  for (int t = 0; t < out.num_tools && t < static_cast<int>(tool_wrench_pub_.size()); ++t) {
    geometry_msgs::WrenchStampedPtr w(new geometry_msgs::WrenchStamped);
    w->header.stamp = stamp;
    w->header.frame_id = params_.tools[t].frame;
    w->wrench = wrench_msg(out.force[t], out.torque[t]);
    tool_wrench_pub_[t].publish(w);
  }
}

}  // namespace deformable_gf
