#!/usr/bin/env bash
# Runs every test of the project: lints, the Rust tests (model core, model
# description, the library through its C ABI), then builds the FMU and runs the
# fmpy tests in the project's virtual environment (created here when missing).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo fmt --all -- --check
cargo clippy --all-targets -- -D warnings
cargo test --workspace
cargo run --release -p build-fmu
python="$(bash scripts/python-env.sh)"
"$python" -m pytest -q tests/python
