#!/usr/bin/env python3
"""Node-level haptics benchmark: deformable_sim's haptic output as a device driver sees it.

Starts its own ROS master (rosmaster --core on a random free port) and the node binary
(default parameters from config/deformable_sim.yaml plus the sphere probe of
config/tools_probe.yaml, posed by /phantom/pose), once per contact mode, and drives the
probe from a 1 kHz driver thread (geometry_msgs/PoseStamped on /phantom/pose) while
recording every ~probe/wrench, ~contact_state and /diagnostics message:

  slide    press 2 mm into the top of the default nodule, scrape +-6 mm in x and draw a
           circle of radius 4 mm at 9 mm/s (the path of test/ros/test_slide.py); the
           converged fraction of the in-contact contact solves (the node's diagnostics
           at the end of the slide), and the largest step |f[k] - f[k-1]| between
           consecutive received wrenches against test_slide.py's bound
           k_max |dp| + 5 mN;
  latency  from 2 mm deep, N alternating steps of the pose by +0.2 / -0.2 mm in z, each
           held 40 +- 5 ms (random phase to the node's loops): the time from the publish of the stepped pose to the receipt of
           the first wrench whose force_z has moved by more than half the expected
           change (measured stiffness x 0.2 mm).

Prints a Markdown report (the suite's page); --out DIR also writes DIR/node_haptics.md
and DIR/raw/node_haptics.csv; --csv-dir DIR writes only the CSV (DIR/node_haptics.csv).
Exits non-zero when the measurement itself fails (no master, the node dies, no wrench
stream, no contact, no converged-fraction diagnostics, steps not seen in the wrench); the
numbers are reported, not judged. --trace also writes every wrench of the steps.

  bench/node/bench_node_haptics.py --out docs/benchmarks     # full run, ~1.5 min
  bench/node/bench_node_haptics.py --quick                   # N = 30, shorter slides
"""
import argparse
import csv
import datetime
import math
import os
import platform
import random
import shlex
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import warnings

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
SIM = "/deformable_sim"
POSE_TOPIC = "/phantom/pose"
FRAME = "deformable_object"
Z_TOP_DEFAULT = 0.0218966     # top of the default nodule [m] (used if no topology arrives)
RADIUS = 0.008                # sphere probe of config/tools_probe.yaml [m]
DEPTH = 0.002                 # press depth [m]
STEP = 0.0002                 # latency step [m]
HOLD = 0.040                  # hold per latency step [s] (mean)
HOLD_JITTER = 0.005           # +- uniform: steps meet the node's 100 Hz contact solves at any phase
SPEED = 0.009                 # slide speed [m/s]
RATE = 1000.0                 # driver rate [Hz]
# test_slide.py's force-step bound: |f[k] - f[k-1]| <= k_max |dp| + SLACK, dp the extent
# of the poses sent in [t[k-1] - LATENCY, t[k]] and the last one before
LATENCY = 0.004               # [s]
SLACK = 0.005                 # [N]
SLIDE_PHASES = ("scrape", "to_circle", "circle", "back")

# the device path shared with the slide rostest
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "test", "ros"))
from piecewise_path import Path, press_secant  # noqa: E402


# ----------------------------------------------------------------------------- setup

def ros_imports(devel):
    """Imports rospy and the package's messages (from the devel space if not sourced)."""
    global rospy, rosparam, rosgraph, np, ContactState, SurfaceTopology, DiagnosticArray, PoseStamped, WrenchStamped
    sys.path[:0] = [p for p in (os.path.join(devel, "lib", "python3", "dist-packages"),) if os.path.isdir(p)]
    try:
        import rospy  # noqa: F401
    except ImportError:
        # a pyenv or venv python3 first on PATH: the system one has rospy
        if os.path.exists("/usr/bin/python3") and os.path.realpath(sys.executable) != os.path.realpath("/usr/bin/python3"):
            os.execv("/usr/bin/python3", ["/usr/bin/python3"] + sys.argv)
        raise
    import numpy as np  # noqa: F401
    import rosgraph  # noqa: F401
    import rosparam  # noqa: F401
    import rospy  # noqa: F811
    from deformable_gf.msg import ContactState, SurfaceTopology  # noqa: F401
    from diagnostic_msgs.msg import DiagnosticArray  # noqa: F401
    from geometry_msgs.msg import PoseStamped, WrenchStamped  # noqa: F401
    globals().update(rospy=rospy, rosparam=rosparam, rosgraph=rosgraph, np=np, ContactState=ContactState,
                     SurfaceTopology=SurfaceTopology, DiagnosticArray=DiagnosticArray, PoseStamped=PoseStamped,
                     WrenchStamped=WrenchStamped)


def free_port():
    for _ in range(200):
        port = random.randint(20000, 40000)
        ok = True
        for host in ("127.0.0.1", "0.0.0.0"):
            s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            try:
                s.bind((host, port))
            except OSError:
                ok = False
            finally:
                s.close()
        if ok:
            return port
    raise RuntimeError("no free port in 20000-40000")


def ros_session(bin_arg, tmp_prefix, name):
    """The node binary, an environment for a private ROS master on a free port (also set
    in this process) and a temporary folder for its logs; imports rospy."""
    ws = os.environ.get("DGF_WS", os.path.join(REPO, ".ws"))
    bindir = os.path.abspath(bin_arg) if bin_arg else os.path.join(ws, "devel", "lib", "deformable_gf")
    node_bin = os.path.join(bindir, "deformable_sim")
    if not os.access(node_bin, os.X_OK):
        sys.exit("%s: no node binary %s (build the workspace or pass --bin)" % (name, node_bin))
    devel = os.path.dirname(os.path.dirname(bindir))
    tmp = tempfile.mkdtemp(prefix=tmp_prefix)
    port = free_port()
    env = dict(os.environ)
    env["PATH"] = "/usr/bin:/bin:" + env.get("PATH", "")
    env["ROS_MASTER_URI"] = "http://localhost:%d" % port
    env["ROS_HOME"] = tmp
    env["ROS_LOG_DIR"] = os.path.join(tmp, "log")
    env.pop("ROS_IP", None)
    env["ROS_HOSTNAME"] = "localhost"
    env.pop("ROS_NAMESPACE", None)
    for k in ("ROS_MASTER_URI", "ROS_HOME", "ROS_LOG_DIR", "ROS_HOSTNAME"):
        os.environ[k] = env[k]
    os.environ.pop("ROS_IP", None)
    os.environ.pop("ROS_NAMESPACE", None)
    ros_imports(devel)
    return node_bin, env, tmp


def start_master(procs, env, tmp, caller):
    master = procs.start("rosmaster", ["rosmaster", "--core", "-p", env["ROS_MASTER_URI"].rsplit(":", 1)[1]], env,
                         os.path.join(tmp, "master.log"))
    m = rosgraph.Master(caller, master_uri=env["ROS_MASTER_URI"])
    if not wait_for(lambda: master.poll() is None and m.is_online(), 20, 0.1):
        raise RuntimeError("rosmaster at %s did not come up (%s)" % (env["ROS_MASTER_URI"], os.path.join(tmp, "master.log")))
    return master


def run_or_exit(name, tmp, procs, body):
    """body(); on any exception the reason and the log folder are printed, every process
    this bench started is stopped and the bench exits 1."""
    try:
        return body()
    except Exception as e:
        print("%s: FAILED: %s (logs in %s)" % (name, e, tmp), file=sys.stderr)
        procs.stop_all()
        sys.exit(1)
    finally:
        procs.stop_all()


class Procs:
    """The processes this bench started; stopped by their PIDs only."""

    def __init__(self):
        self.procs = []

    def start(self, name, cmd, env, log):
        f = open(log, "w")
        p = subprocess.Popen(cmd, env=env, stdout=f, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        p._log, p._name = f, name
        self.procs.append(p)
        return p

    def stop(self, p, timeout=10.0):
        if p not in self.procs:
            return
        self.procs.remove(p)
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
            try:
                p.wait(timeout)
            except subprocess.TimeoutExpired:
                p.terminate()
                try:
                    p.wait(3)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
        p._log.close()

    def stop_all(self):
        for p in reversed(list(self.procs)):
            self.stop(p)


def wait_for(pred, timeout, step=0.005):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if pred():
            return True
        time.sleep(step)
    return bool(pred())


def median(xs):
    s = sorted(xs)
    n = len(s)
    if n == 0:
        return float("nan")
    return s[n // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])


def pct(xs, q):
    """Nearest-rank percentile (q in [0, 100]) of the finite values."""
    s = sorted(x for x in xs if math.isfinite(x))
    if not s:
        return float("nan")
    return s[min(len(s) - 1, max(0, int(math.ceil(q / 100.0 * len(s))) - 1))]


# ----------------------------------------------------------------------------- client

class Logs:
    """Every wrench (receipt monotonic and wall time, stamp, force), contact state and
    diagnostics status of the node, from rospy's receive threads."""

    def __init__(self):
        self.lock = threading.Lock()
        self.clear()
        self.wsub = rospy.Subscriber(SIM + "/probe/wrench", WrenchStamped, self._on_wrench, queue_size=10000,
                                     tcp_nodelay=True)
        self.ssub = None
        self.dsub = rospy.Subscriber("/diagnostics", DiagnosticArray, self._on_diag, queue_size=20)

    def watch_states(self, on):
        """~contact_state only while sliding (a device driver reading the wrench alone does not take it)."""
        if on and self.ssub is None:
            self.ssub = rospy.Subscriber(SIM + "/contact_state", ContactState, self._on_state, queue_size=1000,
                                         tcp_nodelay=True)
        elif not on and self.ssub is not None:
            self.ssub.unregister()
            self.ssub = None

    def clear(self):
        with self.lock:
            self.wrench = []   # (recv mono, recv wall, stamp wall, fx, fy, fz)
            self.states = []   # (recv mono, stamp, in contact, converged, spectral norm of the tool stiffness)
            self.diag = []     # (recv mono, {key: value})

    def _on_wrench(self, m):
        tm, tw = time.monotonic(), time.time()
        f = m.wrench.force
        row = (tm, tw, m.header.stamp.to_sec(), f.x, f.y, f.z)
        with self.lock:
            self.wrench.append(row)

    def _on_state(self, m):
        tm = time.monotonic()
        k = 0.0
        if len(m.tool_stiffness) == 9:
            k = float(np.linalg.norm(np.array(m.tool_stiffness).reshape(3, 3), 2))
        with self.lock:
            self.states.append((tm, m.header.stamp.to_sec(), bool(m.vertex_ids), bool(m.converged), k))

    def _on_diag(self, arr):
        tm = time.monotonic()
        for s in arr.status:
            if "deformable_sim" in s.name:
                with self.lock:
                    self.diag.append((tm, {kv.key: kv.value for kv in s.values}))

    def wrenches(self, since=None):
        with self.lock:
            rows = list(self.wrench)
        return rows if since is None else [r for r in rows if r[0] >= since]

    def status_after(self, t, timeout=5.0):
        """The first diagnostics status received after monotonic time t."""
        def find():
            with self.lock:
                return next((d for tm, d in self.diag if tm > t), None)
        wait_for(lambda: find() is not None, timeout, 0.02)
        return find()

    def state_rows(self, t0, t1):
        with self.lock:
            return [s for s in self.states if t0 <= s[0] <= t1]


def surface_top(timeout):
    got = []
    sub = rospy.Subscriber(SIM + "/surface_topology", SurfaceTopology, lambda m: got.append(m))
    ok = wait_for(lambda: bool(got), timeout, 0.05)
    sub.unregister()
    if not ok:
        return None
    return max(p.z for p in got[0].rest_positions)


class Driver:
    """A device driver thread: publishes target(t) -> (x, y, z) every 1/RATE s (synchronous
    rospy publisher: publish() writes to the socket). A target set by mark() is sent
    from the next tick on, at a random phase (phase_jitter); the monotonic and wall time
    just before its first publish are recorded in `marks`. `sent` logs (wall time, x, y, z) of every pose."""

    def __init__(self, phase_jitter=True):
        self.phase_jitter = phase_jitter
        with warnings.catch_warnings():  # queue_size=None on purpose: publish() writes to the socket
            warnings.simplefilter("ignore")
            self.pub = rospy.Publisher(POSE_TOPIC, PoseStamped, queue_size=None, tcp_nodelay=True)
        self.lock = threading.Lock()
        self.target = None
        self.pending_mark = None
        self.marks = []
        self.sent = []
        self.running = False
        self.thread = None
        self.msg = PoseStamped()
        self.msg.header.frame_id = FRAME
        self.msg.pose.orientation.w = 1.0

    def set(self, target):
        with self.lock:
            self.target = target if callable(target) else (lambda t, v=tuple(target): v)

    def mark(self, xyz):
        """A fixed target whose first publish is timed."""
        with self.lock:
            self.target = lambda t, v=tuple(xyz): v
            self.pending_mark = tuple(xyz)

    def start(self):
        self.running = True
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def stop(self):
        self.running = False
        if self.thread:
            self.thread.join()
            self.thread = None

    def _run(self):
        period = 1.0 / RATE
        next_t = time.monotonic()
        m = self.msg
        while self.running and not rospy.is_shutdown():
            with self.lock:
                target, mark = self.target, self.pending_mark
                self.pending_mark = None
            if mark is not None and self.phase_jitter:
                # a device's clock is not the haptic loop's: start the stepped pose's 1 kHz
                # schedule at a random phase (else every step meets the loop's tick alike)
                time.sleep(random.uniform(0.0, period))
                next_t = time.monotonic()
            if target is not None:
                now = time.time()
                x, y, z = target(now)[:3]
                m.header.stamp = rospy.Time.from_sec(now)
                m.header.seq += 1
                m.pose.position.x, m.pose.position.y, m.pose.position.z = x, y, z
                if mark is not None:
                    self.marks.append((time.monotonic(), time.time(), mark))
                self.pub.publish(m)
                self.sent.append((now, x, y, z))
            next_t += period
            delay = next_t - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            elif delay < -0.05:
                next_t = time.monotonic()

    def rate(self, t0, t1):
        """Poses sent per second in [t0, t1] (wall time)."""
        n = sum(1 for s in self.sent if t0 <= s[0] < t1)
        return n / max(t1 - t0, 1e-9)


# ----------------------------------------------------------------------------- slide

def slide_path(z_contact, quick):
    """test_slide.py's path (shorter with --quick): (duration, phase, f(s) -> (x, y, z))."""
    z_in, z_above = z_contact - DEPTH, z_contact + 0.0005
    a_x, r = (0.002, 0.002) if quick else (0.006, 0.004)
    seg = [(0.5, "approach", lambda s: (0.0, 0.0, z_above)),
           (1.0 if quick else 2.0, "press", lambda s: (0.0, 0.0, z_above + s * (z_in - z_above))),
           (0.5, "hold", lambda s: (0.0, 0.0, z_in))]
    for a, b in ((0.0, a_x), (a_x, -a_x), (-a_x, 0.0)):
        seg.append((abs(b - a) / SPEED, "scrape", lambda s, a=a, b=b: (a + s * (b - a), 0.0, z_in)))
    seg.append((r / SPEED, "to_circle", lambda s: (s * r, 0.0, z_in)))
    seg.append((2 * math.pi * r / SPEED, "circle",
                lambda s: (r * math.cos(2 * math.pi * s), r * math.sin(2 * math.pi * s), z_in)))
    seg.append((r / SPEED, "back", lambda s: ((1 - s) * r, 0.0, z_in)))
    seg.append((0.3, "hold_end", lambda s: (0.0, 0.0, z_in)))
    return seg, a_x, r


def slide_analysis(rows, sent, path, k_states):
    """test_slide.py's force-step check over the sliding phases (stamps = node wall time)."""
    ts = np.array([s[0] for s in sent])
    P = np.array([s[1:4] for s in sent])

    def z_at(t):
        return P[max(int(np.searchsorted(ts, t, side="right")) - 1, 0), 2]

    press = [(z_at(r[2]), r[5]) for r in rows if path.phase_at(r[2])[0] == "press"]
    k_press = press_secant(press)
    k_max = max(k_states, k_press)
    steps = []   # (|df|, bound, |dp|, t, phase, fz)
    gaps = 0
    slide = [r for r in rows if path.phase_at(r[2])[0] in SLIDE_PHASES]
    for a, b in zip(slide, slide[1:]):
        i0 = max(int(np.searchsorted(ts, a[2] - LATENCY, side="right")) - 1, 0)
        i1 = max(int(np.searchsorted(ts, b[2], side="right")), i0 + 1)
        box = P[i0:i1]
        dp = float(np.linalg.norm(box.max(axis=0) - box.min(axis=0)))
        df = math.sqrt(sum((b[i] - a[i]) ** 2 for i in (3, 4, 5)))
        if b[2] - a[2] > 0.0015:
            gaps += 1
        steps.append((df, k_max * dp + SLACK, dp, b[2] - path.t0, path.phase_at(b[2])[0], b[5]))
    worst = max(steps) if steps else (float("nan"),) * 5 + ("",)
    over = [s for s in steps if s[0] > s[1]]
    fz_slide = [r[5] for r in slide]
    fxy = max([math.hypot(r[3], r[4]) for r in slide], default=float("nan"))
    hold = [r[5] for r in rows if path.phase_at(r[2])[0] == "hold"]
    return dict(k_states=k_states, k_press=k_press, k_max=k_max, pairs=len(steps), gaps=gaps,
                df_max=worst[0], df_max_bound=worst[1], df_max_dp=worst[2], df_max_t=worst[3], df_max_phase=worst[4],
                bound_median=median([s[1] for s in steps]), bound_nominal=k_max * SPEED * (0.001 + LATENCY) + SLACK,
                over=len(over), over_twice=sum(1 for s in over if s[0] > 2 * s[1]),
                over_list=sorted(over, reverse=True)[:5],
                fz_hold=median(hold), fxy_max_slide=fxy, fz_min_slide=min(fz_slide) if fz_slide else float("nan"),
                fz_max_slide=max(fz_slide) if fz_slide else float("nan"))


# ----------------------------------------------------------------------------- latency

def settle(logs, tol=5e-4, window=0.1, timeout=3.0):
    """Waits until force_z spans less than tol over the last `window` s; its median then."""
    t_start = time.monotonic()
    time.sleep(window + 0.02)
    while True:
        now = time.monotonic()
        fz = [r[5] for r in logs.wrenches(now - window)]
        if len(fz) > 0.5 * window * RATE and (max(fz) - min(fz) < tol or now - t_start > timeout):
            return median(fz), now - t_start, max(fz) - min(fz)
        time.sleep(0.02)


def latency_steps(logs, driver, z_in, n, jitter=True):
    """The stiffness from the settled forces at z_in and z_in + STEP, then n alternating
    steps held HOLD s each; per step (publish mono, publish wall, direction, expected)."""
    x0 = (0.0, 0.0)
    driver.mark(x0 + (z_in,))
    f_a, t_a, _ = settle(logs)
    driver.mark(x0 + (z_in + STEP,))
    f_b, t_b, _ = settle(logs)
    driver.mark(x0 + (z_in,))
    f_a2, t_a2, _ = settle(logs)
    k = abs(0.5 * (f_a + f_a2) - f_b) / STEP
    n_marks = len(driver.marks)
    next_t = time.monotonic() + 0.01
    for i in range(n):
        up = i % 2 == 0
        driver.mark(x0 + (z_in + STEP if up else z_in,))
        next_t += HOLD + (random.uniform(-HOLD_JITTER, HOLD_JITTER) if jitter else 0.0)
        time.sleep(max(0.0, next_t - time.monotonic()))
    time.sleep(0.05)
    marks = driver.marks[n_marks:]
    return dict(k=k, f_deep=0.5 * (f_a + f_a2), f_shallow=f_b, settle_s=t_a + t_b + t_a2, marks=marks)


def latency_analysis(logs, lat, z_in):
    rows = logs.wrenches()
    recv = [r[0] for r in rows]
    expected = lat["k"] * STEP
    out = []
    marks = lat["marks"]
    for j, (tm, tw, target) in enumerate(marks):
        up = target[2] > z_in + 0.5 * STEP
        sign = -1.0 if up else 1.0      # shallower: less force along +z
        t_end = marks[j + 1][0] if j + 1 < len(marks) else tm + HOLD
        i1 = int(np.searchsorted(recv, tm))
        # the force before: the wrenches of the last 10 ms (at least the last 3 received,
        # however old: a stalled stream still has the previous step's settled force)
        i0 = min(int(np.searchsorted(recv, tm - 0.010)), max(i1 - 3, 0))
        base = median([r[5] for r in rows[i0:i1]])
        hit = None
        for r in rows[i1:]:
            if r[0] > t_end:
                break
            if sign * (r[5] - base) > 0.5 * expected:
                hit = r
                break
        if hit is None:
            out.append(dict(i=j, up=up, base=base, latency=float("nan"), inbound=float("nan"),
                            outbound=float("nan"), fz=float("nan"), level=float("nan"), transient=float("nan")))
        else:
            # the force 3-6 ms after the first moved wrench (before the next contact solve's
            # update has blended in), and how far the first 3 ms went beyond it along the step
            th = hit[0]
            level = median([r[5] for r in rows[i1:] if th + 0.003 <= r[0] < th + 0.006])
            first = [r[5] for r in rows[i1:] if th <= r[0] < th + 0.003]
            transient = max(sign * (f - level) for f in first) if first else float("nan")
            out.append(dict(i=j, up=up, base=base, latency=hit[0] - tm, inbound=hit[2] - tw, outbound=hit[1] - hit[2],
                            fz=hit[5], level=level, transient=transient))
    return out


# ----------------------------------------------------------------------------- a mode

def num(d, key):
    try:
        return float(d.get(key, "nan").split()[0])
    except (ValueError, IndexError, AttributeError):
        return float("nan")


def run_mode(mode, a, procs, env, tmp, logs, driver, node_bin, yamls):
    ns = SIM + "/"
    try:
        rosparam.delete_param(SIM)
    except Exception:
        pass
    for y in yamls:
        for params, pns in rosparam.load_file(y, default_namespace=ns):
            rosparam.upload_params(pns, params)
    rospy.set_param(SIM + "/contact_mode", mode)
    rospy.set_param(SIM + "/haptic_rate", RATE)
    for kv in a.param:
        key, _, value = kv.partition("=")
        rospy.set_param(SIM + "/" + key.strip(), yaml.safe_load(value))
    logs.clear()
    t_start = time.monotonic()
    node = procs.start("deformable_sim", [node_bin, "__name:=deformable_sim"], env,
                       os.path.join(tmp, "node_%s.log" % mode))
    try:
        z_top = surface_top(60.0)
        if node.poll() is not None:
            raise RuntimeError("deformable_sim exited (%s) at start; log: %s" % (node.returncode, node._log.name))
        if z_top is None:
            raise RuntimeError("no %s/surface_topology within 60 s; log: %s" % (SIM, node._log.name))
        if not wait_for(lambda: driver.pub.get_num_connections() > 0, 30, 0.02):
            raise RuntimeError("the node never subscribed to %s" % POSE_TOPIC)
        if not wait_for(lambda: len(logs.wrenches()) > 20, 30, 0.02):
            raise RuntimeError("no %s/probe/wrench stream" % SIM)
        startup = time.monotonic() - t_start
        z_in = z_top + RADIUS - DEPTH
        seg, a_x, r_c = slide_path(z_top + RADIUS, a.quick)
        path = Path(seg, time.time() + 0.3)
        logs.watch_states(True)
        sent0 = len(driver.sent)
        driver.set(path)
        t_slide_mono = time.monotonic()
        time.sleep(path.t0 - time.time() + path.duration)
        driver.mark((0.0, 0.0, z_in))    # hold where the path ends (and the latency part starts)
        t_end_mono = time.monotonic()
        st_slide = logs.status_after(t_end_mono, 5.0)
        if node.poll() is not None:
            raise RuntimeError("deformable_sim exited (%s) during the slide; log: %s" % (node.returncode, node._log.name))
        rows = [r for r in logs.wrenches() if path.t0 <= r[2] <= path.t0 + path.duration]
        sent = driver.sent[sent0:]
        states = logs.state_rows(t_slide_mono, t_end_mono + 0.05)
        logs.watch_states(False)
        k_states = max([s[4] for s in states], default=0.0)
        sl = slide_analysis(rows, sent, path, k_states)
        contact_states = [s for s in states if s[2]]
        sliding = [s for s in contact_states if path.phase_at(s[1])[0] in SLIDE_PHASES]
        sl.update(states_in_contact=len(contact_states), states_converged=sum(1 for s in contact_states if s[3]),
                  sliding_states=len(sliding), sliding_converged=sum(1 for s in sliding if s[3]),
                  driver_rate=driver.rate(path.t0, path.t0 + path.duration),
                  wrench_rate=len(rows) / path.duration, scrape=a_x, circle=r_c, duration=path.duration)
        if not (sl["fz_hold"] > 0.005):
            raise RuntimeError("no contact force 2 mm deep (median force_z %.4g N)" % sl["fz_hold"])
        if st_slide is None or "converged fraction" not in st_slide:
            raise RuntimeError("no /diagnostics status with 'converged fraction' after the slide (keys: %s)"
                               % sorted(st_slide or {}))
        d = st_slide
        sl.update(solves=num(d, "in-contact solves"), unconverged=num(d, "unconverged in-contact solves"),
                  fraction=d.get("converged fraction", "n/a"), contact_solves_all=num(d, "contact solves"),
                  solve_p99_ms=num(d, "contact solve p99 [ms]"), solve_rate=num(d, "contact solve rate [Hz]"))
        # latency
        lat = latency_steps(logs, driver, z_in, a.steps, jitter=not a.fixed_phase)
        t_lat_end = time.monotonic()
        st_end = logs.status_after(t_lat_end, 5.0) or {}
        steps = latency_analysis(logs, lat, z_in)
        trace = None
        if a.trace:
            t0 = lat["marks"][0][0] - 0.1 if lat["marks"] else 0.0
            trace = dict(wrench=[r for r in logs.wrenches(t0)], marks=lat["marks"])
        if node.poll() is not None:
            raise RuntimeError("deformable_sim exited (%s); log: %s" % (node.returncode, node._log.name))
        good = [s for s in steps if math.isfinite(s["latency"])]
        lw = [r for r in logs.wrenches(lat["marks"][0][0]) if r[0] <= t_lat_end] if lat["marks"] else []
        recv_gaps = [b[0] - a_[0] for a_, b in zip(lw, lw[1:])]
        stamp_gaps = [b[2] - a_[2] for a_, b in zip(lw, lw[1:])]
        if len(good) < 0.9 * len(steps) or lat["k"] <= 1.0:
            raise RuntimeError("latency: only %d of %d steps seen in the wrench (k = %.3g N/m)"
                               % (len(good), len(steps), lat["k"]))
        ms = [1e3 * s["latency"] for s in good]
        la = dict(k=lat["k"], f_deep=lat["f_deep"], f_shallow=lat["f_shallow"], n=len(steps), seen=len(good),
                  p50=pct(ms, 50), p99=pct(ms, 99), max=max(ms), mean=sum(ms) / len(ms),
                  in_p50=pct([1e3 * s["inbound"] for s in good], 50),
                  out_p50=pct([1e3 * s["outbound"] for s in good], 50),
                  in_p99=pct([1e3 * s["inbound"] for s in good], 99),
                  out_p99=pct([1e3 * s["outbound"] for s in good], 99),
                  over2=sum(1 for x in ms if x > 2.0),
                  recv_gaps5=sum(1 for x in recv_gaps if x > 0.005), recv_gap_max=max(recv_gaps, default=float("nan")),
                  stamp_gaps5=sum(1 for x in stamp_gaps if x > 0.005),
                  stamp_gap_max=max(stamp_gaps, default=float("nan")),
                  jump=pct([abs(s["level"] - s["base"]) for s in good], 50),
                  tr_p50=pct([s["transient"] for s in good], 50), tr_max=pct([s["transient"] for s in good], 100),
                  tr_big=sum(1 for s in good if s["transient"] > 0.5 * lat["k"] * STEP),
                  p50_up=pct([1e3 * s["latency"] for s in good if s["up"]], 50),
                  p50_down=pct([1e3 * s["latency"] for s in good if not s["up"]], 50),
                  step_p99_us=num(st_end, "haptic step p99 [us]"), step_max_us=num(st_end, "haptic step max [us]"),
                  rate_hz=num(st_end, "haptic rate achieved [Hz]"), period_max_ms=num(st_end, "haptic period max [ms]"),
                  overruns=num(st_end, "haptic overruns"), dropped=num(st_end, "haptic outputs dropped"),
                  limited=num(st_end, "haptic steps limited (force, rate or passivity)"),
                  rt=st_end.get("haptic realtime priority", "n/a"),
                  solves_end=num(st_end, "in-contact solves"), unconverged_end=num(st_end, "unconverged in-contact solves"),
                  refused=num(st_end, "refused tool poses"))
        return dict(mode=mode, z_top=z_top, trace=trace, startup=startup, slide=sl, lat=la, steps=steps, node_log=node._log.name)
    finally:
        procs.stop(node)
        time.sleep(0.3)


# ----------------------------------------------------------------------------- report

def g(x, d=3):
    if isinstance(x, str):
        return x
    return "n/a" if x is None or not math.isfinite(x) else "%.*g" % (d, x + 0.0)  # no "-0"


def fraction_cell(sl):
    if math.isfinite(sl["solves"]) and sl["solves"] > 0:
        return "%s (%d/%d)" % (sl["fraction"], sl["solves"] - sl["unconverged"], sl["solves"])
    return str(sl["fraction"])


def machine():
    facts = []
    try:
        facts.append("nproc %s" % subprocess.run(["nproc"], capture_output=True, text=True).stdout.strip())
    except OSError:
        facts.append("nproc %d" % os.cpu_count())
    try:
        with open("/proc/cpuinfo") as f:
            model = next((ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")), "")
        if model:
            facts.append(model)
    except OSError:
        pass
    facts.append("Linux %s" % platform.release())
    facts.append("Python %s" % platform.python_version())
    return ", ".join(facts)


def report(res, a, cmd, date, wall, load0, load1):
    L = []
    L.append("deformable_sim's haptic output as a device driver sees it: a Python client (rospy, this "
             "bench) streams the sphere probe's pose (r = 8 mm, config/tools_probe.yaml) on %s at 1 kHz from its own "
             "thread and records every `~probe/wrench`, `~contact_state` and `/diagnostics` message. Default "
             "parameters (config/deformable_sim.yaml: haptic loop 1 kHz, contact solves 100 Hz, passivity on, "
             "force-rate limit 200 N/s), the embedded default nodule (top at z = %.4f m), one node per contact "
             "mode on the bench's own master." % (POSE_TOPIC, res[0]["z_top"] if res and "z_top" in res[0] else
                                                   Z_TOP_DEFAULT))
    L.append("")
    L.append("| contact mode | pose->wrench latency p50 / p99 / max [ms] | steps | node: haptic step p99 [us] | "
             "node: haptic rate achieved [Hz] | slide: converged fraction (solves) | slide: largest force step [mN] "
             "| bound at that step [mN] | bound while sliding, median [mN] | steps over their bound |")
    L.append("|---|---|---|---|---|---|---|---|---|---|")
    for r in res:
        la, sl = r["lat"], r["slide"]
        L.append("| %s | %s / %s / %s | %d | %s | %s | %s | %s | %s | %s | %d of %d |" % (
            r["mode"], g(la["p50"]), g(la["p99"]), g(la["max"]), la["n"], g(la["step_p99_us"]), g(la["rate_hz"], 5),
            fraction_cell(sl), g(1e3 * sl["df_max"]), g(1e3 * sl["df_max_bound"]), g(1e3 * sl["bound_median"]),
            sl["over"], sl["pairs"]))
    L.append("")
    L.append("Details:")
    L.append("")
    L.append("| contact mode | k from settled forces [N/m] | force 2.0 / 1.8 mm deep [N] | latency steps seen | "
             "p50 up / down steps [ms] | pose in -> tick p50 / p99 [ms] | tick -> client p50 / p99 [ms] | "
             "steps > 2 ms | wrench gaps > 5 ms at the client / in the node's stamps (largest [ms]) | "
             "node: haptic step max [us] | node: period max [ms] | overruns | outputs dropped | steps limited | "
             "node startup [s] |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in res:
        la = r["lat"]
        L.append("| %s | %s | %s / %s | %d of %d | %s / %s | %s / %s | %s / %s | %d | %s | %s | %s | %s | %s | %s "
                 "| %s |" % (
                     r["mode"], g(la["k"], 4), g(la["f_deep"], 4), g(la["f_shallow"], 4), la["seen"], la["n"],
                     g(la["p50_up"]), g(la["p50_down"]), g(la["in_p50"]), g(la["in_p99"]), g(la["out_p50"]),
                     g(la["out_p99"]), la["over2"],
                     "%d (%s) / %d (%s)" % (la["recv_gaps5"], g(1e3 * la["recv_gap_max"]), la["stamp_gaps5"],
                                            g(1e3 * la["stamp_gap_max"])),
                     g(la["step_max_us"]), g(la["period_max_ms"]), g(la["overruns"]), g(la["dropped"]),
                     g(la["limited"]), g(r["startup"], 2)))
    L.append("")
    L.append("| contact mode | force change 3-6 ms after a step, median [mN] (k x 0.2 mm: k from settled forces) | "
             "transient beyond the new force in the first 3 ms, p50 / max [mN] | steps with a transient > half "
             "the change |")
    L.append("|---|---|---|---|")
    for r in res:
        la = r["lat"]
        L.append("| %s | %s (%s) | %s / %s | %d of %d |" % (
            r["mode"], g(1e3 * la["jump"]), g(1e3 * la["k"] * STEP), g(1e3 * la["tr_p50"]), g(1e3 * la["tr_max"]),
            la["tr_big"], la["seen"]))
    L.append("")
    L.append("| contact mode | slide path | k_max [N/m] (contact states / press secant) | largest step at | "
             "force_z hold / min / max while sliding [N] | max lateral force while sliding [N] | contact states converged: whole path / sliding | "
             "contact solve p99 [ms] | "
             "driver rate [Hz] | wrenches [1/s] | wrench gaps > 1.5 ms |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in res:
        sl = r["slide"]
        L.append("| %s | scrape +-%g mm, circle r = %g mm, %g s | %s (%s / %s) | t = %s s, %s, dp = %s um | "
                 "%s / %s / %s | %s | %d/%d / %d/%d | %s | %s | %s | %d |" % (
                     r["mode"], 1e3 * sl["scrape"], 1e3 * sl["circle"], round(sl["duration"], 2), g(sl["k_max"], 4),
                     g(sl["k_states"], 4), g(sl["k_press"], 4), g(sl["df_max_t"], 4), sl["df_max_phase"],
                     g(1e6 * sl["df_max_dp"]), g(sl["fz_hold"], 4), g(sl["fz_min_slide"], 4), g(sl["fz_max_slide"], 4),
                     g(sl["fxy_max_slide"], 3),
                     sl["states_converged"], sl["states_in_contact"], sl["sliding_converged"], sl["sliding_states"],
                     g(sl["solve_p99_ms"]), g(sl["driver_rate"], 4),
                     g(sl["wrench_rate"], 4), sl["gaps"]))
    L.append("")
    L.append("What is measured:")
    L.append("")
    L.append("- **Latency**: the probe pressed 2 mm into the top and settled, the stiffness k measured from the "
             "settled force_z at 2.0 and 1.8 mm deep; then %d steps of the pose by +0.2 / -0.2 mm in z (alternating, "
             "in contact), each held %s, the driver publishing the new pose at 1 kHz from then on%s. Latency of a "
             "step: from `time.monotonic()` just before the driver thread publishes the first stepped pose "
             "(synchronous rospy publisher, tcp_nodelay) to the receipt, in the subscriber callback, of the first "
             "wrench whose force_z has moved from its value before the step (median of the wrenches received in the "
             "10 ms before, at least the last 3) by more "
             "than half of k x 0.2 mm. It includes the Python publisher -> TCP -> the node's pose thread -> the "
             "haptic loop's next tick (<= 1 ms at 1 kHz) -> the loop's publisher thread -> TCP -> the Python "
             "subscriber (rospy's receive thread, sharing the GIL with the driver thread). The split uses the "
             "wrench's stamp (the node's wall time at the haptic tick): 'pose in -> tick' is publish to tick "
             "(transport, pose thread, waiting for the tick), 'tick -> client' is tick to receipt. Percentiles are "
             "nearest-rank over the steps. Measured on this %s-core machine with the node, the master and the "
             "bench sharing it and other work running (load average %s at the start, %s at the end)." % (
                 a.steps, "exactly 40 ms" if a.fixed_phase else "40 +- 5 ms (uniform)",
                 "" if a.fixed_phase else (
                     "; the driver's schedule restarts at a random phase within the millisecond at each step. Both "
                     "randomisations matter: the driver's 1 kHz, the node's 1 kHz haptic loop and its 100 Hz "
                     "contact-solve timer all run on absolute schedules, so with a fixed 40 ms hold every step "
                     "would meet the node in the same phase and a run would measure one point of the distribution "
                     "(`--fixed-phase` keeps the phases fixed)"),
                 os.cpu_count(), load0, load1))
    L.append("- **Step response**: the force 3-6 ms after the first moved wrench, against k x 0.2 mm from the "
             "settled forces (the rest comes with the next contact solves, blended in over ~5 ms), and the "
             "transient: how far the wrenches of the first 3 ms went beyond that force in the direction of the "
             "change. Two behaviours of the node show here (mechanisms read from src/contact/haptic_renderer.cpp "
             "and src/haptics/haptic_safety.cpp): (a) most steps jump within one tick, and once the passivity "
             "observer's energy has run into debt (the zero-order hold gains energy on every up-down cycle of "
             "these steps) the controller damps along the predicted next motion (= the last one, 0.2 mm/tick) "
             "and the first tick overshoots by a multiple of the change ('haptic steps limited' counts these "
             "ticks); (b) when a new contact solve's buffer is taken in the same tick as the stepped pose, the "
             "renderer blends from the last rendered force to the new model evaluated at the new pose over "
             "~haptic_blend_time (5 ms), so the step itself is ramped and the latency to half the change is "
             "~3-4 ms: these steps make the p99.")
    L.append("- The node's own numbers come from its `/diagnostics` status received after the steps: "
             "'haptic step p99 [us]' is the computation of one haptic tick (render + safety filter) and 'haptic "
             "rate achieved [Hz]' the loop's rate, both over its last 4096 ticks.")
    L.append("- **Slide**: test/ros/test_slide.py's path from 2 mm deep at 9 mm/s with the driver at 1 kHz; "
             "'converged fraction (solves)' is the node's `/diagnostics` 'converged fraction' with "
             "'in-contact solves' minus 'unconverged in-contact solves' over 'in-contact solves', read from the "
             "first status after the slide (the node was started for this mode, so the counts cover the whole path: press, "
             "hold, slide and the static hold until that status); the contact states (~contact_state, by the stamp "
             "of the poses solved for) count the converged in-contact solves over the path as received and over the "
             "sliding phases alone. "
             "'largest force step' is the largest |f[k] - f[k-1]| (3-vector) between consecutive received wrenches "
             "stamped in the sliding phases (scrape, to circle, circle, back). The bound is test_slide.py's: "
             "k_max |dp| + 5 mN, dp the extent (bounding-box diagonal) of the poses sent in "
             "[t[k-1] - 4 ms, t[k]] and the last one before, k_max the largest of the contact states' tool "
             "stiffness (spectral norm) and the press's secant |df|/|dz| over 0.1 mm; 'bound at that step' is its "
             "value at the largest step; at 9 mm/s a 5 ms window gives k_max x 45 um + 5 mN (%s)." % ", ".join(
                 "%s %s mN" % (r["mode"], g(1e3 * r["slide"]["bound_nominal"])) for r in res))
    L.append("")
    L.append("Command: `%s` (%s); wall time %.0f s." % (cmd, date, wall))
    L.append("")
    L.append("Machine: %s." % machine())
    for r in res:
        over = r["slide"]["over_list"]
        if over:
            L.append("")
            L.append("%s: steps over the bound (t [s] from the path start, phase, |df| [mN], bound [mN], |dp| [um]): %s"
                     % (r["mode"], "; ".join("t=%.3f %s %.1f > %.1f (dp %.0f)" % (s[3], s[4], 1e3 * s[0], 1e3 * s[1],
                                                                                   1e6 * s[2]) for s in over)))
    return "\n".join(L) + "\n"


CSV_FIELDS = ["mode", "steps", "steps_seen", "latency_p50_ms", "latency_p99_ms", "latency_max_ms", "latency_mean_ms",
              "latency_p50_up_ms", "latency_p50_down_ms", "inbound_p50_ms", "inbound_p99_ms", "outbound_p50_ms", "outbound_p99_ms", "steps_over_2ms", "recv_gaps_over_5ms", "recv_gap_max_ms", "stamp_gaps_over_5ms",
              "stamp_gap_max_ms", "step_change_3_6ms_mN", "transient_p50_mN",
              "transient_max_mN", "transient_steps_over_half", "k_step_Npm",
              "f_deep_N", "f_shallow_N", "node_haptic_step_p99_us", "node_haptic_step_max_us", "node_haptic_rate_hz",
              "node_haptic_period_max_ms", "node_haptic_overruns", "node_haptic_dropped", "node_haptic_limited",
              "node_realtime", "slide_in_contact_solves", "slide_unconverged", "slide_converged_fraction",
              "slide_states_in_contact", "slide_states_converged",
              "slide_sliding_states", "slide_sliding_converged", "slide_k_max_Npm", "slide_k_states_Npm",
              "slide_k_press_Npm", "slide_pairs", "slide_largest_step_mN", "slide_bound_at_largest_mN",
              "slide_bound_median_mN", "slide_bound_nominal_mN", "slide_steps_over_bound", "slide_steps_over_twice",
              "slide_fz_hold_N", "slide_fz_min_N", "slide_fxy_max_N", "slide_driver_rate_hz", "slide_wrench_rate_hz", "slide_wrench_gaps",
              "startup_s"]


def csv_rows(res):
    out = []
    for r in res:
        la, sl = r["lat"], r["slide"]
        out.append([r["mode"], la["n"], la["seen"], la["p50"], la["p99"], la["max"], la["mean"], la["p50_up"], la["p50_down"], la["in_p50"],
                    la["in_p99"], la["out_p50"], la["out_p99"], la["over2"], la["recv_gaps5"], 1e3 * la["recv_gap_max"], la["stamp_gaps5"],
                    1e3 * la["stamp_gap_max"], 1e3 * la["jump"], 1e3 * la["tr_p50"],
                    1e3 * la["tr_max"], la["tr_big"], la["k"], la["f_deep"], la["f_shallow"],
                    la["step_p99_us"], la["step_max_us"], la["rate_hz"], la["period_max_ms"], la["overruns"],
                    la["dropped"], la["limited"], la["rt"], sl["solves"], sl["unconverged"], sl["fraction"],
                    sl["states_in_contact"], sl["states_converged"], sl["sliding_states"], sl["sliding_converged"],
                    sl["k_max"], sl["k_states"], sl["k_press"],
                    sl["pairs"], 1e3 * sl["df_max"], 1e3 * sl["df_max_bound"], 1e3 * sl["bound_median"],
                    1e3 * sl["bound_nominal"], sl["over"], sl["over_twice"], sl["fz_hold"], sl["fz_min_slide"], sl["fxy_max_slide"],
                    sl["driver_rate"], sl["wrench_rate"], sl["gaps"], r["startup"]])
    return out


def fmt(v):
    return ("%.6g" % v) if isinstance(v, float) else str(v)


def write_csv(path, res):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(CSV_FIELDS)
        for row in csv_rows(res):
            w.writerow([fmt(v) for v in row])


def write_trace_csv(path, res):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["mode", "kind", "recv_mono_s", "recv_wall_s", "stamp_s", "fx_N", "fy_N", "fz_N", "target_z_m"])
        for r in res:
            if not r.get("trace"):
                continue
            for tm, tw, target in r["trace"]["marks"]:
                w.writerow([r["mode"], "publish", "%.6f" % tm, "%.6f" % tw, "", "", "", "", fmt(target[2])])
            for row in r["trace"]["wrench"]:
                w.writerow([r["mode"], "wrench"] + ["%.6f" % x for x in row[:3]] + [fmt(x) for x in row[3:]] + [""])


def write_steps_csv(path, res):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["mode", "step", "direction", "latency_ms", "inbound_ms", "outbound_ms", "fz_before_N", "fz_hit_N",
                    "fz_3_6ms_N", "transient_N"])
        for r in res:
            for s in r["steps"]:
                w.writerow([r["mode"], s["i"], "up" if s["up"] else "down", fmt(1e3 * s["latency"]),
                            fmt(1e3 * s["inbound"]), fmt(1e3 * s["outbound"]), fmt(s["base"]), fmt(s["fz"]),
                            fmt(s["level"]), fmt(s["transient"])])


# ----------------------------------------------------------------------------- main

def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", help="write OUT/node_haptics.md and OUT/raw/node_haptics.csv")
    ap.add_argument("--csv-dir", help="write only the CSV files into this folder (the suite's raw folder)")
    ap.add_argument("--quick", action="store_true", help="N = 30 steps and shorter slides")
    ap.add_argument("--steps", type=int, help="latency steps per mode (default 500; --quick 30)")
    ap.add_argument("--modes", default="frictionless,sticking")
    ap.add_argument("--fixed-phase", action="store_true",
                    help="keep the driver's 1 kHz schedule across steps and hold exactly 40 ms (the steps' "
                    "phase to the node's haptic ticks and contact solves fixed)")
    ap.add_argument("--trace", action="store_true",
                    help="also write every wrench of the latency steps (node_haptics_trace.csv)")
    ap.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                    help="a node parameter over the defaults (YAML value), e.g. haptic_passivity=false")
    ap.add_argument("--keep-logs", action="store_true", help="keep the master's and the node's logs (printed)")
    ap.add_argument("--bin", help="folder of the deformable_sim binary (default: the workspace's devel space)")
    a = ap.parse_args()
    if a.steps is None:
        a.steps = 30 if a.quick else 500
    wall0 = time.monotonic()
    node_bin, env, tmp = ros_session(a.bin, "dgf_node_haptics_", "bench_node_haptics")
    yamls = [os.path.join(REPO, "config", "deformable_sim.yaml"), os.path.join(REPO, "config", "tools_probe.yaml")]

    procs = Procs()

    def on_signal(sig, frame):
        procs.stop_all()
        sys.exit(128 + sig)

    signal.signal(signal.SIGTERM, on_signal)
    load0 = "%.2f" % os.getloadavg()[0]
    date = datetime.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z")
    res = []

    def session():
        start_master(procs, env, tmp, "/bench_node_haptics")
        rospy.init_node("bench_node_haptics", disable_signals=True)
        logs = Logs()
        driver = Driver(phase_jitter=not a.fixed_phase)
        driver.start()
        for mode in a.modes.split(","):
            r = run_mode(mode.strip(), a, procs, env, tmp, logs, driver, node_bin, yamls)
            res.append(r)
            la, sl = r["lat"], r["slide"]
            print("bench_node_haptics: %s: latency p50 %.3f p99 %.3f max %.3f ms; converged %s; largest step "
                  "%.2f mN (bound there %.2f mN)" % (mode, la["p50"], la["p99"], la["max"], fraction_cell(sl),
                                                     1e3 * sl["df_max"], 1e3 * sl["df_max_bound"]), file=sys.stderr)
        driver.stop()
        rospy.signal_shutdown("done")
    run_or_exit("bench_node_haptics", tmp, procs, session)
    wall = time.monotonic() - wall0
    load1 = "%.2f" % os.getloadavg()[0]
    shown = ["bench/node/bench_node_haptics.py"] + [x for x in sys.argv[1:]]
    cmd = " ".join(shlex.quote(x) for x in shown)
    text = report(res, a, cmd, date, wall, load0, load1)
    sys.stdout.write(text)
    if a.csv_dir:
        os.makedirs(a.csv_dir, exist_ok=True)
        write_csv(os.path.join(a.csv_dir, "node_haptics.csv"), res)
        write_steps_csv(os.path.join(a.csv_dir, "node_haptics_steps.csv"), res)
        if a.trace:
            write_trace_csv(os.path.join(a.csv_dir, "node_haptics_trace.csv"), res)
    if a.out:
        os.makedirs(os.path.join(a.out, "raw"), exist_ok=True)
        with open(os.path.join(a.out, "node_haptics.md"), "w") as f:
            f.write("# node_haptics: the node's haptic output seen by a device driver\n\n")
            f.write("Generated by `bench/node/bench_node_haptics.py`; do not edit.\n\n")
            f.write(text)
        write_csv(os.path.join(a.out, "raw", "node_haptics.csv"), res)
        write_steps_csv(os.path.join(a.out, "raw", "node_haptics_steps.csv"), res)
        if a.trace:
            write_trace_csv(os.path.join(a.out, "raw", "node_haptics_trace.csv"), res)
    if a.keep_logs:
        print("bench_node_haptics: logs in %s" % tmp, file=sys.stderr)
    else:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
