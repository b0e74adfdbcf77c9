#!/usr/bin/env bash
# The main job: builds the FMUs (FMI 2.0 in target/fmu/, FMI 3.0 in
# target/fmu/fmi3/) and the system (target/fmu/BeamSystem.ssp), then
# - runs the thesis's experiments through fmpy, each figure a file named after
#   it under target/thesis/: the stiffness study (figure3.png, figure4.png,
#   stiffness.csv), the step response (figure8.png, figure9.png,
#   figure11.png, step_response.csv), and the open- and closed-loop poles from
#   the FMU's Jacobian as a Model Exchange FMU (figure10.png, poles.csv);
# - runs the rotation effects through FlexibleBeam with and without
#   stiffening: Kane, Ryan and Banerjee's spin-up and a fast slew of the
#   thesis beam (target/rotation/{spin_up,slew}.{csv,png});
# - runs BeamSystem.ssp: its 0.5 rad slew in libcosim and with the ZVD shaper
#   in fmpy, side by side, and the thesis step co-simulated against the
#   monolithic closed loop (target/system/slew.{csv,png}, thesis_step.png);
# - runs the default design studies on a local Dask cluster: FlexibleBeam's
#   (125 closed-loop runs over zeta_c, omega_r and tip_mass:
#   target/sweep/{results.csv,sweep.png}) and the system's (30 slews over
#   slew_time, shaper and hub_inertia: target/sweep-system/).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo run --release -p build-fmu
python="$(bash scripts/python-env.sh)"
"$python" examples/thesis_stiffness.py target/fmu/FlexibleBeam.fmu target/thesis
"$python" examples/thesis_step_response.py target/fmu/FlexibleBeam.fmu target/thesis
"$python" examples/thesis_poles.py target/fmu/FlexibleBeam.fmu target/thesis
"$python" examples/rotation_effects.py target/fmu/FlexibleBeam.fmu target/rotation
"$python" examples/system_slew.py target/fmu/BeamSystem.ssp target/fmu/FlexibleBeam.fmu target/system
"$python" examples/sweep.py --out target/sweep
"$python" examples/sweep.py --system --out target/sweep-system
