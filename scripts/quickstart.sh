#!/usr/bin/env bash
# Set up a fresh Debian 12 machine, build packlab and run the main job: the void expansion
# method on scenes/quick.toml. Its packing, history and numbers land in out/quick/.
# This is the README's first command.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)"
# --force: running this script again replaces the previous out/quick (packlab refuses a folder
# holding another run otherwise).
./build/headless/packlab run scenes/quick.toml -o out/quick --force
echo "results in out/quick: index.html (the report), packing.packing (.data, .xyz), history.csv, run.json, results.json"
