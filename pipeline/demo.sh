#!/usr/bin/env bash
# The demo: installs what is needed, builds hysph and runs the 12K dam break through every stage into out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash pipeline/setup.sh
cargo build --release
./target/release/hysph run assets/scenes/dam_break_12k.toml --out out "$@"
echo "particle frames: out/dam_break_12k/sim/frame_*.ply, per-step figures: out/dam_break_12k/sim/stats.csv"
