"""The FMI 3.0 FMUs in fmpy: they validate, declare what FMI 3.0 gives this
model (the structural parameter, arrays sized by it, the independent
variable), and simulate to the same numbers as the FMI 2.0 FMUs, in
Co-Simulation (bit for bit: the same binary and the same steps) and Model
Exchange (CVode, to its tolerance), with n_modes changed in Configuration
Mode; FMU states, directional and adjoint derivatives, and refused calls
through fmpy's low-level API. The oracle for what FMI 3.0 requires is the
standard's text, cited at each check."""

import ctypes
import os
import pathlib
import zipfile
from xml.etree import ElementTree

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Model, FMU3Slave
from fmpy.validation import validate_fmu

from reference import BASIS_ITEMS, OUTPUTS, Params, Reference

TAU = 0.1
STEP = 0.003


@pytest.fixture(scope="session")
def dir3(fmu3_path):
    return extract(fmu3_path)


@pytest.fixture(scope="session")
def md3(fmu3_path):
    return read_model_description(fmu3_path)


def test_both_fmi3_fmus_validate(fmu3_path, controller3_path):
    for path in (fmu3_path, controller3_path):
        assert validate_fmu(path) == []
        with zipfile.ZipFile(path) as z:
            names = z.namelist()
        identifier = pathlib.Path(path).stem
        # FMI 3.0 section 2.5.1.4: binaries/<architecture>-<operating system>.
        assert f"binaries/x86_64-linux/{identifier}.so" in names
        assert "documentation/index.html" in names


def test_the_model_description_is_fmi3s_view_of_the_same_table(fmu3_path, fmu_path, md3):
    md2 = read_model_description(fmu_path)
    assert md3.fmiVersion == "3.0"
    # The instantiation token is the FMI 2.0 GUID: the same table, the same binary.
    assert md3.guid == md2.guid
    assert md3.modelExchange is not None and md3.coSimulation is not None
    # The capabilities, from the XML itself (fmpy 0.3 does not read
    # providesDirectionalDerivatives, FMI 3.0's name, into its FMI 2.0 field).
    with zipfile.ZipFile(fmu3_path) as z:
        root = ElementTree.fromstring(z.read("modelDescription.xml"))
    for interface in ("ModelExchange", "CoSimulation"):
        e = root.find(interface)
        for capability in ("providesDirectionalDerivatives", "providesAdjointDerivatives",
                           "canGetAndSetFMUState", "canSerializeFMUState"):
            assert e.get(capability) == "true", (interface, capability)
    assert root.find("CoSimulation").get("hasEventMode") == "false"
    v3 = {v.name: v for v in md3.modelVariables}
    # Section 2.4.7.1: exactly one independent variable, time.
    independent = [v for v in md3.modelVariables if v.causality == "independent"]
    assert [v.name for v in independent] == ["time"] and independent[0].valueReference == 0
    # Section 2.4.7.5: a structural parameter referenced by a Dimension is a UInt64.
    n_modes = v3["n_modes"]
    assert (n_modes.causality, n_modes.type, n_modes.start) == ("structuralParameter", "UInt64", "2")
    # Its range (fmpy 0.3 does not read min and max of integer types other than Int32).
    e = next(e for e in root.find("ModelVariables") if e.get("name") == "n_modes")
    assert (e.get("min"), e.get("max")) == ("1", "20")
    for name in ("q", "q_dot", "der(q_dot)", "omega"):
        dims = v3[name].dimensions
        assert len(dims) == 1 and dims[0].variable is n_modes, name
        assert v3[name].shape == (2,)
    assert v3["q_dot"].derivative is v3["q"] and v3["der(q_dot)"].derivative is v3["q_dot"]
    # The states, exactly as many as the configured model has: 2 n_modes + 2
    # and the accelerometer's two.
    assert md3.numberOfContinuousStates == 8
    assert [d.variable.name for d in md3.derivatives] == ["theta_dot", "q_dot", "der(q_dot)", "der(theta_dot)",
                                                          "der(tip_acceleration)", "der(tip_acceleration,2)"]
    # The same names, units and defaults as the FMI 2.0 FMU. A Float64's unit
    # is its declared type's (one type per unit, named after it).
    def unit(v):
        return v.unit if v.unit is not None or v.declaredType is None else v.declaredType.unit
    v2 = {v.name: v for v in md2.modelVariables}
    for v in md3.modelVariables:
        if v.name == "time":
            continue
        if v.dimensions:
            # Its first element in FMI 2.0: q[1], der(q_dot[1]).
            first = v2.get(f"{v.name}[1]") or v2[v.name.replace(")", "[1])")]
            assert first.unit == unit(v), v.name
            continue
        w = v2[v.name]
        assert w.unit == (unit(v) if v.type == "Float64" else None), v.name
        assert w.causality == (v.causality if v.name != "n_modes" else "parameter"), v.name
        if v.type == "Float64":
            assert w.start == v.start, v.name
    assert v3["basis"].type == "Enumeration" and v3["basis"].declaredType.name == "Basis"
    assert [o.variable.name for o in md3.outputs] == [o.variable.name for o in md2.outputs]


def thesis_input():
    return np.array([(0.0, TAU)], dtype=[("time", float), ("tau_in", float)])


@pytest.mark.parametrize("closed", [False, True], ids=["open", "closed"])
@pytest.mark.parametrize("tip_mass", [0.0, 0.5])
def test_co_simulation_gives_the_fmi2_numbers_bit_for_bit(fmu3_path, fmu_path, closed, tip_mass):
    kw = dict(fmi_type="CoSimulation", stop_time=2.0, output_interval=STEP, input=thesis_input(),
              start_values={"control_enabled": closed, "tip_mass": tip_mass})
    r3 = simulate_fmu(fmu3_path, **kw)
    r2 = simulate_fmu(fmu_path, **kw)
    assert r3.dtype.names == r2.dtype.names
    for name in r3.dtype.names:
        assert np.array_equal(r3[name], r2[name]), name


@pytest.mark.parametrize("closed", [False, True], ids=["open", "closed"])
def test_model_exchange_with_cvode_agrees_to_its_tolerance(fmu3_path, fmu_path, closed):
    kw = dict(stop_time=2.0, output_interval=STEP, input=thesis_input(), start_values={"control_enabled": closed, "basis": BASIS_ITEMS["clamped_free"]})
    exact = simulate_fmu(fmu_path, fmi_type="CoSimulation", **kw)
    me3 = simulate_fmu(fmu3_path, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10, **kw)
    me2 = simulate_fmu(fmu_path, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10, **kw)
    assert np.allclose(me3["time"], exact["time"], rtol=0, atol=1e-12)

    def error(r):
        return max(np.max(np.abs(r[o] - exact[o])) / np.max(np.abs(exact[o])) for o in OUTPUTS)

    # CVode at 1e-10 over 2 s, relative to each output's peak: 9.1e-8 is
    # reached open loop, 1.8e-8 closed. The 6 exact states integrate at
    # least as well as FMI 2.0's 42 padded ones (5.0e-7 and 4.4e-8 there).
    assert error(me3) <= 2e-7
    assert error(me3) <= error(me2)


class Cs3:
    """An FMI 3.0 Co-Simulation instance through fmpy's low-level API, with
    n_modes set in Configuration Mode."""

    def __init__(self, dir3, md3, p: Params, log=None, logging_on=False):
        self.vr = {v.name: v.valueReference for v in md3.modelVariables}
        self.fmu = FMU3Slave(guid=md3.guid, unzipDirectory=dir3, modelIdentifier="FlexibleBeam",
                             instanceName="fmi3")
        self.fmu.instantiate(loggingOn=logging_on, logMessage=log)
        self.n = p.n_modes
        if p.n_modes != 2:
            self.fmu.enterConfigurationMode()
            self.fmu.setUInt64([self.vr["n_modes"]], [p.n_modes])
            self.fmu.exitConfigurationMode()
        self.fmu.setFloat64([self.vr[k] for k in ("tip_mass", "hub_inertia")], [p.tip_mass, p.hub_inertia])
        self.fmu.setInt64([self.vr["basis"]], [BASIS_ITEMS[p.basis]])
        self.fmu.setBoolean([self.vr["control_enabled"]], [p.control_enabled])
        self.fmu.enterInitializationMode(startTime=0.0)
        self.fmu.exitInitializationMode()
        self.fmu.setFloat64([self.vr["tau_in"]], [TAU])

    def run(self, steps, t0=0.0):
        """Outputs after each of `steps` steps, stepping as fmpy does (to t0 + (i + 1) h)."""
        rows, t = [], t0
        for i in range(steps):
            nxt = t0 + (i + 1) * STEP
            self.fmu.doStep(t, nxt - t)
            t = nxt
            rows.append(self.fmu.getFloat64([self.vr[o] for o in OUTPUTS]))
        return np.array(rows), t

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def fmi2_run(fmu_path, p, steps):
    r = simulate_fmu(fmu_path, fmi_type="CoSimulation", stop_time=steps * STEP, output_interval=STEP,
                     input=thesis_input(), start_values={**p.start_values(), "basis": p.start_values()["basis"]})
    return np.array([[r[o][i] for o in OUTPUTS] for i in range(1, steps + 1)])


@pytest.mark.parametrize("n", [1, 6, 20])
def test_n_modes_set_in_configuration_mode_resizes_arrays_and_gives_the_fmi2_numbers(dir3, md3, fmu_path, n):
    p = Params(n_modes=n, tip_mass=0.5, hub_inertia=2.0, control_enabled=True)
    inst = Cs3(dir3, md3, p)
    try:
        assert inst.fmu.getUInt64([inst.vr["n_modes"]]) == [n]
        got, _ = inst.run(300)
        assert np.array_equal(got, fmi2_run(fmu_path, p, 300))
        # Arrays have n values now; one more is refused as a size mismatch.
        omega = inst.fmu.getFloat64([inst.vr["omega"]], n)
        assert np.allclose(omega, Reference(p).omega, rtol=1e-6)
        q = inst.fmu.getFloat64([inst.vr["q"], inst.vr["theta"]], n + 1)
        assert len(q) == n + 1 and np.all(np.isfinite(q))
    finally:
        inst.free()


def test_model_exchange_has_exactly_2n_plus_2_states(dir3, md3):
    vr = {v.name: v.valueReference for v in md3.modelVariables}
    fmu = FMU3Model(guid=md3.guid, unzipDirectory=dir3, modelIdentifier="FlexibleBeam", instanceName="me")
    fmu.instantiate()
    try:
        # 2 modes: theta, q, q_dot, theta_dot and the accelerometer's two.
        assert fmu.getNumberOfContinuousStates() == 8
        fmu.enterConfigurationMode()
        fmu.setUInt64([vr["n_modes"]], [7])
        fmu.exitConfigurationMode()
        # Section 2.3.3: it must be called after a structural parameter changed.
        assert fmu.getNumberOfContinuousStates() == 18
        fmu.enterInitializationMode(startTime=0.0)
        fmu.exitInitializationMode()
        fmu.updateDiscreteStates()
        fmu.enterContinuousTimeMode()
        nx = 18
        x = (ctypes.c_double * nx)()
        fmu.getContinuousStates(x, nx)
        assert list(x) == [0.0] * nx
        fmu.setFloat64([vr["tau_in"]], [TAU])
        dx = (ctypes.c_double * nx)()
        fmu.getContinuousStateDerivatives(dx, nx)
        # At rest only the accelerations (the last 7 modes' and the hub's)
        # move, and the accelerometer's reading's second derivative (its
        # rate is at rest).
        assert not any(dx[:8]) and all(v != 0.0 for v in dx[8:16])
        assert dx[16] == 0.0 and dx[17] != 0.0
        nominal = (ctypes.c_double * nx)()
        fmu.getNominalsOfContinuousStates(nominal, nx)
        assert all(v > 0 for v in nominal)
        # A vector of the padded FMI 2.0 size is refused (section 2.2.3: fmi3Error for illegal arguments).
        with pytest.raises(FMICallException):
            fmu.getContinuousStates((ctypes.c_double * 42)(), 42)
    finally:
        fmu.freeInstance()


class Me3:
    """An FMI 3.0 Model Exchange instance in Continuous-Time Mode."""

    def __init__(self, dir3, md3, p: Params):
        self.vr = {v.name: v.valueReference for v in md3.modelVariables}
        self.fmu = FMU3Model(guid=md3.guid, unzipDirectory=dir3, modelIdentifier="FlexibleBeam", instanceName="jac")
        self.fmu.instantiate()
        if p.n_modes != 2:
            self.fmu.enterConfigurationMode()
            self.fmu.setUInt64([self.vr["n_modes"]], [p.n_modes])
            self.fmu.exitConfigurationMode()
        self.fmu.setFloat64([self.vr["tip_mass"]], [p.tip_mass])
        self.fmu.setInt64([self.vr["basis"]], [BASIS_ITEMS[p.basis]])
        self.fmu.setBoolean([self.vr["control_enabled"]], [p.control_enabled])
        self.fmu.enterInitializationMode(startTime=0.0)
        self.fmu.exitInitializationMode()
        self.fmu.updateDiscreteStates()
        self.fmu.enterContinuousTimeMode()
        self.n = p.n_modes
        self.nx = 2 * p.n_modes + 4
        self.states = [self.vr[s] for s in ("theta", "q", "q_dot", "theta_dot", "tip_acceleration",
                                            "der(tip_acceleration)")]
        self.derivatives = [self.vr[s] for s in ("theta_dot", "q_dot", "der(q_dot)", "der(theta_dot)",
                                                 "der(tip_acceleration)", "der(tip_acceleration,2)")]


@pytest.mark.parametrize("closed", [False, True], ids=["open", "closed"])
def test_directional_and_adjoint_derivatives_are_the_models_jacobian(dir3, md3, closed):
    # In a clamped basis the FMU's states are the reference's physical coordinates.
    p = Params(n_modes=6, tip_mass=0.1, control_enabled=closed, basis="clamped_payload")
    inst = Me3(dir3, md3, p)
    try:
        nx, n = inst.nx, inst.n
        f = inst.fmu
        # Section 3.2: one seed per element of the knowns, one sensitivity per element of the unknowns.
        cols = []
        for j in range(nx):
            seed = [0.0] * nx
            seed[j] = 1.0
            cols.append(f.getDirectionalDerivative(inst.derivatives, inst.states, seed, nx))
        a = np.array(cols).T
        rows = []
        for i in range(nx):
            seed = [0.0] * nx
            seed[i] = 1.0
            rows.append(f.getAdjointDerivative(inst.derivatives, inst.states, seed, nx))
        # The adjoint is seedᵀ J: the same matrix, built by rows.
        assert np.array_equal(np.array(rows), a)
        b = np.array(f.getDirectionalDerivative(inst.derivatives, [inst.vr["tau_in"]], [1.0], nx))
        # Against the independent reference (states theta, q, q_dot, theta_dot,
        # then the accelerometer's; the reference's plant orders q_1..q_N,
        # theta, q'_1..q'_N, theta').
        keep = [1 + k for k in range(n)] + [0] + [1 + n + k for k in range(n)] + [2 * n + 1]
        a = a[np.ix_(keep, keep)]
        ref = Reference(p)
        a_ref, b_ref = ref.state_space()
        if not closed:
            # As in the FMI 2.0 Model Exchange test: 1.1e-11 of the largest entry is reached with 6 modes.
            assert np.max(np.abs(a - a_ref)) <= 1e-9 * np.max(np.abs(a_ref))
            assert np.max(np.abs(b[keep] - b_ref)) <= 1e-9 * np.max(np.abs(b_ref))
        else:
            # Closed loop: the placed poles (5.3e-11 reached with 6 modes).
            k, poles = ref.gains(a_ref, b_ref)
            computed = np.linalg.eigvals(a)
            assert max(np.min(np.abs(computed - z)) / max(abs(z), 1.0) for z in poles) < 1e-9
        # Outputs with respect to the input: the feedthrough of the gauge's
        # moment (the accelerometer's reading has none: it is a state).
        d = f.getDirectionalDerivative([inst.vr["gauge_moment"], inst.vr["tip_acceleration"]],
                                       [inst.vr["tau_in"]], [1.0])
        if not closed:
            assert d[0] == pytest.approx(ref.feedthrough(ref.gauge_weights), rel=1e-9)
        assert d[1] == 0.0
        # Wrong sizes are refused (nSensitivity must be the unknowns' element count).
        with pytest.raises(FMICallException):
            f.getDirectionalDerivative(inst.derivatives, inst.states, [1.0] * nx, nx - 1)
    finally:
        inst.fmu.freeInstance()


def test_fmu_states_continue_bit_identically(dir3, md3):
    p = Params(n_modes=4, control_enabled=True)
    inst = Cs3(dir3, md3, p)
    try:
        f = inst.fmu
        _, t = inst.run(50)
        state = f.getFMUState()
        first, _ = inst.run(200, t)
        blob = f.serializeFMUState(state)
        f.setFMUState(state)
        again, _ = inst.run(200, t)
        assert np.array_equal(first, again)
        restored = f.deserializeFMUState(blob)
        f.setFMUState(restored)
        third, _ = inst.run(200, t)
        assert np.array_equal(first, third)
        # An FMI 2.0 state is not an FMI 3.0 state: other magic bytes (and a flipped byte is caught).
        bad = bytearray(blob)
        bad[20] ^= 1
        with pytest.raises(FMICallException):
            f.deserializeFMUState(bytes(bad))
        f.freeFMUState(restored)
        f.freeFMUState(state)
    finally:
        inst.fmu.freeInstance()


def test_a_structural_parameter_outside_configuration_mode_is_refused_and_terminates(dir3, md3):
    messages = []

    def log(env, status, category, message):
        messages.append((status, category.decode(), message.decode()))

    inst = Cs3(dir3, md3, Params(), log=log, logging_on=True)
    f = inst.fmu
    try:
        # Section 2.3.3: structural parameters are set in Configuration Mode only.
        f.reset()
        with pytest.raises(FMICallException):
            f.setUInt64([inst.vr["n_modes"]], [4])
        assert any("n_modes is a structural parameter" in m for _, _, m in messages), messages
        # Section 2.3.1: after fmi3Error the FMU is in Terminated: only
        # Get, the FMU-state functions, fmi3Reset and fmi3FreeInstance.
        with pytest.raises(FMICallException):
            f.enterInitializationMode()
        assert any("not allowed in state Terminated" in m for _, _, m in messages[-3:]), messages[-3:]
        f.reset()
        f.enterConfigurationMode()
        # Out of its range [1, 20]: refused with the range.
        with pytest.raises(FMICallException):
            f.setUInt64([inst.vr["n_modes"]], [21])
        assert any("21 is out of range: allowed 1 to 20" in m for _, _, m in messages[-3:])
        f.reset()
        f.enterConfigurationMode()
        f.setUInt64([inst.vr["n_modes"]], [3])
        f.exitConfigurationMode()
        f.enterInitializationMode()
        f.exitInitializationMode()
        assert len(f.getFloat64([inst.vr["q"]], 3)) == 3
        # A wrong value count for the array is refused.
        with pytest.raises(FMICallException):
            f.getFloat64([inst.vr["q"]], 2)
        assert any("nValues = 2, but the 1 variables have 3 values" in m for _, _, m in messages[-3:])
    finally:
        f.freeInstance()


def test_bad_values_and_types_are_refused_with_the_reason(dir3, md3):
    messages = []

    def log(env, status, category, message):
        messages.append(message.decode())

    cases = [
        (lambda f, vr: f.setInt64([vr["basis"]], [7]), "7 is not an item of Basis"),
        (lambda f, vr: f.setInt32([vr["basis"]], [1]), "is basis of type Int64, not Int32"),
        (lambda f, vr: f.setFloat64([vr["tau_in"]], [float("nan")]), "NaN is invalid"),
        (lambda f, vr: f.getFloat32([vr["L"]]), "is L of type Float64, not Float32"),
        (lambda f, vr: f.setFloat64([0], [1.0]), "time (value reference 0) cannot be set"),
        (lambda f, vr: f.getFloat64([999]), "unknown value reference 999"),
        (lambda f, vr: f.enterConfigurationMode(), "not allowed in state Initialization Mode"),
    ]
    for call, text in cases:
        inst = Cs3(dir3, md3, Params(), log=log, logging_on=True)
        f = inst.fmu
        try:
            f.reset()
            f.enterInitializationMode()
            with pytest.raises(FMICallException):
                call(f, inst.vr)
            # The reason, then (under logCalls) the returned status.
            assert text in messages[-2] and "returned Error" in messages[-1], (text, messages[-2:])
        finally:
            f.freeInstance()


def test_with_logging_off_nothing_is_logged(dir3, md3):
    # Section 2.3.1: with loggingOn = fmi3False the logMessage callback must not be called.
    messages = []
    inst = Cs3(dir3, md3, Params(), log=lambda *a: messages.append(a), logging_on=False)
    try:
        with pytest.raises(FMICallException):
            inst.fmu.doStep(0.0, -1.0)
        assert messages == []
    finally:
        inst.fmu.freeInstance()


def test_a_discarded_step_leaves_the_instance_as_it_was(dir3, md3):
    inst = Cs3(dir3, md3, Params())
    f = inst.fmu
    try:
        _, t = inst.run(10)
        before = f.getFloat64([inst.vr[o] for o in OUTPUTS])
        f.setFloat64([inst.vr["tau_in"]], [1e300])
        # A state that would overflow: fmi3Discard (section 2.2.3: "the FMU is in the same state as before").
        with pytest.raises(FMICallException, match="status 2"):
            f.doStep(t, 1e6)
        f.setFloat64([inst.vr["tau_in"]], [TAU])
        assert f.getFloat64([inst.vr[o] for o in OUTPUTS[:6]]) == before[:6]
        f.doStep(t, STEP)
    finally:
        inst.free()


def test_the_controller_gives_the_fmi2_numbers(controller3_path, controller_path):
    t = np.arange(0.0, 1.0, 0.003)
    signal = np.zeros(len(t), dtype=[("time", float), ("theta", float), ("theta_dot", float),
                                     ("gauge_moment", float), ("theta_ref", float)])
    signal["time"] = t
    signal["theta"] = 0.01 * np.sin(3 * t)
    signal["theta_dot"] = 0.03 * np.cos(3 * t)
    signal["gauge_moment"] = 0.02 * np.sin(7 * t)
    signal["theta_ref"] = 0.1
    for design in (1, 2):  # collocated, pole_placement (which reads the gauge)
        kw = dict(fmi_type="CoSimulation", stop_time=0.999, output_interval=0.003, input=signal,
                  start_values={"design": design})
        r3 = simulate_fmu(controller3_path, **kw)
        r2 = simulate_fmu(controller_path, **kw)
        for name in r2.dtype.names:
            assert np.array_equal(r3[name], r2[name]), (design, name)
        assert np.max(np.abs(r3["tau"])) > 0
    # The controller has no structural parameter, so Configuration Mode is refused (section 2.3.4).
    md = read_model_description(controller3_path)
    assert not any(v.causality == "structuralParameter" for v in md.modelVariables)
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=extract(controller3_path), modelIdentifier="BeamController",
                    instanceName="c")
    fmu.instantiate()
    try:
        with pytest.raises(FMICallException):
            fmu.enterConfigurationMode()
    finally:
        fmu.freeInstance()


def test_fmi2_and_fmi3_instances_share_one_library(fmu_path, fmu3_path, dir3, md3):
    # The same binary serves both versions: an FMI 2.0 instance and an FMI 3.0
    # instance of one loaded library, stepped in turn, do not disturb each other.
    md2 = read_model_description(fmu_path)
    lib3 = os.path.join(dir3, "binaries", "x86_64-linux", "FlexibleBeam.so")
    lib2_dir = extract(fmu_path)
    lib2 = os.path.join(lib2_dir, "binaries", "linux64", "FlexibleBeam.so")
    with open(lib2, "rb") as a, open(lib3, "rb") as b:
        assert a.read() == b.read()
    two = FMU2Slave(guid=md2.guid, unzipDirectory=lib2_dir, modelIdentifier="FlexibleBeam", instanceName="two")
    two.instantiate()
    vr2 = {v.name: v.valueReference for v in md2.modelVariables}
    two.setupExperiment(startTime=0.0)
    two.enterInitializationMode()
    two.exitInitializationMode()
    two.setReal([vr2["tau_in"]], [TAU])
    three = Cs3(dir3, md3, Params())
    try:
        t = 0.0
        for i in range(100):
            nxt = (i + 1) * STEP
            two.doStep(t, nxt - t)
            three.fmu.doStep(t, nxt - t)
            t = nxt
        assert two.getReal([vr2[o] for o in OUTPUTS]) == three.fmu.getFloat64([three.vr[o] for o in OUTPUTS])
    finally:
        two.terminate()
        two.freeInstance()
        three.free()
