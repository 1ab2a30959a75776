"""Shared by the Python rostests: a client's view of deformable_sim (its latched
topology, wrench and contact-state streams, diagnostics) and a device driver that
streams poses from its own thread and logs every pose it sent.

Not a test itself (not executable); the test scripts import it from their directory.
"""
import math
import threading
import time

import rospy
from deformable_gf.msg import ContactState, SurfaceTopology
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, WrenchStamped

OBJECT_FRAME = "deformable_object"


def wait_for(pred, timeout, step=0.005):
    """Polls pred until it holds or timeout [s] of wall time passed; returns pred()."""
    end = time.time() + timeout
    while time.time() < end and not rospy.is_shutdown():
        if pred():
            return True
        time.sleep(step)
    return bool(pred())


def stamp_sec(stamp):
    return stamp.secs + 1e-9 * stamp.nsecs


def median(xs):
    s = sorted(xs)
    n = len(s)
    if n == 0:
        return float("nan")
    return s[n // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])


class Nodule:
    """The rest shape from the node's latched ~surface_topology."""

    def __init__(self, sim, timeout=90):
        self.msg = None
        sub = rospy.Subscriber(sim + "/surface_topology", SurfaceTopology, self._on)
        ok = wait_for(lambda: self.msg is not None, timeout, 0.05)
        sub.unregister()
        if not ok:
            raise AssertionError("no %s/surface_topology within %g s: the node did not start" % (sim, timeout))
        pts = self.msg.rest_positions
        self.z_top = max(p.z for p in pts)
        lo = [min(getattr(p, a) for p in pts) for a in "xyz"]
        hi = [max(getattr(p, a) for p in pts) for a in "xyz"]
        self.extent = max(h - l for h, l in zip(hi, lo))
        self.vertex_count = self.msg.vertex_count
        self.fixed = set(self.msg.fixed_vertex_ids)

    def _on(self, msg):
        self.msg = msg

    def max_depth(self, sim):
        """The node's ~max_penetration (0: a quarter of the object size)."""
        m = float(rospy.get_param(sim + "/max_penetration", 0.0))
        return m if m > 0 else 0.25 * self.extent


class WrenchLog:
    """Every WrenchStamped on a topic: (stamp [s], receipt time [s], fx, fy, fz, tx, ty, tz)."""

    def __init__(self, topic):
        self.topic = topic
        self.lock = threading.Lock()
        self.rows = []
        self.frames = set()
        self.sub = rospy.Subscriber(topic, WrenchStamped, self._on, queue_size=5000, tcp_nodelay=True)

    def _on(self, m):
        f, t = m.wrench.force, m.wrench.torque
        row = (stamp_sec(m.header.stamp), time.time(), f.x, f.y, f.z, t.x, t.y, t.z)
        with self.lock:
            self.rows.append(row)
            self.frames.add(m.header.frame_id)

    def count(self):
        with self.lock:
            return len(self.rows)

    def snapshot(self, since=None):
        """Rows with stamp >= since (all rows if None)."""
        with self.lock:
            rows = list(self.rows)
        return rows if since is None else [r for r in rows if r[0] >= since]

    def wait_rows(self, n, since, timeout):
        """Waits for n rows stamped at or after `since`; returns them (maybe fewer)."""
        wait_for(lambda: len(self.snapshot(since)) >= n, timeout, 0.002)
        return self.snapshot(since)

    def settled(self, since, n=20, timeout=5.0):
        """Median force (fx, fy, fz) over the last n rows stamped after `since`."""
        rows = self.wait_rows(n, since, timeout)[-n:]
        if not rows:
            return None
        return tuple(median([r[i] for r in rows]) for i in (2, 3, 4))

    def close(self):
        self.sub.unregister()


class StateLog:
    """ContactState messages with their receipt time."""

    def __init__(self, topic):
        self.lock = threading.Lock()
        self.msgs = []
        self.sub = rospy.Subscriber(topic, ContactState, self._on, queue_size=1000, tcp_nodelay=True)

    def _on(self, m):
        with self.lock:
            self.msgs.append((time.time(), m))

    def snapshot(self):
        with self.lock:
            return list(self.msgs)

    def with_stamp(self, stamp):
        with self.lock:
            for t, m in self.msgs:
                if m.header.stamp == stamp:
                    return t, m
        return None

    def close(self):
        self.sub.unregister()


class DiagLog:
    """The latest /diagnostics status whose name contains the node's name."""

    def __init__(self, node_name):
        self.node_name = node_name
        self.lock = threading.Lock()
        self.latest = None
        self.received = 0
        self.sub = rospy.Subscriber("/diagnostics", DiagnosticArray, self._on, queue_size=10)

    def _on(self, arr):
        for s in arr.status:
            if self.node_name in s.name:
                with self.lock:
                    self.latest = (time.time(), s)
                    self.received += 1

    def next_status(self, timeout=10.0):
        """A status received after this call (diagnostics come once a second)."""
        t0 = time.time()
        ok = wait_for(lambda: self.latest is not None and self.latest[0] > t0, timeout, 0.02)
        return self.latest[1] if ok else None

    def close(self):
        self.sub.unregister()


def pose_msg(x, y, z, frame=OBJECT_FRAME, stamp=None, q=(0.0, 0.0, 0.0, 1.0)):
    m = PoseStamped()
    m.header.frame_id = frame
    m.header.stamp = rospy.Time.now() if stamp is None else stamp
    m.pose.position.x, m.pose.position.y, m.pose.position.z = x, y, z
    (m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z, m.pose.orientation.w) = q
    return m


class Driver:
    """A device driver: publishes target() -> (x, y, z[, frame, q]) at `rate` Hz from its
    own thread (stamps = now) while running; `sent` logs (send time, x, y, z, frame).
    sync: each pose is written to the socket inside publish() (rospy without a queue),
    so a send time is when the pose left, not when it was queued."""

    def __init__(self, topic, rate=1000.0, sync=False):
        self.pub = rospy.Publisher(topic, PoseStamped, queue_size=None if sync else 100, tcp_nodelay=True)
        self.period = 1.0 / rate
        self.lock = threading.Lock()
        self.target = None
        self.sent = []
        self.running = False
        self.thread = None

    def wait_connected(self, timeout=60):
        return wait_for(lambda: self.pub.get_num_connections() > 0, timeout, 0.05)

    def set(self, target):
        """target: a function of the wall time, or a fixed tuple."""
        with self.lock:
            self.target = target if callable(target) else (lambda t, v=tuple(target): v)

    def start(self):
        if self.running:
            return
        self.running = True
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def stop(self):
        self.running = False
        if self.thread:
            self.thread.join()
            self.thread = None

    def _run(self):
        next_t = time.time()
        while self.running and not rospy.is_shutdown():
            now = time.time()
            with self.lock:
                target = self.target
            if target is not None:
                v = target(now)
                frame = v[3] if len(v) > 3 else OBJECT_FRAME
                q = v[4] if len(v) > 4 else (0.0, 0.0, 0.0, 1.0)
                self.pub.publish(pose_msg(v[0], v[1], v[2], frame, rospy.Time.from_sec(now), q))
                self.sent.append((now, v[0], v[1], v[2], frame))
            next_t += self.period
            delay = next_t - time.time()
            if delay > 0:
                time.sleep(delay)
            elif delay < -0.05:
                next_t = time.time()  # far behind: restart the schedule rather than burst

    def achieved_rate(self, t0, t1):
        n = sum(1 for s in self.sent if t0 <= s[0] < t1)
        return n / max(t1 - t0, 1e-9)


def norm(v):
    return math.sqrt(sum(c * c for c in v))
