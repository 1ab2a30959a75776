#!/usr/bin/env bash
# The benchmark and stress suite (issue 7) in one command: runs every bench listed in
# bench/suite.list, then scripts/bench_report.py turns their output into Markdown tables
# and PNG plots and writes the results document.
#   scripts/run_benchmarks.sh            full run (about 30 min on 2 cores): docs/benchmarks/, docs/RESULTS.md
#   scripts/run_benchmarks.sh --quick    short run (under a minute; the test suite runs it): a temporary folder
# Options: --out DIR (where the tables, plots and RESULTS.md go), --bin DIR (the bench
# binaries; skips the build). Exits non-zero if any bench fails, naming it.
set -euo pipefail
source "$(dirname "$0")/env.sh"
quick=0
out=""
bin=""
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick=1 ;;
    --out) out="$2"; shift ;;
    --bin) bin="$2"; shift ;;
    *) echo "usage: run_benchmarks.sh [--quick] [--out DIR] [--bin DIR]" >&2; exit 2 ;;
  esac
  shift
done
if [ -z "${bin}" ]; then
  bash "${DGF_REPO}/scripts/build.sh" benchmarks
  bin="${DGF_WS}/devel/lib/deformable_gf"
fi
if [ -z "${out}" ]; then
  if [ ${quick} = 1 ]; then out="$(mktemp -d /tmp/dgf_benchmarks_XXXXXX)"; else out="${DGF_REPO}/docs/benchmarks"; fi
fi
results="${out}/RESULTS.md"
[ ${quick} = 0 ] && [ "${out}" = "${DGF_REPO}/docs/benchmarks" ] && results="${DGF_REPO}/docs/RESULTS.md"
raw="${out}/raw"
rm -rf "${raw}"
mkdir -p "${raw}"
echo "bench,status,seconds,arguments" > "${raw}/runs.csv"
failed=()
trim() { local s="$1"; s="${s#"${s%%[![:space:]]*}"}"; echo "${s%"${s##*[![:space:]]}"}"; }
while IFS='|' read -r name full quickargs; do
  name="$(trim "${name}")"
  [ -z "${name}" ] && continue
  case "${name}" in \#*) continue ;; esac
  args="$(trim "${full}")"
  [ ${quick} = 1 ] && args="$(trim "${quickargs}")"
  [ "${args}" = "-" ] && continue
  args="${args//\{out\}/${raw}}"
  echo "== ${name} ${args}"
  t0=$(date +%s%N)
  status=0
  # shellcheck disable=SC2086
  "${bin}/${name}" ${args} > "${raw}/${name}.log" 2> "${raw}/${name}.err" || status=$?
  ms=$(( ($(date +%s%N) - t0) / 1000000 ))
  secs=$(printf '%d.%03d' $((ms / 1000)) $((ms % 1000)))
  echo "${name},${status},${secs},\"${args//${raw}/OUT}\"" >> "${raw}/runs.csv"
  if [ ${status} != 0 ]; then
    failed+=("${name}")
    echo "   FAILED (exit ${status}):"; tail -n 5 "${raw}/${name}.err" | sed 's/^/   /'
  else
    echo "   ${secs} s"
  fi
done < "${DGF_REPO}/bench/suite.list"
mode=full
[ ${quick} = 1 ] && mode=quick
python3 "${DGF_REPO}/scripts/bench_report.py" --raw "${raw}" --out "${out}" --results "${results}" --mode "${mode}"
echo "tables and plots: ${out}; results: ${results}"
if [ ${#failed[@]} -gt 0 ]; then
  echo "run_benchmarks: failed: ${failed[*]}" >&2
  exit 1
fi
