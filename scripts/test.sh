#!/usr/bin/env bash
# Configure, build (both cores) and run every test. This is the README's test command.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
cd build
OMP_WAIT_POLICY=passive ctest --output-on-failure -j"$(nproc)" --timeout 600
