#!/usr/bin/env bash
# Issue 15: every preset on the rover_slip scenario (300 frames) without a
# prior, with the scenario's wheel-odometry prior at its honest default sigma,
# and with that sigma claimed 10x too small ("tight"); one line per run with
# vo_eval's t_err / r_err, the prior's own t_err, the failed frames and, over
# the stuck stretch (truth still, wheels 8 cm/frame), the largest VO step.
# Usage: scripts/prior_matrix.sh [OUT_DIR]   (env: SEEDS="3 4 5", NOISE=2,
# PRESETS="jpl best johansson"; needs a built build/).
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-out/prior_matrix}
B=build/examples
mkdir -p "$OUT"
for seed in ${SEEDS:-3 4 5}; do for p in ${PRESETS:-jpl best johansson}; do for m in none honest tight; do
  o=$OUT/n${NOISE:-2}-$p-s$seed-$m
  case $m in
    none) extra=();;
    honest) extra=(--prior scenario);;
    tight) extra=(--prior scenario --prior-sigma-t 0.03 --prior-sigma-floor 0.001 --prior-sigma-r 0.02);;
  esac
  $B/vo_run --config configs/$p.yaml --simulate rover_slip --seed "$seed" --noise "${NOISE:-2}" \
    --out "$o" "${extra[@]}" --quiet >"$o.log" 2>&1
  ev() { $B/vo_eval --gt "$o/ground_truth_kitti.txt" --est "$1" | awk -v k="$2" '$1==k{print $2}'; }
  t=$(ev "$o/trajectory_kitti.txt" t_err)
  r=$(ev "$o/trajectory_kitti.txt" r_err)
  pt=""; [ -f "$o/prior_kitti.txt" ] && pt=$(ev "$o/prior_kitti.txt" t_err)
  fails=$(awk -F, 'NR>1 && $2==0' "$o/stats.csv" | wc -l)
  stuck=$(/usr/bin/python3 - "$o" <<'PY'
import sys
import numpy as np
o = sys.argv[1]
gt = np.loadtxt(o + "/ground_truth_kitti.txt").reshape(-1, 3, 4)[:, :, 3]
est = np.loadtxt(o + "/trajectory_kitti.txt").reshape(-1, 3, 4)[:, :, 3]
d_gt = np.linalg.norm(np.diff(gt, axis=0), axis=1)
d_est = np.linalg.norm(np.diff(est, axis=0), axis=1)
s = d_gt < 1e-9
print("%d %.4f" % (s.sum(), d_est[s].max() if s.any() else -1))
PY
)
  echo "$p seed=$seed $m t_err=$t r_err=$r prior_t_err=$pt failed=$fails stuck(n,max_m)=$stuck"
done; done; done
