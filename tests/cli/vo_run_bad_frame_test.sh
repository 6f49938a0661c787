#!/usr/bin/env bash
# One unusable image in the middle of a sequence (issue 14): the frame is
# reported failed with its reason, the run goes on, the next good frame's
# motion spans the gap; --stop-on-bad-frame ends the run there (exit 3).
# Usage: vo_run_bad_frame_test.sh VO_RUN SOURCE_DIR
set -uo pipefail
VO_RUN=$1
SRC=$2
DATA=${VO_DATA_DIR:-$SRC/../shared/data}
K=$DATA/kitti-06-000-050
if [ ! -d "$K" ]; then
  echo "note: $K missing; skipped"
  exit 0
fi
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
lines() { wc -l <"$1" | tr -d ' '; }

# A copy of frames 0..19 (the images are links; the corrupted ones are files).
make_copy() {  # make_copy DIR
  mkdir -p "$1/image_0" "$1/image_1"
  for i in $(seq 0 19); do
    n=$(printf %06d "$i")
    ln -s "$K/image_0/$n.png" "$1/image_0/$n.png"
    ln -s "$K/image_1/$n.png" "$1/image_1/$n.png"
  done
  cp "$K/calib.txt" "$1/"
  head -20 "$K/poses.txt" >"$1/poses.txt"
  head -20 "$K/times.txt" >"$1/times.txt"
}
make_copy "$TMP/good"
make_copy "$TMP/empty"
rm "$TMP/empty/image_0/000010.png"
: >"$TMP/empty/image_0/000010.png"   # an empty file
make_copy "$TMP/deep"
rm "$TMP/deep/image_1/000007.png"
python3 - "$K/image_1/000007.png" "$TMP/deep/image_1/000007.png" <<'EOF' 2>/dev/null ||
import sys, zlib, struct
# A 16-bit gray PNG of the same size (no third-party module needed).
w, h = 1226, 370
raw = b"".join(b"\x00" + b"\x12\x34" * w for _ in range(h))
def chunk(t, d):
    return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 16, 0, 0, 0, 0)) \
    + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
open(sys.argv[2], "wb").write(png)
EOF
fail "could not write a 16-bit PNG"

run() {  # run NAME ARGS...: sets rc
  local name=$1
  shift
  "$VO_RUN" --config "$SRC/configs/best.yaml" --out "$TMP/out_$name" --quiet "$@" \
    >"$TMP/$name.out" 2>"$TMP/$name.err"
  rc=$?
}

run good --kitti "$TMP/good"
[ "$rc" -eq 0 ] || fail "good copy: exit $rc"

for bad in empty:10 deep:7; do
  name=${bad%%:*}
  frame=${bad##*:}
  run "$name" --kitti "$TMP/$name"
  O=$TMP/out_$name
  [ "$rc" -eq 0 ] || fail "$name: exit $rc, want 0 ($(head -c 300 "$TMP/$name.err"))"
  [ "$(lines "$O/trajectory_kitti.txt")" -eq 20 ] || fail "$name: $(lines "$O/trajectory_kitti.txt") trajectory lines, want 20"
  grep -q "warning: frame $frame: .*000*$frame.png" "$TMP/$name.err" ||
    fail "$name: no warning naming frame $frame and its file: $(cat "$TMP/$name.err")"
  grep -q "unusable 1" "$TMP/$name.out" || fail "$name: summary does not count the unusable frame: $(head -1 "$TMP/$name.out")"
  # stats.csv: the bad frame failed with the reason, every other frame succeeded.
  awk -F, -v f="$frame" 'NR > 1 {
      if ($1 == f) { if ($2 != "0" || index($0, "unusable frame: ") == 0) bad = 1 }
      else if ($2 != "1") bad = 1 }
    END { exit bad }' "$O/stats.csv" || fail "$name: stats.csv rows wrong: $(grep -n "^$frame," "$O/stats.csv")"
  # The bad frame repeats the previous pose.
  [ "$(sed -n "${frame}p" "$O/trajectory_kitti.txt")" = "$(sed -n "$((frame + 1))p" "$O/trajectory_kitti.txt")" ] ||
    fail "$name: the bad frame's pose is not the previous one"
  # The motion across the gap: the last pose no more than 1 cm farther from
  # poses.txt than the good run's. (Session 25: both end ~21 cm from
  # poses.txt after 24 m, the run with the gap 0.3 cm closer; the two runs'
  # end poses differ by 2.8 cm, 1.9 cm with the 3-D residual test.)
  end_error() {  # end_error TRAJECTORY: distance of its last position from poses.txt's
    paste -d' ' "$1" "$TMP/good/poses.txt" | tail -1 |
      awk '{ d = 0; for (k = 4; k <= 12; k += 4) d += ($k - $(k + 12))^2; print sqrt(d) }'
  }
  e_bad=$(end_error "$O/trajectory_kitti.txt")
  e_good=$(end_error "$TMP/out_good/trajectory_kitti.txt")
  awk -v b="$e_bad" -v g="$e_good" 'BEGIN { exit !(b < g + 0.01) }' ||
    fail "$name: the end pose is $e_bad m from poses.txt, the good run's $e_good m"
  [ -s "$O/eval.json" ] || fail "$name: no eval.json"
done

run stop --kitti "$TMP/empty" --stop-on-bad-frame
[ "$rc" -eq 3 ] || fail "--stop-on-bad-frame: exit $rc, want 3"
[ "$(lines "$TMP/out_stop/trajectory_kitti.txt")" -eq 10 ] ||
  fail "--stop-on-bad-frame: $(lines "$TMP/out_stop/trajectory_kitti.txt") lines, want the 10 before the bad frame"
grep -q "frame 10: .*000010.png" "$TMP/stop.err" || fail "--stop-on-bad-frame: reason not named: $(cat "$TMP/stop.err")"

if [ "$fails" -ne 0 ]; then
  echo "$fails check(s) failed"
  exit 1
fi
echo "vo_run bad frames: all checks passed"
