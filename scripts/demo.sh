#!/usr/bin/env bash
# The main job on a mesh the repository ships: read it, check that it can be mapped to the
# sphere, and write the JSON report. Installs what it needs and builds cald first.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release --target cald_app -j "$(nproc)" >/dev/null

cald=build/release/apps/cald/cald
mesh=data/hippocampus_spharmpdm_1002v.off
mkdir -p out/demo

echo "\$ cald check $mesh --report out/demo/hippocampus.check.json"
"$cald" check "$mesh" --report out/demo/hippocampus.check.json
echo
echo "wrote out/demo/hippocampus.check.json"
