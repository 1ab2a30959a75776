#!/usr/bin/env python3
"""rostest: no message kills the node (fuzz.test). For 20 s two storms run at once:
  - poses on phantom/pose for the sphere-probe node, as fast as up to 5 kHz: NaN, Inf,
    1e300 and 2e154 coordinates (2e154 squared overflows), zero, non-unit and non-finite
    quaternions, unknown, malformed and empty frame ids, stamps far in the past and
    future, and valid poses anywhere around the top, deeper than ~max_penetration too;
  - ~contacts for a second node without tools: out-of-range vertex ids, NaN/Inf,
    1e300 and 2e154 displacements and tractions, mismatched lengths, duplicate and
    held vertices, foreign frames, and valid frames between them.
Then both nodes are alive, every wrench either published was finite, the probe's never
exceeded ~haptic_max_force, and a valid pose (a valid contacts frame) gives the same
wrench as before the storm.
"""
import math
import random
import sys
import threading
import time
import unittest

import rosnode
import rospy
import rostest
from deformable_gf.msg import ContactConstraints
from geometry_msgs.msg import PoseStamped, Vector3

import sim_client as sc

SIM = "/deformable_sim"
CSIM = "/deformable_sim_contacts"
RADIUS = 0.008
STORM = 20.0          # [s]
POSE_RATE = 5000.0    # [Hz] target
BAD = [float("nan"), float("inf"), -float("inf"), 1e300, -1e300, 2e154, -2e154, 5e-324]
FRAMES = ["nope", "/" + sc.OBJECT_FRAME, sc.OBJECT_FRAME + "/", "", " ", "a b", "\u03b4", "x" * 4000, "device_base"]


def stamp_of(kind):
    now = rospy.Time.now()
    return {
        0: now,
        1: rospy.Time(0),
        2: rospy.Time(1),
        3: rospy.Time(2 ** 32 - 1, 999999999),
        4: now - rospy.Duration(100000),
        5: now + rospy.Duration(100000),
    }[kind]


def random_unit_q(rng):
    q = [rng.gauss(0, 1) for _ in range(4)]
    n = math.sqrt(sum(c * c for c in q))
    return [c / n for c in q]


def bad_pose(rng, z_contact):
    """One storm pose: mostly bad, some valid (random, up to 15 mm deep)."""
    m = PoseStamped()
    m.header.frame_id = sc.OBJECT_FRAME
    m.header.stamp = rospy.Time.now()
    p = [rng.uniform(-0.008, 0.008), rng.uniform(-0.008, 0.008), z_contact + rng.uniform(-0.015, 0.003)]
    q = [0.0, 0.0, 0.0, 1.0]
    kind = rng.randrange(9)
    if kind == 0:  # a non-finite or huge coordinate
        for i in rng.sample(range(3), rng.randint(1, 3)):
            p[i] = rng.choice(BAD)
    elif kind == 1:
        q = [0.0, 0.0, 0.0, 0.0]
    elif kind == 2:  # norm off by more than 1e-3
        s = rng.choice([1.0011, 1.002, 0.998, 0.95, 1.05, 1.5, 0.5, 1e-6, 1e6])
        q = [c * s for c in random_unit_q(rng)]
    elif kind == 3:
        q = random_unit_q(rng)
        q[rng.randrange(4)] = rng.choice(BAD)
    elif kind == 4:
        m.header.frame_id = rng.choice(FRAMES)
    elif kind == 5:
        m.header.stamp = stamp_of(rng.randrange(1, 6))
    elif kind == 6:  # far away, finite
        p = [rng.choice([1e3, -1e3, 1e9]) for _ in range(3)]
    else:  # valid, anywhere around the top
        q = random_unit_q(rng)
    m.pose.position.x, m.pose.position.y, m.pose.position.z = p
    m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z, m.pose.orientation.w = q
    return m


def v3(x, y, z):
    v = Vector3()
    v.x, v.y, v.z = x, y, z
    return v


def bad_contacts(rng, n, top, fixed):
    """One storm contacts frame for a model of n vertices (top: free vertices near the top)."""
    m = ContactConstraints()
    m.header.frame_id = sc.OBJECT_FRAME if rng.random() < 0.8 else ""
    m.header.stamp = rospy.Time.now()
    ids = rng.sample(top, rng.randint(1, min(20, len(top))))
    disp = [v3(0.0, 0.0, -rng.uniform(0, 0.002)) for _ in ids]
    kind = rng.randrange(12)
    if kind == 0:
        ids[rng.randrange(len(ids))] = rng.choice([n, n + 1, 2 ** 31, 2 ** 32 - 1])
    elif kind == 1:
        d = disp[rng.randrange(len(disp))]
        setattr(d, rng.choice("xyz"), rng.choice(BAD))
    elif kind == 2:  # finite but absurd
        disp = [v3(0.0, 0.0, rng.choice([1e300, -1e300, 2e154, -2e154, 1e3])) for _ in ids]
    elif kind == 3:
        disp = disp[:-1] if len(disp) > 1 else disp + disp
    elif kind == 4:
        m.traction_vertex_ids = rng.sample(top, 3)
        m.tractions = [v3(0, 0, -100.0)] * rng.choice([0, 2, 4])
    elif kind == 5:
        m.traction_vertex_ids = rng.sample(top, 2)
        m.tractions = [v3(0, 0, rng.choice(BAD)), v3(rng.choice(BAD), 0, 0)]
    elif kind == 6:
        ids = ids + ids[:1]
        disp = disp + disp[:1]
    elif kind == 7 and fixed:
        ids[0] = rng.choice(fixed)
    elif kind == 8:
        m.header.frame_id = rng.choice(["nope", "/" + sc.OBJECT_FRAME, "x" * 4000])
    elif kind == 9:
        ids, disp = [], []
    elif kind == 10:
        m.traction_vertex_ids = [ids[0]]
        m.tractions = [v3(0, 0, rng.choice([1e300, 2e154, -1e12]))]
    elif kind == 11:
        m.header.stamp = stamp_of(rng.randrange(1, 6))
    m.vertex_ids = ids
    m.displacements = disp
    return m


def all_finite(rows):
    return all(all(math.isfinite(c) for c in r[2:8]) for r in rows)


def diag_count(status, key):
    for kv in status.values:
        if kv.key == key:
            return int(kv.value)
    raise AssertionError("no diagnostics value '%s' in %s" % (key, status.name))


class FuzzTest(unittest.TestCase):
    def test_node_refusals_are_counted(self):
        """Messages the node refuses before the simulation sees them (a zero quaternion,
        mismatched contacts arrays) are counted once each in the diagnostics."""
        n = 20
        pose_pub = rospy.Publisher("/phantom/pose", PoseStamped, queue_size=100, tcp_nodelay=True)
        cpub = rospy.Publisher(CSIM + "/contacts", ContactConstraints, queue_size=100, tcp_nodelay=True)
        self.assertTrue(sc.wait_for(lambda: pose_pub.get_num_connections() > 0 and cpub.get_num_connections() > 0,
                                    60), "no subscriber on the pose and contacts topics")
        for node, pub, key in ((SIM, pose_pub, "refused tool poses"), (CSIM, cpub, "rejected inputs")):
            diag = sc.DiagLog(node + ": ")  # not the other node's status, whose name starts alike
            status = diag.next_status(30)
            self.assertIsNotNone(status, "no diagnostics from %s" % node)
            before = diag_count(status, key)
            for _ in range(n):
                if pub is pose_pub:
                    m = sc.pose_msg(0.0, 0.0, 0.05, q=(0.0, 0.0, 0.0, 0.0))
                else:
                    m = ContactConstraints()
                    m.header.frame_id = sc.OBJECT_FRAME
                    m.vertex_ids = [0, 1]
                    m.displacements = [v3(0.0, 0.0, -1e-4)]
                pub.publish(m)

            def counted():
                st = diag.next_status(5)
                return -1 if st is None else diag_count(st, key) - before
            self.assertTrue(sc.wait_for(lambda: counted() >= n, 20, 0.1), "%s: '%s' never grew by %d" % (node, key, n))
            self.assertEqual(counted(), n, "%s: '%s'" % (node, key))
            diag.close()
        pose_pub.unregister()
        cpub.unregister()

    def test_storm(self):
        nodule = sc.Nodule(SIM)
        cnodule = sc.Nodule(CSIM)
        f_max = float(rospy.get_param(SIM + "/haptic_max_force", 3.0))
        probe = sc.WrenchLog(SIM + "/probe/wrench")
        obj = sc.WrenchLog(SIM + "/wrench")
        cw = sc.WrenchLog(CSIM + "/wrench")
        driver = sc.Driver("/phantom/pose", rate=500.0)
        storm_pub = rospy.Publisher("/phantom/pose", PoseStamped, queue_size=10000, tcp_nodelay=True)
        cpub = rospy.Publisher(CSIM + "/contacts", ContactConstraints, queue_size=1000, tcp_nodelay=True)
        self.assertTrue(driver.wait_connected(60), "the node never subscribed to /phantom/pose")
        self.assertTrue(sc.wait_for(lambda: storm_pub.get_num_connections() > 0 and cpub.get_num_connections() > 0,
                                    60), "no subscriber on the storm topics")
        self.assertTrue(sc.wait_for(lambda: probe.count() > 20, 60), "no haptic wrench stream")

        z_contact = nodule.z_top + RADIUS
        ref = (0.001, 0.0005, z_contact - 0.002)
        top = [i for i, p in enumerate(cnodule.msg.rest_positions)
               if p.z > cnodule.z_top - 0.002 and i not in cnodule.fixed]
        self.assertGreater(len(top), 5, "too few free vertices near the top")
        ref_ids = top[:8]

        def reference_contacts():
            m = ContactConstraints()
            m.header.frame_id = sc.OBJECT_FRAME
            m.header.stamp = rospy.Time.now()
            m.vertex_ids = ref_ids
            m.displacements = [v3(0.0, 0.0, -0.001) for _ in ref_ids]
            cpub.publish(m)
            t = m.header.stamp.to_sec()
            # the answer carries the frame's stamp (storm frames may carry later ones)
            sc.wait_for(lambda: any(abs(r[0] - t) < 1e-6 for r in cw.snapshot(t)), 15.0, 0.01)
            match = [r for r in cw.snapshot(t) if abs(r[0] - t) < 1e-6]
            return match[0][2:5] if match else None

        def reference_pose():
            driver.set(ref)
            driver.start()
            time.sleep(1.5)
            f = probe.settled(time.time() - 0.3, n=100)
            driver.stop()
            return f

        f_before = reference_pose()
        c_before = reference_contacts()
        self.assertIsNotNone(f_before, "no probe wrench before the storm")
        self.assertGreater(f_before[2], 0.01, "the reference pose gives %s" % (f_before,))
        self.assertIsNotNone(c_before, "no answer to a valid contacts frame before the storm")
        self.assertLess(c_before[2], 0.0, "pushing the top down by 1 mm gives the object wrench %s" % (c_before,))

        # the storm: poses in this thread, contacts in another
        stop = threading.Event()
        counts = {"poses": 0, "contacts": 0}

        def contacts_storm():
            rng = random.Random(2)
            while not stop.is_set():
                cpub.publish(bad_contacts(rng, cnodule.vertex_count, top, sorted(cnodule.fixed)))
                counts["contacts"] += 1
                time.sleep(0.002)

        th = threading.Thread(target=contacts_storm, daemon=True)
        th.start()
        rng = random.Random(1)
        t0 = time.time()
        while time.time() - t0 < STORM:
            storm_pub.publish(bad_pose(rng, z_contact))
            counts["poses"] += 1
            ahead = t0 + counts["poses"] / POSE_RATE - time.time()
            if ahead > 0:
                time.sleep(ahead)
        stop.set()
        th.join()
        rospy.loginfo("storm: %d poses (%.0f/s), %d contacts frames in %.1f s", counts["poses"],
                      counts["poses"] / STORM, counts["contacts"], STORM)

        for name in (SIM, CSIM):
            self.assertTrue(rosnode.rosnode_ping(name, max_count=1, verbose=False),
                            "%s does not answer a ping after the storm" % name)
        f_after = reference_pose()
        c_after = reference_contacts()

        rows = probe.snapshot()
        self.assertTrue(all_finite(rows), "non-finite probe wrench: %s" % [r for r in rows if not all_finite([r])][:5])
        worst = max(rows, key=lambda r: sc.norm(r[2:5]))
        rospy.loginfo("largest probe force %.4f N (~haptic_max_force %.2f N)", sc.norm(worst[2:5]), f_max)
        self.assertLessEqual(sc.norm(worst[2:5]), f_max + 1e-9,
                             "probe force %.4f N > ~haptic_max_force %.2f N" % (sc.norm(worst[2:5]), f_max))
        # else the bound above says nothing: the storm's valid poses pressed the probe in
        self.assertGreater(sc.norm(worst[2:5]), 3 * sc.norm(f_before), "the storm never pressed the probe in")
        for log in (obj, cw):
            bad = [r for r in log.snapshot() if not all_finite([r])]
            self.assertFalse(bad, "non-finite wrench on %s: %s" % (log.topic, bad[:5]))

        self.assertIsNotNone(f_after, "no probe wrench after the storm")
        diff = sc.norm([a - b for a, b in zip(f_after, f_before)])
        self.assertLess(diff, 0.02 * sc.norm(f_before) + 1e-3,
                        "the reference pose gives %s after the storm, %s before" % (f_after, f_before))
        self.assertIsNotNone(c_after, "no answer to a valid contacts frame after the storm")
        cdiff = sc.norm([a - b for a, b in zip(c_after, c_before)])
        self.assertLess(cdiff, 1e-3 * sc.norm(c_before),
                        "the reference contacts frame gives %s after the storm, %s before" % (c_after, c_before))


if __name__ == "__main__":
    rospy.init_node("test_fuzz")
    rostest.rosrun("deformable_gf", "test_fuzz", FuzzTest, sys.argv)
