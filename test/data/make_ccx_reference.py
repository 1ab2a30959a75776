#!/usr/bin/env python3
"""Independent quadratic-tetrahedron reference for the FEM precompute (CalculiX C3D10).

Builds a thin cantilever plate [0, 1] x [0, W] x [0, T] (a regular surface grid, two
triangles per square), meshes it with the tetgen command-line program (-pYq1.5aV -o2:
the switches the precompute passes to the TetGen library, with midside nodes), writes a
CalculiX deck of C3D10 elements on that mesh (E = 2 (1 + nu), i.e. G = 1; the face x = 0
held, with the midside nodes of its edges), loads it in one step per load case with the
consistent nodal forces of a vertex's unit traction hat (int N_a phi_j dA over the
6-node surface triangles, computed here), runs ccx and keeps the mesh, the load cases
and the displacements of every surface node (corners and midside nodes) in
ccx_plate_reference.txt. test_fem_quadratic.cpp rebuilds the same problem on that mesh.

    python3 test/data/make_ccx_reference.py [OUTPUT]    (needs tetgen and ccx on PATH)
"""
import os
import re
import subprocess
import sys
import tempfile

W, T = 0.2, 0.05          # plate width and thickness (length 1)
CELLS = (10, 4, 1)        # surface grid squares along x, y, z
MAX_VOLUME = 2e-4         # tetgen -a
NU = 0.3
E = 2 * (1 + NU)          # G = 1
# load cases: (vertex position, direction 0..2): the hat of the tip's mid-edge top vertex
# in z (bending) and of the tip's corner in y (in-plane bending and twist)
LOADS = [((1.0, W / 2, T), 2), ((1.0, 0.0, 0.0), 1)]
# C3D10 midside order: (1,2) (2,3) (3,1) (1,4) (2,4) (3,4), corners 0-based
EDGES = [(0, 1), (1, 2), (2, 0), (0, 3), (1, 3), (2, 3)]


def box_surface(size, cells):
    """Boundary grid points of the box and outward triangles over each face's squares."""
    index, pts = {}, []

    def vid(i, j, k):
        if (i, j, k) not in index:
            index[(i, j, k)] = len(pts)
            pts.append(tuple(size[d] * (i, j, k)[d] / cells[d] for d in range(3)))
        return index[(i, j, k)]

    tris = []
    centre = [s / 2 for s in size]
    for axis in range(3):
        u, v = [d for d in range(3) if d != axis]
        for side in (0, cells[axis]):
            for a in range(cells[u]):
                for b in range(cells[v]):
                    def g(da, db):
                        c = [0, 0, 0]
                        c[axis], c[u], c[v] = side, a + da, b + db
                        return vid(*c)
                    for tri in ((g(0, 0), g(1, 0), g(1, 1)), (g(0, 0), g(1, 1), g(0, 1))):
                        p = [pts[t] for t in tri]
                        n = cross(sub(p[1], p[0]), sub(p[2], p[0]))
                        mid = [sum(q[d] for q in p) / 3 - centre[d] for d in range(3)]
                        tris.append(tri if dot(n, mid) > 0 else (tri[0], tri[2], tri[1]))
    return pts, tris


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def dot(a, b):
    return sum(a[i] * b[i] for i in range(3))


def area(p0, p1, p2):
    n = cross(sub(p1, p0), sub(p2, p0))
    return 0.5 * dot(n, n) ** 0.5


def run_tetgen(pts, tris, work):
    base = os.path.join(work, "plate")
    with open(base + ".smesh", "w") as f:
        f.write(f"{len(pts)} 3 0 0\n")
        for i, p in enumerate(pts):
            f.write(f"{i} {p[0]!r} {p[1]!r} {p[2]!r}\n")
        f.write(f"{len(tris)} 0\n")
        for t in tris:
            f.write(f"3 {t[0]} {t[1]} {t[2]}\n")
        f.write("0\n0\n")
    subprocess.run(["tetgen", f"-pYQq1.5a{MAX_VOLUME}o2", base + ".smesh"], check=True)
    nodes = []
    with open(base + ".1.node") as f:
        n = int(f.readline().split()[0])
        for _ in range(n):
            w = f.readline().split()
            nodes.append(tuple(float(x) for x in w[1:4]))
    tets = []
    with open(base + ".1.ele") as f:
        count, per = (int(x) for x in f.readline().split()[:2])
        if per != 10:
            sys.exit(f"tetgen wrote {per} nodes per tetrahedron, expected 10 (-o2)")
        for _ in range(count):
            tets.append([int(x) for x in f.readline().split()[1:11]])
    for i, p in enumerate(pts):  # -Y: the surface points first and unmoved
        if max(abs(p[d] - nodes[i][d]) for d in range(3)) > 1e-12:
            sys.exit("tetgen moved or reordered the surface points")
    return nodes, [c3d10_order(t, nodes) for t in tets]


def c3d10_order(t, nodes):
    """Corners positively oriented, then the midside nodes matched to EDGES by position."""
    c = t[:4]
    if dot(cross(sub(nodes[c[1]], nodes[c[0]]), sub(nodes[c[2]], nodes[c[0]])), sub(nodes[c[3]], nodes[c[0]])) < 0:
        c = [c[1], c[0], c[2], c[3]]
    mids = []
    for a, b in EDGES:
        m = [(nodes[c[a]][d] + nodes[c[b]][d]) / 2 for d in range(3)]
        best = min(t[4:], key=lambda k: sum((nodes[k][d] - m[d]) ** 2 for d in range(3)))
        if sum((nodes[best][d] - m[d]) ** 2 for d in range(3)) > 1e-20:
            sys.exit("a second-order node is not at its edge's midpoint")
        mids.append(best)
    return c + mids


def midside_map(tets):
    mid = {}
    for t in tets:
        for e, (a, b) in enumerate(EDGES):
            mid[frozenset((t[a], t[b]))] = t[4 + e]
    return mid


def hat_loads(j, pts, tris, mid):
    """int N_a phi_j dA over the 6-node triangles around surface vertex j."""
    f = {}
    for t in tris:
        if j not in t:
            continue
        A = area(*(pts[v] for v in t))
        p = t.index(j)
        for q in range(3):
            f[t[q]] = f.get(t[q], 0.0) + A * (1 / 30 if q == p else -1 / 60)
            m = mid[frozenset((t[q], t[(q + 1) % 3]))]
            f[m] = f.get(m, 0.0) + A * (2 / 15 if p in (q, (q + 1) % 3) else 1 / 15)
    return f


def num(x):
    """A float in at most 20 characters: ccx reads numeric fields of up to 20."""
    return f"{x:.12e}"


def write_deck(path, nodes, tets, held, surface_nodes, cases):
    with open(path, "w") as f:
        f.write("*HEADING\nthin plate, C3D10, G = 1\n*NODE, NSET=NALL\n")
        for i, p in enumerate(nodes):
            f.write(f"{i + 1}, {num(p[0])}, {num(p[1])}, {num(p[2])}\n")
        f.write("*ELEMENT, TYPE=C3D10, ELSET=EALL\n")
        for e, t in enumerate(tets):
            f.write(f"{e + 1}, " + ", ".join(str(k + 1) for k in t) + "\n")
        f.write("*NSET, NSET=NSURF\n")
        for k in surface_nodes:
            f.write(f"{k + 1},\n")
        f.write(f"*MATERIAL, NAME=M\n*ELASTIC\n{num(E)}, {num(NU)}\n*SOLID SECTION, ELSET=EALL, MATERIAL=M\n")
        f.write("*BOUNDARY\n")
        for k in held:
            f.write(f"{k + 1}, 1, 3\n")
        for loads, d in cases:
            f.write("*STEP\n*STATIC\n*CLOAD, OP=NEW\n")
            for k, v in sorted(loads.items()):
                f.write(f"{k + 1}, {d + 1}, {num(v)}\n")
            f.write("*NODE PRINT, NSET=NSURF\nU\n*END STEP\n")


def read_dat(path, steps):
    out, cur = [], None
    with open(path) as f:
        for line in f:
            if line.strip().startswith("displacements"):
                cur = {}
                out.append(cur)
            elif cur is not None:
                w = line.split()
                if len(w) == 4 and re.fullmatch(r"\d+", w[0]):
                    cur[int(w[0]) - 1] = [float(x) for x in w[1:]]
    if len(out) != steps:
        sys.exit(f"ccx printed {len(out)} displacement blocks, expected {steps}")
    return out


def main():
    out_path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                                "ccx_plate_reference.txt")
    pts, tris = box_surface((1.0, W, T), CELLS)
    with tempfile.TemporaryDirectory() as work:
        nodes, tets = run_tetgen(pts, tris, work)
        mid = midside_map(tets)
        held_vertices = [i for i, p in enumerate(pts) if p[0] == 0.0]
        hs = set(held_vertices)
        held = held_vertices + sorted({m for e, m in mid.items() if e <= hs})
        surface_nodes = sorted(set(range(len(pts))) | {mid[frozenset((t[q], t[(q + 1) % 3]))] for t in tris for q in range(3)})
        cases = []
        for pos, d in LOADS:
            j = min(range(len(pts)), key=lambda i: sum((pts[i][k] - pos[k]) ** 2 for k in range(3)))
            cases.append((j, d, hat_loads(j, pts, tris, mid)))
        write_deck(os.path.join(work, "plate.inp"), nodes, tets, held, surface_nodes, [(c[2], c[1]) for c in cases])
        subprocess.run(["ccx", "-i", "plate"], cwd=work, check=True, stdout=subprocess.DEVNULL)
        disp = read_dat(os.path.join(work, "plate.dat"), len(cases))
    with open(out_path, "w") as f:
        f.write("# CalculiX C3D10 reference, written by test/data/make_ccx_reference.py; do not edit.\n")
        f.write(f"# plate 1 x {W} x {T}, surface grid {CELLS}, tetgen -pYq1.5a{MAX_VOLUME}o2, nu {NU}, G 1, x = 0 held\n")
        f.write(f"surface_vertices {len(pts)}\nnodes {len(nodes)}\n")
        for p in nodes:
            f.write(f"{p[0]!r} {p[1]!r} {p[2]!r}\n")
        f.write(f"faces {len(tris)}\n")
        for t in tris:
            f.write(f"{t[0]} {t[1]} {t[2]}\n")
        f.write(f"tets {len(tets)}\n")
        for t in tets:
            f.write(" ".join(str(k) for k in t) + "\n")
        f.write(f"held_vertices {len(held_vertices)}\n" + " ".join(str(k) for k in held_vertices) + "\n")
        for (j, d, _), u in zip(cases, disp):
            f.write(f"load_case vertex {j} direction {d} nodes {len(u)}\n")
            for k in sorted(u):
                f.write(f"{k} {u[k][0]!r} {u[k][1]!r} {u[k][2]!r}\n")
    print(f"wrote {out_path}: {len(nodes)} nodes, {len(tets)} C3D10 elements, {len(cases)} load cases")


if __name__ == "__main__":
    main()
