#!/usr/bin/env bash
# Issue 16's covariance check: every config on drive, town and rover at 0, 2
# and 5 DN (300 frames, one seed), and one table row per run from vo_eval:
# motion NEES mean (and its 95 % band for the run's length), share of success
# frames beyond 5 sigma on some axis, world-pose NEES at frames 100 and 200.
#
#   scripts/nees_matrix.sh [--configs "C1 C2"] [--seed S] [--noises "0 2 5"]
#                          [--scenarios "drive town rover"] [--out DIR]
# Defaults: the three presets, seed 1, /tmp/vo-nees. At most 2 runs at a time.
set -euo pipefail
cd "$(dirname "$0")/.."
CONFIGS="configs/best.yaml configs/johansson.yaml configs/jpl.yaml"
SCENARIOS="drive town rover"
NOISES="0 2 5"
SEED=1
OUT=/tmp/vo-nees
while [[ $# -gt 0 ]]; do
  case "$1" in
    --configs) CONFIGS=$2; shift 2 ;;
    --scenarios) SCENARIOS=$2; shift 2 ;;
    --noises) NOISES=$2; shift 2 ;;
    --seed) SEED=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    *) echo "nees_matrix.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
RUN=build/examples/vo_run
EVAL=build/examples/vo_eval
[[ -x "$RUN" && -x "$EVAL" ]] || { echo "nees_matrix.sh: build vo_run and vo_eval first" >&2; exit 2; }
jobs_running=0
for cfg in $CONFIGS; do
  for sc in $SCENARIOS; do
    for n in $NOISES; do
      dir="$OUT/$(basename "$cfg" .yaml)/$sc/n$n"
      mkdir -p "$dir"
      ( "$RUN" --config "$cfg" --simulate "$sc" --seed "$SEED" --frames 300 --noise "$n" \
          --out "$dir" --quiet >"$dir/stdout.txt" 2>"$dir/stderr.txt" || true ) &
      jobs_running=$((jobs_running + 1))
      if ((jobs_running >= 2)); then wait -n || true; jobs_running=$((jobs_running - 1)); fi
    done
  done
done
wait || true
echo "| config | scenario | noise DN | motion NEES mean | band | beyond 5 sigma (some axis) % | world NEES at frame |"
echo "|---|---|---|---|---|---|---|"
for cfg in $CONFIGS; do
  for sc in $SCENARIOS; do
    for n in $NOISES; do
      dir="$OUT/$(basename "$cfg" .yaml)/$sc/n$n"
      if [[ ! -s "$dir/trajectory_kitti.txt" ]]; then
        echo "| $(basename "$cfg" .yaml) | $sc | $n | run failed (see $dir/stderr.txt) | | | |"; continue
      fi
      "$EVAL" --gt "$dir/ground_truth_kitti.txt" --est "$dir/trajectory_kitti.txt" --json \
          2>/dev/null >"$dir/eval_cov.json" || true
      python3 - "$dir/eval_cov.json" "$(basename "$cfg" .yaml)" "$sc" "$n" <<'PY'
import json, sys
path, name, sc, n = sys.argv[1:5]
try:
    j = json.load(open(path))
except ValueError:
    print("| %s | %s | %s | vo_eval failed | | | |" % (name, sc, n)); sys.exit(0)
m = j.get("motion_covariance", {})
w = j.get("world_covariance", {})
at = w.get("nees_at_frames", {})
def fmt(x):
    return "n/a" if x is None else "%.2f" % x
print("| %s | %s | %s | %s | [%s, %s] | %s | %s |" % (
    name, sc, n, fmt(m.get("mean_nees")), fmt(m.get("lower95")), fmt(m.get("upper95")),
    fmt(m.get("any_axis_beyond_5sigma_pct")),
    " / ".join("%s: %s" % (k, fmt(v)) for k, v in sorted(at.items(), key=lambda kv: int(kv[0])))))
PY
    done
  done
done
