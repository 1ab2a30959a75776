#!/usr/bin/env bash
# Installs every Debian 12 package deformable_gf needs to build, test and run.
# Idempotent: when everything is present it only runs dpkg-query (seconds).
set -euo pipefail

PKGS=(
  # build tools and the catkin/ROS 1 stack as Debian packages it (under /usr)
  build-essential cmake pkg-config catkin
  libroscpp-dev libroslib-dev ros-message-generation ros-message-runtime
  libstd-msgs-dev libgeometry-msgs-dev libsensor-msgs-dev libvisualization-msgs-dev libstd-srvs-dev
  ros-std-msgs ros-geometry-msgs ros-visualization-msgs ros-std-srvs ros-sensor-msgs
  python3-std-msgs python3-geometry-msgs python3-visualization-msgs python3-std-srvs python3-sensor-msgs
  librostest-dev python3-rostest librosbag-dev python3-rosbag python3-roslaunch
  libros-rosgraph-msgs-dev python3-rosgraph-msgs
  python3-rostopic python3-rosservice python3-rospy python3-rosnode rospack-tools rosbash
  python3-genmsg python3-gencpp python3-genpy
  # tools as URDF, poses through tf2, diagnostics, shape_msgs/Mesh
  liburdfdom-dev liburdfdom-headers-dev
  libtf2-dev libtf2-ros-dev libtf2-msgs-dev libtf2-geometry-msgs-dev libtf2-eigen-dev
  ros-tf2-msgs python3-tf2-msgs python3-tf2-ros python3-tf2-geometry-msgs
  libdiagnostic-msgs-dev ros-diagnostic-msgs python3-diagnostic-msgs
  libshape-msgs-dev ros-shape-msgs python3-shape-msgs
  # the elastic finger example: its links posed from joint_states
  ros-robot-state-publisher python3-yaml
  # core numerics, model files, mesh I/O
  libeigen3-dev libhdf5-dev hdf5-tools libassimp-dev zlib1g-dev libssl-dev libyaml-cpp-dev
  # gf_remesh: decimation, hole filling, exact self-intersection tests, Hausdorff distance;
  # gf_zones: constrained Delaunay meshing of cross-sections
  libcgal-dev
  # registering a probed object's rest pose: point-to-plane ICP of a depth cloud on the mesh
  libopen3d-dev
  # collision queries (contact generation)
  libbullet-dev libbullet-extras-dev
  # FEM precompute
  libsuitesparse-dev libtet1.5-dev tetgen
  # sharded precompute under MPI (the documented recipe and its test)
  openmpi-bin libopenmpi-dev
  # optimised BLAS/LAPACK (Debian alternatives then point libblas.so.3 at OpenBLAS)
  libopenblas-dev
  # Lanczos eigenvalue estimates of compliances too large for dense eigenvalues (header-only)
  libspectra-dev
  # tests and benchmarks
  libgtest-dev googletest libbenchmark-dev
  # the independent quadratic-tetrahedron FEM reference (test/data/make_ccx_reference.py)
  calculix-ccx
  # the demo's picture
  python3-numpy python3-matplotlib
)

# Optional: RViz for launch/demo_rviz.launch (large: Qt and Ogre).
if [ "${1:-}" = "--with-rviz" ]; then PKGS+=(rviz); fi

missing=()
for p in "${PKGS[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#PKGS[@]} packages present"
  exit 0
fi

echo "install_deps: installing ${#missing[@]} missing packages: ${missing[*]}"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
