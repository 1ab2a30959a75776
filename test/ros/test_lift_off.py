#!/usr/bin/env python3
"""rostest: the probe leaves the object in one pose step and comes back (lift_off.test).

A device driver (1 kHz) presses the sphere probe 2 mm into the top, then its pose jumps
1 mm clear of the surface (a flick, or a driver's dropped poses), moves slowly in free
space, and presses again the same way:
  - in free space the rendered force is zero (< 1 mN): nothing is felt where nothing
    is touched, however the tool left the contact;
  - frictionless elastic contact has no memory: the second press gives the same forces
    as the first at every depth (3 % of the largest + 3 mN, every 10 ms), and the same
    force holding.
"""
import sys
import time
import unittest

import numpy as np
import rospy
import rostest

import sim_client as sc

SIM = "/deformable_sim"
RADIUS = 0.008
DEPTH = 0.002
CLEAR = 0.001   # [m] above the surface after the jump
PRESS = 2.0     # [s] from CLEAR above to DEPTH deep
HOLD = 0.5      # [s]


class LiftOffTest(unittest.TestCase):
    def test_jump_out_of_contact_and_back(self):
        nodule = sc.Nodule(SIM)
        wrench = sc.WrenchLog(SIM + "/probe/wrench")
        driver = sc.Driver("/phantom/pose", rate=1000.0, sync=True)
        self.assertTrue(driver.wait_connected(60), "the node never subscribed to /phantom/pose")
        self.assertTrue(sc.wait_for(lambda: wrench.count() > 20, 60), "no haptic wrench stream")
        z_contact = nodule.z_top + RADIUS
        z_clear, z_in = z_contact + CLEAR, z_contact - DEPTH

        def press(t0):  # down from z_clear, then hold DEPTH deep
            return lambda t: (0.0, 0.0, z_clear + (z_in - z_clear) * min(max(t - t0, 0.0) / PRESS, 1.0))

        t1 = time.time() + 0.3
        driver.set(press(t1))
        driver.start()
        time.sleep(t1 + PRESS + HOLD - time.time())
        # one pose step out of contact, rest, a slow move in free space and back
        t_jump = time.time()
        driver.set(lambda t: (0.003 * min(max(t - t_jump - 0.3, 0.0), 1.0 - min(max(t - t_jump - 0.3, 0.0), 1.0)),
                              0.0, z_clear))
        time.sleep(1.3)
        t2 = time.time() + 0.05
        driver.set(press(t2))
        time.sleep(t2 + PRESS + HOLD - time.time())
        driver.stop()
        rows = [r for r in wrench.snapshot(t1) if r[0] <= t2 + PRESS + HOLD]

        # free space: every pose of the last 50 ms at least 0.1 mm clear of the surface
        ts = np.array([s[0] for s in driver.sent])
        zs = np.array([s[3] for s in driver.sent])
        free = []
        for r in rows:
            i0 = int(np.searchsorted(ts, r[0] - 0.05, side="left"))
            i1 = int(np.searchsorted(ts, r[0], side="right"))
            if i1 > i0 and float(zs[i0:i1].min()) > z_contact + 1e-4:
                free.append(r)
        self.assertGreater(len(free), 500, "only %d wrenches with the probe clear of the object" % len(free))
        worst = max(free, key=lambda r: sc.norm(r[2:5]))
        self.assertLess(sc.norm(worst[2:5]), 1e-3,
                        "%.3f s after the jump out of contact, clear of the object, the force is (%.4f, %.4f, %.4f) N"
                        % ((worst[0] - t_jump,) + tuple(worst[2:5])))

        # the second press against the first, at the same time from its start
        first = [r for r in rows if t1 <= r[0] <= t1 + PRESS + HOLD]
        second = [r for r in rows if t2 <= r[0] <= t2 + PRESS + HOLD]
        self.assertTrue(len(first) > 1000 and len(second) > 1000, "too few wrenches while pressing")
        f_max = max(sc.norm(r[2:5]) for r in first)
        self.assertGreater(f_max, 0.01, "pressing 2 mm deep gives only %.4f N" % f_max)
        ts1 = np.array([r[0] - t1 for r in first])
        ts2 = np.array([r[0] - t2 for r in second])
        worst = (0.0, 0.0, None, None)
        for u in np.arange(0.0, PRESS + HOLD, 0.01):
            a = first[int(np.argmin(np.abs(ts1 - u)))]
            b = second[int(np.argmin(np.abs(ts2 - u)))]
            d = sc.norm([x - y for x, y in zip(a[2:5], b[2:5])])
            if d > worst[0]:
                worst = (d, u, a[2:5], b[2:5])
        rospy.loginfo("second press: largest difference %.4f N at %.2f s (largest force %.4f N)", worst[0],
                      worst[1], f_max)
        self.assertLess(worst[0], 0.03 * f_max + 0.003,
                        "%.2f s into the press the force is (%.4f, %.4f, %.4f) N the first time and "
                        "(%.4f, %.4f, %.4f) N after the jump out of contact: |difference| %.4f N, largest %.4f N"
                        % ((worst[1],) + tuple(worst[2]) + tuple(worst[3]) + (worst[0], f_max)))
        hold1 = sc.median([r[4] for r in first if r[0] > t1 + PRESS + 0.2])
        hold2 = sc.median([r[4] for r in second if r[0] > t2 + PRESS + 0.2])
        self.assertLess(abs(hold2 - hold1), 0.03 * hold1, "holding 2 mm deep: %.4f N, after the jump %.4f N"
                        % (hold1, hold2))


if __name__ == "__main__":
    rospy.init_node("test_lift_off")
    rostest.rosrun("deformable_gf", "test_lift_off", LiftOffTest, sys.argv)
