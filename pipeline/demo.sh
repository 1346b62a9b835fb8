#!/usr/bin/env bash
# The demo: installs what is needed, builds hysph, runs the 12K dam break through every stage into out/
# (simulation, surface meshes, VDB volumes, preview pictures), builds a Blender scene from the cache and renders
# one frame of it with Cycles. Extra arguments go to `hysph run` (e.g. --set simulation.end_time=1).
set -euo pipefail
cd "$(dirname "$0")/.."
bash pipeline/setup.sh
cargo build --release
scene=assets/scenes/dam_break_12k.toml
cache=out/dam_break_12k
./target/release/hysph run "$scene" --out out "$@"
blender -b --factory-startup --python pipeline/blender/import.py -- \
  --cache "$cache" --blend "$cache/blend/scene.blend" --samples 16 --resolution 640 360 >/dev/null
last=$(ls "$cache"/surface/surface_*.ply | wc -l)
frame=$(( last > 40 ? 40 : last ))
blender -b "$cache/blend/scene.blend" --python pipeline/blender/render.py -- \
  --out "$cache/render" --frames "$frame-$frame" >/dev/null
cat <<DONE

demo done:
  particle frames  $cache/sim/frame_*.ply  (per-step figures: $cache/sim/stats.csv)
  surface meshes   $cache/surface/surface_*.ply
  VDB volumes      $cache/vdb/fluid_*.vdb
  pictures         $cache/preview/frame_*.png, contact_sheet.png, density_error.png, iterations.png
  Blender scene    $cache/blend/scene.blend
  Cycles render    $cache/render/render_$(printf %04d "$frame").png
DONE
