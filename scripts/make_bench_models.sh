#!/usr/bin/env bash
# Models for the large benchmarks (bench/suite_large.list), each made only when missing:
#   scripts/make_bench_models.sh DIR [BIN [FILE...]]
# FILE...: only these models of DIR (file names, e.g. bunny10242_fem_w02.h5) and the ones they
# are made from; without them every model below:
# DIR/bunny5122_bem.h5 (measured: 4 min, 1.9 GB RAM, 0.8 GB file) and DIR/bunny10242_bem.h5
# (2,365 s CPU: 20-55 min, 7.5 GB RAM, 3.2 GB file), DIR/bunny10242_fem.h5 (FEM, all columns;
# measured 67 min on 2 shared cores, 5.5 GB peak, 3.2 GB file) with its compressions
# DIR/bunny10242_fem_w02.h5 (kept definite) and DIR/bunny10242_fem_w02_indefinite.h5 (not
# repaired; 80 s, 3.6 GB peak), unless a complete model is already there (gf_info reads it). Then the FEM models of hierarchical GFs computed directly (3.83: one solve per
# coarse vertex and direction, as the thesis did for its dragon): DIR/bunny10242_fem_h0.h5
# (the 10,242 bunny's 137 level-0 GFs; measured 1 min 47 s), DIR/ico10242_fem_h2.h5 (the
# 10,242-vertex icosphere's 139 level-2 GFs; 5 min 28 s) and DIR/bunny15362_fem_h1.h5 (the
# bunny remeshed with 4 levels on a 120-face base into DIR/bunny_remeshed_15362.off, 216
# level-1 GFs; 5 min 15 s, 12 GB peak).
# BIN: folder of gf_precompute, gf_info, gf_compress and (for the remeshed models) gf_remesh
# (default: the workspace's, built if needed).
set -euo pipefail
source "$(dirname "$0")/env.sh"
dir="${1:?usage: make_bench_models.sh DIR [BIN [FILE...]]}"
bin="${2:-${DGF_WS}/devel/lib/deformable_gf}"
wanted_files=("${@:3}")
# wanted FILE...: whether any of these is asked for (everything when no FILE was given)
wanted() {
  [ ${#wanted_files[@]} = 0 ] && return 0
  local f w
  for f in "$@"; do
    for w in "${wanted_files[@]}"; do [ "${f}" = "${w}" ] && return 0; done
  done
  return 1
}
tools=(gf_precompute gf_info gf_compress)
wanted bunny15362_fem_h1.h5 bunny65538_fem_h1.h5 && tools+=(gf_remesh)
for t in "${tools[@]}"; do
  if [ ! -x "${bin}/${t}" ]; then
    bash "${DGF_REPO}/scripts/build.sh" "${tools[@]}"
    bin="${DGF_WS}/devel/lib/deformable_gf"
    break
  fi
done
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
# FEM models here use linear tets: the large benches measure compression, memory and load
# time, not the discretisation, and the 10k models by quadratic tets take about twice the
# memory (docs/benchmarks/large/bench_fem_columns_bunny10242q.md)
fem=(--method fem --element linear)
for n in 5122 10242; do
  wanted "bunny${n}_bem.h5" || continue
  precompute_once "bunny${n}_bem.h5" "BEM precompute of data/bunny_remeshed_${n}.off" \
    --mesh "${DGF_REPO}/data/bunny_remeshed_${n}.off" "${bunny[@]}" --method bem
done
# The 10,242 bunny by FEM with every column, and its wavelet compression kept compressed
# in the simulation (bench_model_memory): the dense file is 3.2 GB of float32 GFs. eps 0.02:
# where thresholding alone keeps the full-surface deformation within the bench's error goal
# (bench_scaling); the definiteness repair below adds an error of its own
# (docs/benchmarks.md#large-models).
if wanted bunny10242_fem.h5 bunny10242_fem_w02.h5 bunny10242_fem_w02_indefinite.h5; then
  precompute_once bunny10242_fem.h5 "FEM precompute of data/bunny_remeshed_10242.off" \
    --mesh "${DGF_REPO}/data/bunny_remeshed_10242.off" "${bunny[@]}" "${fem[@]}"
fi
# Thresholding may make its compliance indefinite; gf_compress then repairs that (Lanczos
# estimate, dense Cholesky certificate: 5.5 GB besides the model; measured: 10 min, 9 GB
# peak). Remade unless a complete model is there whose health check (gf_info --check)
# passes, which an indefinite compression without the repair fails.
w02="${dir}/bunny10242_fem_w02.h5"
if ! wanted bunny10242_fem_w02.h5; then
  :
elif [ -f "${w02}" ] && "${bin}/gf_info" --check "${w02}" > /dev/null 2>&1; then
  echo "== ${w02}: present"
else
  echo "== ${w02}: gf_compress of bunny10242_fem.h5, eps 0.02, kept definite"
  "${bin}/gf_compress" --epsilon 0.02 --basis linear "${dir}/bunny10242_fem.h5" "${w02}"
fi
# The same thresholding without the repair, for a node with ~indefinite_model symmetrize
# (rendered from its symmetric part, each contact set certified by Cholesky; multiresolution.md).
w02i="${dir}/bunny10242_fem_w02_indefinite.h5"
if ! wanted bunny10242_fem_w02_indefinite.h5; then
  :
elif [ -f "${w02i}" ] && "${bin}/gf_info" "${w02i}" > /dev/null 2>&1; then
  echo "== ${w02i}: present"
else
  echo "== ${w02i}: gf_compress of bunny10242_fem.h5, eps 0.02, not repaired"
  "${bin}/gf_compress" --epsilon 0.02 --basis linear --allow-indefinite "${dir}/bunny10242_fem.h5" "${w02i}"
fi
# a base gf_remesh fits with 4 levels: 120 faces (4.2% Hausdorff; with 80 or 96 the fit misses the default --max-hausdorff)
if wanted bunny15362_fem_h1.h5; then
  [ -f "${dir}/bunny_remeshed_15362.off" ] ||
    "${bin}/gf_remesh" "${DGF_REPO}/data/bunny.off" "${dir}/bunny_remeshed_15362.off" --base-faces 120 --levels 4
fi
# hierarchical GFs by FEM, a few minutes each
wanted bunny10242_fem_h0.h5 && precompute_once bunny10242_fem_h0.h5 "FEM precompute of hierarchical GFs" \
  --mesh "${DGF_REPO}/data/bunny_remeshed_10242.off" "${bunny[@]}" --hierarchical-level 0 "${fem[@]}"
wanted ico10242_fem_h2.h5 && precompute_once ico10242_fem_h2.h5 "FEM precompute of hierarchical GFs" \
  --builtin icosphere --levels 5 --hierarchical-level 2 "${fem[@]}"
wanted bunny15362_fem_h1.h5 && precompute_once bunny15362_fem_h1.h5 "FEM precompute of hierarchical GFs" \
  --mesh "${dir}/bunny_remeshed_15362.off" "${bunny[@]}" --hierarchical-level 1 "${fem[@]}"
# A model whose dense Xi would not fit in memory (121 GB as float32): the bunny remeshed
# with 5 levels on a 128-face base (65,538 vertices; 120 faces self-intersect at 5 levels)
# and its 229 level-1 hierarchical GFs, on a coarse interior (--max-volume 1e-6: 410k
# tets; the default interior bound fails to allocate). Measured: 2 min, 2 GB peak.
wanted bunny65538_fem_h1.h5 || exit 0
[ -f "${dir}/bunny_remeshed_65538.off" ] ||
  "${bin}/gf_remesh" "${DGF_REPO}/data/bunny.off" "${dir}/bunny_remeshed_65538.off" --base-faces 128 --levels 5
precompute_once bunny65538_fem_h1.h5 "FEM precompute of hierarchical GFs" \
  --mesh "${dir}/bunny_remeshed_65538.off" "${bunny[@]}" --hierarchical-level 1 --max-volume 1e-6 "${fem[@]}"
