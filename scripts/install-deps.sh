#!/usr/bin/env bash
# Install every Debian 12 package the project needs to build and test (core, plugins, headless
# rendering, GUI, benchmarks). Used by .ci/run and scripts/quickstart.sh.
set -euo pipefail
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends \
  cmake g++ make git ca-certificates \
  libeigen3-dev libtomlplusplus-dev libcli11-dev libfmt-dev \
  libgtest-dev libbenchmark-dev libgsl-dev libcgal-dev nlohmann-json3-dev libxxhash-dev zlib1g-dev \
  libvtk9-dev libosmesa6-dev \
  libvtk9-qt-dev qtbase5-dev xvfb xauth \
  lammps openmpi-bin time python3
