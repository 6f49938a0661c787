#!/usr/bin/env bash
# The vo_run command-line contract (issue 7): help, exit codes with a one-line
# reason, the output files and their layout, byte-identical reruns, KITTI
# frame ranges. Usage: vo_run_cli_test.sh VO_RUN SOURCE_DIR
set -uo pipefail
VO_RUN=$1
SRC=$2
DATA=${VO_DATA_DIR:-$SRC/../shared/data}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
expect_rc() {  # expect_rc CODE DESCRIPTION -- ARGS...
  local want=$1 what=$2
  shift 3
  "$VO_RUN" "$@" >"$TMP/out" 2>"$TMP/err"
  local rc=$?
  [ "$rc" -eq "$want" ] || fail "$what: exit $rc, want $want ($(head -c 300 "$TMP/err"))"
}
lines() { wc -l <"$1" | tr -d ' '; }

expect_rc 0 "--help" -- --help
grep -q "^usage: vo_run" "$TMP/out" || fail "--help does not print the usage"
expect_rc 2 "no --config" -- --simulate drive --out "$TMP/x"
grep -q -- "--config" "$TMP/err" || fail "missing --config not named: $(cat "$TMP/err")"
expect_rc 2 "unknown argument" -- --config "$SRC/configs/best.yaml" --bogus --out "$TMP/x"
grep -q "unknown argument '--bogus'" "$TMP/err" || fail "unknown argument not named: $(cat "$TMP/err")"
expect_rc 2 "bad value" -- --config "$SRC/configs/best.yaml" --simulate drive --frames abc --out "$TMP/x"
grep -q "bad value 'abc' for --frames" "$TMP/err" || fail "bad value not named: $(cat "$TMP/err")"
expect_rc 2 "missing config file" -- --config "$TMP/none.yaml" --simulate drive --out "$TMP/x"
grep -q "none.yaml" "$TMP/err" || fail "missing config file not named: $(cat "$TMP/err")"
[ "$(lines "$TMP/err")" -le 2 ] || fail "bad-input message is not one line: $(cat "$TMP/err")"
# Issue 15: the platform prior's options.
expect_rc 2 "missing prior file" -- --config "$SRC/configs/jpl.yaml" --simulate rover_slip --frames 4 \
  --prior "$TMP/no_prior.txt" --out "$TMP/x"
grep -q "no_prior.txt" "$TMP/err" || fail "missing prior file not named: $(cat "$TMP/err")"
expect_rc 2 "bad prior sigma" -- --config "$SRC/configs/jpl.yaml" --simulate rover_slip --prior scenario \
  --prior-sigma-r 0 --out "$TMP/x"
grep -q "bad value '0' for --prior-sigma-r" "$TMP/err" || fail "bad prior sigma not named: $(cat "$TMP/err")"
expect_rc 2 "scenario prior without one" -- --config "$SRC/configs/jpl.yaml" --simulate drive --frames 4 \
  --prior scenario --out "$TMP/x"
grep -q "has no platform prior" "$TMP/err" || fail "scenario without prior not named: $(cat "$TMP/err")"

# Synthetic drive, 12 frames: every output file, in its layout.
for run in a b; do
  expect_rc 0 "simulate run $run" -- --config "$SRC/configs/best.yaml" --simulate drive \
    --frames 12 --noise 1 --out "$TMP/$run" --quiet
done
D=$TMP/a
for f in trajectory_kitti.txt trajectory_tum.txt stats.csv config.yaml eval.json ground_truth_kitti.txt; do
  [ -s "$D/$f" ] || fail "simulate: $f missing or empty"
done
[ "$(lines "$D/trajectory_kitti.txt")" -eq 12 ] || fail "trajectory_kitti.txt: $(lines "$D/trajectory_kitti.txt") lines, want 12"
awk 'NF != 12 { bad = 1 } END { exit bad }' "$D/trajectory_kitti.txt" || fail "trajectory_kitti.txt: a line without 12 numbers"
awk 'NF != 8 { bad = 1 } END { exit bad }' "$D/trajectory_tum.txt" || fail "trajectory_tum.txt: a line without 8 fields"
[ "$(lines "$D/stats.csv")" -eq 13 ] || fail "stats.csv: $(lines "$D/stats.csv") lines, want header + 12"
head -1 "$D/trajectory_kitti.txt" | grep -q "^1 0 0 0 0 1 0 0 0 0 1 0$" || fail "frame 0 is not the identity: $(head -1 "$D/trajectory_kitti.txt")"
for k in t_err_pct r_err_deg_per_m motion_nees_mean motion_nees_median; do
  grep -q "\"$k\"" "$D/eval.json" || fail "eval.json has no $k"
done
cmp -s "$TMP/a/trajectory_kitti.txt" "$TMP/b/trajectory_kitti.txt" || fail "two identical runs differ"

# KITTI frame range: line i is frame i's pose.
K=$DATA/kitti-06-000-050
if [ -d "$K" ]; then
  expect_rc 0 "kitti range" -- --config "$SRC/configs/best.yaml" --kitti "$K" --first 0 --last 5 \
    --out "$TMP/k" --quiet
  [ "$(lines "$TMP/k/trajectory_kitti.txt")" -eq 6 ] || fail "kitti --first 0 --last 5: $(lines "$TMP/k/trajectory_kitti.txt") lines, want 6"
  [ -s "$TMP/k/eval.json" ] || fail "kitti with poses.txt: no eval.json"
  expect_rc 2 "kitti folder missing" -- --config "$SRC/configs/best.yaml" --kitti "$TMP/nope" --out "$TMP/k2"
  grep -q "nope" "$TMP/err" || fail "missing KITTI folder not named: $(cat "$TMP/err")"
else
  echo "note: $K missing; the KITTI part was not run"
fi

if [ "$fails" -ne 0 ]; then
  echo "$fails check(s) failed"
  exit 1
fi
echo "vo_run command line: all checks passed"
