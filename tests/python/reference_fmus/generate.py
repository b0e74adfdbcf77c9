"""Writes the test data of the Reference-FMUs parity tests: the results of
the original Reference-FMUs (built from source with cmake, by a person; CI
cannot fetch them) in fmpy on their default experiments, one CSV per model,
FMI version and interface, and `manifest.json` (where they came from).

    python tests/python/reference_fmus/generate.py BUILD2/fmus BUILD3/fmus COMMIT
    python tests/python/reference_fmus/generate.py --co-simulation-modes BUILD3/fmus

(the second writes only the FMI 3.0 runs with Event Mode and early return,
CS_MODES, which the first writes too).

The inputs of Feedthrough (which has no default input) are
`feedthrough_inputs(version)`, shared with the tests.
"""

import json
import platform
import subprocess
import sys
from pathlib import Path

import fmpy
import numpy as np

HERE = Path(__file__).resolve().parent

MODELS = ["BouncingBall", "Dahlquist", "Feedthrough", "Resource", "Stair", "VanDerPol"]


def feedthrough_inputs(version):
    """Steps and ramps on every input fmpy can drive (numbers, Booleans, the
    Enumeration) and on the tunable parameter, over Feedthrough's default
    experiment (0 to 2 s); FMI 2.0 has only the Float64, Int32, Boolean and
    Enumeration ones."""
    t = np.array([0.0, 0.5, 0.5, 1.0, 1.0, 1.5, 1.5, 2.0])
    # Each event time appears twice: the value before it, then after it.
    def stepped(at, low, high):
        out = []
        for i, tt in enumerate(t):
            before = tt < at or (tt == at and i + 1 < len(t) and t[i + 1] == at)
            out.append(low if before else high)
        return np.array(out)
    signals = [
        ("time", np.float64, t),
        ("Float64_continuous_input", np.float64, 0.75 * t),
        ("Float64_discrete_input", np.float64, stepped(1.0, 0.0, 3.0)),
        ("Float64_tunable_parameter", np.float64, stepped(1.0, 0.0, 1.0)),
        ("Int32_input", np.int32, stepped(0.5, 0, -7)),
        ("Boolean_input", np.bool_, stepped(1.5, False, True)),
        ("Enumeration_input", np.int64 if version == 3 else np.int32, stepped(1.0, 1, 2)),
    ]
    if version == 3:
        signals += [
            ("Float32_continuous_input", np.float32, (0.25 * t).astype(np.float32)),
            ("Float32_discrete_input", np.float32, stepped(0.5, 0.0, -1.5)),
            ("Int8_input", np.int8, stepped(0.5, 0, -100)),
            ("UInt8_input", np.uint8, stepped(1.0, 0, 200)),
            ("Int16_input", np.int16, stepped(1.5, 0, -30000)),
            ("UInt16_input", np.uint16, stepped(0.5, 0, 60000)),
            ("UInt32_input", np.uint32, stepped(1.0, 0, 4_000_000_000)),
            ("Int64_input", np.int64, stepped(1.5, 0, -(2**62))),
            ("UInt64_input", np.uint64, stepped(0.5, 0, 2**63 + 5)),
        ]
    dtype = [(name, kind) for name, kind, _ in signals]
    rows = list(zip(*[values for _, _, values in signals]))
    return np.array(rows, dtype=dtype)


def simulate(path, version, interface, model):
    """A run on the default experiment (Feedthrough with its inputs)."""
    kwargs = {}
    if model == "Feedthrough":
        kwargs["input"] = feedthrough_inputs(version)
    return fmpy.simulate_fmu(str(path), fmi_type=interface, **kwargs)


# FMI 3.0 Co-Simulation as a master may ask for it (eventModeUsed,
# earlyReturnAllowed), on the Reference-FMUs with events: BouncingBall
# (state events) and Stair (time events, termination).
CS_MODE_MODELS = ["BouncingBall", "Stair"]
CS_MODES = [(True, False), (False, True), (True, True)]


def cs_mode_name(model, event_mode, early_return):
    """The test data file of a model in one of CS_MODES."""
    return f"{model}_fmi3_CoSimulation_eventMode{int(event_mode)}_earlyReturn{int(early_return)}.csv"


def simulate_cs_mode(path, event_mode, early_return):
    """A default experiment through fmpy's Co-Simulation master with Event
    Mode and early return as asked."""
    return fmpy.simulate_fmu(str(path), fmi_type="CoSimulation",
                             use_event_mode=event_mode, early_return_allowed=early_return)


def write_cs_modes(fmi3_dir):
    """The CS_MODES runs of the original, and their entry in the manifest."""
    runs = {}
    for model in CS_MODE_MODELS:
        for event_mode, early_return in CS_MODES:
            result = simulate_cs_mode(Path(fmi3_dir) / f"{model}.fmu", event_mode, early_return)
            name = cs_mode_name(model, event_mode, early_return)
            write_csv(result, HERE / name)
            runs[name] = len(result)
    path = HERE / "manifest.json"
    manifest = json.loads(path.read_text())
    manifest["co-simulation modes"] = {
        "run with": f"fmpy {fmpy.__version__}: fmpy.simulate_fmu(path, fmi_type='CoSimulation', "
                    "use_event_mode=..., early_return_allowed=...), the default experiment",
        "runs": runs,
    }
    path.write_text(json.dumps(manifest, indent=2) + "\n")


def write_csv(result, path):
    names = result.dtype.names
    with open(path, "w") as f:
        f.write(",".join(names) + "\n")
        for row in result:
            f.write(",".join(repr(x.item()) if hasattr(x, "item") else repr(x) for x in row) + "\n")


def interface_of(md):
    """What a model description says a user sees: the experiment, the
    interfaces and capabilities, every variable's name, type, causality,
    variability, initial, start, bounds and unit, the derivatives and the
    event indicators (by variable name: value references are the exporter's
    own)."""
    by_vr = {v.valueReference: v.name for v in md.modelVariables}
    exp = md.defaultExperiment
    unit = lambda v: v.unit or (v.declaredType.unit if v.declaredType is not None else None)
    interfaces = {}
    for name in ["modelExchange", "coSimulation"]:
        i = getattr(md, name)
        if i is not None:
            interfaces[name] = {
                "canGetAndSetFMUstate": bool(i.canGetAndSetFMUstate),
                "canSerializeFMUstate": bool(i.canSerializeFMUstate),
                "providesDirectionalDerivative": bool(i.providesDirectionalDerivative),
            }
    return {
        "modelName": md.modelName,
        "description": md.description,
        "numberOfEventIndicators": md.numberOfEventIndicators,
        "defaultExperiment": None if exp is None else {
            "startTime": exp.startTime, "stopTime": exp.stopTime, "stepSize": exp.stepSize},
        "interfaces": interfaces,
        "variables": [
            {
                "name": v.name,
                "type": v.type,
                "causality": v.causality,
                "variability": v.variability,
                "initial": v.initial,
                "start": v.start,
                "min": v.min,
                "max": v.max,
                "unit": unit(v),
                "derivative": None if v.derivative is None else v.derivative.name,
            }
            for v in md.modelVariables
        ],
        "eventIndicators": [by_vr.get(e.variable.valueReference) for e in md.eventIndicators],
    }


def main(fmi2_dir, fmi3_dir, commit):
    interfaces = {}
    for version, folder in [(2, Path(fmi2_dir)), (3, Path(fmi3_dir))]:
        for model in MODELS:
            md = fmpy.read_model_description(str(folder / f"{model}.fmu"))
            interfaces[f"{model}_fmi{version}"] = interface_of(md)
    (HERE / "interfaces.json").write_text(json.dumps(interfaces, indent=1) + "\n")
    runs = {}
    for version, folder in [(2, Path(fmi2_dir)), (3, Path(fmi3_dir))]:
        for model in MODELS:
            for interface in ["CoSimulation", "ModelExchange"]:
                result = simulate(folder / f"{model}.fmu", version, interface, model)
                name = f"{model}_fmi{version}_{interface}.csv"
                write_csv(result, HERE / name)
                runs[name] = len(result)
    compiler = subprocess.run(["gcc", "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    cmake = subprocess.run(["cmake", "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    manifest = {
        "source": "modelica/Reference-FMUs",
        "commit": commit,
        "describes": "v0.0.41 plus the commits after it up to the one above",
        "built with": f"{cmake}, {compiler}, CMAKE_BUILD_TYPE=Release, FMI_VERSION 2 and 3 "
                      "(FMI 3.0 with -Wno-error=stringop-truncation: gcc 12 refuses Resource/model.c otherwise)",
        "run with": f"fmpy {fmpy.__version__} on Python {platform.python_version()}: "
                    "fmpy.simulate_fmu(path, fmi_type=...), the default experiment and solver "
                    "(Feedthrough with feedthrough_inputs(version))",
        "runs": runs,
    }
    (HERE / "manifest.json").write_text(json.dumps(manifest, indent=2) + "\n")
    write_cs_modes(fmi3_dir)


if __name__ == "__main__":
    if sys.argv[1] == "--co-simulation-modes":
        write_cs_modes(sys.argv[2])
    else:
        main(*sys.argv[1:4])
