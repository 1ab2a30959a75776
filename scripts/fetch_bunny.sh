#!/usr/bin/env bash
# Fetches the Stanford bunny from the npm package `bunny` (public domain) and converts it
# to data/bunny.off (vertex and face order kept). The converted file is committed, so the
# build and the tests do not need the network; run this only to reproduce it.
set -euo pipefail
REPO="$(cd "$(dirname "$0")/.." && pwd)"
OUT="${1:-${REPO}/data/bunny.off}"
TMP="$(mktemp -d)"
trap 'rm -rf "${TMP}"' EXIT
(cd "${TMP}" && npm pack --silent bunny@1.0.1 >/dev/null && tar xzf bunny-1.0.1.tgz)
python3 "${REPO}/scripts/bunny_js_to_off.py" "${TMP}/package/index.js" "${OUT}"
