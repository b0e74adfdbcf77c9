#!/usr/bin/env bash
# Runs every test of the project: lints; the Rust tests (model core and the
# digital controller, model description, build-fmu, the libraries through
# their C ABI: lifecycle, state machine, FMU state, threads, fuzzing, cycles);
# a bounded fuzzing slice and the leak cycles under valgrind; then builds the
# FMUs and the system and runs the Python tests (fmpy, libcosim, Ecos, and
# fmi-sim on the FMI 3.0 FMU) in the project's virtual environment (created
# here when missing).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo fmt --all -- --check
cargo clippy --all-targets -- -D warnings
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --workspace --quiet
cargo test --workspace
bash tests/valgrind.sh
cargo run --release -p build-fmu
python="$(bash scripts/python-env.sh)"
# Ecos (ecospy), the third master of BeamSystem.ssp, needs Debian's libtbb12.
bash scripts/debian-package.sh libtbb12 libtbb.so.12
# fmi-sim (rust-fmi's importer) runs the FMI 3.0 FlexibleBeam.
FMI_SIM="$(bash scripts/fmi-sim.sh)"
export FMI_SIM
"$python" -m pytest -q tests/python
