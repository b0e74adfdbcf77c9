"""The FlexibleBeam FMU through fmpy: validation, the interface contract, the
thesis experiment against the independent reference, step-size independence,
and refused calls."""

import pathlib
import zipfile
from dataclasses import replace
from xml.etree import ElementTree

import fmpy
import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2Discard, fmi2Error
from fmpy.validation import validate_fmu
from lxml import etree

from reference import BASIS_ITEMS, OUTPUTS, Params, Reference, exact_frequencies

# The interface contract (shared/spec/fmu-interface.md): name -> (type, causality, variability, unit, start).
CONTRACT = {
    "L": ("Real", "parameter", "fixed", "m", 5.0),
    "EI": ("Real", "parameter", "fixed", "N.m2", 14.7917),
    "rho": ("Real", "parameter", "fixed", "kg/m", 0.27126),
    "tip_mass": ("Real", "parameter", "fixed", "kg", 0.0),
    "hub_inertia": ("Real", "parameter", "fixed", "kg.m2", 0.0),
    "n_modes": ("Integer", "parameter", "fixed", None, 2),
    "basis": ("Enumeration", "parameter", "fixed", None, 3),
    "zeta": ("Real", "parameter", "fixed", "1", 0.01),
    "control_enabled": ("Boolean", "parameter", "fixed", None, False),
    "zeta_c": ("Real", "parameter", "fixed", "1", 0.5),
    "omega_r": ("Real", "parameter", "fixed", "rad/s", 2.0),
    "gauge_position": ("Real", "parameter", "fixed", "m", 0.5),
    "tau_in": ("Real", "input", "continuous", "N.m", 0.0),
    # Issue 18's rotation effects.
    "stiffening": ("Boolean", "parameter", "fixed", None, False),
    "drive": ("Enumeration", "parameter", "fixed", None, 1),
    "rel_tol": ("Real", "parameter", "fixed", "1", 1e-8),
    "theta_ddot_in": ("Real", "input", "continuous", "rad/s2", 0.0),
    # Issue 22's accelerometer and hub friction (system.md).
    "accelerometer_bandwidth": ("Real", "parameter", "fixed", "Hz", 20.0),
    "hub_damping": ("Real", "parameter", "fixed", "N.m.s/rad", 0.0),
    "tip_position": ("Real", "output", "continuous", "m", None),
    "tip_deflection": ("Real", "output", "continuous", "m", None),
    "theta": ("Real", "output", "continuous", "rad", None),
    "theta_dot": ("Real", "output", "continuous", "rad/s", None),
    "tau": ("Real", "output", "continuous", "N.m", None),
    "rigid_tip_position": ("Real", "output", "continuous", "m", None),
    "root_moment": ("Real", "output", "continuous", "N.m", None),
    "tip_acceleration": ("Real", "output", "continuous", "m/s2", None),
    "gauge_moment": ("Real", "output", "continuous", "N.m", None),
    "beam_rate": ("Real", "output", "continuous", "rad/s", None),
    "envelope": ("Real", "output", "continuous", "1", None),
    "rate_limit": ("Real", "calculatedParameter", "fixed", "rad/s", None),
    "deflection_limit": ("Real", "calculatedParameter", "fixed", "m", None),
    "omega[1]": ("Real", "calculatedParameter", "fixed", "rad/s", None),
    "omega[2]": ("Real", "calculatedParameter", "fixed", "rad/s", None),
}

# SI exponents (kg, m, s, rad) of the units the contract uses.
UNITS = {"m": (0, 1, 0, 0), "kg": (1, 0, 0, 0), "kg/m": (1, -1, 0, 0), "kg.m2": (1, 2, 0, 0),
         "N.m": (1, 2, -2, 0), "N.m2": (1, 3, -2, 0), "m/s2": (0, 1, -2, 0), "rad": (0, 0, 0, 1),
         "rad/s": (0, 0, -1, 1), "rad/s2": (0, 0, -2, 1), "Hz": (0, 0, -1, 0), "N.m.s/rad": (1, 2, -1, -1),
         "1": (0, 0, 0, 0)}

STEP = 0.003
TAU = 0.1


def test_validate_fmu_reports_no_problem(fmu_path):
    assert validate_fmu(fmu_path) == []


def fmi2_schema():
    """The FMI 2.0 modelDescription schema as fmpy ships it (the standard's XSD files)."""
    path = pathlib.Path(fmpy.__file__).parent / "schema" / "fmi2" / "fmi2ModelDescription.xsd"
    return etree.XMLSchema(etree.parse(str(path)))


def test_model_description_is_valid_against_the_fmi2_schema(fmu_path):
    schema = fmi2_schema()
    with zipfile.ZipFile(fmu_path) as z:
        xml = z.read("modelDescription.xml")
    document = etree.fromstring(xml)
    assert schema.validate(document), schema.error_log
    # The schema is a real oracle: a description that breaks it is caught.
    broken = etree.fromstring(xml)
    broken.find("ModelVariables/ScalarVariable").set("causality", "sometimes")
    assert not schema.validate(broken)


def test_every_contract_variable_is_declared_as_specified(fmu_path):
    md = read_model_description(fmu_path)
    assert md.fmiVersion == "2.0"
    assert md.modelName == "FlexibleBeam"
    assert md.coSimulation.modelIdentifier == "FlexibleBeam"
    variables = {v.name: v for v in md.modelVariables}
    assert set(CONTRACT) <= set(variables)
    for name, (type_, causality, variability, unit, start) in CONTRACT.items():
        v = variables[name]
        assert (v.type, v.causality, v.variability, v.unit) == (type_, causality, variability, unit), name
        if start is None:
            assert v.start is None and v.initial == "calculated", name
        else:
            assert v.start is not None and type(start)(v.start if type_ != "Boolean" else v.start in ("true", True)) == start, name
        if causality == "parameter":
            assert v.initial == "exact", name
    # fmpy fills in the default `initial`; the XML itself must not state one for the input.
    with zipfile.ZipFile(fmu_path) as z:
        root = ElementTree.fromstring(z.read("modelDescription.xml"))
    for sv in root.iter("ScalarVariable"):
        if sv.get("causality") == "input":
            assert "initial" not in sv.attrib and sv[0].get("start") is not None, sv.get("name")
    units = {u.name: u for u in md.unitDefinitions}
    for name, (kg, m, s, rad) in UNITS.items():
        bu = units[name].baseUnit
        assert (bu.kg, bu.m, bu.s, bu.rad, bu.factor) == (kg, m, s, rad, 1.0), name
    outputs = [u.variable.name for u in md.outputs]
    # The linear outputs (the reference's) and the envelope's measure.
    assert outputs == OUTPUTS + ["envelope"]
    # tau = tau_in - K x and the moments (the inertial loads) see the input
    # directly (system.md), the torque's or, with drive = motion, the hub's
    # acceleration; the accelerometer's reading is a state of its filter;
    # the other knowns an output depends on are states.
    direct = {u.variable.name: [d.name for d in u.dependencies if d.causality == "input"] for u in md.outputs}
    feedthrough = ("tau", "root_moment", "gauge_moment")
    assert direct == {name: (["tau_in", "theta_ddot_in"] if name in feedthrough else []) for name in outputs}
    states = {d.variable.derivative.name for d in md.derivatives}
    for u in md.outputs:
        assert {d.name for d in u.dependencies if d.causality != "input"} <= states, u.variable.name
    initial = [u.variable.name for u in md.initialUnknowns]
    # Every output among them, in index order (the envelope's comes last).
    assert [n for n in initial if n in outputs] == outputs and {"omega[1]", "omega[2]"} <= set(initial)
    w1 = Reference(Params(basis="clamped_free")).omega[0]
    # The thesis run: two periods of the thesis model's first flexible mode,
    # sampled every 3 ms.
    assert float(md.defaultExperiment.stopTime) == pytest.approx(4 * np.pi / w1, rel=1e-12)
    assert float(md.defaultExperiment.stepSize) == STEP


def run_fmu(fmu_path, params, step=STEP, stop=None):
    stop = stop if stop is not None else 4 * np.pi / Reference(params).omega[0]
    start = params.start_values()
    start["tau_in"] = TAU
    return simulate_fmu(fmu_path, start_values=start, stop_time=stop, output_interval=step, output=OUTPUTS)


CASES = [
    # The thesis's shapes.
    Params(n_modes=2, basis="clamped_free"),
    Params(n_modes=2, control_enabled=True, basis="clamped_free"),
    Params(n_modes=6, basis="clamped_free"),
    Params(n_modes=6, control_enabled=True, basis="clamped_free"),
    # The clamped beam's shapes with the payload at its end.
    Params(n_modes=4, tip_mass=0.5, hub_inertia=2.0, basis="clamped_payload"),
    Params(n_modes=4, tip_mass=0.5, hub_inertia=2.0, control_enabled=True, basis="clamped_payload"),
    Params(n_modes=4, tip_mass=0.5, hub_inertia=2.0, basis="clamped_free"),
    Params(n_modes=4, tip_mass=0.5, hub_inertia=2.0, control_enabled=True, basis="clamped_free"),
    # The free system's modes (the default): the reference's Rayleigh-Ritz on
    # their shapes seen from the hub, against the FMU's closed forms.
    Params(n_modes=2),
    Params(n_modes=2, control_enabled=True),
    Params(n_modes=8, tip_mass=0.5),
    Params(n_modes=4, tip_mass=0.3, hub_inertia=0.5, control_enabled=True),
    # The hub's bearing's viscous friction, which the pole placement does not know.
    Params(n_modes=4, tip_mass=0.5, hub_inertia=2.0, hub_damping=0.3),
    Params(n_modes=4, tip_mass=0.5, hub_inertia=2.0, hub_damping=0.3, control_enabled=True),
    Params(n_modes=6, hub_damping=0.05),
]


def case_name(p):
    friction = f"-c{p.hub_damping}" if p.hub_damping else ""
    return f"N{p.n_modes}-tip{p.tip_mass}-hub{p.hub_inertia}{friction}-{'closed' if p.control_enabled else 'open'}-{p.basis}"


@pytest.mark.parametrize("params", CASES, ids=case_name)
def test_thesis_experiment_matches_the_independent_reference(fmu_path, params):
    result = run_fmu(fmu_path, params)
    ref = Reference(params)
    assert np.allclose(np.diff(result["time"][:-1]), STEP, rtol=0, atol=1e-12)
    expected = ref.simulate(TAU, result["time"])
    for j, name in enumerate(OUTPUTS, start=1):
        peak = np.max(np.abs(expected[:, j]))
        err = np.max(np.abs(result[name] - expected[:, j]))
        # The two sides share no code (quadrature vs closed forms, physical vs
        # modal coordinates, place_poles vs residues, expm vs Pade); they agree
        # to 1.5e-10 of the peak at worst (N = 6, open loop: the reference's
        # quadrature at 1e-12 and eigh), 1e-12 for most. 1e-9 holds that.
        assert err <= 1e-9 * peak, f"{name}: {err:.3e} of peak {peak:.3e}"


def test_open_loop_tip_oscillates_about_the_rigid_trajectory_and_closed_loop_damps_it(fmu_path):
    open_ = run_fmu(fmu_path, Params(basis="clamped_free"))
    closed = run_fmu(fmu_path, Params(control_enabled=True, basis="clamped_free"))
    lag_open = open_["tip_position"] - open_["rigid_tip_position"]
    lag_closed = closed["tip_position"] - closed["rigid_tip_position"]
    assert np.mean(lag_open) < 0, "Fig. 8: the tip lags the rigid-link trajectory"
    crossings = np.sum(np.diff(np.sign(lag_open - np.mean(lag_open))) != 0)
    assert crossings >= 3, "and oscillates about it"
    # Fig. 9: with zeta_c = 0.5 the vibration dies out. The closed-loop deflection
    # still follows the slow rigid-body acceleration, so compare what oscillates:
    # the residual about a quadratic trend over the second period (measured:
    # 0.003 closed against 0.021 open), and the number of turning points (4 against 19).
    def vibration(r):
        half = len(r) // 2
        t, d = r["time"][half:], r["tip_deflection"][half:]
        return np.max(np.abs(d - np.polyval(np.polyfit(t, d, 2), t)))

    def turning_points(r):
        return int(np.sum(np.diff(np.sign(np.diff(r["tip_deflection"]))) != 0))

    assert vibration(closed) < 0.25 * vibration(open_)
    assert turning_points(closed) * 3 < turning_points(open_)


def test_result_does_not_depend_on_the_communication_step(fmu_path):
    for params in (Params(n_modes=6), Params(n_modes=6, control_enabled=True)):
        fine = run_fmu(fmu_path, params, step=0.003, stop=3.0)
        coarse = run_fmu(fmu_path, params, step=0.1, stop=3.0)
        # Common communication points of the two grids: every 0.3 s.
        common = [(100 * k, 3 * k) for k in range(11)]
        for i_fine, i_coarse in common:
            assert fine["time"][i_fine] == pytest.approx(coarse["time"][i_coarse], abs=1e-12)
        for name in OUTPUTS:
            peak = np.max(np.abs(fine[name]))
            err = max(abs(fine[name][i] - coarse[name][j]) for i, j in common)
            # The bound 1e-9 of the peak; the transition is exact for any h.
            assert err <= 1e-9 * peak, f"{name}: {err:.3e} of {peak:.3e}"


def instantiate(fmu_path, **start):
    md = read_model_description(fmu_path)
    from fmpy import extract
    unzipdir = extract(fmu_path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier="FlexibleBeam", instanceName="pytest")
    fmu.instantiate()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    return fmu, vr


@pytest.mark.parametrize("params", [Params(), Params(n_modes=6, tip_mass=0.5, hub_inertia=2.0)])
def test_natural_frequencies_match_the_reference(fmu_path, params):
    fmu, vr = instantiate(fmu_path)
    fmu.setupExperiment(startTime=0.0)
    fmu.setReal([vr["L"], vr["EI"], vr["rho"], vr["tip_mass"], vr["hub_inertia"]],
                [params.L, params.EI, params.rho, params.tip_mass, params.hub_inertia])
    fmu.setInteger([vr["n_modes"]], [params.n_modes])
    fmu.enterInitializationMode()
    w = fmu.getReal([vr["omega[1]"], vr["omega[2]"]])
    # Closed forms against quadrature + eigh: agreement to ~1e-12; 1e-9 relative.
    assert w == pytest.approx(list(Reference(params).omega[:2]), rel=1e-9)
    fmu.exitInitializationMode()
    fmu.terminate()
    fmu.freeInstance()


def frequencies(fmu_path, params):
    fmu, vr = instantiate(fmu_path)
    fmu.setupExperiment(startTime=0.0)
    fmu.setReal([vr["tip_mass"], vr["hub_inertia"]], [params.tip_mass, params.hub_inertia])
    fmu.setInteger([vr["n_modes"], vr["basis"]], [params.n_modes, BASIS_ITEMS[params.basis]])
    fmu.enterInitializationMode()
    w = fmu.getReal([vr["omega[1]"], vr["omega[2]"]])
    fmu.freeInstance()
    return np.array(w)


def test_the_payload_basis_converges_to_the_exact_beam(fmu_path):
    params = Params(tip_mass=0.5, hub_inertia=2.0)
    exact = exact_frequencies(params, 2)
    # The spec's digits.
    assert exact == pytest.approx([2.07504, 5.70189], rel=5e-6)
    error = lambda n, basis: np.abs(frequencies(fmu_path, replace(params, n_modes=n, basis=basis)) - exact) / exact
    # The bounds for the payload basis (1.3e-6, 3.2e-6 and 7.4e-8,
    # 1.8e-7 are reached) against the clamped-free basis there.
    assert np.all(error(4, "clamped_payload") < 1e-5) and np.all(error(6, "clamped_payload") < 1e-6)
    assert error(4, "clamped_free")[0] > 2e-4 and error(6, "clamped_free")[0] > 8e-5
    # Without a tip mass the two bases are one.
    thesis = Params(n_modes=6, basis="clamped_payload")
    assert np.array_equal(frequencies(fmu_path, thesis), frequencies(fmu_path, replace(thesis, basis="clamped_free")))


def test_the_system_basis_has_the_exact_frequencies_at_every_n(fmu_path):
    # Against the reference's own determinant (brentq to 1e-15; 4e-16 of
    # mpmath's roots at 60 digits up to mode 20): every retained frequency
    # is the free system's at any N, with and without hub and payload, where
    # a clamped basis's top mode is an artefact.
    for hub, tip in ((0.0, 0.0), (0.5, 0.3)):
        exact = exact_frequencies(Params(hub_inertia=hub, tip_mass=tip), 8)
        for n in (1, 2, 4, 8):
            fmu, vr = instantiate(fmu_path)
            fmu.setupExperiment(startTime=0.0)
            fmu.setReal([vr["tip_mass"], vr["hub_inertia"]], [tip, hub])
            fmu.setInteger([vr["n_modes"], vr["basis"]], [n, BASIS_ITEMS["system"]])
            fmu.enterInitializationMode()
            w = np.array(fmu.getReal([vr[f"omega[{k}]"] for k in range(1, n + 1)]))
            fmu.freeInstance()
            # The eigen-solution of M and K: 1e-14 is reached.
            assert np.all(np.abs(w / exact[:n] - 1) < 1e-13), (hub, tip, n, w / exact[:n] - 1)
        params = Params(n_modes=8, hub_inertia=hub, tip_mass=tip)
        clamped = frequencies(fmu_path, replace(params, basis="clamped_payload"))
        assert np.all(clamped >= exact[:2] * (1 - 1e-12))


def test_a_basis_that_is_not_an_item_is_refused_naming_the_items(fmu_path, capfd):
    fmu, vr = instantiate(fmu_path)
    with pytest.raises(FMICallException):
        fmu.setInteger([vr["basis"]], [4])
    out = capfd.readouterr().out
    assert "basis = 4 is not an item of Basis: allowed clamped_free (1), clamped_payload (2), system (3)" in out
    fmu.freeInstance()
    md = read_model_description(fmu_path)
    basis = next(v for v in md.modelVariables if v.name == "basis")
    assert [(i.name, int(i.value)) for i in basis.declaredType.items] == [("clamped_free", 1), ("clamped_payload", 2), ("system", 3)]


def test_refused_calls_raise_fmpy_errors_and_leave_python_running(fmu_path):
    fmu, vr = instantiate(fmu_path)
    with pytest.raises(FMICallException):
        fmu.doStep(0.0, 0.1)  # before initialization
    fmu.setupExperiment(startTime=0.0)
    fmu.setReal([vr["L"]], [-5.0])
    fmu.enterInitializationMode()
    with pytest.raises(FMICallException):
        fmu.exitInitializationMode()  # L = -5 takes effect here
    fmu.reset()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    with pytest.raises(FMICallException):
        fmu.setReal([vr["tau_in"]], [float("nan")])
    with pytest.raises(FMICallException):
        fmu.doStep(0.0, -1.0)
    with pytest.raises(FMICallException):
        fmu.getReal([12345])
    fmu.doStep(0.0, 0.1)
    assert fmu.getReal([vr["tau"]]) == [0.0]
    fmu.terminate()
    fmu.freeInstance()


def test_simulate_fmu_reports_a_bad_parameter(fmu_path, capfd):
    with pytest.raises(FMICallException):
        simulate_fmu(fmu_path, start_values={"n_modes": 0})
    assert "n_modes = 0" in capfd.readouterr().out


def started(fmu_path, n_modes=4, control=True):
    fmu, vr = instantiate(fmu_path)
    fmu.setupExperiment(startTime=0.0)
    fmu.setInteger([vr["n_modes"]], [n_modes])
    fmu.setBoolean([vr["control_enabled"]], [control])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    return fmu, vr


def advance(fmu, vr, k0, k1):
    """Steps k0..k1 of 3 ms with a varying input; every output after each step.
    A master that rolls back passes noSetFMUStatePriorToCurrentPoint = False."""
    out = []
    outputs = [vr[name] for name in OUTPUTS]
    for k in range(k0, k1):
        t = k * STEP
        fmu.setReal([vr["tau_in"]], [0.1 * np.cos(2 * t)])
        fmu.doStep(t, STEP, noSetFMUStatePriorToCurrentPoint=False)
        out.append(fmu.getReal(outputs))
    return out


def test_capabilities_are_declared(fmu_path):
    cs = read_model_description(fmu_path).coSimulation
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate and cs.providesDirectionalDerivative
    assert cs.canHandleVariableCommunicationStepSize


def test_roll_back_with_get_and_set_fmu_state_reproduces_the_run(fmu_path):
    fmu, vr = started(fmu_path)
    advance(fmu, vr, 0, 100)
    state = fmu.getFMUstate()
    first = advance(fmu, vr, 100, 250)
    fmu.setFMUstate(state)
    assert advance(fmu, vr, 100, 250) == first  # bit-identical
    fmu.freeFMUstate(state)
    fmu.terminate()
    fmu.freeInstance()


def test_serialized_state_continues_identically_in_a_fresh_instance(fmu_path):
    a, vr = started(fmu_path, n_modes=6)
    advance(a, vr, 0, 120)
    state = a.getFMUstate()
    data = a.serializeFMUstate(state)
    a.freeFMUstate(state)
    continued = advance(a, vr, 120, 300)
    a.terminate()
    a.freeInstance()

    b, _ = instantiate(fmu_path)  # fresh: default parameters, never initialized
    restored = b.deSerializeFMUstate(data)
    b.setFMUstate(restored)
    b.freeFMUstate(restored)
    assert b.getInteger([vr["n_modes"]]) == [6]
    assert advance(b, vr, 120, 300) == continued
    b.terminate()
    b.freeInstance()


def test_bad_serialized_bytes_are_refused(fmu_path, capfd):
    fmu, vr = started(fmu_path)
    state = fmu.getFMUstate()
    data = bytes(fmu.serializeFMUstate(state))
    fmu.freeFMUstate(state)
    corrupt = bytearray(data)
    corrupt[len(corrupt) // 2] ^= 0x40
    for bad in (data[:-1], data[: len(data) // 2], bytes(corrupt), b"", b"garbage" * 10):
        with pytest.raises(FMICallException):
            fmu.deSerializeFMUstate(bad)
    assert "fmi2DeSerializeFMUstate: refused" in capfd.readouterr().out
    advance(fmu, vr, 0, 5)  # the instance is untouched
    fmu.terminate()
    fmu.freeInstance()


def test_directional_derivative_through_fmpy(fmu_path):
    fmu, vr = started(fmu_path)
    outputs = [vr[name] for name in OUTPUTS]
    d = fmu.getDirectionalDerivative(outputs, [vr["tau_in"]], [1.0])
    # tau = tau_in - K x: 1; the moments w^T M^-1 e (closed forms against
    # the reference's quadrature at 1e-12 per entry: 3e-12 relative
    # measured, 1e-10 allowed); without hub inertia the root moment's is 1
    # exactly; the accelerometer's reading and the others respond through
    # the state.
    ref = Reference(Params(n_modes=4, control_enabled=True))
    assert d[:6] == [0.0, 0.0, 0.0, 0.0, 1.0, 0.0]
    assert d[6] == 1.0
    assert d[7] == 0.0
    assert d[8] == pytest.approx(ref.feedthrough(ref.gauge_weights), rel=1e-10)
    assert d[9] == 0.0
    with pytest.raises(FMICallException):
        fmu.getDirectionalDerivative([vr["L"]], [vr["tau_in"]], [1.0])
    fmu.terminate()
    fmu.freeInstance()


def test_every_refused_call_raises_instead_of_crashing(fmu_path):
    fmu, vr = instantiate(fmu_path)
    refused = [
        lambda: fmu.exitInitializationMode(),
        lambda: fmu.getReal([vr["L"]]),
        lambda: fmu.terminate(),
        lambda: fmu.getRealStatus(2),
    ]
    for call in refused:
        with pytest.raises(FMICallException):
            call()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    refused = [
        lambda: fmu.setReal([vr["L"]], [1.0]),             # fixed after initialization
        lambda: fmu.setInteger([vr["tau_in"]], [1]),        # a Real as Integer
        lambda: fmu.setReal([vr["tau_in"]], [float("inf")]),
        lambda: fmu.doStep(0.0, 0.0),
        lambda: fmu.doStep(0.0, float("nan")),
        lambda: fmu.doStep(1.0, 0.1),                       # not the FMU's time
        lambda: fmu.getReal([999]),
        lambda: fmu.enterInitializationMode(),
        lambda: fmu.cancelStep(),
        lambda: fmu.setRealInputDerivatives([vr["tau_in"]], [1], [0.0]),
    ]
    for call in refused:
        with pytest.raises(FMICallException):
            call()
    fmu.doStep(0.0, 0.1)
    assert fmu.getRealStatus(2) == pytest.approx(0.1)  # fmi2LastSuccessfulTime
    assert not fmu.getBooleanStatus(3)  # fmi2Terminated: the model never asks to stop
    fmu.reset()  # back to instantiated, defaults restored
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    assert fmu.getReal([vr["L"], vr["tau_in"]]) == [5.0, 0.0]
    fmu.exitInitializationMode()
    fmu.terminate()
    fmu.freeInstance()


def test_a_later_start_time_gives_the_same_response_shifted(fmu_path):
    start = {"tau_in": TAU, "control_enabled": True}
    at_zero = simulate_fmu(fmu_path, start_values=start, start_time=0.0, stop_time=1.5,
                           output_interval=STEP, output=OUTPUTS)
    later = simulate_fmu(fmu_path, start_values=start, start_time=10.0, stop_time=11.5,
                         output_interval=STEP, output=OUTPUTS)
    assert len(at_zero) == len(later)
    assert later["time"][0] == 10.0
    for name in OUTPUTS:
        peak = np.max(np.abs(at_zero[name]))
        # fmpy's step sizes near t = 10 s jitter by ~ulp(10 s) = 2e-15 s; each
        # run reuses one transition (the cache follows the master's clock),
        # computed from step sizes that differ by that much: 1e-12 of the peak.
        assert np.max(np.abs(at_zero[name] - later[name])) <= 1e-12 * peak, name


def test_a_step_the_model_cannot_compute_is_discarded_and_a_stored_state_leads_on(fmu_path, capfd):
    fmu, vr = started(fmu_path)
    advance(fmu, vr, 0, 10)
    state = fmu.getFMUstate()
    continued = advance(fmu, vr, 10, 20)
    fmu.setFMUstate(state)
    t = 10 * STEP
    with pytest.raises(FMICallException) as refused:
        fmu.doStep(t, 1e30, noSetFMUStatePriorToCurrentPoint=False)  # A h far beyond 1e19
    assert refused.value.status == fmi2Discard
    assert "stepFailed" in capfd.readouterr().out
    assert fmu.getRealStatus(2) == pytest.approx(t)  # fmi2LastSuccessfulTime: nothing was computed
    assert not fmu.getBooleanStatus(3)
    fmu.setFMUstate(state)
    assert advance(fmu, vr, 10, 20) == continued
    fmu.freeFMUstate(state)
    fmu.terminate()
    fmu.freeInstance()


def test_status_the_slave_cannot_give_is_discarded(fmu_path):
    fmu, vr = started(fmu_path)
    fmu.doStep(0.0, STEP)
    for query in (lambda: fmu.getStatus(0), lambda: fmu.getIntegerStatus(0),
                  lambda: fmu.getStringStatus(1), lambda: fmu.getRealStatus(0)):
        with pytest.raises(FMICallException) as e:
            query()
        assert e.value.status == fmi2Discard
    assert fmu.getRealStatus(2) == pytest.approx(STEP)
    fmu.doStep(STEP, STEP)  # nothing changed
    fmu.terminate()
    fmu.freeInstance()


def test_a_step_past_the_stop_time_is_an_error_and_a_stored_state_leads_on(fmu_path):
    fmu, vr = instantiate(fmu_path)
    fmu.setupExperiment(startTime=0.0, stopTime=0.3)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.setReal([vr["tau_in"]], [0.1])
    fmu.doStep(0.0, 0.1)
    state = fmu.getFMUstate()
    with pytest.raises(FMICallException) as e:
        fmu.doStep(0.1, 0.3)
    assert e.value.status == fmi2Error
    with pytest.raises(FMICallException):
        fmu.doStep(0.1, 0.1)  # the error state
    fmu.setFMUstate(state)
    fmu.doStep(0.1, 0.2)  # up to the stop time
    fmu.freeFMUstate(state)
    fmu.terminate()
    fmu.freeInstance()


def test_the_step_that_leaves_the_linear_range_warns_once_through_fmpy(fmu_path, capfd):
    # The thesis experiment stays inside the envelope (system.md).
    run_fmu(fmu_path, Params())
    run_fmu(fmu_path, Params(n_modes=20))
    assert "left the linear model's range" not in capfd.readouterr().out
    # 0.25 N.m for 14 s: the beam's rate 0.25 t / J passes a quarter of the
    # hub-locked first frequency at 11.7 s (the tip stays below 0.23 m of
    # its 0.30 m); fmpy goes on (fmi2Warning), and the FMU says so once,
    # with the value and the limit.
    r = simulate_fmu(fmu_path, start_values={"tau_in": 0.25}, stop_time=14.0, output_interval=STEP,
                     output=["beam_rate", "tip_deflection", "envelope", "rate_limit", "deflection_limit"])
    assert r["time"][-1] == pytest.approx(14.0)
    out = capfd.readouterr().out
    assert out.count("left the linear model's range") == 1, out
    assert "the beam's rate" in out and "at most 0.259637 rad/s" in out, out
    # The output envelope: the larger ratio to a limit, past 1 where the
    # warning came.
    ratio = np.maximum(np.abs(r["beam_rate"]) / r["rate_limit"], np.abs(r["tip_deflection"]) / r["deflection_limit"])
    assert np.array_equal(r["envelope"], ratio)
    crossing = r["time"][np.argmax(r["envelope"] > 1)]
    assert crossing == pytest.approx(11.7, abs=0.1) and np.max(np.abs(r["tip_deflection"])) < 0.25
    # The envelope is in the interface: its limits, and the rate it watches.
    # The hub-locked first frequency independently: the first root of the
    # clamped beam carrying the tip mass (reference.py's brentq).
    from reference import clamped_mass_roots
    for tip_mass in (0.0, 0.5):
        p = Params(tip_mass=tip_mass)
        r = simulate_fmu(fmu_path, start_values={"tip_mass": tip_mass}, stop_time=STEP, output_interval=STEP,
                         output=["rate_limit", "deflection_limit"])
        lam = clamped_mass_roots(1, tip_mass / (p.rho * p.L))[0]
        w_c1 = lam**2 / p.L**2 * np.sqrt(p.EI / p.rho)
        assert r["rate_limit"][0] == pytest.approx(w_c1 / 4, rel=1e-12), tip_mass
        # The tip slope of the quasi-static shape at the 1 % of the small-
        # slope kinematics: (1 + psi^2)^(-3/2) = 0.99, psi(L) L / u(L) =
        # (1/8 + mu/2) / (11/120 + mu/3).
        psi = np.sqrt(0.99 ** (-2 / 3) - 1)
        mu = tip_mass / (p.rho * p.L)
        assert r["deflection_limit"][0] == pytest.approx(psi * p.L * (11 / 120 + mu / 3) / (1 / 8 + mu / 2), rel=1e-14)
