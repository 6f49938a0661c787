#!/usr/bin/env bash
# Runs pipeline presets over the issue-12 synthetic scenarios ("test worlds as
# hard as users' data": town, highway, rover, handheld) and prints one
# markdown table row per run.
#
#   scripts/scenarios.sh [--configs "C1 C2 ..."] [--scenarios "S1 S2 ..."]
#                        [--seeds "K1 K2 ..."] [--frames F] [--first N] [--last M]
#                        [--lengths L1,L2,...] [--supersample K] [--jobs 1|2] [--out DIR]
#                        [--reuse] [--table-only]
#
# Defaults: --configs "configs/best.yaml configs/jpl.yaml configs/johansson.yaml"
#           --scenarios "town town_nuisance highway rover handheld"
#           --seeds "1 2 3" --frames 300 --jobs 2 --out /tmp/vo-scenarios
# A scenario NAME_nuisance is NAME rendered with --noise 4 --gain-jitter 0.15
# --blur 3 (any vo_run --simulate name works, e.g. drive, free, rover_nuisance).
# --first/--last (frame range) and --lengths (evaluation segment lengths, m)
# and --supersample (simulate: 2 = 2x2 rays per pixel) are passed to vo_run as
# they are. Each run goes to
# DIR/<config>/<scenario>/seed<K>/ (vo_run's files plus stdout.txt, stderr.txt,
# rc); --reuse skips runs whose rc file exists, --table-only runs nothing.
# At most 2 runs at a time (the machine has 2 cores). Needs build/examples/vo_run
# (cmake --build build --target vo_run_program).
#
# Columns: config | scenario | seed | frames | rc (vo_run exit status) |
# t_err % | r_err deg/m (eval.json) | failed frames | max failed in a row
# (stats.csv `success`) | worst rot err deg | worst trans err % of step: the
# largest error of the per-frame motion T_prev_curr against the ground truth
# (ground_truth_kitti.txt, trajectory_kitti.txt) among the frames that report
# success; the % is |t_est - t_gt| / |t_gt| over frames whose true step is
# >= 1 cm (a car at rest has no step to take a percentage of).
set -euo pipefail
cd "$(dirname "$0")/.."

CONFIGS="configs/best.yaml configs/jpl.yaml configs/johansson.yaml"
SCENARIOS="town town_nuisance highway rover handheld"
SEEDS="1 2 3"
FRAMES=300
JOBS=2
OUT=/tmp/vo-scenarios
REUSE=0
TABLE_ONLY=0
EXTRA=()
usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --configs) CONFIGS=$2; shift 2 ;;
    --scenarios) SCENARIOS=$2; shift 2 ;;
    --seeds) SEEDS=$2; shift 2 ;;
    --frames) FRAMES=$2; shift 2 ;;
    --first|--last|--lengths|--supersample) EXTRA+=("$1" "$2"); shift 2 ;;
    --jobs) JOBS=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    --reuse) REUSE=1; shift ;;
    --table-only) TABLE_ONLY=1; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "scenarios.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$JOBS" == 1 || "$JOBS" == 2 ]] || { echo "scenarios.sh: --jobs must be 1 or 2" >&2; exit 2; }
RUN=build/examples/vo_run
if [[ "$TABLE_ONLY" == 0 && ! -x "$RUN" ]]; then
  echo "scenarios.sh: $RUN missing (cmake --build build --target vo_run_program)" >&2
  exit 2
fi

# run_one CONFIG SCENARIO SEED DIR: one vo_run, its exit status into DIR/rc.
run_one() {
  local cfg=$1 scen=$2 seed=$3 dir=$4
  local args=(--config "$cfg" --seed "$seed" --frames "$FRAMES")
  if [[ "$scen" == *_nuisance ]]; then
    args+=(--simulate "${scen%_nuisance}" --noise 4 --blur 3 --gain-jitter 0.15)
  else
    args+=(--simulate "$scen")
  fi
  mkdir -p "$dir"
  rm -f "$dir/rc"
  local rc=0
  "$RUN" "${args[@]}" ${EXTRA[@]+"${EXTRA[@]}"} --out "$dir" --quiet \
    >"$dir/stdout.txt" 2>"$dir/stderr.txt" || rc=$?
  echo "$rc" >"$dir/rc"
}

RUNS=()
for cfg in $CONFIGS; do
  for scen in $SCENARIOS; do
    for seed in $SEEDS; do
      RUNS+=("$cfg|$scen|$seed|$OUT/$(basename "$cfg" .yaml)/$scen/seed$seed")
    done
  done
done

if [[ "$TABLE_ONLY" == 0 ]]; then
  running=0
  for r in "${RUNS[@]}"; do
    IFS='|' read -r cfg scen seed dir <<<"$r"
    if [[ "$REUSE" == 1 && -s "$dir/rc" ]]; then continue; fi
    run_one "$cfg" "$scen" "$seed" "$dir" &
    running=$((running + 1))
    if ((running >= JOBS)); then
      wait -n || true
      running=$((running - 1))
    fi
  done
  wait || true
fi

printf '%s\n' "${RUNS[@]}" | PYTHONPATH="scripts${PYTHONPATH:+:$PYTHONPATH}" python3 -c '
import json, math, os, sys

from wrong_successes import angle_deg, mul, read_kitti, rel, tr

def fmt(x, spec):
    return "n/a" if x is None else format(x, spec)

print("| config | scenario | seed | frames | rc | t_err % | r_err deg/m | failed | max failed in a row | worst rot err deg | worst trans err % of step |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for line in sys.stdin:
    line = line.strip()
    if not line:
        continue
    cfg, scen, seed, d = line.split("|")
    name = os.path.basename(cfg)
    if name.endswith(".yaml"):
        name = name[:-5]
    rc = open(os.path.join(d, "rc")).read().strip() if os.path.exists(os.path.join(d, "rc")) else "n/a"
    t_err = r_err = None
    try:
        e = json.load(open(os.path.join(d, "eval.json")))
        t_err, r_err = e.get("t_err_pct"), e.get("r_err_deg_per_m")
    except (OSError, ValueError):
        pass
    success = []
    try:
        with open(os.path.join(d, "stats.csv")) as f:
            header = f.readline().strip().split(",")
            col = header.index("success")
            for row in f:
                fields = row.rstrip("\n").split(",")
                if len(fields) > col:
                    success.append(fields[col] == "1")
    except (OSError, ValueError):
        pass
    failed = sum(1 for s in success if not s) if success else None
    run = best = 0
    for s in success:
        run = 0 if s else run + 1
        best = max(best, run)
    worst_r = worst_t = None
    try:
        gt = read_kitti(os.path.join(d, "ground_truth_kitti.txt"))
        est = read_kitti(os.path.join(d, "trajectory_kitti.txt"))
        n = min(len(gt), len(est), len(success))
        for i in range(1, n):
            if not success[i]:
                continue
            Rg, tg = rel(gt[i - 1], gt[i])
            Re, te = rel(est[i - 1], est[i])
            worst_r = max(worst_r or 0.0, angle_deg(mul(tr(Re), Rg)))
            step = math.sqrt(sum(x * x for x in tg))
            if step >= 0.01:
                err = math.sqrt(sum((tg[k] - te[k]) ** 2 for k in range(3)))
                worst_t = max(worst_t or 0.0, 100.0 * err / step)
    except OSError:
        pass
    print("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
        name, scen, seed, len(success) if success else "n/a", rc, fmt(t_err, ".3f"),
        fmt(r_err, ".5f"), fmt(failed, "d"), best if success else "n/a",
        fmt(worst_r, ".3f"), fmt(worst_t, ".1f")))
'
