#!/usr/bin/env python3
"""Writes block.off: the closed surface of the box [0, 0.04] x [0, 0.02] x [0, 0.02] m on a
uniform grid of 4 mm (10 x 5 x 5 cells), outward triangles. The zones rostest cuts it at
x = 0.02 (a grid plane) into two cubes and compares them with one model of the block."""
import itertools
import sys

N = (10, 5, 5)
H = 0.004


def main(path):
    index, verts, faces = {}, [], []

    def vid(p):
        if p not in index:
            index[p] = len(verts)
            verts.append(p)
        return index[p]

    for axis in range(3):
        u, v = [a for a in range(3) if a != axis]
        for side in (0, N[axis]):
            for i, j in itertools.product(range(N[u]), range(N[v])):
                quad = []
                for di, dj in ((0, 0), (1, 0), (1, 1), (0, 1)):
                    p = [0, 0, 0]
                    p[axis], p[u], p[v] = side, i + di, j + dj
                    quad.append(vid(tuple(p)))
                # (u, v, axis) is right-handed for axis 0 and 2 only; flip to face outward
                outward = (side == N[axis]) == (axis != 1)
                a, b, c, d = quad if outward else quad[::-1]
                faces += [(a, b, c), (a, c, d)]
    with open(path, "w") as f:
        f.write("OFF\n%d %d 0\n" % (len(verts), len(faces)))
        for p in verts:
            f.write("%.6g %.6g %.6g\n" % tuple(H * x for x in p))
        for t in faces:
            f.write("3 %d %d %d\n" % t)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "block.off")
