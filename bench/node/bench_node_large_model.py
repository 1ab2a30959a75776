#!/usr/bin/env python3
"""The node on a large model: deformable_sim loads a model file and a device driver
presses the sphere probe into it at 1 kHz, as with any model.

Starts its own ROS master and the node (config/deformable_sim.yaml, the sphere probe of
config/tools_probe.yaml posed by /phantom/pose, ~model_path MODEL), then:
  load     from the node's start to its latched ~surface_topology (the model loaded and
           every constraint level built), and the node's resident memory then and at its
           peak (/proc/PID/status VmRSS, VmHWM);
  press    the probe above the vertex farthest along +z (of the first --nodes ids), pressed DEPTH along -z over 1 s,
           held HOLD s, lifted: the wrench rate during the hold, the force there, and the
           node's contact-solve rate and p50/p99 from /diagnostics.
Prints a Markdown report; --out DIR also writes DIR/node_large_model.md. Exits non-zero
when the measurement fails (the node dies, no topology, no wrench, no contact force).

  bench/node/bench_node_large_model.py --model ~/.cache/deformable_gf/models/bunny65538_fem_h1.h5 \
      --param indefinite_model=symmetrize --nodes 258
"""
import argparse
import os
import shlex
import shutil
import sys
import time

import bench_node_haptics as bn

DEPTH = 0.002   # [m]
HOLD = 3.0      # [s]


def proc_status(pid):
    out = {}
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            k, _, v = line.partition(":")
            if k in ("VmRSS", "VmHWM"):
                out[k] = int(v.split()[0]) / 1024.0  # MiB
    return out


def run(a, procs, env, tmp, node_bin):
    for y in (os.path.join(bn.REPO, "config", "deformable_sim.yaml"), os.path.join(bn.REPO, "config", "tools_probe.yaml")):
        for params, pns in bn.rosparam.load_file(y, default_namespace=bn.SIM + "/"):
            bn.rosparam.upload_params(pns, params)
    bn.rospy.set_param(bn.SIM + "/model_path", os.path.abspath(a.model))
    bn.rospy.set_param(bn.SIM + "/haptic_rate", bn.RATE)
    for kv in a.param:
        key, _, value = kv.partition("=")
        bn.rospy.set_param(bn.SIM + "/" + key.strip(), bn.yaml.safe_load(value))
    got = []
    sub = bn.rospy.Subscriber(bn.SIM + "/surface_topology", bn.SurfaceTopology, lambda m: got.append(m))
    logs = bn.Logs()
    t0 = time.monotonic()
    node = procs.start("deformable_sim", [node_bin, "__name:=deformable_sim"], env, os.path.join(tmp, "node.log"))
    if not bn.wait_for(lambda: bool(got) or node.poll() is not None, a.timeout, 0.05) or not got:
        raise RuntimeError("no ~surface_topology within %g s (node %s); log: %s"
                           % (a.timeout, "exited" if node.poll() is not None else "running", node._log.name))
    load_s = time.monotonic() - t0
    sub.unregister()
    print("bench_node_large_model: loaded in %.1f s; pressing" % load_s, file=sys.stderr)
    mem_loaded = proc_status(node.pid)
    # a model of hierarchical GFs constrains only the nodes of its level (ids [0, n_l) of
    # the nested subdivision order): press one of them
    top = max(got[0].rest_positions[:a.nodes or None], key=lambda p: p.z)
    n = len(got[0].rest_positions)
    driver = bn.Driver(phase_jitter=False)
    driver.start()
    try:
        if not bn.wait_for(lambda: driver.pub.get_num_connections() > 0, 30, 0.02):
            raise RuntimeError("the node never subscribed to %s" % bn.POSE_TOPIC)
        z0 = top.z + bn.RADIUS
        t_start = time.time() + 0.5
        ramp = 1.0

        def target(t):
            s = min(max((t - t_start) / ramp, 0.0), 1.0)
            return (top.x, top.y, z0 - s * DEPTH)
        driver.set(target)
        time.sleep(0.5 + ramp)
        hold0 = time.monotonic()
        time.sleep(HOLD)
        hold1 = time.monotonic()
        status = logs.status_after(hold1, 5.0) or {}
        if node.poll() is not None:
            raise RuntimeError("deformable_sim exited (%s) during the press; log: %s" % (node.returncode, node._log.name))
        rows = [r for r in logs.wrenches() if hold0 <= r[0] <= hold1]
        driver.set((top.x, top.y, z0 + 0.005))
        time.sleep(0.3)
    finally:
        driver.stop()
    if not rows:
        raise RuntimeError("no %s/probe/wrench during the hold" % bn.SIM)
    fz = bn.median([r[5] for r in rows])
    if not fz > 1e-4:
        raise RuntimeError("no contact force %g mm deep (median force_z %.4g N)" % (1e3 * DEPTH, fz))
    mem_end = proc_status(node.pid)
    return dict(n=n, load_s=load_s, rss_loaded=mem_loaded.get("VmRSS"), hwm=mem_end.get("VmHWM"),
                rss_end=mem_end.get("VmRSS"), wrench_hz=len(rows) / (hold1 - hold0), fz=fz,
                solve_hz=status.get("contact solve rate [Hz]", "n/a"), solve_p50=status.get("contact solve p50 [ms]", "n/a"),
                solve_p99=status.get("contact solve p99 [ms]", "n/a"), level=status.get("constraint level", "n/a"),
                file_mib=os.path.getsize(a.model) / 2.0**20)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--model", required=True, help="GF model file")
    ap.add_argument("--out", help="write OUT/node_large_model.md")
    ap.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                    help="a node parameter (YAML value), after the config files; e.g. indefinite_model=symmetrize")
    ap.add_argument("--nodes", type=int, default=0,
                    help="press the highest of the vertices 0..N-1 (the constraint level's nodes of a model of "
                         "hierarchical GFs); default: of all")
    ap.add_argument("--timeout", type=float, default=1800.0, help="[s] for the load")
    ap.add_argument("--bin", help="folder of the deformable_sim binary (default: the workspace's devel space)")
    a = ap.parse_args()
    if not os.path.isfile(a.model):
        sys.exit("bench_node_large_model: no model file %s" % a.model)
    node_bin, env, tmp = bn.ros_session(a.bin, "dgf_node_large_", "bench_node_large_model")
    procs = bn.Procs()

    def session():
        bn.start_master(procs, env, tmp, "/bench_node_large_model")
        bn.rospy.init_node("bench_node_large_model", disable_signals=True)
        r = run(a, procs, env, tmp, node_bin)
        bn.rospy.signal_shutdown("done")
        return r
    r = bn.run_or_exit("bench_node_large_model", tmp, procs, session)
    cmd = " ".join(shlex.quote(x) for x in ["bench/node/bench_node_large_model.py"] + sys.argv[1:])
    text = ("Model `%s` (%.0f MiB file, %d vertices), `%s`, %s.\n\n"
            "| load [s] | RSS loaded [MiB] | RSS peak [MiB] | RSS after the press [MiB] | wrench rate [Hz] | force_z held [N] | "
            "contact solves [Hz] | solve p50 / p99 [ms] | constraint level |\n|---|---|---|---|---|---|---|---|---|\n"
            "| %.1f | %.0f | %.0f | %.0f | %.0f | %.4f | %s | %s / %s | %s |\n"
            % (os.path.basename(a.model), r["file_mib"], r["n"], cmd, bn.machine(), r["load_s"], r["rss_loaded"],
               r["hwm"], r["rss_end"], r["wrench_hz"], r["fz"], r["solve_hz"], r["solve_p50"], r["solve_p99"], r["level"]))
    sys.stdout.write(text)
    if a.out:
        os.makedirs(a.out, exist_ok=True)
        with open(os.path.join(a.out, "node_large_model.md"), "w") as f:
            f.write("# node_large_model: the node on a large model\n\nGenerated by `bench/node/bench_node_large_model.py`; do not edit.\n\n")
            f.write(text)
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
