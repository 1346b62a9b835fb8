#!/usr/bin/env bash
# The demo: installs what is needed, builds hysph, runs the lighthouse ocean shot (the paper's Figure 7
# lighthouse on a rock, hit by JONSWAP waves that relaxation bands take from an [ocean] far field, with
# whitewater; assets/scenes/lighthouse_waves.toml) into out/ for its first END seconds (default 2: the bands
# ramp the waves in from 0.5 s over 1 s), stage by stage: simulation, whitewater, far-field displacement maps and
# preview pictures of every frame, the surface meshes of the frames to render; builds a Blender scene of the
# sequence (Blender 4.5 as bpy) and renders it with Cycles: every other frame (half the scene's fps), 640 × 360,
# 8 samples, denoised, assembled into out/lighthouse_waves/render/shot.mp4 with a strip of 6 of its frames
# (strip.png). HIRES=1 renders every frame at 1280 × 720 with 64 samples; END=5 HIRES=1 is the full shot.
# Extra arguments go to every hysph stage (e.g. --threads 2).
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
if [ "${HIRES:-0}" = 1 ]; then
  step=1 width=1280 height=720 samples=64
else
  step=2 width=640 height=360 samples=8
fi
t=$SECONDS
for f in $(seq 1 "$step" "$last"); do  # only the frames that are rendered
  ./target/release/hysph surface "$scene" "${args[@]}" --frames "$f" >/dev/null
done
echo "demo: surface ($(seq 1 "$step" "$last" | wc -l) frames) took $((SECONDS - t)) s"
py=target/blender-venv/bin/python
t=$SECONDS
$py pipeline/blender/import.py -- --cache "$cache" --blend "$cache/blend/scene.blend" \
  --frames "1-$last" --step "$step" --samples "$samples" --resolution "$width" "$height" >/dev/null
rm -f "$cache"/render/render_*.png
$py pipeline/blender/render.py -- --blend "$cache/blend/scene.blend" --out "$cache/render" \
  --mp4 "$cache/render/shot.mp4" | grep -E "^render.py: [0-9]+ frames"
# A strip of 6 of the rendered frames, evenly spaced, each 320 wide.
pngs=("$cache"/render/render_*.png)
strip=()
for k in 0 1 2 3 4 5; do strip+=(-i "${pngs[$(( k * (${#pngs[@]} - 1) / 5 ))]}"); done
ffmpeg -y -loglevel error "${strip[@]}" -filter_complex \
  "[0]scale=320:-2[a];[1]scale=320:-2[b];[2]scale=320:-2[c];[3]scale=320:-2[d];[4]scale=320:-2[e];[5]scale=320:-2[f];[a][b][c][d][e][f]hstack=inputs=6" \
  "$cache/render/strip.png"
echo "demo: Blender scene and render took $((SECONDS - t)) s"
cat <<DONE

demo done in $((SECONDS - built)) s after $((built - start)) s of setup and build:
  particle frames  $cache/sim/frame_*.ply  (per-step figures: $cache/sim/stats.csv)
  whitewater       $cache/whitewater/whitewater_*.ply  (per-frame counts: $cache/whitewater/counts.csv)
  surface meshes   $cache/surface/surface_*.ply  (every ${step}th frame; all: hysph surface $scene --out out --set simulation.end_time=${END:-2})
  far-field ocean  $cache/ocean/ocean_c*_*.exr (displacement maps per cascade), cascades.json
  pictures         $cache/preview/frame_*.png, contact_sheet.png, density_error.png, iterations.png,
                   whitewater_counts.png
  Blender scene    $cache/blend/scene.blend
  Cycles render    $cache/render/render_*.png, the shot $cache/render/shot.mp4, strip.png
DONE
