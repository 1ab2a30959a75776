// deformable_sim: what a solve publishes (wrenches, contact state, support wrench),
// the graphics path (deformed surface) and the haptic loop's publisher.
#include <deformable_gf/ContactState.h>
#include <deformable_gf/DeformedSurface.h>
#include <geometry_msgs/WrenchStamped.h>
#include <visualization_msgs/Marker.h>

#include <algorithm>

#include "ros_conversions.h"
#include "sim_node.h"

namespace deformable_gf {

void DeformableSimNode::publish_solve_outputs(const ros::Time& stamp) {
  geometry_msgs::WrenchStamped w;
  w.header.stamp = stamp;
  w.header.frame_id = frame_id_;
  w.wrench = wrench_msg(solution_);
  wrench_pub_.publish(w);
  if (!haptic_)  // without a haptic loop every solve gives each tool its wrench, within the force limit
    for (size_t t = 0; t < tools_.size(); ++t) {
      geometry_msgs::WrenchStamped tw;
      tw.header.stamp = stamp;
      tw.header.frame_id = tools_[t].frame;
      const double n = tool_force_[t].norm(), fmax = haptic_options_.safety.max_force;
      const double s = n > fmax ? fmax / n : 1.0;
      tw.wrench = wrench_msg(s * tool_force_[t], s * tool_torque_[t]);
      tool_wrench_pub_[t].publish(tw);
    }
  if (support_pub_.getNumSubscribers() > 0) {
    // what a force/torque sensor under the support reads: the force the object exerts on it
    const Eigen::Matrix3Xd p = solver_->support_tractions(solution_);
    const double L = model_->length_scale_m;
    Eigen::Vector3d F = Eigen::Vector3d::Zero(), T = Eigen::Vector3d::Zero();
    for (size_t j = 0; j < model_->fixed.size(); ++j) {
      const int v = model_->fixed[j];
      const Eigen::Vector3d fj = -model_->areas(v) * L * L * p.col(j);
      F += fj;
      T += (L * model_->mesh.vertices.col(v)).cross(fj);
    }
    geometry_msgs::WrenchStamped sw;
    sw.header = w.header;
    sw.wrench = wrench_msg(F, T);
    support_pub_.publish(sw);
  }
  if (contact_state_pub_.getNumSubscribers() > 0) {
    ContactState cs;
    cs.header = w.header;
    cs.model_generation = generation_;
    cs.constraint_level = level_;
    cs.frictionless = contact_options_.mode == ContactMode::Frictionless;
    cs.passes = contact_.passes;
    cs.converged = contact_.converged;
    for (size_t t = 0; t < tools_.size(); ++t) {
      cs.tool_names.push_back(tools_[t].name);
      // the pose the contact was solved for: the buffer model's linearisation point
      geometry_msgs::Point o;
      const Eigen::Vector3d p = t < solve_origins_.size() ? solve_origins_[t] : Eigen::Vector3d::Zero();
      o.x = p.x();
      o.y = p.y();
      o.z = p.z();
      cs.tool_origins.push_back(o);
      cs.tool_wrenches.push_back(wrench_msg(tool_force_[t], tool_torque_[t]));
    }
    for (size_t i = 0; i < solution_.constrained.size(); ++i) {
      cs.vertex_ids.push_back(solution_.constrained[i]);
      cs.vertex_tool.push_back(i < contact_.tool_of_vertex.size() ? std::max(0, contact_.tool_of_vertex[i]) : 0);
      geometry_msgs::Vector3 v;
      v.x = solution_.nodal_forces(0, i);
      v.y = solution_.nodal_forces(1, i);
      v.z = solution_.nodal_forces(2, i);
      cs.vertex_forces.push_back(v);
    }
    if (!solution_.constrained.empty()) {
      const Eigen::MatrixXd K = solver_->contact_stiffness();
      cs.stiffness_cols = static_cast<uint32_t>(K.cols());
      for (Eigen::Index r = 0; r < 3; ++r)
        for (Eigen::Index c = 0; c < K.cols(); ++c) cs.contact_stiffness.push_back(K(r, c));
      if (!tools_.empty() && contact_.tool_of_vertex.size() == solution_.constrained.size()) {
        const Eigen::MatrixXd KT = solver_->translation_stiffness(contact_.tool_of_vertex, static_cast<int>(tools_.size()));
        for (Eigen::Index r = 0; r < KT.rows(); ++r)
          for (Eigen::Index c = 0; c < KT.cols(); ++c) cs.tool_stiffness.push_back(KT(r, c));
      }
    }
    contact_state_pub_.publish(cs);
  }
}

// Sums the deformation only if someone listens, and only for the region of interest;
// returns its time (0 if skipped).
double DeformableSimNode::publish_surface() {
  if (!model_) return 0.0;
  const bool want_surface = surface_pub_.getNumSubscribers() > 0;
  const bool want_marker = marker_pub_.getNumSubscribers() > 0;
  if (!want_surface && !want_marker) {
    ++deformation_skipped_;
    return 0.0;
  }
  const auto t0 = Clock::now();
  DeformedSurface s;
  std::vector<geometry_msgs::Point> all;
  Eigen::Matrix3Xd full;
  if (roi_.empty()) {
    // Only the GF columns whose loads changed since the last publish are summed (eq. 2.21).
    full = deformation_.update(*solver_, solution_);
  } else {
    const Eigen::Matrix3Xd u = solver_->displacements(solution_, roi_);  // selective (eq. 2.39)
    full = Eigen::Matrix3Xd::Zero(3, model_->num_vertices());
    for (size_t i = 0; i < roi_.size(); ++i) full.col(roi_[i]) = u.col(i);
    s.vertex_ids.assign(roi_.begin(), roi_.end());
  }
  // point probes' loads (eq. 4.34), superposed: exact alone, an approximation next to
  // rigid-tool constraints (the point load does not see those constraints)
  for (const auto& p : probes_)
    if (p && p->state().in_contact) full += p->deformation();
  fill_positions(*model_, full, all);
  if (roi_.empty()) s.positions = all;
  else for (int v : roi_) s.positions.push_back(all[v]);
  s.deformation_seconds = since(t0);
  s.header.stamp = stamp_.isZero() ? ros::Time::now() : stamp_;
  s.header.frame_id = frame_id_;
  s.model_generation = generation_;
  if (want_surface) surface_pub_.publish(s);
  if (want_marker) {
    visualization_msgs::Marker m;
    m.header = s.header;
    fill_marker(*model_, all, m);
    marker_pub_.publish(m);
  }
  ++deformations_;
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
    w->header.frame_id = tools_[t].frame;
    w->wrench = wrench_msg(out.force[t], out.torque[t]);
    tool_wrench_pub_[t].publish(w);
  }
}

}  // namespace deformable_gf
