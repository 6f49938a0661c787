#!/usr/bin/env bash
# Regenerates every number of docs/experiments.md (Johansson thesis ch. 4,
# issue 6; JPL model refinement and tracker figures, issue 5).
#
#   scripts/experiments.sh [OUT_DIR]      (default /tmp/vo-experiments)
#
# Needs build/examples/vo_run (cmake --build build --target vo_run_program) and
# /work/shared/data (or VO_DATA_DIR). Runs sequentially (ms/frame figures are
# wall-clock on whatever else the machine is doing); takes 10-20 minutes.
# Prints markdown table rows; each run's folder keeps stdout.txt, eval.json,
# stats.csv, trajectory_kitti.txt, ground_truth_kitti.txt.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-/tmp/vo-experiments}
DATA=${VO_DATA_DIR:-/work/shared/data}
RUN=build/examples/vo_run
SUM="python3 scripts/exp_summary.py"
E=configs/experiments
mkdir -p "$OUT"

run() {  # run NAME CONFIG ARGS...   (skips a run whose stdout.txt exists when REUSE=1)
  local name=$1 cfg=$2
  shift 2
  if [[ "${REUSE:-0}" == 1 && -s "$OUT/$name/stdout.txt" ]]; then return; fi
  mkdir -p "$OUT/$name"
  "$RUN" --config "$cfg" "$@" --out "$OUT/$name" --quiet >"$OUT/$name/stdout.txt" 2>"$OUT/$name/stderr.txt"
}

SCEN="still rotate90 forward sideways free johansson6"
VARIANTS="rt_none rt_ee t_none t_ee r_none r_ee"

# ---- 1. Johansson's six experiments in the synthetic world ------------------
for s in $SCEN; do
  for v in $VARIANTS; do run "sim_${s}_johansson_${v}" "$E/johansson_${v}.yaml" --simulate "$s"; done
  run "sim_${s}_jpl" configs/jpl.yaml --simulate "$s"
done

echo "## 1a. drift (still, rotate90): run | frames | failed | ms/frame | inliers | dx dy dz mm | |d| mm | rot err deg | est rotvec x/y/z deg | gt rotvec y deg | ATE mm"
for s in still rotate90; do
  for v in $VARIANTS; do $SUM drift "$OUT/sim_${s}_johansson_${v}" "$s johansson $v"; done
  $SUM drift "$OUT/sim_${s}_jpl" "$s jpl"
done
echo "## 1b. endpoint eq. 4.1: run | frames | failed | ms/frame | inliers | x % | y % | z % | 3-D (norm) % | mean of axes % | ATE m | path m"
for s in forward sideways free johansson6; do
  for v in $VARIANTS; do $SUM endpoint "$OUT/sim_${s}_johansson_${v}" "$s johansson $v"; done
  $SUM endpoint "$OUT/sim_${s}_jpl" "$s jpl"
done

# ---- 3. Standing still on real EuRoC (95 frames, gyro prior present) --------
EU="$DATA/euroc-v101-static"
for v in $VARIANTS; do run "euroc_johansson_${v}" "$E/johansson_${v}.yaml" --euroc "$EU"; done
run euroc_jpl configs/jpl.yaml --euroc "$EU"
echo "## 3. EuRoC static drift: run | frames | failed | ms/frame | inliers | dx dy dz mm | |d| mm | rot err deg | est rotvec x/y/z deg | gt rotvec y deg | ATE mm"
for v in $VARIANTS; do $SUM drift "$OUT/euroc_johansson_${v}" "euroc johansson $v"; done
$SUM drift "$OUT/euroc_jpl" "euroc jpl"

# ---- 4. Issue 5: model refinement (and track age) ---------------------------
K06="$DATA/kitti-06-000-050"
for c in jpl:configs/jpl.yaml refine:$E/jpl_refine.yaml refine_age5:$E/jpl_refine_age5.yaml \
         refine_age10:$E/jpl_refine_age10.yaml age5:$E/jpl_age5.yaml; do
  n=${c%%:*}; f=${c#*:}
  run "drive_${n}" "$f" --simulate drive --frames 500
  run "k06_${n}" "$f" --kitti "$K06" --lengths 5,10,20,30,40,50
done
echo "## 4. model refinement: run | frames | failed | ms/frame | inliers | t_err % | r_err deg/m | ATE m | ATE aligned m | path m"
for n in jpl refine refine_age5 refine_age10 age5; do $SUM kitti "$OUT/drive_${n}" "drive500 $n"; done
for n in jpl refine refine_age5 refine_age10 age5; do $SUM kitti "$OUT/k06_${n}" "kitti-06 $n"; done

# ---- 5./6. Tracker figures and matches per frame ----------------------------
run k06_johansson configs/johansson.yaml --kitti "$K06" --lengths 5,10,20,30,40,50
echo "## 5/6. stats: run | frames | failed | mean features | mean matches | min | median | max matches | mean inliers | min inliers | matches_i/features_{i-1} | inliers/matches | ms columns in stats.csv"
$SUM stats "$OUT/drive_jpl" "drive500 jpl"
$SUM stats "$OUT/drive_refine" "drive500 jpl+refine"
$SUM stats "$OUT/k06_jpl" "kitti-06 jpl"
$SUM stats "$OUT/k06_johansson" "kitti-06 johansson"
$SUM kitti "$OUT/k06_johansson" "kitti-06 johansson"

# ---- 2. Experiment 6 at point level (cube, docs/motion.md) ------------------
echo "## 2. cube (Johansson experiment 6 at point level): vo_motion_solver_cube_test"
CUBE=build/tests/motion_solver/vo_motion_solver_cube_test
[[ -x "$CUBE" ]] || cmake --build build --target vo_motion_solver_cube_test -j2
"$CUBE" | grep '^\[cube\]'
