#!/usr/bin/env python3
"""Writes a tool-pose contact sequence as a bag: a spherical probe tip (PoseStamped on
<device>/pose, metres, as a haptic device driver publishes it) comes down onto the top of
the object, scrapes across it, presses deeper and lifts off.

    make_tool_bag.py OUT.bag [--top Z] [--radius R] [--rate HZ] [--device NAME] [--frame F]

--top is the object's highest z in its frame (gf_info prints the bounding box; the
default is the embedded nodule's 0.0218966 m); --radius the probe tip radius (the URDF
probe's 0.008 m). The shipped data/probe_scrape.bag was made with the defaults.
"""
import argparse
import math

import rosbag
import rospy
from geometry_msgs.msg import PoseStamped


def path(t, top, r):
    """Tip centre at time t [s] (piecewise linear)."""
    above, depth1, depth2 = top + r + 0.003, top + r - 0.002, top + r - 0.003
    keys = [(0.0, (-0.004, 0.0, above)), (1.0, (-0.004, 0.0, depth1)), (3.0, (0.004, 0.001, depth1)),
            (3.5, (0.004, 0.001, depth2)), (4.5, (0.004, 0.001, above))]
    for (t0, p0), (t1, p1) in zip(keys, keys[1:]):
        if t <= t1:
            a = (t - t0) / (t1 - t0)
            return tuple(p0[i] + a * (p1[i] - p0[i]) for i in range(3))
    return keys[-1][1]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--top", type=float, default=0.0218966)
    ap.add_argument("--radius", type=float, default=0.008)
    ap.add_argument("--rate", type=float, default=100.0)
    ap.add_argument("--device", default="phantom")
    ap.add_argument("--frame", default="deformable_object")
    a = ap.parse_args()
    if not (a.rate > 0 and a.radius > 0 and math.isfinite(a.top)):
        ap.error("--rate and --radius must be positive and --top finite")
    n = int(4.5 * a.rate) + 1
    start = rospy.Time(1.0)
    with rosbag.Bag(a.out, "w") as bag:
        for k in range(n):
            t = k / a.rate
            m = PoseStamped()
            m.header.seq = k
            m.header.stamp = start + rospy.Duration(t)
            m.header.frame_id = a.frame
            m.pose.position.x, m.pose.position.y, m.pose.position.z = path(t, a.top, a.radius)
            m.pose.orientation.w = 1.0
            bag.write(a.device + "/pose", m, m.header.stamp)
    print("wrote %d poses on %s/pose to %s" % (n, a.device, a.out))


if __name__ == "__main__":
    main()
