#!/usr/bin/env bash
# The main job: builds the FMUs and the system (target/fmu/), then
# - runs the thesis step-response experiment through fmpy
#   (target/thesis/step_response.{csv,png}: the thesis's Figures 8, 9, 11);
# - reads the open- and closed-loop poles from the FMU's Jacobian, as a Model
#   Exchange FMU in fmpy (target/thesis/poles.{csv,png}: the thesis's Figure 10);
# - runs BeamSystem.ssp in libcosim: a 0.5 rad slew under the sampled
#   controller and the thesis step co-simulated against the monolithic closed
#   loop (target/system/slew.{csv,png}).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo run --release -p build-fmu
python="$(bash scripts/python-env.sh)"
"$python" examples/thesis_step_response.py target/fmu/FlexibleBeam.fmu target/thesis
"$python" examples/thesis_poles.py target/fmu/FlexibleBeam.fmu target/thesis
"$python" examples/system_slew.py target/fmu/BeamSystem.ssp target/fmu/FlexibleBeam.fmu target/system
