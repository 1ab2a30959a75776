#!/usr/bin/env python3
"""rostest: launch/record_contacts.launch records a contact sequence (record_contacts.test).

The test drives the sphere probe into the top and holds it, then stops the recorder
with SIGINT (Ctrl-C, as the launch file says) so that rosbag closes NAME.bag.active into
NAME.bag, and reads the bag back: the pose topic, the contact states (in contact) and
the probe's wrench stream, each with what was going on.
"""
import os
import sys
import time
import unittest

import rosbag
import rospy
import rostest

import recorder
import sim_client as sc

SIM = "/deformable_sim"
RECORDER = "/record_contacts"
TOPICS = ["/phantom/pose", SIM + "/contact_state", SIM + "/probe/wrench"]
RADIUS = 0.008


class RecordContactsTest(unittest.TestCase):
    def test_bag_holds_poses_states_and_wrenches(self):
        bag_path = rospy.get_param("~bag")
        nodule = sc.Nodule(SIM)
        self.assertTrue(sc.wait_for(lambda: recorder.subscribed("/test_record_contacts", RECORDER, TOPICS), 60, 0.2),
                        "%s never subscribed to %s" % (RECORDER, TOPICS))
        driver = sc.Driver("/phantom/pose", rate=200.0)
        self.assertTrue(driver.wait_connected(60), "the node never subscribed to /phantom/pose")
        z_contact = nodule.z_top + RADIUS
        t0 = time.time() + 0.2
        driver.set(lambda t: (0.0, 0.0, z_contact + 0.001 - 0.003 * min(max(t - t0, 0.0) / 1.5, 1.0)))
        driver.start()
        time.sleep(3.2)
        driver.stop()
        time.sleep(0.3)  # the last messages reach the recorder
        sent = len(driver.sent)

        recorder.stop(self, "/test_record_contacts", RECORDER, bag_path)

        with rosbag.Bag(bag_path) as bag:
            info = bag.get_type_and_topic_info().topics
            for t in TOPICS:
                self.assertIn(t, info, "topic %s not in the bag (it has %s)" % (t, sorted(info)))
            self.assertGreaterEqual(info["/phantom/pose"].message_count, 0.9 * sent,
                                    "%d of %d poses recorded" % (info["/phantom/pose"].message_count, sent))
            states = [m for _, m, _ in bag.read_messages(topics=[SIM + "/contact_state"])]
            wrenches = [m for _, m, _ in bag.read_messages(topics=[SIM + "/probe/wrench"])]
        rospy.loginfo("bag: %d poses (of %d sent), %d contact states, %d probe wrenches",
                      info["/phantom/pose"].message_count, sent, len(states), len(wrenches))
        self.assertTrue(any(s.vertex_ids for s in states), "no contact state in contact among %d" % len(states))
        self.assertGreater(len(wrenches), 1000, "only %d probe wrenches in ~3 s of a 1 kHz stream" % len(wrenches))
        self.assertGreater(max(w.wrench.force.z for w in wrenches), 0.01, "no contact force in the recorded wrenches")
        self.assertEqual({w.header.frame_id for w in wrenches}, {"probe_link"})
        os.remove(bag_path)


if __name__ == "__main__":
    rospy.init_node("test_record_contacts")
    rostest.rosrun("deformable_gf", "test_record_contacts", RecordContactsTest, sys.argv)
