#!/usr/bin/env python3
"""Writes the elastic finger example's joint motion as a bag of sensor_msgs/JointState
on joint_states (what a robot driver publishes, robot_state_publisher turns into tf):
the knuckle at rest for 1 s, curling to --angle over 3 s onto the obstacle, held 1 s,
opened again over 1 s.

    make_finger_bag.py OUT.bag [--angle RAD] [--rate HZ]

The shipped data/finger_close.bag was made with the defaults.
"""
import argparse
import math

import rosbag
import rospy
from sensor_msgs.msg import JointState


def angle(t, a):
    keys = [(0.0, 0.0), (1.0, 0.0), (4.0, a), (5.0, a), (6.0, 0.0)]
    for (t0, q0), (t1, q1) in zip(keys, keys[1:]):
        if t <= t1:
            return q0 + (t - t0) / (t1 - t0) * (q1 - q0)
    return keys[-1][1]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--angle", type=float, default=-0.15)
    ap.add_argument("--rate", type=float, default=50.0)
    a = ap.parse_args()
    if not (a.rate > 0 and math.isfinite(a.angle) and abs(a.angle) <= 0.3):
        ap.error("--rate must be positive and --angle within the URDF limits (0.3 rad)")
    start = rospy.Time(1.0)
    with rosbag.Bag(a.out, "w") as bag:
        for k in range(int(6.0 * a.rate) + 1):
            t = k / a.rate
            m = JointState()
            m.header.seq = k
            m.header.stamp = start + rospy.Duration(t)
            m.name = ["knuckle"]
            m.position = [angle(t, a.angle)]
            bag.write("joint_states", m, m.header.stamp)


if __name__ == "__main__":
    main()
