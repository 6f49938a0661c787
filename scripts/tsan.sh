#!/usr/bin/env bash
# ThreadSanitizer build and run of the tests that exercise `pipeline:
# threads:` (issue 17): the task runner, the detectors' DetectStereo on a
# 3-thread runner, and every preset at threads 1, 2, 3 (which runs the chunked
# fast_grid, brief_stereo, brief_temporal, Förstner, predicted_correlation and
# pyramid_correlation). Measured: clean (session 13, ~15 min with the build).
#
#   scripts/tsan.sh
#
# Configures build-tsan/ with -DVO_TSAN=ON at -O1 -g1 (examples, benchmarks
# and the Python module off), builds the library and those tests under
# /tmp/vo-build.lock, and runs them; any race report fails the run
# (halt_on_error).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-tsan -DVO_TSAN=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DVO_BUILD_EXAMPLES=OFF -DVO_BUILD_BENCHMARKS=OFF -DVO_BUILD_PYTHON=OFF >/dev/null
# The brief_stereo and brief_temporal unit tests (their chunked-equals-serial
# cases) link the detector's objects into the executable; until session 14
# those carried target_clones ifuncs, whose resolvers run before the TSan
# runtime starts and crashed both executables with SIGSEGV at start-up
# (google/sanitizers#342); the CPU dispatch is now a function pointer.
existing="vo_core_parallel_test vo_robustness_determinism_test vo_contract_builtin_conformance_test"
existing="$existing vo_stereo_matcher_brief_stereo_test vo_tracker_brief_temporal_test"
# shellcheck disable=SC2086
flock /tmp/vo-build.lock cmake --build build-tsan -j2 --target vo $existing
export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1}
status=0
cd build-tsan
for t in $existing; do
  exe=$(find tests -type f -executable -name "$t" | head -1)
  echo "== $t"
  (cd "$(dirname "$exe")" && "./$t" --gtest_brief=1 \
     --gtest_filter='TaskRunner.*:Determinism.Pipeline*:*DetectStereo*:*Chunked*:*Conformance*') || status=1
done
[ $status -eq 0 ] && echo "tsan: all passed"
exit $status
