#!/usr/bin/env python3
"""Publishes an object's registered rest pose as a static transform (tf2), for
launch/record_probing.launch: the bag then holds the registration it was recorded with.

ROS parameters (private): ~pose ("x y z roll pitch yaw", metres and radians; rotation
Rz(yaw) Ry(pitch) Rx(roll), as gf_bag_to_measurements --object-pose), ~parent (default
world), ~child (default deformable_object).
"""
import math
import sys

import rospy
import tf2_ros
from geometry_msgs.msg import TransformStamped


def quaternion(roll, pitch, yaw):
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy)


def main():
    rospy.init_node("publish_rest_pose")
    text = str(rospy.get_param("~pose", ""))
    try:
        v = [float(x) for x in text.replace(",", " ").split()]
    except ValueError:
        v = []
    if len(v) != 6 or not all(math.isfinite(x) for x in v):
        rospy.logfatal("~pose must be 'x y z roll pitch yaw' (6 numbers), got '%s'", text)
        sys.exit(1)
    t = TransformStamped()
    t.header.stamp = rospy.Time.now()
    t.header.frame_id = rospy.get_param("~parent", "world")
    t.child_frame_id = rospy.get_param("~child", "deformable_object")
    t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = v[:3]
    q = quaternion(*v[3:])
    t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z, t.transform.rotation.w = q
    broadcaster = tf2_ros.StaticTransformBroadcaster()
    broadcaster.sendTransform(t)
    rospy.spin()


if __name__ == "__main__":
    main()
