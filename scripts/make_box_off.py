#!/usr/bin/env python3
"""Writes the closed surface of an axis-aligned box as an OFF file: the box
[0, cx h] x [0, cy h] x [0, cz h] m on a uniform grid of spacing h, outward triangles.

    make_box_off.py OUT.off --cells CX,CY,CZ --spacing H

The build makes the zones rostest's block (10,5,5 cells of 4 mm, cut at x = 0.02 into
two cubes) and the elastic finger example's finger (4,4,12 cells of 4 mm, cut at the
knuckle z = 0.024) with it.
"""
import argparse
import itertools


def box_surface(cells, h):
    index, verts, faces = {}, [], []

    def vid(p):
        if p not in index:
            index[p] = len(verts)
            verts.append(p)
        return index[p]

    for axis in range(3):
        u, v = [a for a in range(3) if a != axis]
        for side in (0, cells[axis]):
            for i, j in itertools.product(range(cells[u]), range(cells[v])):
                quad = []
                for di, dj in ((0, 0), (1, 0), (1, 1), (0, 1)):
                    p = [0, 0, 0]
                    p[axis], p[u], p[v] = side, i + di, j + dj
                    quad.append(vid(tuple(p)))
                # (u, v, axis) is right-handed for axes x and z only: flip to face outward
                outward = (side == cells[axis]) == (axis != 1)
                a, b, c, d = quad if outward else quad[::-1]
                faces += [(a, b, c), (a, c, d)]
    return [tuple(h * x for x in p) for p in verts], faces


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--cells", required=True, help="cells along x, y, z")
    ap.add_argument("--spacing", type=float, required=True, help="grid spacing [m]")
    a = ap.parse_args()
    cells = tuple(int(c) for c in a.cells.split(","))
    if len(cells) != 3 or min(cells) < 1 or not a.spacing > 0:
        ap.error("--cells needs three positive integers and --spacing a positive length")
    verts, faces = box_surface(cells, a.spacing)
    with open(a.out, "w") as f:
        f.write("OFF\n%d %d 0\n" % (len(verts), len(faces)))
        for p in verts:
            f.write("%.9g %.9g %.9g\n" % p)
        for t in faces:
            f.write("3 %d %d %d\n" % t)


if __name__ == "__main__":
    main()
