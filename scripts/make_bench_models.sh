#!/usr/bin/env bash
# Models for the large benchmarks (bench/suite_large.list), each made only when missing:
#   scripts/make_bench_models.sh DIR [BIN]
# writes DIR/bunny5122_bem.h5 (measured: 4 min, 1.9 GB RAM, 0.8 GB file) and DIR/bunny10242_bem.h5
# (2,365 s CPU: 20-55 min, 7.5 GB RAM, 3.2 GB file), DIR/bunny10242_fem.h5 (FEM, all columns)
# with its compression DIR/bunny10242_fem_w05.h5, unless a complete model is already there (gf_info
# reads it). Then the FEM models of hierarchical GFs computed directly (3.83: one solve per
# coarse vertex and direction, as the thesis did for its dragon): DIR/bunny10242_fem_h0.h5
# (the 10,242 bunny's 137 level-0 GFs; measured 1 min 47 s), DIR/ico10242_fem_h2.h5 (the
# 10,242-vertex icosphere's 139 level-2 GFs; 5 min 28 s) and DIR/bunny15362_fem_h1.h5 (the
# bunny remeshed with 4 levels on a 120-face base into DIR/bunny_remeshed_15362.off, 216
# level-1 GFs; 5 min 15 s, 12 GB peak).
# BIN: folder of gf_precompute, gf_info, gf_remesh and gf_compress (default: the workspace's, built if needed).
set -euo pipefail
source "$(dirname "$0")/env.sh"
dir="${1:?usage: make_bench_models.sh DIR [BIN]}"
bin="${2:-${DGF_WS}/devel/lib/deformable_gf}"
if [ ! -x "${bin}/gf_precompute" ] || [ ! -x "${bin}/gf_info" ] || [ ! -x "${bin}/gf_remesh" ] || [ ! -x "${bin}/gf_compress" ]; then
  bash "${DGF_REPO}/scripts/build.sh" gf_precompute gf_info gf_remesh gf_compress
  bin="${DGF_WS}/devel/lib/deformable_gf"
fi
mkdir -p "${dir}"
# precompute_once FILE WHAT ARGS...: gf_precompute ARGS into DIR/FILE unless a complete model is
# there; a partial file from an interrupted run is resumed by the same command.
precompute_once() {
  local out="${dir}/$1" what="$2"
  shift 2
  if [ -f "${out}" ] && "${bin}/gf_info" "${out}" > /dev/null 2>&1; then
    echo "== ${out}: present"
    return
  fi
  echo "== ${out}: ${what}"
  "${bin}/gf_precompute" "$@" --quiet --output "${out}"
}
bunny=(--scale 0.01 --fix-bottom 0.05 --axis y)
for n in 5122 10242; do
  precompute_once "bunny${n}_bem.h5" "BEM precompute of data/bunny_remeshed_${n}.off" \
    --mesh "${DGF_REPO}/data/bunny_remeshed_${n}.off" "${bunny[@]}" --method bem
done
# The 10,242 bunny by FEM with every column, and its wavelet compression kept compressed
# in the simulation (bench_model_memory): the dense file is 3.6 GB of float32 GFs.
precompute_once bunny10242_fem.h5 "FEM precompute of data/bunny_remeshed_10242.off" \
  --mesh "${DGF_REPO}/data/bunny_remeshed_10242.off" "${bunny[@]}" --method fem
# Thresholding makes its compliance indefinite; gf_compress repairs that (Lanczos estimate,
# dense Cholesky certificate: 5.5 GB besides the model; measured 12 min, 9 GB peak). Remade unless a complete model is there
# whose health check (gf_info --check) passes, which a compression without the repair fails.
w05="${dir}/bunny10242_fem_w05.h5"
if [ -f "${w05}" ] && "${bin}/gf_info" --check "${w05}" > /dev/null 2>&1; then
  echo "== ${w05}: present"
else
  echo "== ${w05}: gf_compress of bunny10242_fem.h5, eps 0.05, kept definite"
  "${bin}/gf_compress" --epsilon 0.05 --basis linear "${dir}/bunny10242_fem.h5" "${w05}"
fi
# a base gf_remesh fits with 4 levels: 120 faces (4.2% Hausdorff; with 80 or 96 the fit misses the default --max-hausdorff)
[ -f "${dir}/bunny_remeshed_15362.off" ] ||
  "${bin}/gf_remesh" "${DGF_REPO}/data/bunny.off" "${dir}/bunny_remeshed_15362.off" --base-faces 120 --levels 4
# hierarchical GFs by FEM, a few minutes each
precompute_once bunny10242_fem_h0.h5 "FEM precompute of hierarchical GFs" \
  --mesh "${DGF_REPO}/data/bunny_remeshed_10242.off" "${bunny[@]}" --hierarchical-level 0 --method fem
precompute_once ico10242_fem_h2.h5 "FEM precompute of hierarchical GFs" \
  --builtin icosphere --levels 5 --hierarchical-level 2 --method fem
precompute_once bunny15362_fem_h1.h5 "FEM precompute of hierarchical GFs" \
  --mesh "${dir}/bunny_remeshed_15362.off" "${bunny[@]}" --hierarchical-level 1 --method fem
# A model whose dense Xi would not fit in memory (121 GB as float32): the bunny remeshed
# with 5 levels on a 128-face base (65,538 vertices; 120 faces self-intersect at 5 levels)
# and its 229 level-1 hierarchical GFs, on a coarse interior (--max-volume 1e-6: 410k
# tets; the default interior bound fails to allocate). Measured: 2 min, 2 GB peak.
[ -f "${dir}/bunny_remeshed_65538.off" ] ||
  "${bin}/gf_remesh" "${DGF_REPO}/data/bunny.off" "${dir}/bunny_remeshed_65538.off" --base-faces 128 --levels 5
precompute_once bunny65538_fem_h1.h5 "FEM precompute of hierarchical GFs" \
  --mesh "${dir}/bunny_remeshed_65538.off" "${bunny[@]}" --hierarchical-level 1 --max-volume 1e-6 --method fem
