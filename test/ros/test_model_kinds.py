#!/usr/bin/env python3
"""rostest: the same press on the nodule's dense, wavelet-compressed and hierarchical
model files (model_kinds.test), one pose per step, solved forces compared:
  - wavelet (fast summation, never decompressed) against dense: within
    ~wavelet_tolerance of the dense force's scale at every depth;
  - hierarchical GFs of level 2 against the dense model constrained at level 2
    (~set_constraint_level): the same constraint problem, so the same forces to the
    float32 storage of both files;
  - the measured model (a synthetic probing session on the dense model: 1 % force
    noise, 20 um marker noise; estimated reciprocal, compressed at eps 0.02) against
    dense: within MEASURED_TOLERANCE of the dense force's scale at every depth, both
    the solved force and the 1 kHz haptic wrench the device gets at each held pose;
  - each: pushing (force_z >= 0) and non-decreasing with depth within 5 %.
"""
import sys
import unittest

import rospy
import rostest
from deformable_gf.srv import SetConstraintLevel
from geometry_msgs.msg import PoseStamped

import sim_client as sc

STEP = 0.0004    # [m]
DEPTH = 0.004    # [m] deepest step: inside ~max_penetration of the nodule
RADIUS = 0.008   # [m] the sphere of tools_probe.yaml
SIMS = ["dense", "dense_level2", "wavelet", "hierarchical", "measured"]
# measured against the truth: the estimate's error at 1 % noise, within the
# compression's 2 %
MEASURED_TOLERANCE = 0.02


def press(sim, haptic=None):
    """Solved force_z of the probe at each depth, from the contact state answering each pose;
    with a list `haptic`, also the settled haptic wrench's force_z at each depth into it."""
    node = "/%s/deformable_sim" % sim
    nodule = sc.Nodule(node)
    states = sc.StateLog(node + "/contact_state")
    wrench = sc.WrenchLog(node + "/probe/wrench") if haptic is not None else None
    pub = rospy.Publisher("/%s/phantom/pose" % sim, PoseStamped, queue_size=10, tcp_nodelay=True)
    try:
        assert sc.wait_for(lambda: pub.get_num_connections() > 0, 60), sim + ": no subscriber to phantom/pose"
        assert sc.wait_for(lambda: states.sub.get_num_connections() > 0, 30), sim + ": no contact_state"
        out = []
        d = STEP
        while d <= DEPTH + 1e-9:
            stamp = rospy.Time.now()
            pub.publish(sc.pose_msg(0.0, 0.0, nodule.z_top + RADIUS - d, stamp=stamp))
            assert sc.wait_for(lambda: states.with_stamp(stamp) is not None, 5.0, 0.002), \
                "%s: no answer at depth %.4f m" % (sim, d)
            out.append((d, states.with_stamp(stamp)[1].tool_wrenches[0].force.z))
            if wrench is not None:
                settled = wrench.settled(sc.stamp_sec(stamp))
                assert settled is not None, "%s: no haptic wrench at depth %.4f m" % (sim, d)
                haptic.append(settled[2])
            d += STEP
        return out
    finally:
        if wrench is not None:
            wrench.close()
        states.close()
        pub.unregister()


class ModelKindsTest(unittest.TestCase):
    def test_kinds_agree(self):
        rospy.wait_for_service("/dense_level2/deformable_sim/set_constraint_level", 60)
        r = rospy.ServiceProxy("/dense_level2/deformable_sim/set_constraint_level", SetConstraintLevel)(2)
        self.assertTrue(r.success, r.message)
        haptic = []
        f = {s: press(s, haptic if s == "measured" else None) for s in SIMS}
        table = "\n".join("  d=%.4f " % f["dense"][i][0] + " ".join("%s=%.5f" % (s, f[s][i][1]) for s in SIMS)
                          for i in range(len(f["dense"])))
        for s in SIMS:
            run_max = 0.0
            for d, fz in f[s]:
                self.assertGreaterEqual(fz, -1e-6, "%s pulls at depth %.4f m:\n%s" % (s, d, table))
                run_max = max(run_max, fz)
                self.assertGreaterEqual(fz, 0.95 * run_max, "%s force drops at depth %.4f m:\n%s" % (s, d, table))
            self.assertGreater(f[s][-1][1], 0.01, "%s: no force at the deepest step:\n%s" % (s, table))
        tol = float(rospy.get_param("~wavelet_tolerance"))
        scale = max(abs(fz) for _, fz in f["dense"])
        for (d, fd), (_, fw) in zip(f["dense"], f["wavelet"]):
            self.assertLessEqual(abs(fw - fd), tol * scale,
                                 "wavelet model off by %.5f N at depth %.4f m (allowed %.5f N):\n%s"
                                 % (fw - fd, d, tol * scale, table))
        for (d, fd), (_, fm), fh in zip(f["dense"], f["measured"], haptic):
            self.assertLessEqual(abs(fm - fd), MEASURED_TOLERANCE * scale,
                                 "measured model off the truth by %.5f N at depth %.4f m (allowed %.5f N):\n%s"
                                 % (fm - fd, d, MEASURED_TOLERANCE * scale, table))
            self.assertLessEqual(abs(fh - fd), MEASURED_TOLERANCE * scale,
                                 "measured model's haptic force %.5f N off the truth's %.5f N at depth %.4f m:\n%s"
                                 % (fh, fd, d, table))
        scale2 = max(abs(fz) for _, fz in f["dense_level2"])
        for (d, fd), (_, fh) in zip(f["dense_level2"], f["hierarchical"]):
            self.assertLessEqual(abs(fh - fd), 1e-4 * scale2,
                                 "hierarchical GFs off the dense model at level 2 by %.6f N at depth %.4f m:\n%s"
                                 % (fh - fd, d, table))


if __name__ == "__main__":
    rospy.init_node("test_model_kinds")
    rostest.rosrun("deformable_gf", "test_model_kinds", ModelKindsTest, sys.argv)
