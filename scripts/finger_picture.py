#!/usr/bin/env python3
"""ROS node for launch/finger_demo.launch (picture:=PNG): keeps the finger's first
surface (straight, at rest) and the deformed surface at the largest force on the
obstacle, and once the finger has let go again writes both side by side with the obstacle, the
curled one coloured by its contact displacement.

Parameters: ~png (output path), ~sim (the simulator's namespace, /deformable_sim),
~obstacle_center and ~obstacle_size [m] (the URDF's obstacle box in finger_base).
"""
import os
import threading
import time

import rospy
from deformable_gf.msg import ContactState, DeformedSurface, SurfaceTopology


class Recorder:
    def __init__(self, sim):
        self.lock = threading.Lock()
        self.topo = {}        # generation -> topology
        self.best = (0.0, None)  # (force on the obstacle, deformed surface)
        self.force = 0.0
        rospy.Subscriber(sim + "/surface_topology", SurfaceTopology, self.on_topology, queue_size=100)
        rospy.Subscriber(sim + "/contact_state", ContactState, self.on_state, queue_size=100)
        rospy.Subscriber(sim + "/deformed_mesh", DeformedSurface, self.on_surface, queue_size=10)

    def on_topology(self, m):
        with self.lock:
            self.topo[m.model_generation] = m

    def on_state(self, m):
        if m.tool_wrenches:
            f = m.tool_wrenches[0].force
            with self.lock:
                self.force = (f.x ** 2 + f.y ** 2 + f.z ** 2) ** 0.5

    def on_surface(self, m):
        with self.lock:
            if self.force > self.best[0] and m.model_generation in self.topo:
                self.best = (self.force, m)


def box_edges(c, s):
    import itertools
    corners = [[c[i] + (0.5 if b else -0.5) * s[i] for i, b in enumerate(bits)] for bits in itertools.product((0, 1), repeat=3)]
    return [(p, q) for p, q in itertools.combinations(corners, 2) if sum(a != b for a, b in zip(p, q)) == 1]


def draw(png, straight, topo, surface, force, center, size):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    tri = np.array(topo.triangles, dtype=int).reshape(-1, 3)
    rest0 = np.array([[p.x, p.y, p.z] for p in straight.rest_positions]) * 1e3
    rest = np.array([[p.x, p.y, p.z] for p in topo.rest_positions]) * 1e3
    deformed = np.array([[p.x, p.y, p.z] for p in surface.positions]) * 1e3
    disp = np.linalg.norm(deformed - rest, axis=1)
    fig = plt.figure(figsize=(10, 6))
    lo = np.minimum(rest0.min(axis=0), np.array(center) * 1e3 - np.array(size) * 5e2)
    hi = np.maximum(rest0.max(axis=0), np.array(center) * 1e3 + np.array(size) * 5e2)
    panels = [(rest0, None, "straight, at rest"), (deformed, disp, "curled onto the obstacle: %.2f N" % force)]
    for k, (pts, colour, name) in enumerate(panels):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        surf = ax.plot_trisurf(pts[:, 0], pts[:, 1], pts[:, 2], triangles=tri, color="0.8", cmap=None if colour is None else "viridis",
                               linewidth=0.1, edgecolor="k", antialiased=True)
        if colour is not None:
            surf.set_array(colour[tri].mean(axis=1))
            surf.set_clim(0, max(colour.max(), 1e-9))
            cb = fig.colorbar(surf, ax=ax, shrink=0.6, pad=0.1)
            cb.set_label("contact displacement [mm]")
        for p, q in box_edges(center, size):
            ax.plot(*[[1e3 * p[i], 1e3 * q[i]] for i in range(3)], color="tab:red", linewidth=1)
        ax.set_xlim(lo[0], hi[0]); ax.set_ylim(lo[1], hi[1]); ax.set_zlim(lo[2], hi[2])
        ax.set_box_aspect(hi - lo)
        ax.view_init(elev=10, azim=-20)
        ax.set_xlabel("x [mm]"); ax.set_ylabel("y [mm]"); ax.set_zlabel("z [mm]")
        ax.set_title(name)
    tmp = png + ".tmp.png"  # renamed over the target: never a half-written picture
    fig.savefig(tmp, dpi=100)
    os.replace(tmp, png)


def main():
    rospy.init_node("finger_picture")
    png = os.path.abspath(rospy.get_param("~png", "finger.png"))
    rec = Recorder(rospy.get_param("~sim", "/deformable_sim"))
    center = rospy.get_param("~obstacle_center", [0.008, 0.0225, 0.038])
    size = rospy.get_param("~obstacle_size", [0.03, 0.01, 0.016])
    # Drawn once the finger has let go of the obstacle again (or at shutdown).
    while not rospy.is_shutdown():
        with rec.lock:
            done = rec.best[1] is not None and rec.force == 0.0
        if done:
            break
        time.sleep(0.05)  # wall time: simulated time stops with the bag
    with rec.lock:
        force, surface = rec.best
        topo = dict(rec.topo)
    if surface is None or 1 not in topo:
        print("finger_picture: no contact seen (or the straight finger's surface missed); no picture written")
        return
    draw(png, topo[1], topo[surface.model_generation], surface, force, center, size)
    rospy.loginfo("finger_picture: wrote %s (largest force %.3f N)", png, force)


if __name__ == "__main__":
    main()
