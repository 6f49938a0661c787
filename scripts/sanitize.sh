#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer build and test run.
#
#   scripts/sanitize.sh [target-regex]
#
# Configures build-asan/ with -DVO_SANITIZE=ON at -O1 -g1 (the optimisation
# level the ASan documentation suggests, line tables for the reports; -O2 -g
# took 2.2x the compile time: 248 s vs 114 s of CPU for ml.cpp alone) and
# examples, benchmarks and the Python module off (an instrumented extension
# cannot load into an uninstrumented python), builds the library and every
# test (each build step under /tmp/vo-build.lock, one test folder at a time so
# other builds in the tree can interleave), then runs ctest. With an argument, only
# the test executables whose target name (vo_<folder>_<name>_test) matches the
# regex are built and run, two at a time (CI runs a representative subset this
# way). Any sanitizer report fails the test that produced it (halt_on_error,
# -fno-sanitize-recover=undefined).
set -euo pipefail
cd "$(dirname "$0")/.."
regex=${1:-}
cmake -S . -B build-asan -DVO_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DVO_BUILD_EXAMPLES=OFF -DVO_BUILD_BENCHMARKS=OFF -DVO_BUILD_PYTHON=OFF >/dev/null
flock /tmp/vo-build.lock cmake --build build-asan --target vo -j2
# One folder of tests per lock hold.
for dir in tests/*/; do
  d=$(basename "$dir")
  targets=$(cd "$dir" && ls *_test.cpp 2>/dev/null | sed "s/\.cpp$//; s/^/vo_${d}_/" || true)
  [ -z "$targets" ] && continue
  if [ -n "$regex" ]; then
    targets=$(echo "$targets" | grep -E "$regex" || true)
    [ -z "$targets" ] && continue
  fi
  # Folders with extra targets (plugins) are built whole.
  extra=""
  [ "$d" = pipeline ] && extra="vo_wrong_version_plugin vo_not_a_plugin"
  # shellcheck disable=SC2086
  targets=$(echo $targets)
  # shellcheck disable=SC2086
  flock /tmp/vo-build.lock cmake --build build-asan -j2 --target $targets $extra
done
export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1:abort_on_error=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
cd build-asan
if [ -n "$regex" ]; then
  # The matching executables, two at a time (the machine's cores); each one's
  # output is kept and printed in name order, so a report stays readable.
  logs=$(mktemp -d)
  find tests -type f -executable -name 'vo_*_test' | sort | while read -r exe; do
    if basename "$exe" | grep -Eq "$regex"; then echo "$exe"; fi
  done > "$logs/list"
  # shellcheck disable=SC2016
  xargs -P 2 -I{} sh -c 'exe=$1; log=$2/$(basename "$exe").log
    (cd "$(dirname "$exe")" && "./$(basename "$exe")" --gtest_brief=1) > "$log" 2>&1 \
      || echo "$(basename "$exe")" >> "$2/failed"' _ {} "$logs" < "$logs/list"
  while read -r exe; do
    echo "== $(basename "$exe")"
    cat "$logs/$(basename "$exe").log"
  done < "$logs/list"
  status=0
  if [ -s "$logs/failed" ]; then
    echo "sanitize.sh: failed: $(sort "$logs/failed" | tr '\n' ' ')"
    status=1
  fi
  rm -rf "$logs"
  exit $status
else
  ctest --output-on-failure -j2 --timeout 1800
fi
