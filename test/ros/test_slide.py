#!/usr/bin/env python3
"""rostest: a device driver streaming poses at 1 kHz presses the sphere probe 2 mm into
the top of the nodule, scrapes +-6 mm in x at 9 mm/s and draws a circle of radius 4 mm
(slide.test). Read: the haptic wrench stream, the contact states, /diagnostics.

  - converged: at least 99.5 % of the in-contact contact solves converged, both as the
    node reports it (a /diagnostics key containing "converged") and as its contact
    states say;
  - no force steps: for consecutive haptic wrenches k-1, k (stamped t[k-1], t[k])
        |f[k] - f[k-1]| <= k_max * |dp| + 5 mN,
    dp the extent (bounding-box diagonal) of the poses sent in [t[k-1] - LATENCY, t[k]]
    and the last one before (whichever of them the node used for either step), k_max the
    largest tool stiffness seen: the spectral norm of the contact states' tool stiffness
    and the secant |df|/|dz| of the slow press, whichever is larger. At 9 mm/s the
    window (one 1 ms step + LATENCY) spans ~45 um: with k_max ~250 N/m the bound is
    ~16 mN, so 20 mN single-step jumps (seen on 0.14 N at active-set changes) fail it;
    the test checks that the bound while sliding stays below 20 mN. Up to TOLERATED
    steps may exceed it (a pose the node took late), none by more than twice;
  - contact all along: the force stays positive while the probe is in the object.
"""
import math
import sys
import time
import unittest

import numpy as np
import rospy
import rostest

import sim_client as sc
from piecewise_path import Path, press_secant

SIM = "/deformable_sim"
RADIUS = 0.008
DEPTH = 0.002
LATENCY = 0.004    # [s] pose transport allowance (localhost, tcp_nodelay: p99.9 ~3 ms)
SLACK = 0.005      # [N]
TOLERATED = 3      # steps over the bound (none over twice it)
SPEED = 0.009      # [m/s]


def trajectory(z_contact):
    """Piecewise path: (duration, phase, f(s) -> (x, y, z)) with s in [0, 1]."""
    z_in = z_contact - DEPTH
    z_above = z_contact + 0.0005
    seg = []
    seg.append((0.5, "approach", lambda s: (0.0, 0.0, z_above)))
    seg.append((2.0, "press", lambda s: (0.0, 0.0, z_above + s * (z_in - z_above))))
    seg.append((0.5, "hold", lambda s: (0.0, 0.0, z_in)))
    for a, b in ((0.0, 0.006), (0.006, -0.006), (-0.006, 0.0)):
        seg.append((abs(b - a) / SPEED, "scrape", lambda s, a=a, b=b: (a + s * (b - a), 0.0, z_in)))
    r = 0.004
    seg.append((r / SPEED, "to_circle", lambda s: (s * r, 0.0, z_in)))
    seg.append((2 * math.pi * r / SPEED, "circle",
                lambda s: (r * math.cos(2 * math.pi * s), r * math.sin(2 * math.pi * s), z_in)))
    seg.append((r / SPEED, "back", lambda s: ((1 - s) * r, 0.0, z_in)))
    seg.append((0.3, "hold_end", lambda s: (0.0, 0.0, z_in)))
    return seg


def converged_fraction(status):
    """The node's converged fraction: the diagnostics key that says 'converged' (not
    'unconverged'), preferring one that says 'fraction'; as a fraction."""
    keys = [kv for kv in status.values if "converged" in kv.key.lower() and "unconverged" not in kv.key.lower()]
    keys.sort(key=lambda kv: "fraction" not in kv.key.lower())
    for kv in keys:
        v = kv.value.strip().rstrip("%").strip()
        try:
            if "/" in v:
                a, b = v.split("/")[:2]
                return kv.key, float(a) / max(float(b.split()[0]), 1.0)
            x = float(v.split()[0])
        except (ValueError, IndexError):
            continue
        return kv.key, x / 100.0 if x > 1.0 else x
    return None, None


class SlideTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.nodule = sc.Nodule(SIM)
        cls.wrench = sc.WrenchLog(SIM + "/probe/wrench")
        cls.states = sc.StateLog(SIM + "/contact_state")
        cls.diag = sc.DiagLog("deformable_sim")
        cls.driver = sc.Driver("/phantom/pose", rate=1000.0, sync=True)
        if not cls.driver.wait_connected(60):
            raise AssertionError("the node never subscribed to /phantom/pose")
        if not sc.wait_for(lambda: cls.wrench.count() > 20, 60):
            raise AssertionError("no haptic wrench stream")
        z_contact = cls.nodule.z_top + RADIUS
        path = Path(trajectory(z_contact), time.time() + 0.3)
        cls.path = path
        cls.driver.set(path)
        cls.driver.start()
        time.sleep(path.t0 - time.time() + path.duration + 0.2)
        cls.driver.stop()
        time.sleep(0.1)
        # while the driver streams the path (after it stops the tool goes stale and fades)
        cls.rows = [r for r in cls.wrench.snapshot(path.t0) if r[0] <= path.t0 + path.duration]
        cls.sent = np.array([s[:4] for s in cls.driver.sent])
        cls.status = cls.diag.next_status(5.0)

    def in_phase(self, t, names):
        return self.path.phase_at(t)[0] in names

    def test_driver_rate(self):
        rate = self.driver.achieved_rate(self.path.t0, self.path.t0 + self.path.duration)
        rospy.loginfo("driver: %.0f poses/s", rate)
        self.assertGreater(rate, 300.0, "the test's device driver only managed %.0f poses/s" % rate)

    def test_converged_fraction(self):
        contact = [m for _, m in self.states.snapshot() if m.vertex_ids]
        self.assertGreater(len(contact), 100, "only %d in-contact contact states" % len(contact))
        ok = sum(1 for m in contact if m.converged)
        frac = ok / len(contact)
        rospy.loginfo("contact states: %d/%d in-contact solves converged", ok, len(contact))
        self.assertIsNotNone(self.status, "no /diagnostics status from deformable_sim")
        key, reported = converged_fraction(self.status)
        self.assertIsNotNone(key, "the node's diagnostics have no converged-fraction key (containing 'converged' "
                             "with a number); keys: %s"
                             % [kv.key for kv in self.status.values])
        self.assertGreaterEqual(reported, 0.995, "diagnostics '%s' = %.4f < 99.5 %%" % (key, reported))
        self.assertGreaterEqual(frac, 0.995, "contact states: only %d of %d in-contact solves converged"
                                % (ok, len(contact)))

    def stiffness(self):
        k_state = 0.0
        for _, m in self.states.snapshot():
            if len(m.tool_stiffness) == 9:
                K = np.array(m.tool_stiffness).reshape(3, 3)
                k_state = max(k_state, float(np.linalg.norm(K, 2)))
        # secant over every 0.1 mm of the slow press (quasi-static there)
        press = [(self.z_at(r[0]), r[4]) for r in self.rows if self.in_phase(r[0], ("press",))]
        k_press = press_secant(press)
        return k_state, k_press

    def z_at(self, t):
        i = max(int(np.searchsorted(self.sent[:, 0], t, side="right")) - 1, 0)
        return self.sent[i, 3]

    def test_force_steps_bounded_by_stiffness_times_motion(self):
        k_state, k_press = self.stiffness()
        k_max = max(k_state, k_press)
        rospy.loginfo("k_max = %.1f N/m (contact states %.1f, press secant %.1f)", k_max, k_state, k_press)
        self.assertGreater(k_max, 1.0, "no stiffness measured (k_state %.3g, k_press %.3g)" % (k_state, k_press))
        ts = self.sent[:, 0]
        P = self.sent[:, 1:4]
        moving = ("press", "hold", "scrape", "to_circle", "circle", "back", "hold_end")
        worst = []
        bounds = []
        df_max = 0.0
        checked = 0
        for a, b in zip(self.rows, self.rows[1:]):
            if not (self.in_phase(a[0], moving) and self.in_phase(b[0], moving)):
                continue
            i0 = max(int(np.searchsorted(ts, a[0] - LATENCY, side="right")) - 1, 0)
            i1 = max(int(np.searchsorted(ts, b[0], side="right")), i0 + 1)
            box = P[i0:i1]
            dp = float(np.linalg.norm(box.max(axis=0) - box.min(axis=0)))
            df = math.sqrt(sum((b[i] - a[i]) ** 2 for i in (2, 3, 4)))
            checked += 1
            bound = k_max * dp + SLACK
            if self.in_phase(b[0], ("scrape", "circle")):
                bounds.append(bound)
            df_max = max(df_max, df)
            excess = df - bound
            if excess > 0:
                worst.append((excess, b[0] - self.path.t0, self.path.phase_at(b[0])[0], df, dp, b[4], bound))
        self.assertGreater(checked, 3000, "only %d wrench pairs during the motion" % checked)
        typical = sc.median(bounds)
        rospy.loginfo("force steps: largest %.4f N of %d; bound while sliding: median %.4f N", df_max, checked, typical)
        self.assertLess(typical, 0.02, "the step bound while sliding (median %.4f N) is too loose to catch a 20 mN "
                        "jump" % typical)
        worst.sort(reverse=True)
        rospy.loginfo("force steps over the bound: %s", ["t=%.3f %s |df|=%.4f |dp|=%.2e" % w[1:5] for w in worst[:5]])
        # a pose the node's pose thread took late (scheduling on a loaded machine) moves
        # a step by more than the window: up to TOLERATED such steps, none over twice
        # the bound
        big = [w for w in worst if w[3] > 2 * w[6]]
        self.assertFalse(len(worst) > TOLERATED or big,
                         "%d of %d steps exceed k_max*|dp| + 5 mN (k_max %.1f N/m; up to %d tolerated, none above "
                         "twice the bound); worst (t [s], phase, |df| [N], |dp| [m], fz [N]):\n%s" % (
                             len(worst), checked, k_max, TOLERATED, "\n".join(
                                 "  t=%.3f %s |df|=%.4f |dp|=%.2e fz=%.4f" % w[1:6] for w in worst[:10])))

    def test_contact_all_along(self):
        inside = [r for r in self.rows if self.in_phase(r[0], ("scrape", "to_circle", "circle", "back"))]
        self.assertGreater(len(inside), 3000, "only %d wrenches while sliding" % len(inside))
        low = min(r[4] for r in inside)
        hold = [r[4] for r in self.rows if self.in_phase(r[0], ("hold",))]
        self.assertTrue(hold, "no wrench while holding 2 mm deep")
        f_hold = sc.median(hold)
        rospy.loginfo("hold force %.4f N; least force_z while sliding %.4f N", f_hold, low)
        self.assertGreater(f_hold, 0.01, "holding 2 mm deep gives %.4f N" % f_hold)
        # the shallowest point of the scrape (x = 6 mm) is still ~1.4 mm deep
        self.assertGreater(low, 0.2 * f_hold, "force_z falls to %.4f N while sliding in contact" % low)


if __name__ == "__main__":
    rospy.init_node("test_slide")
    rostest.rosrun("deformable_gf", "test_slide", SlideTest, sys.argv)
