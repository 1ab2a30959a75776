#!/usr/bin/env python3
"""Converts the npm package `bunny`'s index.js (exports.positions=[[x,y,z],...];
exports.cells=[[i,j,k],...]) to an OFF file, keeping the vertex and face order."""
import json
import re
import sys


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: bunny_js_to_off.py INDEX_JS OUT_OFF")
    text = open(sys.argv[1]).read()
    arrays = {}
    for name in ("positions", "cells"):
        m = re.search(r"exports\.%s\s*=\s*(\[.*?\]\])" % name, text, re.S)
        if not m:
            sys.exit("bunny_js_to_off: no exports.%s array in %s" % (name, sys.argv[1]))
        arrays[name] = json.loads(m.group(1))
    pos, cells = arrays["positions"], arrays["cells"]
    if any(len(c) != 3 for c in cells):
        sys.exit("bunny_js_to_off: a cell is not a triangle")
    with open(sys.argv[2], "w") as o:
        o.write("OFF\n# Stanford bunny (Stanford 3D Scanning Repository), public domain;\n"
                "# converted from the npm package bunny@1.0.1 (Mikola Lysenko) by scripts/fetch_bunny.sh\n")
        o.write("%d %d 0\n" % (len(pos), len(cells)))
        for p in pos:
            o.write("%r %r %r\n" % tuple(float(x) for x in p))
        for c in cells:
            o.write("3 %d %d %d\n" % tuple(c))
    print("bunny_js_to_off: %d vertices, %d triangles -> %s" % (len(pos), len(cells), sys.argv[2]))


if __name__ == "__main__":
    main()
