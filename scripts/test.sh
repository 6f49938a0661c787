#!/usr/bin/env bash
# README command 2: build everything and run every test, then build the consumer
# project in tests/consumer against the installed tree.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install_deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2
(cd build && ctest --output-on-failure -j2 --timeout 900)
# Install into a private prefix and build an outside project with find_package(vo).
rm -rf build/install build/consumer
cmake --install build --prefix build/install >/dev/null
cmake -S tests/consumer -B build/consumer -DCMAKE_PREFIX_PATH="$PWD/build/install" -DCMAKE_BUILD_TYPE=Release
cmake --build build/consumer -j2
LD_LIBRARY_PATH="$PWD/build/install/lib:${LD_LIBRARY_PATH:-}" ./build/consumer/vo_consumer tests/consumer/consumer.yaml
# The installed programs run from their prefix alone (RUNPATH $ORIGIN/../lib).
env -u LD_LIBRARY_PATH ./build/install/bin/vo_run --help >/dev/null
# The installed Python module loads libvo from its prefix too (from another folder).
SITE="$PWD/build/install/lib/python3/dist-packages"
PY=$(sed -n 's/^Python3_EXECUTABLE:FILEPATH=//p' build/CMakeCache.txt)
if [ -d "$SITE/vo" ]; then
  (cd / && env -u LD_LIBRARY_PATH PYTHONPATH="$SITE" "$PY" -c \
    "import sys, vo; assert vo.__file__.startswith(sys.argv[1]), vo.__file__; vo.stages()" "$SITE")
fi
echo "all tests passed"
