#!/usr/bin/env bash
# The main job on a mesh the repository ships: read it, check that it can be mapped to the
# sphere, map it (one-to-one, near area-preserving), describe it by a degree-15 SPHARM model,
# reconstruct that model and measure how far it is from the original, remesh it on a level-4 icosphere and write its
# geometry image. Installs what it needs and builds cald first.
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
echo
echo "\$ cald spharm $mesh out/demo/hippocampus.sphere.off -o out/demo/hippocampus.spharm.json --degree 15"
"$cald" spharm "$mesh" out/demo/hippocampus.sphere.off -o out/demo/hippocampus.spharm.json \
    --degree 15 --map-report out/demo/hippocampus.map.json --csv out/demo/hippocampus.spharm.csv
echo
echo "\$ cald reconstruct out/demo/hippocampus.spharm.json -o out/demo/hippocampus.degree15.off --level 4"
"$cald" reconstruct out/demo/hippocampus.spharm.json -o out/demo/hippocampus.degree15.off --level 4
echo
# The distance to the original: the degree-15 model against a degree-30 one of the same mesh
# (the detail that degrees 16-30 add), in units of the normalised (unit-area) surface.
"$cald" spharm --quiet "$mesh" out/demo/hippocampus.sphere.off -o out/demo/hippocampus.degree30.json \
    --degree 30
echo "\$ cald distance out/demo/hippocampus.spharm.json out/demo/hippocampus.degree30.json --degree 30"
"$cald" distance out/demo/hippocampus.spharm.json out/demo/hippocampus.degree30.json --degree 30
echo
echo "\$ cald remesh $mesh out/demo/hippocampus.sphere.off -o out/demo/hippocampus.remeshed.off --level 4"
"$cald" remesh "$mesh" out/demo/hippocampus.sphere.off -o out/demo/hippocampus.remeshed.off --level 4
echo
echo "\$ cald geometry-image $mesh out/demo/hippocampus.sphere.off --size 257 -o out/demo/hippocampus.gim.png"
"$cald" geometry-image "$mesh" out/demo/hippocampus.sphere.off --size 257 -o out/demo/hippocampus.gim.png
