#!/usr/bin/env python3
"""Plays a recorded ContactConstraints sequence through deformable_sim in lock step,
prints what happened per frame, and draws the object at its largest contact.

Each bag message is published and its answer (SolveStats, DeformedSurface) awaited
before the next, so no frame is dropped however slow the machine. To replay at the
recorded rate instead, use `rosbag play BAG` and watch the topics.

ROS parameters (private): ~bag (path), ~png (output picture), ~topic (contacts topic
in the bag, default 'contacts'), ~answer_timeout (s, default 5), ~sim (namespace of the
simulator node, default 'deformable_sim').
"""
import os
import statistics
import sys

import rosbag
import rospy
from deformable_gf.msg import ContactConstraints, DeformedSurface, SolveStats, SurfaceTopology


def key(stamp):
    return (stamp.secs, stamp.nsecs)


class Player:
    def __init__(self, sim):
        self.topology = None
        self.stats = {}
        self.surfaces = {}
        rospy.Subscriber(sim + "/surface_topology", SurfaceTopology, self.on_topology)
        rospy.Subscriber(sim + "/solve_stats", SolveStats, self.on_stats)
        rospy.Subscriber(sim + "/deformed_mesh", DeformedSurface, self.on_surface)
        self.pub = rospy.Publisher(sim + "/contacts", ContactConstraints, queue_size=100)

    def on_topology(self, msg):
        self.topology = msg

    def on_stats(self, msg):
        self.stats[key(msg.header.stamp)] = msg

    def on_surface(self, msg):
        self.surfaces[key(msg.header.stamp)] = msg

    def wait(self, cond, timeout):
        end = rospy.Time.now() + rospy.Duration(timeout)
        while not rospy.is_shutdown() and not cond():
            if rospy.Time.now() > end:
                return False
            rospy.sleep(0.002)
        return cond()


def draw(png, topo, surface, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    tri = np.array(topo.triangles, dtype=int).reshape(-1, 3)
    rest = np.array([[p.x, p.y, p.z] for p in topo.rest_positions]) * 1e3
    deformed = np.array([[p.x, p.y, p.z] for p in surface.positions]) * 1e3
    disp = np.linalg.norm(deformed - rest, axis=1)
    face_disp = disp[tri].mean(axis=1)
    fig = plt.figure(figsize=(11, 5.5))
    lo, hi = rest.min(axis=0), rest.max(axis=0)
    for k, (pts, name) in enumerate([(rest, "rest shape"), (deformed, title)]):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        if k == 0:
            ax.plot_trisurf(pts[:, 0], pts[:, 1], pts[:, 2], triangles=tri, color="0.8",
                            linewidth=0.1, edgecolor="k", antialiased=True)
        else:
            surf = ax.plot_trisurf(pts[:, 0], pts[:, 1], pts[:, 2], triangles=tri, cmap="viridis",
                                   linewidth=0.1, edgecolor="k", antialiased=True)
            surf.set_array(face_disp)
            surf.set_clim(0, max(disp.max(), 1e-9))
        ax.set_xlim(lo[0], hi[0]); ax.set_ylim(lo[1], hi[1]); ax.set_zlim(lo[2], hi[2])
        ax.set_box_aspect(hi - lo)
        ax.view_init(elev=15, azim=-60)
        ax.set_xlabel("x [mm]"); ax.set_ylabel("y [mm]"); ax.set_zlabel("z [mm]")
        ax.set_title(name)
    cb = fig.colorbar(surf, ax=fig.axes, shrink=0.6, pad=0.08)
    cb.set_label("displacement [mm]")
    # Written next to the target and renamed: a reader never sees a half-written picture.
    tmp = png + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, png)


def main():
    rospy.init_node("play_contact_bag")
    bag_path = rospy.get_param("~bag")
    png = rospy.get_param("~png", os.path.abspath("deformable_gf_demo.png"))
    topic = rospy.get_param("~topic", "contacts")
    timeout = rospy.get_param("~answer_timeout", 5.0)
    with rosbag.Bag(bag_path) as bag:
        msgs = [m for _, m, _ in bag.read_messages(topics=[topic])]
    if not msgs:
        rospy.logfatal("bag %s has no messages on topic '%s'", bag_path, topic)
        sys.exit(1)
    p = Player(rospy.get_param("~sim", "deformable_sim"))
    rospy.wait_for_service(rospy.get_param("~sim", "deformable_sim") + "/load_model", timeout=30)
    if not p.wait(lambda: p.topology is not None and p.pub.get_num_connections() > 0, 30):
        rospy.logfatal("deformable_sim did not connect within 30 s")
        sys.exit(1)
    print(f"playing {len(msgs)} contact frames from {bag_path} "
          f"through a {p.topology.vertex_count}-vertex model ({p.topology.model_path})")
    print(" frame  contacts   |F| [N]    Fx [N]    Fy [N]    Fz [N]  factor [us]  force [us]  deform [us]")
    answered = []
    for i, m in enumerate(msgs):
        m.header.stamp = rospy.Time(1.0 + i * 1e-3) if m.header.stamp.is_zero() else m.header.stamp
        p.pub.publish(m)
        if not p.wait(lambda: key(m.header.stamp) in p.stats and key(m.header.stamp) in p.surfaces, timeout):
            print(f"{i:6d}  no answer within {timeout} s (rejected? see deformable_sim's log)")
            continue
        s = p.stats[key(m.header.stamp)]
        f = s.wrench.force
        mag = (f.x ** 2 + f.y ** 2 + f.z ** 2) ** 0.5
        answered.append((mag, i, s))
        print(f"{i:6d}  {s.constrained_vertices:8d}  {mag:8.3f}  {f.x:8.3f}  {f.y:8.3f}  {f.z:8.3f}"
              f"  {s.factor_seconds * 1e6:11.1f}  {s.force_seconds * 1e6:10.1f}  {s.deformation_seconds * 1e6:11.1f}")
    if len(answered) != len(msgs):
        # a frame without an answer is lost data: no picture, a failing exit code
        rospy.logfatal("%d of %d frames were not answered", len(msgs) - len(answered), len(msgs))
        sys.exit(1)
    mag, i, s = max(answered, key=lambda a: a[0])
    solves = [a[2] for a in answered]
    refactor = [x.factor_seconds * 1e6 for x in solves if x.refactored and x.constrained_vertices > 0]
    print(f"answered {len(answered)}/{len(msgs)} frames; largest contact at frame {i}: "
          f"{s.constrained_vertices} vertices, |F| = {mag:.3f} N")
    print("median times [us]: factor %.1f (over %d refactorisations), force %.1f, full deformation %.1f" % (
        statistics.median(refactor) if refactor else 0.0, len(refactor),
        statistics.median(x.force_seconds * 1e6 for x in solves),
        statistics.median(x.deformation_seconds * 1e6 for x in solves)))
    draw(png, p.topology, p.surfaces[key(s.header.stamp)],
         f"frame {i}: {s.constrained_vertices} contacts, |F| = {mag:.2f} N")
    print(f"picture: {png}")
    sys.exit(0 if len(answered) == len(msgs) else 1)


if __name__ == "__main__":
    main()
