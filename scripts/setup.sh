#!/usr/bin/env bash
# README command 1: install the dependencies, build (Release), make `import vo`
# work for Debian's python3 from any folder, and run the main job on the
# built-in default (the synthetic drive, no data needed).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install_deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2
./scripts/python_path.sh
./scripts/demo.sh
