#!/usr/bin/env python3
"""Puts one zone of a zone file (docs/multizone.md) on a tf2 frame / URDF link, with the
rigid offset of its model frame in that frame; the file is rewritten whole (a temporary
file renamed over it), everything else kept.

    set_zone_frame.py ZONES.yaml --zone NAME --frame LINK [--translation x,y,z] [--rpy r,p,y]

gf_zones writes every zone on one frame; a kinematic chain puts each on its link. The
elastic finger example puts its distal zone on the link `phalanx`, whose origin is the
knuckle at z = 0.024 m: --translation 0,0,-0.024.
"""
import argparse
import os
import sys
import tempfile

import yaml


def triple(text, what):
    try:
        v = [float(c) for c in text.split(",")]
    except ValueError:
        v = []
    if len(v) != 3:
        sys.exit("set_zone_frame: %s needs three numbers, got '%s'" % (what, text))
    return v


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("zones")
    ap.add_argument("--zone", required=True)
    ap.add_argument("--frame", required=True)
    ap.add_argument("--translation", default="0,0,0")
    ap.add_argument("--rpy", default="0,0,0")
    a = ap.parse_args()
    with open(a.zones) as f:
        doc = yaml.safe_load(f)
    zones = [z for z in doc.get("zones", []) if z.get("name") == a.zone]
    if len(zones) != 1:
        sys.exit("set_zone_frame: %s has no zone named '%s' (zones: %s)"
                 % (a.zones, a.zone, ", ".join(str(z.get("name")) for z in doc.get("zones", []))))
    zones[0]["frame"] = a.frame
    zones[0]["offset"] = {"translation": triple(a.translation, "--translation"), "rotation_rpy": triple(a.rpy, "--rpy")}
    folder = os.path.dirname(os.path.abspath(a.zones))
    fd, tmp = tempfile.mkstemp(dir=folder, suffix=".yaml")
    with os.fdopen(fd, "w") as f:
        yaml.safe_dump(doc, f, default_flow_style=None, sort_keys=False)
    os.replace(tmp, a.zones)


if __name__ == "__main__":
    main()
