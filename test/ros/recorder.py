"""Shared by the rostests of the recording launch files: whether a rosbag recorder has
subscribed, and stopping it with SIGINT (Ctrl-C, as the launch files say) so that rosbag
closes NAME.bag.active into NAME.bag.

Not a test itself (not executable); the test scripts import it from their directory.
"""
import os
import signal
from xmlrpc.client import ServerProxy

import rosgraph
import rosnode

import sim_client as sc


def subscribed(caller, node, topics):
    """Whether `node` subscribes to every topic of `topics` (asking the master as `caller`)."""
    _, subs, _ = rosgraph.Master(caller).getSystemState()
    have = {t for t, nodes in subs if node in nodes}
    return all(t in have for t in topics)


def stop(test, caller, node, bag_path, timeout=20):
    """Sends SIGINT to the recorder `node` and asserts (on the unittest `test`) that it closed `bag_path`."""
    api = rosnode.get_api_uri(rosgraph.Master(caller), node, skip_cache=True)
    test.assertTrue(api, "no API URI for " + node)
    code, _, pid = ServerProxy(api).getPid(caller)
    test.assertEqual(code, 1, "getPid failed on " + node)
    os.kill(pid, signal.SIGINT)
    closed = sc.wait_for(lambda: os.path.exists(bag_path) and not os.path.exists(bag_path + ".active"), timeout, 0.1)
    test.assertTrue(closed, "rosbag did not close %s after SIGINT (exists: %s, .active: %s)"
                    % (bag_path, os.path.exists(bag_path), os.path.exists(bag_path + ".active")))
