// deformable_sim: tool poses, point probes, the contact solve, prescribed-displacement frames.
#include <deformable_gf/ContactState.h>
#include <deformable_gf/DeformedSurface.h>
#include <deformable_gf/SolveStats.h>
#include <geometry_msgs/WrenchStamped.h>
#include <tf2_eigen/tf2_eigen.h>
#include <visualization_msgs/Marker.h>

#include <algorithm>

#include "deformable_gf/haptics/haptic_clamp.h"
#include "deformable_gf/haptics/surface_point.h"
#include "ros_conversions.h"
#include "sim_node.h"

namespace deformable_gf {

void DeformableSimNode::on_pose(int t, const geometry_msgs::PoseStamped::ConstPtr& msg) {
  Eigen::Isometry3d pose;
  if (!pose_from_msg(msg->pose, pose)) {
    ++refused_poses_;
    ROS_WARN_THROTTLE(1.0, "deformable_sim: tool '%s': pose on %s has NaN/Inf or a quaternion whose norm is not 1 "
                      "within 1e-3; keeping its last good pose", tools_[t].name.c_str(), tools_[t].pose_topic.c_str());
    return;
  }
  accept_pose(t, msg->header, pose);
}

void DeformableSimNode::on_point(int t, const geometry_msgs::PointStamped::ConstPtr& msg) {
  const Eigen::Vector3d p(msg->point.x, msg->point.y, msg->point.z);
  if (!p.allFinite()) {
    ++refused_poses_;
    ROS_WARN_THROTTLE(1.0, "deformable_sim: tool '%s': point on %s has NaN/Inf; keeping its last good position",
                      tools_[t].name.c_str(), tools_[t].point_topic.c_str());
    return;
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = p;
  accept_pose(t, msg->header, pose);
}

// Poses farther than 1000 object sizes from the object are pose errors (a unit or frame
// mix-up, an uninitialised driver), and would overflow the geometric queries.
std::string DeformableSimNode::implausible(const Eigen::Isometry3d& pose) {
  if (!pose.matrix().allFinite()) return "it is not finite";
  Eigen::Vector3d centre;
  double size;
  {  // set by load() on the main thread; poses arrive on their own thread
    std::lock_guard<std::mutex> lock(pose_mutex_);
    centre = object_centre_m_;
    size = object_size_m_;
  }
  if (!(size > 0)) return "";  // no model yet
  const double d = (pose.translation() - centre).norm();
  if (!(d <= 1000 * size))
    return "it is " + std::to_string(d) + " m from the object, more than 1000 object sizes";
  return "";
}

// Into the object frame through tf2 at the message's stamp; a stamp just ahead of the
// newest transform (a frame driven at 100-1000 Hz, a pose that arrived first) takes the
// newest transform if it is within ~tf_timeout of the stamp. Stale transforms are refused.
bool DeformableSimNode::to_object_frame(int t, const std_msgs::Header& header, Eigen::Isometry3d& pose) {
  const std::string& frame = header.frame_id;
  if (frame.empty() || frame == frame_id_) return true;
  geometry_msgs::TransformStamped T;
  try {
    T = tf_buffer_.lookupTransform(frame_id_, frame, header.stamp, ros::Duration(0));
  } catch (const tf2::ExtrapolationException& e) {
    try {
      T = tf_buffer_.lookupTransform(frame_id_, frame, ros::Time(0));
    } catch (const tf2::TransformException& e2) {
      ++refused_poses_;
      ROS_WARN_THROTTLE(1.0, "deformable_sim: tool '%s': no transform %s -> %s (%s); keeping its last good pose",
                        tools_[t].name.c_str(), frame.c_str(), frame_id_.c_str(), e2.what());
      return false;
    }
    const double gap = std::abs((header.stamp - T.header.stamp).toSec());
    if (!T.header.stamp.isZero() && !header.stamp.isZero() && gap > tf_timeout_) {
      ++refused_poses_;
      ROS_WARN_THROTTLE(1.0, "deformable_sim: tool '%s': the newest transform %s -> %s is %.3f s from the pose's stamp "
                        "(> ~tf_timeout); keeping its last good pose", tools_[t].name.c_str(), frame.c_str(),
                        frame_id_.c_str(), gap);
      return false;
    }
  } catch (const tf2::TransformException& e) {
    ++refused_poses_;
    ROS_WARN_THROTTLE(1.0, "deformable_sim: tool '%s': no transform %s -> %s (%s); keeping its last good pose",
                      tools_[t].name.c_str(), frame.c_str(), frame_id_.c_str(), e.what());
    return false;
  }
  pose = tf2::transformToEigen(T) * pose;
  return true;
}

void DeformableSimNode::accept_pose(int t, const std_msgs::Header& header, Eigen::Isometry3d pose) {
  try {
    if (!to_object_frame(t, header, pose)) return;
    const std::string why = implausible(pose);
    if (!why.empty()) {
      ++refused_poses_;
      ROS_WARN_THROTTLE(1.0, "deformable_sim: tool '%s': pose refused: %s; keeping its last good pose",
                        tools_[t].name.c_str(), why.c_str());
      return;
    }
    {
      std::lock_guard<std::mutex> lock(pose_mutex_);
      tool_pose_[t] = pose;
      tool_seen_[t] = true;
      tool_stamp_[t] = header.stamp;
      tool_received_[t] = Clock::now();
      poses_changed_ = true;
    }
    if (haptic_) haptic_->set_pose(t, ToolPose{pose.translation(), pose.linear(), true});
    if (solve_on_pose_) solve_contact(header.stamp.isZero() ? ros::Time::now() : header.stamp);
  } catch (const std::exception& e) {  // nothing a message carries may end the node
    ++callback_errors_;
    ROS_ERROR_THROTTLE(1.0, "deformable_sim: tool '%s': pose not used: %s", tools_[t].name.c_str(), e.what());
  }
}

void DeformableSimNode::make_probes() {
  probes_.clear();
  probes_.resize(tools_.size());
  if (!model_) return;
  for (size_t t = 0; t < tools_.size(); ++t) {
    if (!tools_[t].point) continue;
    try {
      if (!stiffness_model_)
        stiffness_model_ = std::make_shared<SurfaceStiffnessModel>(model_, shear_modulus_, probe_radius_, rigid_stiffness_);
      probes_[t] = std::make_unique<PointProbe>(stiffness_model_, tools_[t].static_friction, tools_[t].kinetic_friction);
    } catch (const std::exception& e) {
      ROS_ERROR("deformable_sim: point probe '%s' cannot run on this model: %s", tools_[t].name.c_str(), e.what());
    }
  }
}

// The god object of every point probe at its device position (thesis 4.2.4), and its
// local model for the haptic loop: f(p) = -K^H(x_C) (p - x_C), i.e. f0 at p0 with K^H.
void DeformableSimNode::update_probes(const std::vector<Eigen::Isometry3d>& poses, const std::vector<bool>& seen,
                                      HapticBuffer& b) {
  for (size_t t = 0; t < probes_.size(); ++t) {
    if (!probes_[t] || !seen[t]) continue;
    const GodObjectState& st = probes_[t]->update(poses[t].translation());
    HapticToolState& h = b.tool[t];
    h = HapticToolState();
    h.p0 = poses[t].translation();
    if (!st.in_contact) continue;
    h.in_contact = true;
    h.f0 = st.device_force;
    Eigen::Matrix3d K = stiffness_model_->haptic_stiffness(st.proxy);
    if (k_max_ > 0) K = clamp_stiffness(K, k_max_);
    b.K[t * kMaxHapticTools + t] = K;
  }
}

bool DeformableSimNode::update_tf_poses() {
  bool any = false;
  for (size_t t = 0; t < tools_.size(); ++t) {
    if (!tools_[t].pose_topic.empty() || !tools_[t].point_topic.empty()) continue;
    geometry_msgs::TransformStamped T;
    try {
      T = tf_buffer_.lookupTransform(frame_id_, tools_[t].frame, ros::Time(0));
    } catch (const tf2::TransformException& e) {
      ROS_WARN_THROTTLE(2.0, "deformable_sim: tool '%s': no transform %s -> %s yet (%s)", tools_[t].name.c_str(),
                        tools_[t].frame.c_str(), frame_id_.c_str(), e.what());
      continue;
    }
    // A static transform has stamp 0 and never goes stale.
    if (!T.header.stamp.isZero() && (ros::Time::now() - T.header.stamp).toSec() > tf_timeout_) {
      ROS_WARN_THROTTLE(2.0, "deformable_sim: tool '%s': transform %s -> %s is %.2f s old (> ~tf_timeout); keeping its last good pose",
                        tools_[t].name.c_str(), tools_[t].frame.c_str(), frame_id_.c_str(),
                        (ros::Time::now() - T.header.stamp).toSec());
      continue;
    }
    const Eigen::Isometry3d pose = tf2::transformToEigen(T);
    const std::string why = implausible(pose);
    if (!why.empty()) {
      ++refused_poses_;
      ROS_WARN_THROTTLE(2.0, "deformable_sim: tool '%s': transform refused: %s; keeping its last good pose",
                        tools_[t].name.c_str(), why.c_str());
      continue;
    }
    // a fresh transform keeps the tool alive even when it does not move
    if (haptic_) haptic_->set_pose(static_cast<int>(t), ToolPose{pose.translation(), pose.linear(), true});
    std::lock_guard<std::mutex> lock(pose_mutex_);
    tool_received_[t] = Clock::now();
    if (tool_seen_[t] && tool_pose_[t].isApprox(pose, 1e-15) && tool_stamp_[t] == T.header.stamp) continue;
    tool_pose_[t] = pose;
    tool_seen_[t] = true;
    tool_stamp_[t] = T.header.stamp;
    poses_changed_ = true;
    any = true;
  }
  return any;
}

std::vector<bool> DeformableSimNode::fresh_tools(const std::vector<bool>& seen) {
  // Deterministic replay (~solve_on_pose) never drops a tool on wall time; the haptic
  // loop still fades a stale tool's force.
  std::vector<bool> fresh = seen;
  if (solve_on_pose_) return fresh;
  const auto now = Clock::now();
  std::lock_guard<std::mutex> lock(pose_mutex_);
  for (size_t t = 0; t < fresh.size(); ++t) {
    const bool stale = seen[t] && std::chrono::duration<double>(now - tool_received_[t]).count() > haptic_options_.pose_timeout;
    if (stale && !tool_stale_[t])
      ROS_WARN_THROTTLE(1.0, "deformable_sim: tool '%s': no pose for %.3f s (> ~pose_timeout); its force fades out and it leaves the contact",
               tools_[t].name.c_str(), std::chrono::duration<double>(now - tool_received_[t]).count());
    if (stale != tool_stale_[t]) poses_changed_ = true;  // solve again without (or with) it
    tool_stale_[t] = stale;
    fresh[t] = seen[t] && !stale;
  }
  return fresh;
}

void DeformableSimNode::on_contact_timer() {
  try {
    update_tf_poses();
    std::vector<bool> seen;
    {
      std::lock_guard<std::mutex> lock(pose_mutex_);
      seen = tool_seen_;
    }
    const std::vector<bool> fresh = fresh_tools(seen);  // marks tools that went stale or came back
    // every tick, moved or not: a display transforms the 1 kHz wrenches at their stamps
    std::vector<Eigen::Isometry3d> poses;
    {
      std::lock_guard<std::mutex> lock(pose_mutex_);
      poses = tool_pose_;
    }
    broadcast_tool_frames(poses, fresh, ros::Time::now());
  } catch (const std::exception& e) {
    ++callback_errors_;
    ROS_ERROR_THROTTLE(1.0, "deformable_sim: tool poses not updated: %s", e.what());
  }
  bool changed;
  {
    std::lock_guard<std::mutex> lock(pose_mutex_);
    changed = poses_changed_;
  }
  if (changed) solve_contact(ros::Time::now());
  else ++solves_skipped_unchanged_;  // nothing moved: nothing to compute
}

void DeformableSimNode::hold_haptic_force() {
  if (!haptic_) return;
  HapticBuffer held = last_good_buffer_;  // the last good force, not extrapolated
  for (auto& k : held.K) k.setZero();
  for (auto& k : held.KT) k.setZero();
  held.solve_id = ++buffer_id_;
  haptic_->set_buffer(held);
}

void DeformableSimNode::broadcast_tool_frames(const std::vector<Eigen::Isometry3d>& poses, const std::vector<bool>& seen,
                                              const ros::Time& stamp) {
  // one transform per stamp: listeners warn about repeated stamps (a paused sim clock)
  if (!tf_broadcaster_ || stamp == last_tf_stamp_) return;
  last_tf_stamp_ = stamp;
  std::vector<geometry_msgs::TransformStamped> out;
  for (size_t t = 0; t < tools_.size(); ++t) {
    // tf-driven tools' frames are someone else's; the object frame is never a tool frame
    if (!seen[t] || (tools_[t].pose_topic.empty() && tools_[t].point_topic.empty()) || tools_[t].frame == frame_id_)
      continue;
    geometry_msgs::TransformStamped T = tf2::eigenToTransform(poses[t]);
    T.header.stamp = stamp;
    T.header.frame_id = frame_id_;
    T.child_frame_id = tools_[t].frame;
    out.push_back(T);
  }
  if (!out.empty()) tf_broadcaster_->sendTransform(out);
}

void DeformableSimNode::solve_contact(const ros::Time& stamp) {
  const int previous_level = level_;
  try {
    solve_contact_unguarded(stamp);
  } catch (const std::exception& e) {
    ++rejected_;
    ROS_ERROR_THROTTLE(1.0, "deformable_sim: contact frame not used: %s; keeping the last good state", e.what());
    if (level_ != previous_level) use_level(previous_level);
    hold_haptic_force();
  }
}

void DeformableSimNode::solve_contact_unguarded(const ros::Time& stamp) {
  if (!model_) {
    ROS_WARN_THROTTLE(5.0, "deformable_sim: no model loaded; tool poses are not solved (call ~load_model)");
    return;
  }
  std::vector<Eigen::Isometry3d> poses;
  std::vector<bool> seen;
  {
    std::lock_guard<std::mutex> lock(pose_mutex_);
    poses = tool_pose_;
    seen = tool_seen_;
    for (size_t t = 0; t < seen.size(); ++t) seen[t] = seen[t] && !tool_stale_[t];  // stale tools leave the contact
    poses_changed_ = false;
  }
  // Only tools whose pose is known take part; their pieces in the object frame.
  std::vector<RigidTool> posed;
  std::vector<int> posed_tool;
  size_t k = 0;
  for (size_t t = 0; t < tools_.size(); ++t)
    for (const ToolPart& part : tools_[t].parts) {
      if (seen[t]) {
        posed.push_back(parts_[k]);
        posed.back().set_pose(poses[t] * part.part_to_link);
        posed_tool.push_back(static_cast<int>(t));
      }
      ++k;
    }
  const double L = model_->length_scale_m;
  const double max_depth = max_penetration_ > 0 ? max_penetration_ : 0.25 * object_extent_m_.maxCoeff();
  const auto t0 = Clock::now();
  std::vector<int> before = contact_.vertices;  // last frame's active set
  std::sort(before.begin(), before.end());
  ContactResult res;
  // Every frame starts at the requested level and degrades only as far as it must
  // (thesis 3.6.2): first to the finest level whose predicted capacitance update for
  // last frame's contact set fits ~max_update_seconds, then further while the contact
  // set exceeds ~max_contact_vertices. Each level has its own hierarchical CMA.
  const int previous_level = level_;
  auto keep_last_good = [&] {
    if (level_ != previous_level) use_level(previous_level);
    hold_haptic_force();
  };
  const HierarchicalSolver::LevelChoice choice =
      hier_->choose_level(requested_level_, warm_start_, max_update_seconds_, 0);
  if (!choice.within_budget) ++budget_exceeded_;
  if (choice.level < requested_level_)
    ROS_WARN_THROTTLE(1.0, "deformable_sim: predicted capacitance update %.2g s exceeds ~max_update_seconds = %.2g s at "
                      "level %d; constraint level lowered to %d", hier_->predicted_seconds(requested_level_,
                      hier_->restrict_to_level(warm_start_, requested_level_)), max_update_seconds_, requested_level_,
                      choice.level);
  if (level_ != choice.level) use_level(choice.level);
  for (;;) {
    res = solve_unilateral_contact(*solver_, posed, contact_options_, warm_start_);
    if (static_cast<int>(res.vertices.size()) <= max_contact_vertices_) break;
    ++budget_exceeded_;
    if (level_ == 0) {
      ROS_WARN_THROTTLE(1.0, "deformable_sim: %zu contact vertices exceed ~max_contact_vertices = %d at the coarsest "
                        "constraint level; keeping the last good state", res.vertices.size(), max_contact_vertices_);
      keep_last_good();
      return;
    }
    use_level(level_ - 1);  // graceful degradation (thesis 3.6.2): coarser hierarchical constraints
    ROS_WARN_THROTTLE(1.0, "deformable_sim: %zu contact vertices exceed ~max_contact_vertices = %d; constraint level "
                      "lowered to %d", res.vertices.size(), max_contact_vertices_, level_);
  }
  // A tool deep inside the object is outside linear elasticity (and usually a pose error):
  // its origin inside and far from the surface (Bullet ray and distance queries), or a
  // vertex deep inside it along its normal.
  double depth = res.max_depth;
  for (size_t t = 0; t < tools_.size(); ++t) {
    if (!seen[t]) continue;
    const Eigen::Vector3d o = poses[t].translation();
    if (!surface_rays_->contains(o)) continue;
    const auto c = surface_rays_->closest_point(o, max_depth);
    // no surface point within max_depth: deeper than that (the value is only compared)
    depth = std::max(depth, c ? (L * surface_position(model_->mesh, *c) - o).norm() : 2 * max_depth);
  }
  if (depth > max_depth) {
    ++rejected_;
    ++refused_poses_;
    ROS_WARN_THROTTLE(1.0, "deformable_sim: a tool is %.4f m deep inside the object, more than %.4f m (~max_penetration); "
                      "keeping the last good state and force", depth, max_depth);
    keep_last_good();
    return;
  }
  last_solve_seconds_ = since(t0);
  std::vector<int> after = res.vertices;
  std::sort(after.begin(), after.end());
  // the same set (and, frictionless, the same object normals): C^-1 is reused as it is
  if (!after.empty() && after == before) ++refactor_skipped_;
  ++solves_;
  if (!res.vertices.empty()) {
    ++contact_solves_;
    if (!res.converged) {
      ++unconverged_;
      ROS_WARN_THROTTLE(1.0, "deformable_sim: contact active set not converged in %d passes (%d vertices infeasible); "
                        "using the last pass", res.passes, res.infeasible);
    }
  }
  solve_stats_.record(std::chrono::duration<double>(t0.time_since_epoch()).count(), last_solve_seconds_);

  // per-tool view: pieces -> tools
  std::vector<int> tool_of_vertex(res.vertices.size(), -1);
  for (size_t i = 0; i < res.vertices.size(); ++i)
    if (res.tool_of_vertex[i] >= 0) tool_of_vertex[i] = posed_tool[res.tool_of_vertex[i]];
  std::vector<Eigen::Vector3d> origins;
  for (const auto& P : poses) origins.push_back(P.translation());
  HapticBuffer buffer = make_haptic_buffer(*solver_, res.solution, tool_of_vertex, origins, k_max_);
  update_probes(poses, seen, buffer);
  buffer.solve_id = ++buffer_id_;
  last_good_buffer_ = buffer;
  if (haptic_) haptic_->set_buffer(buffer);
  std::vector<Eigen::Vector3d> f(tools_.size()), tau(tools_.size());
  render_haptic_buffer(buffer, origins.data(), f.data(), tau.data());  // at the solve pose: exact
  for (size_t t = 0; t < tools_.size(); ++t) {
    tool_force_[t] = poses[t].linear().transpose() * f[t];
    tool_torque_[t] = poses[t].linear().transpose() * tau[t];
  }
  res.tool_of_vertex = tool_of_vertex;
  solve_origins_ = origins;
  contact_ = std::move(res);
  warm_start_ = contact_.vertices;
  solution_ = contact_.solution;
  stamp_ = stamp;
  surface_dirty_ = true;
  publish_solve_outputs(stamp);
  if (publish_rate_ <= 0) publish_surface();
}

void DeformableSimNode::on_contacts(const ContactConstraints::ConstPtr& msg) {
  if (!model_) {
    ROS_WARN_THROTTLE(5.0, "deformable_sim: no model loaded; contacts message ignored (call ~load_model)");
    return;
  }
  ContactInput in;
  std::string err = contacts_from_msg(*msg, model_->num_vertices(), in);
  // Displacements beyond the object's size are outside linear elasticity (and usually
  // a unit error); they would be rendered as enormous forces.
  const double size = object_extent_m_.norm();
  for (Eigen::Index i = 0; err.empty() && i < in.displacements.cols(); ++i)
    if (in.displacements.col(i).norm() > size)
      err = "contacts message: displacement of vertex " + std::to_string(in.constrained[i]) + " is " +
            std::to_string(in.displacements.col(i).norm()) + " m, larger than the object (" + std::to_string(size) + " m)";
  for (Eigen::Index i = 0; err.empty() && i < in.tractions.cols(); ++i)
    if (in.tractions.col(i).norm() > 1e3 * shear_modulus_)
      err = "contacts message: traction at vertex " + std::to_string(in.traction_ids[i]) + " is " +
            std::to_string(in.tractions.col(i).norm()) + " Pa, more than 1000 shear moduli";
  // Without a transform the displacements would be misread in another frame.
  if (err.empty() && !msg->header.frame_id.empty() && msg->header.frame_id != frame_id_)
    err = "contacts message in frame '" + msg->header.frame_id + "', but the object frame is '" + frame_id_ +
          "' (send it in the object frame or leave frame_id empty)";
  if (err.empty() && !tools_.empty())
    err = "contacts message while ~tools are configured (the tools' contact owns the constraints)";
  if (!err.empty()) {
    ++rejected_;
    ROS_ERROR_THROTTLE(1.0, "deformable_sim: rejected %s; keeping the last good state", err.c_str());
    return;
  }
  SolveStats stats;
  const int previous_level = level_;
  try {
    // the level in force: the requested one, or coarser when the predicted update is over
    // ~max_update_seconds (3.6.2); a coarser level keeps the constraints at its own nodes
    const HierarchicalSolver::LevelChoice choice =
        hier_->choose_level(requested_level_, in.constrained, max_update_seconds_, 0);
    if (!choice.within_budget) ++budget_exceeded_;
    if (level_ != choice.level) use_level(choice.level);
    stats.predicted_update_seconds = choice.predicted_seconds;
    const std::vector<char> nodes = hier_->level_mask(level_);
    std::vector<int> S;
    Eigen::Matrix3Xd u(3, 0);
    for (size_t i = 0; i < in.constrained.size(); ++i)
      if (nodes[in.constrained[i]] || !model_->is_free(in.constrained[i])) {  // fixed: refused with the reason below
        S.push_back(in.constrained[i]);
        u.conservativeResize(3, u.cols() + 1);
        u.col(u.cols() - 1) = in.displacements.col(i);
      }
    auto t0 = Clock::now();
    stats.refactored = S != solver_->constrained();
    if (stats.refactored) solver_->set_constraints(S);
    stats.factor_seconds = since(t0);
    last_update_seconds_ = stats.factor_seconds;
    t0 = Clock::now();
    solution_ = solver_->solve(u, in.traction_ids, in.tractions);
    stats.force_seconds = since(t0);
    last_solve_seconds_ = stats.factor_seconds + stats.force_seconds;
    stats.constrained_vertices = static_cast<uint32_t>(S.size());
  } catch (const std::exception& e) {
    ++rejected_;
    if (level_ != previous_level) use_level(previous_level);
    ROS_ERROR_THROTTLE(1.0, "deformable_sim: rejected contacts message: %s; keeping the last good state", e.what());
    return;
  }
  ++solves_;
  solve_stats_.record(std::chrono::duration<double>(Clock::now().time_since_epoch()).count(), last_solve_seconds_);
  stamp_ = msg->header.stamp.isZero() ? ros::Time::now() : msg->header.stamp;
  contact_ = ContactResult();
  publish_solve_outputs(stamp_);
  surface_dirty_ = true;
  if (publish_rate_ <= 0) stats.deformation_seconds = publish_surface();
  stats.header.stamp = stamp_;
  stats.header.frame_id = frame_id_;
  stats.model_generation = generation_;
  stats.constraint_level = level_;
  stats.capacitance_rcond = solver_->capacitance_rcond();
  stats.wrench = wrench_msg(solution_);
  stats_pub_.publish(stats);
}

}  // namespace deformable_gf
