#!/usr/bin/env bash
# Runs every test of the project: lints; the Rust tests (model core, model
# description, the library through its C ABI: lifecycle, state machine, FMU
# state, threads, fuzzing, cycles); a bounded fuzzing slice and the leak cycles
# under valgrind; then builds the FMU and runs the fmpy tests in the project's
# virtual environment (created here when missing).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo fmt --all -- --check
cargo clippy --all-targets -- -D warnings
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --workspace --quiet
cargo test --workspace
bash tests/valgrind.sh
cargo run --release -p build-fmu
python="$(bash scripts/python-env.sh)"
"$python" -m pytest -q tests/python
