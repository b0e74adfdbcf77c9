"""The Modelica Reference-FMUs, written with the exporter (fmu/bouncing-ball,
dahlquist, feedthrough, resource, stair, van-der-pol), against the
originals: their interface as fmpy reads it, and their results in fmpy on
the default experiments (Feedthrough with inputs on every type fmpy can
drive), FMI 2.0 and 3.0, Co-Simulation and Model Exchange. The originals'
results are test data (reference_fmus/, manifest.json says where they came
from: built from source with cmake, run in the same fmpy); CI cannot build
them.
"""

import json
import pathlib
import zipfile

import fmpy
import numpy as np
import pytest

from conftest import ROOT
from reference_fmus.generate import (CS_MODE_MODELS, CS_MODES, MODELS, cs_mode_name, interface_of, simulate,
                                     simulate_cs_mode)

DATA = pathlib.Path(__file__).parent / "reference_fmus"
REFERENCE = json.loads((DATA / "interfaces.json").read_text())

# What differs from the originals by design (the closing note of issue 17
# lists them): FMI 2.0's model description has no independent variable
# `time` (it is optional there; FMI 3.0 has it); VanDerPol's FMI 2.0
# modelName is capitalised in the original ("Van der Pol").
DIFFERENCES = {("time", 2), ("modelName", "VanDerPol", 2)}


def ours(model, version):
    path = ROOT / "target" / "fmu" / ("fmi3" if version == 3 else "") / f"{model}.fmu"
    if not path.exists():
        pytest.fail(f"{path} does not exist: run `cargo run --release -p build-fmu` first")
    return path


def number(x):
    return None if x is None else float(x)


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("model", MODELS)
def test_the_model_description_is_valid_and_says_what_the_originals_says(model, version):
    md = fmpy.read_model_description(str(ours(model, version)), validate=True)
    mine, theirs = interface_of(md), REFERENCE[f"{model}_fmi{version}"]
    if ("modelName", model, version) not in DIFFERENCES:
        assert mine["modelName"] == theirs["modelName"]
    for key in ["description", "numberOfEventIndicators", "interfaces", "eventIndicators"]:
        assert mine[key] == theirs[key], key
    e, f = mine["defaultExperiment"], theirs["defaultExperiment"]
    assert (number(e["startTime"]) or 0.0, number(e["stopTime"]), number(e["stepSize"])) == (
        number(f["startTime"]) or 0.0, number(f["stopTime"]), number(f["stepSize"]))
    expected = [v for v in theirs["variables"] if not (v["name"] == "time" and ("time", version) in DIFFERENCES)]
    assert [v["name"] for v in mine["variables"]] == [v["name"] for v in expected]
    for a, b in zip(mine["variables"], expected):
        for key in ["type", "causality", "variability", "derivative", "unit"]:
            assert a[key] == b[key], (a["name"], key)
        # A start, bound or initial the original leaves to its default is the
        # same value written out (FMI's defaults: initial from the table of
        # causality and variability).
        if b["initial"] is not None:
            assert a["initial"] == b["initial"], a["name"]
        for key in ["start", "min", "max"]:
            if a["type"] in ("String", "Binary", "Boolean"):
                assert a[key] == b[key], (a["name"], key)
            else:
                assert number(a[key]) == number(b[key]), (a["name"], key)


def load(name):
    return np.genfromtxt(DATA / name, delimiter=",", names=True, dtype=None, encoding=None)


def runs():
    for model in MODELS:
        for version in [2, 3]:
            for interface in ["CoSimulation", "ModelExchange"]:
                yield model, version, interface


@pytest.mark.parametrize("model,version,interface", list(runs()))
def test_the_results_are_the_originals(model, version, interface):
    reference = load(f"{model}_fmi{version}_{interface}.csv")
    result = simulate(ours(model, version), version, interface, model)
    assert result.dtype.names == reference.dtype.names
    # The same output grid (and, for Model Exchange, the same events and
    # solver steps of fmpy's CVode).
    assert len(result) == len(reference)
    assert np.array_equal(result["time"], reference["time"])
    for name in reference.dtype.names[1:]:
        got, want = np.asarray(result[name]), np.asarray(reference[name])
        if got.dtype.kind in "fc" and interface == "ModelExchange":
            # The same equations in the same order, integrated by the same
            # CVode: bit for bit (reached); the bound, 1e-3 of the
            # peak, is far above. 1e-12 of the peak leaves room for a libm
            # that rounds one operation differently.
            peak = max(np.max(np.abs(want)), 1e-300)
            assert np.max(np.abs(got - want)) <= 1e-12 * peak, name
        elif got.dtype.kind in "fc":
            # Co-Simulation: the same forward Euler steps: exactly.
            assert np.array_equal(got.astype(np.float64), want.astype(np.float64)), name
        else:
            # Discrete values (integers, Booleans, the Enumeration): exactly.
            assert np.array_equal(got.astype(want.dtype), want), name


def without_no_op_events(rows, regular):
    """The rows of a Co-Simulation run with Event Mode, less each Event Mode
    that changed no value: the two rows a master records at its instant
    (before and after), or, at an instant of the master's regular grid
    (`regular`), the second of them."""
    kept, i = [], 0
    while i < len(rows):
        pair = i + 1 < len(rows) and rows[i]["time"] == rows[i + 1]["time"]
        if pair and all(np.array_equal(rows[i][n], rows[i + 1][n]) for n in rows.dtype.names):
            if rows[i]["time"] in regular:
                kept.append(rows[i])
            i += 2
        else:
            kept.append(rows[i])
            i += 1
    return np.array(kept, dtype=rows.dtype)


@pytest.mark.parametrize("event_mode,early_return", CS_MODES)
@pytest.mark.parametrize("model", CS_MODE_MODELS)
def test_event_mode_and_early_return_are_the_originals(model, event_mode, early_return):
    """FMI 3.0 Co-Simulation with eventModeUsed and earlyReturnAllowed
    (section 4.2.1), through fmpy's master, against the original run the
    same way: BouncingBall's bounces and Stair's time events where the
    original has them (handled inside the step, left to the master's Event
    Mode at a communication point, or returned early at), bit for bit."""
    original = load(cs_mode_name(model, event_mode, early_return))
    result = simulate_cs_mode(ours(model, 3), event_mode, early_return)
    regular = set(load(f"{model}_fmi3_CoSimulation.csv")["time"])
    # The original BouncingBall compares each internal step's event
    # indicator with its value from before the last event it left to the
    # master's Event Mode (src/fmi3Functions.c and cosimulation.c at the
    # manifest's commit: prez is not taken afresh after eventUpdate there),
    # so it reports an event one internal step after such a bounce, whose
    # Event Mode changes nothing (and, with early return, returns early for
    # it). Ours takes the indicators afresh at fmi3EnterStepMode. Those
    # events are all that differ; without Event Mode, or without state
    # events (Stair), there are none.
    expected = without_no_op_events(original, regular)
    if event_mode and model == "BouncingBall":
        assert len(expected) < len(original)
    else:
        assert len(expected) == len(original)
    if model == "Stair" and event_mode and early_return:
        # Asked to terminate in the master's Event Mode at 9 s (which fmpy's
        # master does not heed), the original's next fmi3DoStep takes one
        # internal step first (it checks terminateSimulation after
        # doFixedStep) and returns early at 9.2 s; ours computes nothing and
        # returns at 9 s, where the model asked. The last row's time is all
        # that differs.
        assert (original["time"][-1], result["time"][-1]) == (9.200000000000001, 9.0)
        original, result, expected = original[:-1], result[:-1], expected[:-1]
    assert result.dtype.names == original.dtype.names
    assert len(result) == len(expected)
    for name in original.dtype.names:
        # The same forward Euler steps, the same events: exactly.
        assert np.array_equal(np.asarray(result[name]), np.asarray(expected[name])), name
    if early_return and model == "BouncingBall":
        # Early returns happened: a time off the master's grid (Stair's time
        # events fall on communication points).
        assert any(t not in regular for t in result["time"])


def test_the_manifest_names_the_source_and_every_run():
    manifest = json.loads((DATA / "manifest.json").read_text())
    assert manifest["source"] == "modelica/Reference-FMUs" and len(manifest["commit"]) == 40
    assert sorted(manifest["runs"]) == sorted(f"{m}_fmi{v}_{i}.csv" for m, v, i in runs())
    modes = manifest["co-simulation modes"]["runs"]
    assert sorted(modes) == sorted(cs_mode_name(model, *m) for model in CS_MODE_MODELS for m in CS_MODES)


def test_resource_ships_its_file_and_reads_it_through_both_resource_locations():
    for version in [2, 3]:
        with zipfile.ZipFile(ours("Resource", version)) as z:
            assert z.read("resources/y.txt").startswith(b"a")
        result = simulate(ours("Resource", version), version, "CoSimulation", "Resource")
        assert set(result["y"]) == {ord("a")}
