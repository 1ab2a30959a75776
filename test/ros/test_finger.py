#!/usr/bin/env python3
"""rostest: the elastic finger example (finger.test). While the bag curls the knuckle to
-0.15 rad and opens it again:
  - no force on the obstacle while the pad is off it (the 1.5 mm gap closes near
    -0.08 rad), then a force that pushes the obstacle away from the pad (+y), grows as the
    knuckle curls, stays bounded, and is gone once the finger has opened;
  - the knuckle's seam wrench is published with every solve and is nonzero in contact;
  - the node bonded the zones anew as the knuckle turned (unions made, seam
    refactorisations counted in the diagnostics).
"""
import os
import sys
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import JointState

import sim_client as sc

SIM = "/deformable_sim"
CLOSED = -0.15       # [rad] the bag's deepest angle
CONTACT = -0.08      # [rad] the pad meets the obstacle between this and -0.1 (1.5 mm gap, 22 mm lever)
BOUND = 5.0          # [N] far above what 1.6 mm of a G = 20 kPa pad can push


class FingerTest(unittest.TestCase):
    def test_curling_onto_the_obstacle(self):
        lock = threading.Lock()
        angle = [None]
        rows = []   # (knuckle angle, closing?, fx, fy, fz, seam |f|)
        seam = [None]
        last_angle = [0.0]

        def on_joint(m):
            if "knuckle" in m.name:
                with lock:
                    q = m.position[m.name.index("knuckle")]
                    angle[0] = (q, q <= last_angle[0] + 1e-9)
                    last_angle[0] = q

        def on_seam(m):
            with lock:
                seam[0] = sc.norm((m.wrench.force.x, m.wrench.force.y, m.wrench.force.z))

        def on_state(m):
            with lock:
                if angle[0] is None or not m.tool_wrenches:
                    return
                f = m.tool_wrenches[0].force
                rows.append((angle[0][0], angle[0][1], f.x, f.y, f.z, seam[0]))

        subs = [rospy.Subscriber("/joint_states", JointState, on_joint),
                rospy.Subscriber(SIM + "/seam/zone0_zone1/wrench", WrenchStamped, on_seam),
                rospy.Subscriber(SIM + "/contact_state", sc.ContactState, on_state)]
        start = time.time()
        # Diagnostics come once a second of simulated time, which stops with the bag:
        # listen from the start and keep the last.
        diag = sc.DiagLog(SIM)
        try:
            self.assertTrue(sc.wait_for(lambda: angle[0] is not None, 60), "no joint_states from the bag")
            self.assertTrue(sc.wait_for(lambda: angle[0][0] < CLOSED + 0.01, 60), "the knuckle never curled")
            self.assertTrue(sc.wait_for(lambda: angle[0][0] > -0.005 and not angle[0][1], 60), "the knuckle never opened")
            time.sleep(1.0)  # wall time: the last solves' answers
        finally:
            for s in subs + [diag.sub]:
                s.unregister()
        st = diag.latest[1] if diag.latest else None
        with lock:
            data = list(rows)
        self.assertGreater(len(data), 50, "too few contact states")
        table = "\n".join("  q=%+.4f %s f=(%+.4f %+.4f %+.4f) seam=%s" % (q, "closing" if c else "opening", fx, fy, fz, s)
                          for q, c, fx, fy, fz, s in data[::5])
        rospy.loginfo("finger: %d contact states\n%s\ndiagnostics: %s", len(data), table,
                      {kv.key: kv.value for kv in st.values} if st else None)
        fmax = max(sc.norm(r[2:5]) for r in data)
        self.assertLess(fmax, BOUND, "unbounded force %.3f N:\n%s" % (fmax, table))
        for q, closing, fx, fy, fz, _ in data:
            # opening, the force may lag the angle by one union (made at most 20 times a second)
            if q > CONTACT + (0 if closing else 0.03):
                self.assertLess(sc.norm((fx, fy, fz)), 1e-3, "force before the pad reaches the obstacle (q = %.3f):\n%s"
                                % (q, table))
        deep = [r for r in data if r[0] < CLOSED + 0.02]
        self.assertTrue(deep, "no contact state with the knuckle curled:\n" + table)
        for q, _, fx, fy, fz, s in deep:
            self.assertGreater(fy, 0.01, "the pad does not push the obstacle away at q = %.3f:\n%s" % (q, table))
            self.assertGreater(fy, 2 * max(abs(fx), abs(fz)), "the force is not along the pad's normal:\n" + table)
            self.assertIsNotNone(s, "no seam wrench during contact")
            self.assertGreater(s, 0, "the seam carries nothing during contact:\n" + table)
        # Grows as the knuckle curls: in the order the states came, while closing. (The
        # union is made again at most 20 times a second and lags the joint angle, by more
        # on a loaded machine, so the force is compared over time, not binned by the
        # latest angle.)
        # The closing phase is every state before the knuckle first reached its deepest
        # angle (the bag may repeat an angle while opening, which the flag takes for closing).
        deepest = next(i for i, r in enumerate(data) if r[0] < CLOSED + 0.02)
        closing = [r for r in data[:deepest + 1] if r[0] < CONTACT]
        run = 0.0
        for q, _, _, fy, _, _ in closing:
            self.assertGreater(fy, 0.9 * run - 1e-4, "the force falls to %.4f N at q = %.3f while curling:\n%s"
                               % (fy, q, table))
            run = max(run, fy)
        final = data[-1]
        self.assertLess(sc.norm(final[2:5]), 1e-3, "force left on after the finger opened:\n" + table)

        # The example's picture is written once the finger has let go.
        png = rospy.get_param("~picture", "")
        if png:
            self.assertTrue(sc.wait_for(lambda: os.path.exists(png) and os.path.getmtime(png) > start, 30),
                            "the picture %s was not written" % png)
            with open(png, "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n", png + " is not a PNG")
        self.assertIsNotNone(st, "no diagnostics")
        values = {kv.key: kv.value for kv in st.values}
        self.assertGreater(int(values.get("zone unions made", "0")), 5, values)
        self.assertGreater(int(values.get("seam refactorisations", "0")), 5, values)


if __name__ == "__main__":
    rospy.init_node("test_finger")
    rostest.rosrun("deformable_gf", "test_finger", FingerTest, sys.argv)
