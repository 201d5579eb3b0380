#!/usr/bin/env bash
# Sets up, builds and runs the main job, then prints its headline metrics.
# Today the main job is the model validation of thesis 6.1.1: recorded valve commands replayed
# open loop through the Table 6.1 plant with the 6.1.1 valve delays and production sensor noise.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup-debian.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
out=${1:-out/main}
build/release/bin/epclutch simulate scenarios/thesis-ch6-model-validation.toml --out "$out" --force
echo "--- $out/metrics.json"
cat "$out/metrics.json"
