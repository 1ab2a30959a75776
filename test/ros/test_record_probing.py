#!/usr/bin/env python3
"""rostest: launch/record_probing.launch records a probing session (record_probing.test).

The test makes a synthetic session with the package's tools (gf_synthetic_probe_bag), plays
its wrenches, probe poses and clouds to the recorder (the camera's static transform too;
the object's rest pose comes from the launch file's object_pose), stops the recorder with
SIGINT, converts the recorded bag with gf_bag_to_measurements and compares the result with
the ROS-free synthetic output (gf_synthetic_probe) of the same session.
"""
import os
import subprocess
import sys
import tempfile
import time
import unittest

import rosbag
import roslib.packages
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import PointCloud2
from tf2_msgs.msg import TFMessage

import recorder
import sim_client as sc

RECORDER = "/record_probing"
TOPICS = ["/tf", "/tf_static", "/probe/wrench", "/camera/depth/points"]


def tool(name):
    path = roslib.packages.find_node("deformable_gf", name)
    if not path:
        raise RuntimeError("cannot find the tool " + name)
    return path[0]


def run(*args):
    r = subprocess.run([str(a) for a in args], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("%s failed: %s%s" % (args[0], r.stdout, r.stderr))
    return r.stdout


def records(path):
    """The measurement file's records (lists of strings), comments and the format line dropped."""
    out = []
    with open(path) as f:
        for line in f:
            line = line.strip()
            if line and not line.startswith("#") and not line.startswith("format"):
                out.append([x.strip() for x in line.split(",")])
    return out


class RecordProbingTest(unittest.TestCase):
    def test_recorded_session_converts_to_the_synthetic_measurements(self):
        bag_path = rospy.get_param("~bag")
        pose = rospy.get_param("~object_pose").split()
        work = tempfile.mkdtemp(prefix="dgf_record_probing_")
        model, plan = os.path.join(work, "model.h5"), os.path.join(work, "plan.yaml")
        run(tool("gf_precompute"), "--builtin", "nodule", "--levels", "2", "--precision", "float64", "--quiet",
            "--output", model)
        run(tool("gf_probe_plan"), "--model", model, "--level", "1", "--force", "1.5", "--output", plan)
        scene = ["--model", model, "--plan", plan, "--shear-modulus", "1e5", "--object-pose", ",".join(pose),
                 "--camera-position", "0.5,-0.35,1.0", "--camera-target", "0.4,-0.1,0.7"]
        synthetic, direct = os.path.join(work, "synthetic.bag"), os.path.join(work, "direct.txt")
        run(tool("gf_synthetic_probe"), *scene, "--output", direct)
        run(tool("gf_synthetic_probe_bag"), *scene, "--output", synthetic)

        self.assertTrue(sc.wait_for(lambda: recorder.subscribed("/test_record_probing", RECORDER, TOPICS), 60, 0.2),
                        "%s never subscribed to %s" % (RECORDER, TOPICS))
        pubs = {"/tf": rospy.Publisher("/tf", TFMessage, queue_size=100),
                "/probe/wrench": rospy.Publisher("/probe/wrench", WrenchStamped, queue_size=100),
                "/camera/depth/points": rospy.Publisher("/camera/depth/points", PointCloud2, queue_size=100)}
        static = tf2_ros.StaticTransformBroadcaster()
        self.assertTrue(sc.wait_for(lambda: all(p.get_num_connections() > 0 for p in pubs.values()), 30, 0.1),
                        "the recorder did not connect to the publishers")
        sent = 0
        with rosbag.Bag(synthetic) as bag:
            for topic, msg, _ in bag.read_messages():
                if topic == "/tf_static":  # the camera; the rest pose is the launch file's
                    static.sendTransform([t for t in msg.transforms if t.child_frame_id != "deformable_object"])
                else:
                    pubs[topic].publish(msg)
                    sent += 1
                time.sleep(0.01)
        time.sleep(2.0)  # the last messages reach the recorder, also on a loaded machine

        recorder.stop(self, "/test_record_probing", RECORDER, bag_path)
        with rosbag.Bag(bag_path) as bag:
            counts = {t: i.message_count for t, i in bag.get_type_and_topic_info().topics.items()}
        self.assertEqual(sum(counts.get(t, 0) for t in pubs), sent, "recorded %s of %d sent" % (counts, sent))

        converted = os.path.join(work, "converted.txt")
        run(tool("gf_bag_to_measurements"), "--bag", bag_path, "--model", model, "--plan", plan, "--output", converted)
        a, b = records(direct), records(converted)
        self.assertEqual(len(a), len(b))
        for ra, rb in zip(a, b):
            ids = 2 if ra[0] == "tip" else 3  # record kind, press id and (but for a tip) vertex
            self.assertEqual(ra[:ids], rb[:ids])
            self.assertEqual(len(ra), len(rb), "%s vs %s" % (ra, rb))
            for x, y in zip(ra[ids:], rb[ids:]):
                self.assertAlmostEqual(float(x), float(y), delta=1e-9, msg="%s vs %s" % (ra, rb))
        os.remove(bag_path)


if __name__ == "__main__":
    rospy.init_node("test_record_probing")
    rostest.rosrun("deformable_gf", "test_record_probing", RecordProbingTest, sys.argv)
