#!/usr/bin/env bash
# Set up a fresh Debian 12 machine, build packlab and run the main job on the default scene.
# Its packing and numbers land in out/relax/. This is the README's first command.
set -euo pipefail
cd "$(dirname "$0")/.."
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
if ! dpkg -s libtomlplusplus-dev libcli11-dev libfmt-dev libgtest-dev >/dev/null 2>&1; then
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends \
    cmake g++ make libeigen3-dev libtomlplusplus-dev libcli11-dev libfmt-dev libgtest-dev libbenchmark-dev
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target packlab
./build/headless/packlab run scenes/relax.toml -o out/relax
echo "results: out/relax (packing.packing, packing.data, packing.xyz, stages.csv, log.csv, run.log)"
