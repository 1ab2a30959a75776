#!/usr/bin/env bash
# The benchmark and stress suite (docs/benchmarks.md) in one command: runs every bench listed in
# bench/suite.list, then scripts/bench_report.py turns their output into Markdown tables
# and PNG plots and writes the results document and summary.json (the headline numbers the
# benches write as {out}/summary_<bench>.json, merged; docs/benchmarks.md lists the keys).
#   scripts/run_benchmarks.sh            full run (about 30 min on 2 cores): docs/benchmarks/, docs/RESULTS.md
#   scripts/run_benchmarks.sh --quick    short run (under a minute; the test suite runs it): a temporary folder
#   scripts/run_benchmarks.sh --large    only bench/suite_large.list, into docs/benchmarks/large/: the
#                                        benches on the remeshed bunny's dense BEM models (5,122 and 10,242
#                                        vertices), which scripts/make_bench_models.sh makes first if they
#                                        are missing (two hours and more, up to 12 GB, the first time; kept in
#                                        $DGF_MODELS, default ~/.cache/deformable_gf/models)
# Options: --out DIR (where the tables, plots and RESULTS.md go), --bin DIR (the bench
# binaries; skips the build), --only B1,B2 (rerun only these benches of the list, keep the
# other benches' outputs of the last run in DIR/raw, and rewrite the report from all of them;
# with --large, make only the models these benches read). Exits non-zero if any bench fails, naming it.
set -euo pipefail
command_line="scripts/run_benchmarks.sh${*:+ $*}"  # for summary.json
started="$(date -u +%Y-%m-%dT%H:%M:%SZ)"
source "$(dirname "$0")/env.sh"
quick=0
large=0
only=""
out=""
bin=""
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick=1 ;;
    --large) large=1 ;;
    --out) out="$2"; shift ;;
    --bin) bin="$2"; shift ;;
    --only) only=",$2,"; shift ;;
    *) echo "usage: run_benchmarks.sh [--quick | --large] [--only B1,B2,...] [--out DIR] [--bin DIR]" >&2; exit 2 ;;
  esac
  shift
done
if [ -z "${bin}" ]; then
  bash "${DGF_REPO}/scripts/build.sh" benchmarks
  bin="${DGF_WS}/devel/lib/deformable_gf"
fi
if [ ${quick} = 1 ] && [ ${large} = 1 ]; then echo "run_benchmarks: --quick and --large exclude each other" >&2; exit 2; fi
models="${DGF_MODELS:-${HOME}/.cache/deformable_gf/models}"
trim() { local s="$1"; s="${s#"${s%%[![:space:]]*}"}"; echo "${s%"${s##*[![:space:]]}"}"; }
# The name an entry of the list is reported under: "binary@tag" -> binary_tag; a script
# of the repository (an entry with a "/", e.g. bench/node/bench_node_haptics.py) -> its
# file name without extension and "bench_" prefix (node_haptics).
bench_name() {
  local exe="${1%%@*}" tag=""
  [[ "$1" == *@* ]] && tag="_${1#*@}"
  if [[ "${exe}" == */* ]]; then
    exe="${exe##*/}"
    exe="${exe%.*}"
    exe="${exe#bench_}"
  fi
  echo "${exe}${tag}"
}
list="${DGF_REPO}/bench/suite.list"
if [ ${large} = 1 ]; then
  list="${DGF_REPO}/bench/suite_large.list"
  # with --only, just the models those benches read (a full set takes an hour and more)
  needed=()
  if [ -n "${only}" ]; then
    while IFS='|' read -r entry full _; do
      entry="$(trim "${entry}")"
      case "${entry}" in ""|\#*) continue ;; esac
      [[ "${only}" == *",$(bench_name "${entry}"),"* ]] || continue
      for f in $(grep -o '{models}/[^ ]*' <<< "${full}" || true); do needed+=("${f#\{models\}/}"); done
    done < "${list}"
  fi
  if [ -z "${only}" ] || [ ${#needed[@]} -gt 0 ]; then
    bash "${DGF_REPO}/scripts/make_bench_models.sh" "${models}" "${bin}" "${needed[@]}"
  fi
fi
if [ -z "${out}" ]; then
  if [ ${quick} = 1 ]; then out="$(mktemp -d /tmp/dgf_benchmarks_XXXXXX)"
  elif [ ${large} = 1 ]; then out="${DGF_REPO}/docs/benchmarks/large"
  else out="${DGF_REPO}/docs/benchmarks"; fi
fi
results="${out}/RESULTS.md"
[ ${quick} = 0 ] && [ ${large} = 0 ] && [ "${out}" = "${DGF_REPO}/docs/benchmarks" ] && results="${DGF_REPO}/docs/RESULTS.md"
raw="${out}/raw"
if [ -z "${only}" ] || [ ! -f "${raw}/runs.csv" ]; then
  rm -rf "${raw}"
  mkdir -p "${raw}"
  echo "bench,status,seconds,arguments,binary" > "${raw}/runs.csv"
fi
failed=()
while IFS='|' read -r entry full quickargs; do
  entry="$(trim "${entry}")"
  [ -z "${entry}" ] && continue
  case "${entry}" in \#*) continue ;; esac
  # "binary@tag": a second run of a binary, reported as binary_tag
  exe="${entry%%@*}"
  name="$(bench_name "${entry}")"
  run="${bin}/${exe}"
  [[ "${exe}" == */* ]] && run="${DGF_REPO}/${exe}"  # a script of the repository
  args="$(trim "${full}")"
  [ ${quick} = 1 ] && args="$(trim "${quickargs}")"
  [ "${args}" = "-" ] && continue
  if [ -n "${only}" ]; then
    [[ "${only}" == *",${name},"* ]] || continue
    echo "${name}" >> "${raw}/rerun.txt"  # the report names the benches rerun after the run
    grep -v "^${name}," "${raw}/runs.csv" > "${raw}/runs.csv.tmp" || true
    mv "${raw}/runs.csv.tmp" "${raw}/runs.csv"
  fi
  args="${args//\{out\}/${raw}}"
  args="${args//\{models\}/${models}}"
  args="${args//\{bin\}/${bin}}"
  args="${args//\{repo\}/${DGF_REPO}}"
  echo "== ${name} ${args}"
  rm -f "${raw}/summary_${name}.json"  # a bench's headline numbers are from its latest run only
  t0=$(date +%s%N)
  status=0
  # shellcheck disable=SC2086
  "${run}" ${args} > "${raw}/${name}.log" 2> "${raw}/${name}.err" || status=$?
  ms=$(( ($(date +%s%N) - t0) / 1000000 ))
  secs=$(printf '%d.%03d' $((ms / 1000)) $((ms % 1000)))
  shown="${args//${raw}/OUT}"
  shown="${shown//${bin}/BIN}"
  shown="${shown//${DGF_REPO}/REPO}"
  echo "${name},${status},${secs},\"${shown//${models}/MODELS}\",${exe}" >> "${raw}/runs.csv"
  if [ ${status} != 0 ]; then
    failed+=("${name}")
    echo "   FAILED (exit ${status}):"; tail -n 5 "${raw}/${name}.err" | sed 's/^/   /'
  else
    echo "   ${secs} s"
  fi
done < "${list}"
if [ -n "${only}" ]; then  # the report lists the benches in the order of the list
  { echo "bench,status,seconds,arguments,binary"
    while IFS='|' read -r entry _; do
      entry="$(trim "${entry}")"
      case "${entry}" in ""|\#*) continue ;; esac
      grep "^$(bench_name "${entry}")," "${raw}/runs.csv" || true
    done < "${list}"; } > "${raw}/runs.csv.tmp"
  mv "${raw}/runs.csv.tmp" "${raw}/runs.csv"
fi
mode=full
[ ${quick} = 1 ] && mode=quick
[ ${large} = 1 ] && mode=large
python3 "${DGF_REPO}/scripts/bench_report.py" --raw "${raw}" --out "${out}" --results "${results}" --mode "${mode}" \
  --command "${command_line}" --date "${started}"
echo "tables and plots: ${out}; results: ${results}"
if [ ${#failed[@]} -gt 0 ]; then
  echo "run_benchmarks: failed: ${failed[*]}" >&2
  exit 1
fi
