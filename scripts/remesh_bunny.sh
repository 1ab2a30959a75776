#!/usr/bin/env bash
# Remeshes data/bunny.off (the npm Stanford bunny, 1,839 vertices) into semi-regular meshes
# with gf_remesh: 5,122 and 10,242 vertices (3 Loop levels each; committed under data/) and
# 20,482 vertices (3 levels; 2 MB, so made here rather than committed).
# Usage: scripts/remesh_bunny.sh [OUT_DIR]   (default data/; needs a built workspace)
set -euo pipefail
source "$(dirname "$0")/env.sh"
BIN="${DGF_WS}/devel/lib/deformable_gf/gf_remesh"
OUT="${1:-${DGF_REPO}/data}"
mkdir -p "${OUT}"
cd "${DGF_REPO}"
for cfg in "160 3 5122" "320 3 10242" "640 3 20482"; do
  set -- ${cfg}
  "${BIN}" data/bunny.off "${OUT}/bunny_remeshed_$3.off" --base-faces "$1" --levels "$2" \
    --report "${OUT}/bunny_remeshed_$3.yaml"
done
