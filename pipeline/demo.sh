#!/usr/bin/env bash
# The demo: installs what is needed, builds hysph, runs the lighthouse ocean shot (the paper's Figure 7
# lighthouse on a rock, hit by JONSWAP waves that relaxation bands take from an [ocean] far field, with
# whitewater; assets/scenes/lighthouse_waves.toml) into out/ for its first END seconds (default 2: the bands
# ramp the waves in from 0.5 s over 1 s), stage by stage: simulation, whitewater, far-field ocean meshes and
# preview pictures of every frame, the surface mesh of the last frame; builds a Blender scene of that frame
# and renders it with Cycles (960 × 540, 16 samples). Extra arguments go to every stage (e.g. --threads 2);
# END=5 runs the whole 5 s shot.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$SECONDS
bash pipeline/setup.sh
cargo build --release
built=$SECONDS
scene=assets/scenes/lighthouse_waves.toml
cache=out/lighthouse_waves
args=(--out out --set "simulation.end_time=${END:-2}" "$@")
stage() {
  local t=$SECONDS
  ./target/release/hysph "$1" "$scene" "${args[@]}" "${@:2}"
  echo "demo: $1 took $((SECONDS - t)) s"
}
for s in sim whitewater ocean preview; do
  stage "$s"
done
last=$(ls "$cache"/sim/frame_*.ply | wc -l)
stage surface --frames "$last"
t=$SECONDS
blender -b --factory-startup --python pipeline/blender/import.py -- --cache "$cache" \
  --blend "$cache/blend/scene.blend" --frames "$last-$last" --samples 16 --resolution 960 540 >/dev/null
blender -b "$cache/blend/scene.blend" --python pipeline/blender/render.py -- \
  --out "$cache/render" --frames "$last-$last" >/dev/null
echo "demo: Blender scene and render took $((SECONDS - t)) s"
n=$(printf %04d "$last")
cat <<DONE

demo done in $((SECONDS - built)) s after $((built - start)) s of setup and build:
  particle frames  $cache/sim/frame_*.ply  (per-step figures: $cache/sim/stats.csv)
  whitewater       $cache/whitewater/whitewater_*.ply  (per-frame counts: $cache/whitewater/counts.csv)
  surface mesh     $cache/surface/surface_$n.ply  (all frames: hysph surface $scene --out out --set simulation.end_time=${END:-2})
  far-field ocean  $cache/ocean/ocean_*.ply
  pictures         $cache/preview/frame_*.png, contact_sheet.png, density_error.png, iterations.png,
                   whitewater_counts.png
  Blender scene    $cache/blend/scene.blend
  Cycles render    $cache/render/render_$n.png
DONE
