#!/usr/bin/env python3
"""rostest: the demo of run_demo.sh (demo.launch) plays the whole shipped sequence and
writes its picture."""
import os
import sys
import time
import unittest

import rospy
import rostest


class DemoTest(unittest.TestCase):
    def test_demo_writes_its_picture(self):
        png = rospy.get_param("~png")
        start = time.time()
        end = start + 150
        while time.time() < end and not (os.path.exists(png) and os.path.getmtime(png) >= start - 1):
            time.sleep(0.2)
        self.assertTrue(os.path.exists(png) and os.path.getmtime(png) >= start - 1,
                        "the demo wrote no picture at " + png)
        self.assertGreater(os.path.getsize(png), 10000)


if __name__ == "__main__":
    rospy.init_node("test_demo")
    rostest.rosrun("deformable_gf", "test_demo", DemoTest, sys.argv)
