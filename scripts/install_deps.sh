#!/usr/bin/env bash
# Installs the Debian packages vo needs to build, test and benchmark, and the
# Python module's: pybind11 and the development files to build it, numpy,
# pytest and Dask distributed (vo.batch) for Debian's /usr/bin/python3.
set -euo pipefail
PKGS="cmake g++ make libopencv-dev libeigen3-dev libgtest-dev libgmock-dev libbenchmark-dev
      python3-dev pybind11-dev python3-numpy python3-pytest python3-distributed"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
missing=""
for p in $PKGS; do
  dpkg -s "$p" >/dev/null 2>&1 || missing="$missing $p"
done
if [ -n "$missing" ]; then
  echo "installing:$missing"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $missing
fi
