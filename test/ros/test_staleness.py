#!/usr/bin/env python3
"""rostest: a device driver that stops (staleness.test). The driver holds the sphere
probe 2 mm deep, then stops publishing:
  - a gap shorter than ~pose_timeout does not change the force;
  - within ~pose_timeout + ~stale_fade_time (+ 0.3 s for a loaded machine) of the last
    pose the rendered force is below 10 % of what it was, and stays there;
  - /diagnostics names the tool as stale then, and not while its poses flow;
  - when the driver resumes, the force comes back.
"""
import sys
import time
import unittest

import rospy
import rostest

import sim_client as sc

SIM = "/deformable_sim"
TOOL = "probe"
RADIUS = 0.008
SLACK = 0.3   # [s]
FALSY = ("", "0", "false", "no", "none", "ok", "[]", "-")


def names_stale_tool(status):
    """A key, value or the message mentions 'stale' together with the tool's name."""
    if status is None:
        return False
    texts = [status.message] + ["%s %s" % (kv.key, kv.value) for kv in status.values
                                if kv.value.strip().lower() not in FALSY]
    return any("stale" in t.lower() and TOOL in t for t in texts)


class StalenessTest(unittest.TestCase):
    def test_stopped_driver_fades_and_recovers(self):
        nodule = sc.Nodule(SIM)
        timeout = float(rospy.get_param(SIM + "/pose_timeout", 0.1))
        fade = float(rospy.get_param(SIM + "/stale_fade_time", 0.05))
        wrench = sc.WrenchLog(SIM + "/" + TOOL + "/wrench")
        diag = sc.DiagLog("deformable_sim")
        driver = sc.Driver("/phantom/pose", rate=500.0)
        self.assertTrue(driver.wait_connected(60), "the node never subscribed to /phantom/pose")
        self.assertTrue(sc.wait_for(lambda: wrench.count() > 20, 60), "no haptic wrench stream")
        pose = (0.001, 0.0, nodule.z_top + RADIUS - 0.002)
        driver.set(pose)
        driver.start()
        time.sleep(1.5)
        f_hold = wrench.settled(time.time() - 0.3, n=100)
        self.assertIsNotNone(f_hold, "no wrench while holding")
        f_hold = sc.norm(f_hold)
        self.assertGreater(f_hold, 0.01, "holding 2 mm deep gives only %.4f N" % f_hold)
        status = diag.next_status(5.0)
        self.assertIsNotNone(status, "no /diagnostics status from deformable_sim")
        self.assertFalse(names_stale_tool(status), "diagnostics call '%s' stale while its poses flow: %s"
                         % (TOOL, [(kv.key, kv.value) for kv in status.values
                                   if "stale" in (kv.key + kv.value).lower()]))

        driver.stop()
        t_stop = driver.sent[-1][0]
        deadline = t_stop + timeout + fade + SLACK
        time.sleep(deadline - time.time() + 0.3)
        rows = wrench.snapshot(t_stop)
        early = [sc.norm(r[2:5]) for r in rows if r[0] < t_stop + 0.3 * timeout]
        late = [(r[0] - t_stop, sc.norm(r[2:5])) for r in rows if r[0] >= deadline]
        self.assertTrue(early, "no wrench right after the driver stopped")
        self.assertGreater(min(early), 0.5 * f_hold, "the force drops to %.4f N (hold %.4f N) within %.3f s of the "
                           "last pose, less than ~pose_timeout %.3f s" % (min(early), f_hold, 0.3 * timeout, timeout))
        self.assertTrue(late, "no wrench after the stale deadline: the haptic stream stopped")
        worst = max(late, key=lambda x: x[1])
        self.assertLess(worst[1], 0.1 * f_hold, "%.3f s after the last pose the force is still %.4f N (hold %.4f N; "
                        "limit 10 %% after pose_timeout %.3f + stale_fade_time %.3f + %.1f s)"
                        % (worst[0], worst[1], f_hold, timeout, fade, SLACK))
        named = sc.wait_for(lambda: names_stale_tool(diag.next_status(3.0)), 6.0, 0.0)
        last = diag.latest[1] if diag.latest else None
        self.assertTrue(named, "diagnostics do not name '%s' as stale; values: %s"
                        % (TOOL, [(kv.key, kv.value) for kv in last.values] if last else None))

        t_resume = time.time()
        driver.start()
        back = sc.wait_for(lambda: sc.norm(wrench.settled(time.time() - 0.05, n=10, timeout=0.2) or (0, 0, 0))
                           > 0.9 * f_hold, 3.0, 0.02)
        self.assertTrue(back, "the force does not return within 3 s of the driver resuming; now %s"
                        % (wrench.settled(time.time() - 0.05, n=10),))
        rospy.loginfo("hold %.4f N, after stop %.5f N, back after %.3f s", f_hold, worst[1], time.time() - t_resume)
        driver.stop()


if __name__ == "__main__":
    rospy.init_node("test_staleness")
    rostest.rosrun("deformable_gf", "test_staleness", StalenessTest, sys.argv)
