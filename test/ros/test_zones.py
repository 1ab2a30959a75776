#!/usr/bin/env python3
"""rostest: a multizone object in the node (zones.test). The test block cut into two
cubes bonded at a traction seam runs as one object (~zones) beside one model of the
whole block (~model_path); a sphere presses across the seam, one pose per step:
  - the zoned node's surface is the block's own surface (the seam caps are inside);
  - on both, the force pushes the probe out and grows with depth; the zoned object's
    force is the whole block's within the two meshes' discretisation difference;
  - the seam wrench is published with every solve, carries part of the press and grows;
  - the zones' support wrenches together balance the press;
  - the diagnostics count one union and no seam refactorisation (nothing moved);
  - the same block cut into BEM zones (gf_zones --method bem) presses like the whole
    block too, its supports balancing the press within the BEM's own balance error.
"""
import sys
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseStamped

import sim_client as sc

RADIUS = 0.008                       # [m] the probe of tools_probe.yaml
X, Y = 0.021, 0.010                  # [m] just beside the seam plane x = 0.02, mid-width
DEPTHS = [-0.0004 + 0.0002 * i for i in range(9)]  # [m] from 0.4 mm above contact to 1.2 mm deep
AGREE = 0.2                          # relative force difference allowed between the two meshes
AGREE_BEM = 0.15                     # ... BEM zones against the whole block's FEM model (measured 5-6 %)
BALANCE_BEM = 0.05                   # BEM reactions balance a load to its discretisation error
ZONED, WHOLE, ZONED_BEM = "/zoned/deformable_sim", "/whole/deformable_sim", "/zoned_bem/deformable_sim"


def read_off(path):
    with open(path) as f:
        words = f.read().split()
    nv = int(words[1])
    return [tuple(float(w) for w in words[4 + 3 * i:7 + 3 * i]) for i in range(nv)]


class ZonesTest(unittest.TestCase):
    def press(self, sim, seam_topic=None, balance=1e-6):
        body = sc.Nodule(sim)
        states = sc.StateLog(sim + "/contact_state")
        seam = sc.WrenchLog(seam_topic) if seam_topic else None
        parts = [sc.WrenchLog(sim + "/zone/zone%d/wrench" % k) for k in (0, 1)] if seam_topic else []
        pub = rospy.Publisher(sim.rsplit("/", 1)[0] + "/phantom/pose", PoseStamped, queue_size=10, tcp_nodelay=True)
        rows = []
        try:
            self.assertTrue(sc.wait_for(lambda: pub.get_num_connections() > 0, 60), sim + ": no pose subscriber")
            self.assertTrue(sc.wait_for(lambda: states.sub.get_num_connections() > 0, 30), sim + ": no contact_state")
            if seam:
                self.assertTrue(sc.wait_for(lambda: seam.sub.get_num_connections() > 0, 30), seam_topic + ": no publisher")
            for d in DEPTHS:
                stamp = rospy.Time.now()
                pub.publish(sc.pose_msg(X, Y, body.z_top + RADIUS - d, stamp=stamp))
                self.assertTrue(sc.wait_for(lambda: states.with_stamp(stamp) is not None, 5.0, 0.002),
                                "%s: no answer at depth %.4f m" % (sim, d))
                f = states.with_stamp(stamp)[1].tool_wrenches[0].force
                s = None
                if seam:
                    sc.wait_for(lambda: seam.snapshot(sc.stamp_sec(stamp)), 2.0, 0.002)
                    got = [r for r in seam.snapshot(sc.stamp_sec(stamp)) if abs(r[0] - sc.stamp_sec(stamp)) < 1e-9]
                    self.assertTrue(got, "%s: no seam wrench for the solve at depth %.4f m" % (seam_topic, d))
                    s = got[0][2:5]
                    z = []
                    for log in parts:
                        sc.wait_for(lambda: [r for r in log.snapshot(sc.stamp_sec(stamp)) if abs(r[0] - sc.stamp_sec(stamp)) < 1e-9],
                                    2.0, 0.002)
                        mine = [r for r in log.snapshot(sc.stamp_sec(stamp)) if abs(r[0] - sc.stamp_sec(stamp)) < 1e-9]
                        self.assertTrue(mine, "%s: no zone wrench for the solve at depth %.4f m" % (log.topic, d))
                        z.append(mine[0][2:5])
                    # the zones' supports carry the press together: sum = force on the object = -(force on the probe)
                    total = [z[0][i] + z[1][i] + (f.x, f.y, f.z)[i] for i in range(3)]
                    self.assertLess(sc.norm(total), balance * max(sc.norm((f.x, f.y, f.z)), 1e-9) + 1e-12,
                                    "the zones' support wrenches %s do not balance the press %s at depth %.4f m"
                                    % (z, (f.x, f.y, f.z), d))
                rows.append((d, (f.x, f.y, f.z), s))
                rospy.loginfo("%s depth %.4f: force %s seam %s", sim, d, (f.x, f.y, f.z), s)
        finally:
            states.close()
            if seam:
                seam.close()
            for log in parts:
                log.close()
            pub.unregister()
        return body, rows

    def check_physics(self, zoned, whole, agree):
        """Both push the probe out, more with depth; they agree within `agree`; the seam
        carries a growing part of the press."""
        table = "\n".join("  d=%+.4f zoned fz=%.5f whole fz=%.5f seam=%s" % (z[0], z[1][2], w[1][2], z[2])
                          for z, w in zip(zoned, whole))
        last = {"zoned": 0.0, "whole": 0.0}
        last_seam = 0.0
        for z, w in zip(zoned, whole):
            d = z[0]
            for name, f in (("zoned", z[1]), ("whole", w[1])):
                self.assertGreaterEqual(f[2], -1e-6, "%s pulls the probe at depth %.4f m:\n%s" % (name, d, table))
                self.assertGreaterEqual(f[2], 0.98 * last[name], "%s force drops at depth %.4f m:\n%s" % (name, d, table))
                last[name] = max(last[name], f[2])
            if d >= 0.0004:
                self.assertGreater(z[1][2], 0, "no contact force at depth %.4f m:\n%s" % (d, table))
                self.assertLess(abs(z[1][2] - w[1][2]), agree * w[1][2],
                                "zoned and whole block differ by more than %.0f %% at depth %.4f m:\n%s"
                                % (100 * agree, d, table))
                seam_norm = sc.norm(z[2])
                self.assertGreater(seam_norm, 0.02 * z[1][2], "the seam carries nothing at %.4f m:\n%s" % (d, table))
                self.assertLess(seam_norm, sc.norm(z[1]), "the seam carries more than the press at %.4f m:\n%s"
                                % (d, table))
                self.assertGreater(seam_norm, last_seam, "the seam force does not grow at %.4f m:\n%s" % (d, table))
                last_seam = seam_norm

    def test_zoned_block_presses_like_the_whole_block(self):
        zoned_body, zoned = self.press(ZONED, ZONED + "/seam/zone0_zone1/wrench")
        _, whole = self.press(WHOLE)
        # The union's surface is the block's: every vertex of block.off, and the points the
        # cut added on the seam's rim (where its cross-section meets the block's faces).
        rest = [(p.x, p.y, p.z) for p in zoned_body.msg.rest_positions]
        key = lambda p: tuple(round(c / 1e-7) for c in p)
        have = set(key(p) for p in rest)
        block = read_off(rospy.get_param("~block_off"))
        missing = [p for p in block if key(p) not in have]
        self.assertFalse(missing, "block vertices missing from the zoned surface: %s" % missing[:5])
        on_face = lambda c, hi: abs(c) < 1e-9 or abs(c - hi) < 1e-9
        extra = set(have) - set(key(p) for p in block)
        for p in rest:
            if key(p) in extra:
                self.assertTrue(abs(p[0] - 0.02) < 1e-9 and (on_face(p[1], 0.02) or on_face(p[2], 0.02)),
                                "a zoned surface vertex off the block's surface or the seam rim: %s" % (p,))
        self.assertEqual(len(rest), len(block) + len(extra))

        self.check_physics(zoned, whole, AGREE)

        diag = sc.DiagLog(ZONED)
        try:
            st = diag.next_status(15.0)
        finally:
            diag.close()
        self.assertIsNotNone(st, "no diagnostics from the zoned node")
        values = {kv.key: kv.value for kv in st.values}
        self.assertEqual(values.get("zone unions made"), "1", values)
        self.assertEqual(values.get("seam refactorisations"), "0", values)

    def test_bem_zones_press_like_the_whole_block(self):
        _, zoned = self.press(ZONED_BEM, ZONED_BEM + "/seam/zone0_zone1/wrench", BALANCE_BEM)
        _, whole = self.press(WHOLE)
        self.check_physics(zoned, whole, AGREE_BEM)


if __name__ == "__main__":
    rospy.init_node("test_zones")
    rostest.rosrun("deformable_gf", "test_zones", ZonesTest, sys.argv)
