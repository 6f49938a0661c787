#!/usr/bin/env bash
# The main job on the built-in default: the best preset on the synthetic
# KITTI-like drive (no data set needed). Writes out/demo/ and prints the
# evaluation against the synthetic ground truth.
set -euo pipefail
cd "$(dirname "$0")/.."
FRAMES="${VO_DEMO_FRAMES:-300}"
./build/examples/vo_run --config configs/best.yaml --simulate drive --frames "$FRAMES" --out out/demo
echo "outputs in out/demo/ (trajectory_kitti.txt, trajectory_tum.txt, stats.csv, config.yaml, covariance.txt, covariance_world.txt, eval.json, trajectory.png, errors.png)"
