#!/usr/bin/env bash
# The whole test suite, as CI runs it: system packages, formatting, lints, then every test in the release
# profile (the physics tests are slow without optimisation).
set -euo pipefail
cd "$(dirname "$0")/.."
bash pipeline/setup.sh
cargo fmt --all -- --check
cargo clippy --release --all-targets -- -D warnings
cargo test --release
