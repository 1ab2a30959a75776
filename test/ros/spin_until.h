// Shared by the rostests: spin the callbacks until a condition holds or time runs out.
#pragma once

#include <ros/ros.h>

namespace deformable_gf::test {

template <class Pred>
bool spin_until(Pred pred, double seconds) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::ok() && !pred() && ros::WallTime::now() < end) {
    ros::spinOnce();
    ros::WallDuration(0.002).sleep();
  }
  ros::spinOnce();
  return pred();
}

}  // namespace deformable_gf::test
