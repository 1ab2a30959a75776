#!/usr/bin/env python3
"""Checks that scripts/install_deps.sh installs what package.xml declares: every
dependency key of package.xml must map to Debian 12 packages (rosdep's keys, resolved
here by a table, since rosdep's database is not reachable offline) that install_deps.sh
lists. Exits non-zero naming each key that is unmapped or not installed.

    check_deps.py [PACKAGE_XML] [INSTALL_DEPS_SH]
"""
import re
import sys
import xml.etree.ElementTree as ET

# rosdep key -> the Debian 12 packages it resolves to (build, run and test as declared)
DEBIAN = {
    "catkin": ["catkin"],
    "roscpp": ["libroscpp-dev"],
    "roslib": ["libroslib-dev"],
    "rospy": ["python3-rospy"],
    "rosbag": ["librosbag-dev", "python3-rosbag"],
    "robot_state_publisher": ["ros-robot-state-publisher"],
    "rostest": ["librostest-dev", "python3-rostest"],
    "message_generation": ["ros-message-generation"],
    "message_runtime": ["ros-message-runtime"],
    "std_msgs": ["libstd-msgs-dev", "ros-std-msgs", "python3-std-msgs"],
    "std_srvs": ["libstd-srvs-dev", "ros-std-srvs", "python3-std-srvs"],
    "geometry_msgs": ["libgeometry-msgs-dev", "ros-geometry-msgs", "python3-geometry-msgs"],
    "visualization_msgs": ["libvisualization-msgs-dev", "ros-visualization-msgs", "python3-visualization-msgs"],
    "shape_msgs": ["libshape-msgs-dev", "ros-shape-msgs", "python3-shape-msgs"],
    "diagnostic_msgs": ["libdiagnostic-msgs-dev", "ros-diagnostic-msgs", "python3-diagnostic-msgs"],
    "tf2": ["libtf2-dev"],
    "tf2_ros": ["libtf2-ros-dev", "python3-tf2-ros"],
    "tf2_eigen": ["libtf2-eigen-dev"],
    "tf2_msgs": ["libtf2-msgs-dev", "ros-tf2-msgs", "python3-tf2-msgs"],
    "rosgraph_msgs": ["libros-rosgraph-msgs-dev", "python3-rosgraph-msgs"],
    "urdfdom": ["liburdfdom-dev"],
    "bullet": ["libbullet-dev", "libbullet-extras-dev"],
    "eigen": ["libeigen3-dev"],
    "hdf5": ["libhdf5-dev"],
    "assimp": ["libassimp-dev"],
    "suitesparse": ["libsuitesparse-dev"],
    "tetgen": ["libtet1.5-dev", "tetgen"],
    "openssl": ["libssl-dev"],
    "zlib": ["zlib1g-dev"],
    "yaml-cpp": ["libyaml-cpp-dev"],
    "cgal": ["libcgal-dev"],
    "libopen3d-dev": ["libopen3d-dev"],
    "sensor_msgs": ["libsensor-msgs-dev", "ros-sensor-msgs", "python3-sensor-msgs"],
    "liblapack-dev": ["libopenblas-dev"],  # OpenBLAS provides LAPACK through Debian's alternatives
    "libopenblas-dev": ["libopenblas-dev"],
    "gtest": ["libgtest-dev"],
    "python3-matplotlib": ["python3-matplotlib"],
    "python3-numpy": ["python3-numpy"],
    "calculix-ccx": ["calculix-ccx"],
    "libspectra-dev": ["libspectra-dev"],
}

DEP_TAGS = ("depend", "build_depend", "build_export_depend", "exec_depend", "test_depend", "buildtool_depend")


def main():
    xml_path = sys.argv[1] if len(sys.argv) > 1 else "package.xml"
    sh_path = sys.argv[2] if len(sys.argv) > 2 else "scripts/install_deps.sh"
    keys = sorted({e.text.strip() for tag in DEP_TAGS for e in ET.parse(xml_path).getroot().iter(tag)})
    sh = open(sh_path).read()
    listed = set(re.findall(r"[a-z0-9][a-z0-9+.-]+", sh[sh.index("PKGS=("):sh.index("\n)\n")]))
    problems = []
    for k in keys:
        if k not in DEBIAN:
            problems.append("package.xml key '%s' has no Debian mapping in check_deps.py" % k)
            continue
        missing = [d for d in DEBIAN[k] if d not in listed]
        if missing:
            problems.append("package.xml key '%s' needs %s, which install_deps.sh does not install" % (k, ", ".join(missing)))
    for p in problems:
        print(p)
    print("check_deps: %d package.xml keys, %d problems" % (len(keys), len(problems)))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
