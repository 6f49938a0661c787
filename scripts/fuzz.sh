#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ (clang, ASan + UBSan) in build-fuzz/ and
# runs each for a bounded time.
#
#   scripts/fuzz.sh [seconds-per-target] [target ...]
#
# Default: 60 s each for fuzz_config fuzz_kitti_calib fuzz_kitti_poses fuzz_cahv_file
# fuzz_euroc, one after another (one core). The seed corpus fuzz/corpus/<target>
# is read-only input; new inputs go to build-fuzz/corpus/<target>; crashes to
# build-fuzz/artifacts/<target>/ (exit status 1 on a finding). Environment:
# FUZZ_JOBS=2 runs two targets at a time. The build step takes /tmp/vo-build.lock
# so it is serialised with other builds in the same tree.
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-60}
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(fuzz_config fuzz_kitti_calib fuzz_kitti_poses fuzz_euroc fuzz_cahv_file)
jobs=${FUZZ_JOBS:-1}

if [ ! -f build-fuzz/CMakeCache.txt ]; then
  CC=clang CXX=clang++ cmake -S fuzz -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
fi
flock /tmp/vo-build.lock cmake --build build-fuzz -j2 --target "${targets[@]}"

run_one() {
  local t=$1
  mkdir -p "build-fuzz/corpus/$t" "build-fuzz/artifacts/$t"
  local log="build-fuzz/$t.log"
  echo "== $t for ${secs}s (log: $log)"
  # -rss_limit_mb: OpenCV's parser may allocate; a real leak still shows.
  if ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
      "build-fuzz/$t" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 \
      -max_len=4096 -print_final_stats=1 \
      -artifact_prefix="build-fuzz/artifacts/$t/" \
      "build-fuzz/corpus/$t" "fuzz/corpus/$t" >"$log" 2>&1; then
    grep -E "stat::number_of_executed_units|Done [0-9]+ runs" "$log" | tail -2 | sed "s/^/   $t: /"
  else
    echo "   $t: FINDING, see $log and build-fuzz/artifacts/$t/"
    tail -40 "$log"
    return 1
  fi
}

status=0
if [ "$jobs" -ge 2 ]; then
  pids=()
  for t in "${targets[@]}"; do
    run_one "$t" & pids+=($!)
    if [ ${#pids[@]} -ge "$jobs" ]; then wait "${pids[0]}" || status=1; pids=("${pids[@]:1}"); fi
  done
  for p in "${pids[@]}"; do wait "$p" || status=1; done
else
  for t in "${targets[@]}"; do run_one "$t" || status=1; done
fi
exit $status
