#!/usr/bin/env bash
# The whole test suite, as CI runs it: system packages (OpenVDB and its readers, Python's plyfile, Blender 4.5 as
# bpy, ffmpeg; Slurm and munge for the farm test), formatting, lints, the import check, then every test in the release profile (the physics tests are
# slow without optimisation).
set -euo pipefail
cd "$(dirname "$0")/.."
bash pipeline/setup.sh
# The farm test submits jobs to a real single-node Slurm on localhost.
if [ "$(id -u)" = "0" ]; then bash pipeline/slurm/local-cluster.sh; else sudo bash pipeline/slurm/local-cluster.sh; fi
cargo fmt --all -- --check
cargo clippy --release --all-targets -- -D warnings
# No import cycles and no upward imports between the crate's modules (docs/architecture.md, "Layers").
python3 pipeline/check_imports.py --self-test
python3 pipeline/check_imports.py
cargo test --release
