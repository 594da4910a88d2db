#!/usr/bin/env bash
# The main job on a mesh the repository ships: read it, check that it can be mapped to the
# sphere, map it (CALD), and write the sphere mesh and the JSON reports. Installs what it needs
# and builds cald first.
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
echo "\$ cald map $mesh -o out/demo/hippocampus.sphere.off --report out/demo/hippocampus.map.json"
"$cald" map --quiet "$mesh" -o out/demo/hippocampus.sphere.off --report out/demo/hippocampus.map.json
