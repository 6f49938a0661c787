#!/usr/bin/env bash
# Compares two builds of libvo on one preset's pipeline_benchmark, alternating
# them so the shared VM's speed drifts hit both alike.
#
#   scripts/bench_ab.sh LIB_DIR_A LIB_DIR_B PRESET [ROUNDS]
#
# LIB_DIR_*: directories holding a copy of build/src/libvo.so* (copy it after
# building each version: cp -a build/src/libvo.so* DIR/). The benchmark binary
# is build/benchmarks/pipeline_benchmark, run with LD_LIBRARY_PATH=DIR (it links
# libvo through the Pipeline API only, so one binary serves both libraries).
# PRESET: best, johansson or jpl (configs/PRESET.yaml on kitti-06-000-050).
# Prints one line per run: the label (A or B), ms_per_frame and each stage's ms.
set -euo pipefail
cd "$(dirname "$0")/.."
[[ $# -ge 3 ]] || { sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
A=$1; B=$2; P=$3; ROUNDS=${4:-2}
BIN=build/benchmarks/pipeline_benchmark
[[ -x "$BIN" ]] || { echo "bench_ab.sh: build $BIN first" >&2; exit 2; }
for dir in "$A" "$B"; do
  ls "$dir"/libvo.so* > /dev/null 2>&1 || { echo "bench_ab.sh: no libvo.so* in $dir" >&2; exit 2; }
done
for ((r = 1; r <= ROUNDS; ++r)); do
  for label in A B; do
    dir=$A; [[ $label == B ]] && dir=$B
    LD_LIBRARY_PATH=$dir "$BIN" --benchmark_filter="BM_Pipeline/$P/" --benchmark_min_time=3 2>/dev/null |
      grep -o 'BM_Pipeline.*' | tr ' ' '\n' | grep '=' |
      grep -v 'items_per\|outside\|inliers_per\|failed' | tr '\n' ' ' | sed "s/^/$P $label /"
    echo
  done
done
