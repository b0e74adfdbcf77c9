"""The FMI 3.0 FlexibleBeam in fmi-sim (rust-fmi's importer, a third
implementation of the FMI 3.0 calling sequence besides fmpy and the tests'
own): Co-Simulation gives the FMI 2.0 FMU's numbers in fmpy bit for bit,
Model Exchange with fmi-sim's forward Euler converges to them at first
order. $FMI_SIM is the binary (tests/run.sh builds it with
scripts/fmi-sim.sh)."""

import csv
import os
import pathlib
import subprocess

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import ROOT
from reference import OUTPUTS

TAU = 0.1
STEP = 0.003
STOP = 0.999


@pytest.fixture(scope="session")
def fmi_sim():
    path = pathlib.Path(os.environ.get("FMI_SIM", ROOT / "target" / "fmi-sim" / "bin" / "fmi-sim"))
    assert path.exists(), f"{path} does not exist: run `bash scripts/fmi-sim.sh` (tests/run.sh does)"
    return str(path)


def run(fmi_sim, fmu, tmp_path, interface, interval, closed):
    out = tmp_path / f"{interface}-{interval}-{closed}.csv"
    args = [fmi_sim, "--model", fmu, "-o", str(out), interface, "-f", str(STOP),
            "--output-interval", str(interval), "-n", "0",
            "--init-values", f"tau_in={TAU}", "--init-values", f"control_enabled={'true' if closed else 'false'}"]
    done = subprocess.run(args, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    return {name: data[:, i] for i, name in enumerate(header)}


def exact(fmu_path, closed):
    return simulate_fmu(fmu_path, fmi_type="CoSimulation", stop_time=STOP, output_interval=STEP,
                        input=np.array([(0.0, TAU)], dtype=[("time", float), ("tau_in", float)]),
                        start_values={"control_enabled": closed})


@pytest.mark.parametrize("closed", [False, True], ids=["open", "closed"])
def test_co_simulation_gives_the_fmi2_numbers_in_fmpy(fmi_sim, fmu3_path, fmu_path, tmp_path, closed):
    got = run(fmi_sim, fmu3_path, tmp_path, "co-simulation", STEP, closed)
    ref = exact(fmu_path, closed)
    assert np.allclose(got["time"], ref["time"], rtol=0, atol=1e-12)
    for o in OUTPUTS:
        # The same exact step: fmi-sim's step sizes differ from fmpy's in
        # the last bits, which reuse the same cached transition, and its CSV
        # prints each value so that it reads back exactly.
        assert np.array_equal(got[o], ref[o]), o


@pytest.mark.parametrize("closed", [False, True], ids=["open", "closed"])
def test_model_exchange_with_forward_euler_converges_at_first_order(fmi_sim, fmu3_path, fmu_path, tmp_path, closed):
    ref = exact(fmu_path, closed)
    errors = []
    for h in (2e-4, 1e-4):
        got = run(fmi_sim, fmu3_path, tmp_path, "model-exchange", h, closed)
        # fmi-sim's Euler steps at the output interval, and repeats the row
        # after its first step now that the model has an event indicator
        # (the hub friction's): keep the 3 ms points, the last row at each.
        rows = [np.flatnonzero(np.abs(got["time"] - t) < 1e-9)[-1] for t in ref["time"]]
        points = {o: got[o][rows] for o in ["time"] + OUTPUTS}
        assert np.allclose(points["time"], ref["time"], rtol=0, atol=1e-9)
        errors.append(max(np.max(np.abs(points[o] - ref[o])) / np.max(np.abs(ref[o])) for o in OUTPUTS))
    # First order: halving h halves the error (ratios 2.02 open, 2.00 closed reached).
    assert 1.9 < errors[0] / errors[1] < 2.1, errors
    # The error of forward Euler at h = 1e-4 over 1 s, relative to each
    # output's peak: 1.6e-2 open loop (the rigid-body drift), 6.0e-3 closed
    # (the accelerometer's reading: its filter, at 126 rad/s, is the
    # fastest motion of the closed loop; 1.7e-3 for the other outputs).
    assert errors[1] < (2e-2 if not closed else 7e-3), errors
