#!/usr/bin/env python3
"""rostest: a slow straight press on the top of the nodule, for every simulator of
~sims (sphere and URDF probe, frictionless and sticking; press_sweep.test).

Each step sends one pose (solve_on_pose: solved in order) and waits for its contact
state, then reads the force the haptic loop renders there once it has settled:
  - contact never pulls: force_z >= 0 at every step;
  - from first contact to the refusal depth (~max_penetration) the force is positive
    and non-decreasing, within 5 % of its running maximum (no pass-through);
  - deeper than ~max_penetration the pose is refused: the rendered force is held at
    the last good value, constant, never larger (no extrapolation of the local model).
"""
import sys
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseStamped

import sim_client as sc

STEP = 0.0002          # [m] press increment
START = -0.0006        # [m] first step: 0.6 mm above contact
BEYOND = 0.0012        # [m] steps continue this far past ~max_penetration
MARGIN = 0.0003        # [m] around ~max_penetration either verdict is allowed
SETTLE = 0.02          # [s] rendered force read this long after the solve's answer
REPLY_TIMEOUT = 2.0    # [s] for the contact state of an accepted pose
REFUSED_WAIT = 0.4     # [s] a pose that may be refused has no answer to wait for
RADIUS = 0.008         # [m] probe tip radius of both tool configurations


class PressSweepTest(unittest.TestCase):
    def sweep(self, sim):
        nodule = sc.Nodule(sim)
        max_depth = nodule.max_depth(sim)
        wrench = sc.WrenchLog(sim + "/probe/wrench")
        states = sc.StateLog(sim + "/contact_state")
        pub = rospy.Publisher(sim.rsplit("/", 1)[0] + "/phantom/pose", PoseStamped, queue_size=10,
                              tcp_nodelay=True)
        try:
            self.assertTrue(sc.wait_for(lambda: pub.get_num_connections() > 0, 60),
                            sim + ": the node never subscribed to its device pose topic")
            self.assertTrue(sc.wait_for(lambda: wrench.count() > 20, 60), sim + ": no haptic wrench stream")
            self.assertTrue(sc.wait_for(lambda: states.sub.get_num_connections() > 0, 30),
                            sim + ": no contact_state publisher")
            z_contact = nodule.z_top + RADIUS
            steps = []
            d = START
            while d <= max_depth + BEYOND + 1e-9:
                stamp = rospy.Time.now()
                pub.publish(sc.pose_msg(0.0, 0.0, z_contact - d, stamp=stamp))
                must_answer = d <= max_depth - MARGIN
                sc.wait_for(lambda: states.with_stamp(stamp) is not None,
                            REPLY_TIMEOUT if must_answer else REFUSED_WAIT, 0.002)
                answer = states.with_stamp(stamp)
                t_ref = answer[0] if answer else time.time()
                rendered = wrench.settled(t_ref + SETTLE, n=10)
                self.assertIsNotNone(rendered, "%s: haptic wrench stream stopped at depth %.4f m" % (sim, d))
                solved = answer[1].tool_wrenches[0].force.z if answer and answer[1].tool_wrenches else None
                steps.append((d, rendered[2], solved, answer is not None))
                rospy.loginfo("%s d=%.4f rendered fz=%.5f solved=%s answered=%s", sim, d, rendered[2], solved,
                              answer is not None)
                d += STEP
        finally:
            wrench.close()
            states.close()
            pub.unregister()
        return steps, max_depth

    def check(self, sim, steps, max_depth):
        table = "\n".join("  d=%+.4f rendered=%.5f solved=%s answered=%s" % s for s in steps)
        where = "%s (max_penetration %.4f m):\n%s" % (sim, max_depth, table)
        for d, f, _, _ in steps:
            self.assertGreaterEqual(f, -1e-5, "contact pulls: force_z %.5f N at depth %.4f m; %s" % (f, d, where))
        inside = [s for s in steps if s[0] <= max_depth - MARGIN]
        refused = [s for s in steps if s[0] > max_depth + MARGIN]
        self.assertTrue(refused, "sweep did not pass ~max_penetration; " + where)
        for d, _, _, answered in inside:
            self.assertTrue(answered, "pose at depth %.4f m (< max_penetration) was not solved; %s" % (d, where))
        first = next((i for i, s in enumerate(inside) if s[1] > 1e-4), None)
        self.assertIsNotNone(first, "no contact force before ~max_penetration; " + where)
        self.assertLessEqual(inside[first][0], 0.0005,
                             "first contact only at depth %.4f m; %s" % (inside[first][0], where))
        run_max = 0.0
        for d, f, solved, _ in inside[first:]:
            run_max = max(run_max, f)
            self.assertGreater(f, 0.95 * run_max,
                               "rendered force drops to %.5f N at depth %.4f m (running max %.5f N); %s"
                               % (f, d, run_max, where))
        solved_max = 0.0
        for d, _, solved, _ in inside[first:]:
            if solved is None:
                continue
            solved_max = max(solved_max, solved)
            self.assertGreater(solved, 0.95 * solved_max,
                               "solved force drops to %.5f N at depth %.4f m (running max %.5f N); %s"
                               % (solved, d, solved_max, where))
        last_good = inside[-1][1]
        ceiling = max(s[1] for s in steps if s[0] <= max_depth + MARGIN)
        for d, f, _, _ in refused:
            self.assertLessEqual(f, 1.01 * ceiling + 1e-4,
                                 "deeper than max_penetration (depth %.4f m) the force grows to %.5f N, above the "
                                 "last good %.5f N: extrapolated, not held; %s" % (d, f, ceiling, where))
            self.assertGreaterEqual(f, 0.98 * last_good,
                                    "deeper than max_penetration (depth %.4f m) the force falls to %.5f N from %.5f N "
                                    "(not held; pass-through?); %s" % (d, f, last_good, where))
        held = [s[1] for s in refused]
        self.assertLessEqual(max(held) - min(held), 0.01 * max(held) + 1e-4,
                             "force not constant while refused: %.5f .. %.5f N; %s" % (min(held), max(held), where))


def add_sweep(index, sim):
    def test(self):
        steps, max_depth = self.sweep(sim)
        self.check(sim, steps, max_depth)
    # one test case per simulator, in the order of ~sims (unittest sorts by name)
    setattr(PressSweepTest, "test_%d_%s" % (index, sim.strip("/").split("/")[0]), test)


if __name__ == "__main__":
    rospy.init_node("test_press_sweep")
    for i, s in enumerate(rospy.get_param("~sims")):
        add_sweep(i, s)
    rostest.rosrun("deformable_gf", "test_press_sweep", PressSweepTest, sys.argv)
