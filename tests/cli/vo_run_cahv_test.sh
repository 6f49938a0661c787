#!/usr/bin/env bash
# vo_run --cahv (issue 15): a CAHV pair equivalent to the rectified pinhole of
# calib.txt (C = 0 and (b, 0, 0), A = (0, 0, 1), H = (fx, 0, cx), V = (0, fy, cy))
# gives the same trajectory as calib.txt within 1 mm on KITTI 06 frames 0-19;
# --help names the option; bad model files and --cahv without --kitti are
# refused with a one-line reason. Usage: vo_run_cahv_test.sh VO_RUN SOURCE_DIR
set -uo pipefail
VO_RUN=$1
SRC=$2
SEQ=${VO_DATA_DIR:-$SRC/../shared/data}/kitti-06-000-050
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# (Into a file first: grep -q closes the pipe at its match, and with pipefail the
# program's SIGPIPE on the rest of a help text over 4 KiB would fail the check.)
"$VO_RUN" --help >"$TMP/help.txt"
grep -q -- "--cahv LEFT RIGHT" "$TMP/help.txt" || fail "--help does not list --cahv"
"$VO_RUN" --config "$SRC/configs/best.yaml" --cahv a b --out "$TMP/x" 2>"$TMP/err"
[ $? -eq 2 ] && grep -q -- "--cahv needs --kitti" "$TMP/err" || fail "--cahv without --kitti: $(cat "$TMP/err")"
if [ ! -d "$SEQ" ]; then
  echo "SKIP: $SEQ not found (set VO_DATA_DIR)"
  exit 77
fi

# The two models from calib.txt (P0, P1) and the image size from the PNG header.
read -r W H < <(od -An -tu1 -j16 -N8 "$SEQ/image_0/000000.png" |
  awk '{ print $1*16777216 + $2*65536 + $3*256 + $4, $5*16777216 + $6*65536 + $7*256 + $8 }')
awk -v W="$W" -v H="$H" -v out="$TMP" '
  $1 == "P0:" { fx = $2; cx = $4; fy = $7; cy = $8 }
  $1 == "P1:" { b = -$5 / $2 }
  END {
    for (k = 0; k < 2; ++k) {
      f = out "/" (k == 0 ? "left" : "right") ".cahv"
      printf "# KITTI 06 camera %d as CAHV\nDimensions = %d %d\n", k, W, H > f
      printf "C = %.17g 0 0\nA = 0 0 1\n", k == 0 ? 0 : b > f
      printf "H = %.17g 0 %.17g\nV = 0 %.17g %.17g\n", fx, cx, fy, cy > f
    }
  }' "$SEQ/calib.txt"

for run in calib cahv; do
  extra=()
  [ "$run" = cahv ] && extra=(--cahv "$TMP/left.cahv" "$TMP/right.cahv")
  "$VO_RUN" --config "$SRC/configs/best.yaml" --kitti "$SEQ" --first 0 --last 19 --quiet \
    --out "$TMP/$run" "${extra[@]}" >"$TMP/$run.out" 2>"$TMP/$run.err" ||
    fail "$run run failed: $(cat "$TMP/$run.err")"
done
# Largest difference of the camera positions (columns 4, 8, 12), metres.
diff_m=$(paste "$TMP/calib/trajectory_kitti.txt" "$TMP/cahv/trajectory_kitti.txt" | awk '
  NF != 24 { bad = 1 }
  { for (c = 4; c <= 12; c += 4) { d = $c - $(c + 12); if (d < 0) d = -d; if (d > m) m = d } ; n++ }
  END { if (bad || n != 20) print "bad"; else printf "%.9f\n", m }')
echo "CAHV vs calib.txt, 20 frames: largest position difference $diff_m m"
[ "$diff_m" != bad ] || fail "trajectories do not have 20 lines of 12 numbers"
awk -v d="$diff_m" 'BEGIN { exit !(d <= 0.001) }' || fail "CAHV trajectory differs by $diff_m m (> 1 mm)"

# A malformed model: refused, with the file and the line.
printf 'C = 0 0 0\nA = 0 0\n' >"$TMP/bad.cahv"
"$VO_RUN" --config "$SRC/configs/best.yaml" --kitti "$SEQ" --cahv "$TMP/bad.cahv" "$TMP/right.cahv" \
  --out "$TMP/bad" 2>"$TMP/err"
[ $? -eq 2 ] && grep -q "bad.cahv:2: A has 2 numbers" "$TMP/err" || fail "bad model file: $(cat "$TMP/err")"

[ $fails -eq 0 ] && echo "vo_run --cahv: all checks passed"
exit $((fails > 0))
