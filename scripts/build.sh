#!/usr/bin/env bash
# Installs missing Debian packages, then builds the catkin workspace (Release).
# The workspace lives in .ws (override with DGF_WS); its src/ links to this repo.
set -euo pipefail
source "$(dirname "$0")/env.sh"
bash "${DGF_REPO}/scripts/install_deps.sh"
mkdir -p "${DGF_WS}/src"
ln -sfn "${DGF_REPO}" "${DGF_WS}/src/deformable_gf"
cd "${DGF_WS}"
catkin_make -DCMAKE_BUILD_TYPE=Release -DCATKIN_ENABLE_TESTING=ON -j"$(nproc)" "$@"
