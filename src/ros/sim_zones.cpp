// deformable_sim: a multizone object (~zones): the zones' frames from tf2, the union the
// Simulation runs on, and the seam wrenches.
#include <geometry_msgs/WrenchStamped.h>
#include <tf2_eigen/tf2_eigen.h>

#include "ros_conversions.h"
#include "sim_node.h"

namespace deformable_gf {

void DeformableSimNode::start_zones() {
  zoned_ = std::make_unique<ZonedObject>(params_.zones_path, params_.simulation.shear_modulus);
  // per seam what it carries, then per zone what its carrier (the link it rides on, or a rigid zone) reads
  const auto valid = [](const std::string& name) { std::string err; return ros::names::validate(name, err); };
  for (const std::string& name : zoned_->carrier_names(valid))
    seam_pubs_.push_back(pnh_.advertise<geometry_msgs::WrenchStamped>(name + "/wrench", 100));
  for (int s = 0; s < static_cast<int>(zoned_->file().seams.size()); ++s)
    ROS_INFO("deformable_sim: seam %d (%s): %s", s, zoned_->seam_name(s).c_str(), seam_pubs_[s].getTopic().c_str());
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(tf_buffer_, nh_);
  // The frames' first transforms may lag: waited for in wall time (a simulated clock may
  // not run yet). Bad zones or seams end the node here.
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(std::max(2.0, 4 * params_.tf_timeout));
  for (const std::string& f : zoned_->frames_to_look_up(params_.frame_id))
    while (!tf_buffer_.canTransform(params_.frame_id, f, ros::Time(0)) && ros::WallTime::now() < end)
      ros::WallDuration(0.01).sleep();
  update_zones();
  const double rate = params_.zone_update_rate > 0 ? params_.zone_update_rate : 1.0;  // 0: until bonded
  zone_timer_ = nh_.createTimer(ros::Duration(1.0 / rate), [this](const ros::TimerEvent&) {
    if (params_.zone_update_rate > 0 || !zoned_->current())
      guarded("updating the zones' frames", [this] { update_zones(); });
  });
}

// The zones' frame poses in the object frame; a changed configuration makes the union
// again (MultizoneSolver refactors when a relative orientation changed). A missing
// transform leaves everything as it is.
void DeformableSimNode::update_zones() {
  const auto lookup = [this](const std::string& frame) -> std::optional<Eigen::Isometry3d> {
    try {
      return tf2::transformToEigen(tf_buffer_.lookupTransform(params_.frame_id, frame, ros::Time(0)));
    } catch (const tf2::TransformException& e) {  // retried at the next update; the last union stays
      ROS_ERROR_THROTTLE(1.0, "deformable_sim: no transform from zone frame '%s' to '%s' (%s)%s", frame.c_str(),
                         params_.frame_id.c_str(), e.what(), zoned_->current() ? "; keeping the zones where they were" : "");
      return std::nullopt;
    }
  };
  if (!zoned_->update(*sim_, params_.frame_id, lookup, params_.zones_path)) return;
  model_changed();
  publish_topology();
  if (contact_timer_.isValid()) solve_contact(ros::Time::now());  // the tools' forces on the new union at once (not at start)
}

void DeformableSimNode::publish_seam_wrenches(const ros::Time& stamp) {
  if (!zoned_ || !zoned_->current()) return;
  bool wanted = false;
  for (const ros::Publisher& p : seam_pubs_) wanted = wanted || p.getNumSubscribers() > 0;
  if (!wanted) return;
  const std::vector<Wrench> w = zoned_->carrier_wrenches(sim_->solution());
  geometry_msgs::WrenchStamped m;
  m.header.stamp = stamp;
  m.header.frame_id = params_.frame_id;
  for (size_t i = 0; i < seam_pubs_.size(); ++i) {
    m.wrench = wrench_msg(w[i].force, w[i].torque);
    seam_pubs_[i].publish(m);
  }
}

}  // namespace deformable_gf
