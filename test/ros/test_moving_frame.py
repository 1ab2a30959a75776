#!/usr/bin/env python3
"""rostest: tool poses in a frame broadcast dynamically (moving_frame.test).

The test broadcasts deformable_object -> device_base at 500 Hz with stamps = now (a
fixed offset: translation (0.01, 0, 0.005), 30 degrees about z), as a device's base
frame would come from a robot. Its driver (500 Hz) lowers the sphere probe 2 mm into the top, scrapes
+-3 mm at 9 mm/s and lifts it clear, in deformable_object; then the same physical poses
given in device_base:
  - the device_base poses are accepted: holding, the same force as in the object frame
    (3 %); along the scrape, every 10 ms, within 3 % of its largest force + 3 mN (poses
    taken only now and then would leave the probe behind: at 9 mm/s a 10 ms lag is
    ~90 um, ~20 mN here);
  - the node broadcasts the tool frame: deformable_object -> probe_link is on TF, at
    the tool's pose in the object frame.
"""
import math
import sys
import threading
import time
import unittest

import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import TransformStamped

import sim_client as sc

SIM = "/deformable_sim"
RADIUS = 0.008
BASE_T = (0.01, 0.0, 0.005)
BASE_YAW = math.radians(30.0)


def to_base(p):
    """The object-frame point p in device_base coordinates: R^T (p - t)."""
    x, y, z = (p[i] - BASE_T[i] for i in range(3))
    c, s = math.cos(BASE_YAW), math.sin(BASE_YAW)
    return (c * x + s * y, -s * x + c * y, z)


class BaseBroadcaster:
    def __init__(self, rate=500.0):
        self.tf = tf2_ros.TransformBroadcaster()
        self.period = 1.0 / rate
        self.running = True
        self.sent = 0
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def run(self):
        T = TransformStamped()
        T.header.frame_id = sc.OBJECT_FRAME
        T.child_frame_id = "device_base"
        T.transform.translation.x, T.transform.translation.y, T.transform.translation.z = BASE_T
        T.transform.rotation.z = math.sin(0.5 * BASE_YAW)
        T.transform.rotation.w = math.cos(0.5 * BASE_YAW)
        next_t = time.time()
        while self.running and not rospy.is_shutdown():
            T.header.stamp = rospy.Time.now()
            self.tf.sendTransform(T)
            self.sent += 1
            next_t += self.period
            time.sleep(max(0.0, next_t - time.time()))

    def stop(self):
        self.running = False
        self.thread.join()


RAMP = 0.35   # [s] down into contact and back out, 3 mm each way
LIFT = 0.003  # [m] above the scrape's depth: 1 mm clear of the surface


def scrape(z):
    """Down into contact, x from -3 mm to +3 mm and back at 9 mm/s (y = -1 mm, 2 mm deep),
    and out again; u [s] from the scrape's start: before -2 RAMP and after the scrape
    + RAMP 1 mm above the surface. Gradual: no pose jumps into or out of contact.
    Returns (path, scrape duration)."""
    half = 0.006 / 0.009

    def at(u):
        if u < 0.0:  # above, coming down, holding at the start from -RAMP on
            return (-0.003, -0.001, z + LIFT * min(1.0, max(0.0, -u / RAMP - 1.0)))
        if u > 2 * half:
            return (-0.003, -0.001, z + LIFT * min(1.0, (u - 2 * half) / RAMP))
        s = u / half if u <= half else 2.0 - u / half
        return (-0.003 + 0.006 * s, -0.001, z)
    return at, 2 * half


class MovingFrameTest(unittest.TestCase):
    def run_path(self, driver, wrench, path, duration, in_base):
        """Runs the path given in deformable_object or in device_base; returns (force while
        holding at its start, wrench rows of the scrape, its start, force once out again)."""
        t0 = time.time() + 2 * RAMP + 0.05
        q = (0.0, 0.0, -math.sin(0.5 * BASE_YAW), math.cos(0.5 * BASE_YAW))  # identity in the object frame
        if in_base:
            driver.set(lambda t: to_base(path(t - t0)) + ("device_base", q))
        else:
            driver.set(lambda t: path(t - t0))
        time.sleep(max(0.0, t0 - time.time()))
        hold = wrench.settled(t0 - 0.15, n=100)
        time.sleep(duration + RAMP + 0.3)
        out = wrench.settled(time.time() - 0.1, n=50)
        return hold, [r for r in wrench.snapshot(t0) if r[0] <= t0 + duration], t0, out

    def test_pose_in_a_dynamic_frame(self):
        nodule = sc.Nodule(SIM)
        wrench = sc.WrenchLog(SIM + "/probe/wrench")
        buf = tf2_ros.Buffer()
        listener = tf2_ros.TransformListener(buf)  # noqa: F841 (kept: it owns the subscriptions)
        base = BaseBroadcaster()
        driver = sc.Driver("/phantom/pose", rate=500.0)
        self.assertTrue(driver.wait_connected(60), "the node never subscribed to /phantom/pose")
        self.assertTrue(sc.wait_for(lambda: wrench.count() > 20, 60), "no haptic wrench stream")
        path, duration = scrape(nodule.z_top + RADIUS - 0.002)
        driver.set(path(-10.0))
        driver.start()

        hold_obj, rows_obj, t_obj, out_obj = self.run_path(driver, wrench, path, duration, in_base=False)
        self.assertIsNotNone(hold_obj, "no probe wrench while holding in the object frame")
        self.assertGreater(hold_obj[2], 0.01, "2 mm deep in the object frame gives force %s" % (hold_obj,))
        self.assertLess(sc.norm(out_obj), 0.05 * sc.norm(hold_obj), "lifted 1 mm clear, the force is still %s"
                        % (out_obj,))
        hold_base, rows_base, t_base, out_base = self.run_path(driver, wrench, path, duration, in_base=True)
        rospy.loginfo("holding: object frame %s, device_base %s", hold_obj, hold_base)
        self.assertIsNotNone(hold_base, "no probe wrench while holding in device_base")
        self.assertGreater(hold_base[2], 0.5 * hold_obj[2],
                           "poses in device_base (broadcast at 500 Hz, stamps = now) are not accepted: the probe "
                           "stays lifted (force %s, object-frame force %s)" % (hold_base, hold_obj))
        diff = sc.norm([a - b for a, b in zip(hold_base, hold_obj)])
        self.assertLess(diff, 0.03 * sc.norm(hold_obj), "same pose, other frame: force %s in device_base, %s in %s"
                        % (hold_base, hold_obj, sc.OBJECT_FRAME))
        # along the path: every pose must be taken (a refused one leaves the probe behind)
        f_max = max(sc.norm(r[2:5]) for r in rows_obj)
        worst = (0.0, 0.0, None, None)
        u = 0.0
        while u <= duration:
            a = min(rows_obj, key=lambda r: abs(r[0] - t_obj - u))
            b = min(rows_base, key=lambda r: abs(r[0] - t_base - u))
            d = sc.norm([x - y for x, y in zip(a[2:5], b[2:5])])
            if d > worst[0]:
                worst = (d, u, a[2:5], b[2:5])
            u += 0.01
        rospy.loginfo("along the path: largest difference %.4f N at %.2f s (max force %.4f N)", worst[0], worst[1],
                      f_max)
        self.assertLess(worst[0], 0.03 * f_max + 0.003,
                        "along the scrape, %.2f s in, the force is (%.4f, %.4f, %.4f) N in device_base and "
                        "(%.4f, %.4f, %.4f) N in the object frame: |difference| %.4f N, largest force %.4f N"
                        % ((worst[1],) + tuple(worst[3]) + tuple(worst[2]) + (worst[0], f_max)))
        self.assertLess(sc.norm(out_base), 0.05 * sc.norm(hold_obj), "lifted 1 mm clear in device_base, the force "
                        "is still %s" % (out_base,))

        # the tool frame on TF, at the tool's object-frame pose
        p = path(-10.0)  # where the device_base run left the probe
        found = sc.wait_for(lambda: buf.can_transform(sc.OBJECT_FRAME, "probe_link", rospy.Time(0)), 5.0, 0.05)
        self.assertTrue(found, "no TF %s -> probe_link: the node does not broadcast the tool frame"
                        % sc.OBJECT_FRAME)
        T = buf.lookup_transform(sc.OBJECT_FRAME, "probe_link", rospy.Time(0))
        t, r = T.transform.translation, T.transform.rotation
        self.assertLess(sc.norm((t.x - p[0], t.y - p[1], t.z - p[2])), 1e-6,
                        "TF probe_link at (%g, %g, %g), the tool is at %s" % (t.x, t.y, t.z, p))
        self.assertGreater(abs(r.w), 1 - 1e-6, "TF probe_link rotation %s, the tool's is identity" % (r,))
        age = (rospy.Time.now() - T.header.stamp).to_sec()
        self.assertLess(age, 1.0, "TF probe_link is %.2f s old while the tool's poses stream" % age)
        driver.stop()
        base.stop()


if __name__ == "__main__":
    rospy.init_node("test_moving_frame")
    rostest.rosrun("deformable_gf", "test_moving_frame", MovingFrameTest, sys.argv)
