#!/usr/bin/env bash
# The main job: builds FlexibleBeam.fmu, then runs the thesis step-response
# experiment through fmpy and writes target/thesis/step_response.{csv,png}.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo run --release -p build-fmu
python="$(bash scripts/python-env.sh)"
"$python" examples/thesis_step_response.py target/fmu/FlexibleBeam.fmu target/thesis
