// deformable_sim: what a solve publishes (wrenches, contact state, support wrench),
// the graphics path (deformed surface) and the haptic loop's publisher.
#include <deformable_gf/ContactState.h>
#include <deformable_gf/DeformedSurface.h>
#include <geometry_msgs/WrenchStamped.h>
#include <tf2_eigen/tf2_eigen.h>
#include <visualization_msgs/Marker.h>

#include "ros_conversions.h"
#include "sim_node.h"

namespace deformable_gf {

void DeformableSimNode::publish_solve_outputs(const ros::Time& stamp) {
  geometry_msgs::WrenchStamped w;
  w.header.stamp = stamp;
  w.header.frame_id = params_.frame_id;
  w.wrench = wrench_msg(sim_->solution());
  wrench_pub_.publish(w);
  publish_seam_wrenches(stamp);
  if (!haptic_)  // without a haptic loop every solve gives each tool its wrench, within the force limit
    for (size_t t = 0; t < params_.tools.size(); ++t) {
      geometry_msgs::WrenchStamped tw;
      tw.header.stamp = stamp;
      tw.header.frame_id = params_.tools[t].frame;
      const Wrench lw = sim_->limited_tool_wrench(static_cast<int>(t), params_.haptic.safety.max_force);
      tw.wrench = wrench_msg(lw.force, lw.torque);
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
  const ContactReport r = sim_->contact_report();
  ContactState cs;
  cs.header = w.header;
  cs.model_generation = sim_->generation();
  cs.constraint_level = r.level;
  cs.frictionless = r.frictionless;
  cs.passes = r.passes;
  cs.converged = r.converged;
  cs.tool_names = r.tool_names;
  for (size_t t = 0; t < r.tool_names.size(); ++t) {
    cs.tool_origins.push_back(tf2::toMsg(r.tool_origins[t]));
    cs.tool_wrenches.push_back(wrench_msg(r.tool_force[t], r.tool_torque[t]));
  }
  cs.vertex_ids.assign(r.vertex_ids.begin(), r.vertex_ids.end());
  cs.vertex_tool.assign(r.vertex_tool.begin(), r.vertex_tool.end());
  for (Eigen::Index i = 0; i < r.vertex_forces.cols(); ++i) {
    cs.vertex_forces.emplace_back();
    tf2::toMsg(Eigen::Vector3d(r.vertex_forces.col(i)), cs.vertex_forces.back());
  }
  cs.stiffness_cols = static_cast<uint32_t>(r.contact_stiffness.cols());
  for (Eigen::Index i = 0; i < r.contact_stiffness.rows(); ++i)  // row-major, as the message says
    for (Eigen::Index c = 0; c < r.contact_stiffness.cols(); ++c) cs.contact_stiffness.push_back(r.contact_stiffness(i, c));
  for (Eigen::Index i = 0; i < r.tool_stiffness.rows(); ++i)
    for (Eigen::Index c = 0; c < r.tool_stiffness.cols(); ++c) cs.tool_stiffness.push_back(r.tool_stiffness(i, c));
  contact_state_pub_.publish(cs);
}

// Sums the deformation only if someone listens (and only for the region of interest);
// returns its time (0 if skipped).
double DeformableSimNode::publish_surface() {
  if (!sim_->has_model()) return 0.0;
  const bool want_surface = surface_pub_.getNumSubscribers() > 0;
  const bool want_marker = marker_pub_.getNumSubscribers() > 0;
  if (!want_surface && !want_marker) {
    sim_->count_skipped_deformation();
    return 0.0;
  }
  const std::vector<int>& roi = sim_->config().region_of_interest;
  const std::vector<geometry_msgs::Point> all = points_msg(sim_->deformed_positions());
  DeformedSurface s;
  if (roi.empty()) {
    s.positions = all;
  } else {
    s.vertex_ids.assign(roi.begin(), roi.end());
    for (int v : roi) s.positions.push_back(all[v]);
  }
  s.deformation_seconds = sim_->counters().last_deformation_seconds;
  s.header.stamp = stamp_.isZero() ? ros::Time::now() : stamp_;
  s.header.frame_id = params_.frame_id;
  s.model_generation = sim_->generation();
  if (want_surface) surface_pub_.publish(s);
  if (want_marker) {
    visualization_msgs::Marker m;
    m.header = s.header;
    fill_marker(sim_->model(), all, m);
    marker_pub_.publish(m);
  }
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
