#!/usr/bin/env bash
# The main job on the embedded default model: build (which makes or reuses the
# default GF model), launch deformable_sim, play the shipped contact sequence
# through it, print per-frame contacts, forces and solve times, and write a PNG of
# the object at its largest contact next to its rest shape.
#   usage: scripts/run_demo.sh [PNG_PATH]   (default ./deformable_gf_demo.png)
set -euo pipefail
source "$(dirname "$0")/env.sh"
png="$(realpath -m "${1:-deformable_gf_demo.png}")"
mkdir -p "${DGF_WS}"
bash "${DGF_REPO}/scripts/build.sh" > "${DGF_WS}/build.log" 2>&1 || {
  tail -n 40 "${DGF_WS}/build.log"; echo "build failed (full log: ${DGF_WS}/build.log)"; exit 1; }
echo "built workspace ${DGF_WS} (log: ${DGF_WS}/build.log)"
set +u; source "${DGF_WS}/devel/setup.bash"; set -u
"${DGF_WS}/devel/lib/deformable_gf/gf_info" "${DGF_WS}/devel/share/deformable_gf/models/nodule.h5" | head -n 9
rm -f "${png}"
# a private master on a free port, so the demo never talks to someone else's robot
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI="http://127.0.0.1:${port}"
# The player is the launch's required node: its clean exit ends the launch, and
# roslaunch reports that as a "REQUIRED process has died" banner. The player writes
# the picture only after answering every frame, so the picture is the verdict and
# roslaunch's start-up and shutdown chatter is left out; anything else it prints (a
# real error) still shows.
roslaunch -p "${port}" deformable_gf demo.launch png:="${png}" 2>&1 | sed -u 's/\x1b\[[0-9;]*m//g' | grep -v -E "^(\.\.\. logging|Checking log|started roslaunch|SUMMARY|=*REQUIRED process \[play_contact_bag-[0-9]+\] has died!|process has finished cleanly|log file: .*play_contact_bag|Initiating shutdown!|\[[a-z_]+-[0-9]+\] killing on exit|\[master\] killing on exit|\.\.\. shutting down processing monitor|=======|PARAMETERS| \* /|NODES|  /$|    (deformable_sim|play_contact_bag) |auto-starting|process\[master\]|ROS_MASTER_URI|setting /run_id|process\[rosout|started core|shutting down|done|$)" || true
[ -s "${png}" ] || { echo "demo failed: no picture was written"; exit 1; }
echo "demo finished: the picture is ${png}"
