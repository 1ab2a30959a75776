#!/usr/bin/env bash
# Installs the built workspace into a temporary prefix, builds a downstream catkin
# package against that install space alone, runs one CMA solve with it on the installed
# default model, and starts deformable_sim from the install space with only the
# install space on the package path.
#   check_install.sh BUILD_DIR   (the catkin workspace's build directory)
set -euo pipefail
build="$1"
export PATH="/usr/bin:/bin:/usr/sbin:/sbin:${PATH}"
here="$(cd "$(dirname "$0")" && pwd)"
tmp="$(mktemp -d)"
trap 'kill ${master_pid:-} 2>/dev/null || true; rm -rf "${tmp}"' EXIT
prefix="${tmp}/install"
cmake --install "${build}" --prefix "${prefix}" > "${tmp}/install.log"
# catkin writes its setup files to the configured prefix; they locate themselves
# through _CATKIN_SETUP_DIR
cp "${build}"/catkin_generated/installspace/{setup.sh,local_setup.sh,_setup_util.py,env.sh} "${prefix}/"
unset ROS_PACKAGE_PATH CMAKE_PREFIX_PATH LD_LIBRARY_PATH PKG_CONFIG_PATH PYTHONPATH
export _CATKIN_SETUP_DIR="${prefix}"
set +u  # catkin's setup script reads unset variables
# shellcheck disable=SC1091
. "${prefix}/setup.sh"
set -u
export ROS_PACKAGE_PATH="${prefix}/share"
found="$(rospack find deformable_gf)"
[ "${found}" = "${prefix}/share/deformable_gf" ] || { echo "rospack finds deformable_gf at ${found}"; exit 1; }
model="${prefix}/share/deformable_gf/models/nodule.h5"
[ -f "${model}" ] || { echo "the default model is not installed"; exit 1; }
for f in launch/deformable_sim.launch config/deformable_sim.yaml urdf/probe_tool.urdf data/probe_scrape.bag; do
  [ -f "${prefix}/share/deformable_gf/${f}" ] || { echo "not installed: ${f}"; exit 1; }
done
[ -f "${prefix}/include/deformable_gf/cma/capacitance_solver.h" ] || { echo "headers not installed"; exit 1; }

ws="${tmp}/ws"
mkdir -p "${ws}/src"
cp -r "${here}/downstream" "${ws}/src/dgf_downstream"
(cd "${ws}" && catkin_make -DCMAKE_BUILD_TYPE=Release > "${tmp}/downstream.log" 2>&1) || { tail -30 "${tmp}/downstream.log"; exit 1; }
out="$("${ws}/devel/lib/dgf_downstream/one_solve" "${model}")"
echo "downstream: ${out}"
# the solve linked the installed core, not the build's
# (through a file: with pipefail, grep -q leaving early can SIGPIPE ldd and fail the check)
ldd "${ws}/devel/lib/dgf_downstream/one_solve" > "${tmp}/ldd.txt"
grep -q "${prefix}/lib/libdeformable_gf_core.so" "${tmp}/ldd.txt" ||
  { echo "one_solve is not linked against the install space"; cat "${tmp}/ldd.txt"; exit 1; }

# the node from the install space on its default model
port=$((20000 + RANDOM % 20000))
export ROS_MASTER_URI="http://127.0.0.1:${port}" ROS_HOME="${tmp}/ros_home"
rosmaster --core -p "${port}" > "${tmp}/master.log" 2>&1 &
master_pid=$!
sleep 2
node="${prefix}/lib/deformable_gf/deformable_sim"
# run_node LOG ARGS...: the installed node until it has said what it loaded (at most 30 s)
run_node() {
  local log="$1"
  shift
  timeout 60 "${node}" "$@" > "${log}" 2>&1 &
  local pid=$!
  for _ in $(seq 1 300); do
    grep -q "deformable_sim: model" "${log}" && break
    sleep 0.1
  done
  kill -INT "${pid}" 2>/dev/null || true
  wait "${pid}" 2>/dev/null || true
}
run_node "${tmp}/node.log" __name:=installed_sim
grep -q "deformable_sim: model ${model} " "${tmp}/node.log" || { echo "the installed node did not load the installed model:"; cat "${tmp}/node.log"; exit 1; }
echo "installed node: $(grep -o 'deformable_sim: model [^,]*' "${tmp}/node.log")"

# The finger example's zones are installed beside the default model and found as
# models://finger/zones.yaml (its link frames are absent here: the node says so and runs).
zones="${prefix}/share/deformable_gf/models/finger/zones.yaml"
[ -f "${zones}" ] && [ -f "${prefix}/share/deformable_gf/models/finger/zone1.h5" ] || { echo "the finger's zones are not installed"; exit 1; }
for f in launch/finger_demo.launch urdf/elastic_finger.urdf config/tools_finger.yaml data/finger_close.bag; do
  [ -f "${prefix}/share/deformable_gf/${f}" ] || { echo "not installed: ${f}"; exit 1; }
done
run_node "${tmp}/zones.log" __name:=installed_zones _zones:=models://finger/zones.yaml _tf_timeout:=0.1
grep -q "deformable_sim: model ${zones} " "${tmp}/zones.log" || { echo "the installed node did not read the installed zones:"; cat "${tmp}/zones.log"; exit 1; }
grep -q "no transform from zone frame 'phalanx'" "${tmp}/zones.log" || { echo "the zones' frame was not looked up:"; cat "${tmp}/zones.log"; exit 1; }
echo "installed zones: $(grep -o 'deformable_sim: model [^,]*' "${tmp}/zones.log")"
