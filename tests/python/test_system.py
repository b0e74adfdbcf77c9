"""BeamController.fmu and BeamSystem.ssp (shared/spec/system.md): the
controller's contract, what it claims of its collocated gains checked
independently, the SSD against the SSP 1.0 schema that fmpy ships, three
masters (libcosim, fmpy, Ecos) against each other and against the
independent sampled-data reference, the default slew inside the linear
model's range, robustness on converged plants as the study in beam/ says,
any communication step, pole placement's convergence and observer, the
shapers, and refused input."""

import os
import pathlib
import zipfile

import fmpy
import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu
from lxml import etree

from cosim import COLUMNS, Unit, run_loop
from reference import Params
from sampled_reference import ControllerParams, SampledController, SampledPlant, spectral_radius

STEP = 0.003
STEPS = 8333  # 25 s, the system's default experiment
HUB = 0.5     # the system's motor and hub (kg.m2)

# The controller's interface (system.md): name -> (type, causality, variability, unit, start).
CONTRACT = {
    "L": ("Real", "parameter", "fixed", "m", 5.0),
    "EI": ("Real", "parameter", "fixed", "N.m2", 14.7917),
    "rho": ("Real", "parameter", "fixed", "kg/m", 0.27126),
    "tip_mass": ("Real", "parameter", "fixed", "kg", 0.0),
    "hub_inertia": ("Real", "parameter", "fixed", "kg.m2", 0.0),
    "n_modes": ("Integer", "parameter", "fixed", None, 2),
    "basis": ("Enumeration", "parameter", "fixed", None, 3),
    "zeta": ("Real", "parameter", "fixed", "1", 0.01),
    "gauge_position": ("Real", "parameter", "fixed", "m", 0.5),
    "design": ("Enumeration", "parameter", "fixed", None, 1),
    "zeta_c": ("Real", "parameter", "fixed", "1", 0.5),
    "omega_r": ("Real", "parameter", "fixed", "rad/s", 2.0),
    "observer_factor": ("Real", "parameter", "fixed", "1", 4.0),
    "sample_period": ("Real", "parameter", "fixed", "s", 0.003),
    "torque_limit": ("Real", "parameter", "fixed", "N.m", 1.0),
    "slew_time": ("Real", "parameter", "fixed", "s", 10.0),
    "shaper": ("Enumeration", "parameter", "fixed", None, 1),
    "theta": ("Real", "input", "continuous", "rad", 0.0),
    "theta_dot": ("Real", "input", "continuous", "rad/s", 0.0),
    "gauge_moment": ("Real", "input", "continuous", "N.m", 0.0),
    "r": ("Real", "input", "continuous", "N.m", 0.0),
    "theta_ref": ("Real", "input", "continuous", "rad", 0.0),
    "tau": ("Real", "output", "discrete", "N.m", None),
    "tip_deflection_est": ("Real", "output", "discrete", "m", None),
    "theta_set": ("Real", "output", "discrete", "rad", None),
    # Positioning (issue 22): integral action, the identified payload and
    # friction.
    "integral_factor": ("Real", "parameter", "fixed", "1", 0.05),
    "identify": ("Boolean", "parameter", "fixed", None, True),
    "payload_est": ("Real", "output", "discrete", "kg", None),
    "friction_est": ("Real", "output", "discrete", "N.m", None),
    "ki": ("Real", "calculatedParameter", "fixed", "N.m/(rad.s)", None),
    # The design loop's margins at the plant's input (issue 22).
    "gain_margin": ("Real", "calculatedParameter", "fixed", "1", None),
    "gain_reduction_margin": ("Real", "calculatedParameter", "fixed", "1", None),
    "phase_margin": ("Real", "calculatedParameter", "fixed", "deg", None),
}

GAINS = ["kp", "kd", "rate_filter", "omega_1", "zeta_1", "ki"]
# The structured law's numbers (0 for the other laws).
STRUCTURED = ["lead_zero", "lead_pole", "ppf_gain", "ppf_frequency", "ppf_damping", "gauge_feedthrough"]
MARGINS = ["gain_margin", "gain_reduction_margin", "phase_margin"]


def gains(controller_path, params: Params, c: ControllerParams = ControllerParams()):
    """The design's calculated parameters by name, as the FMU reports them."""
    unit = Unit(controller_path, "gains", {**design_values(params), **c.start_values()})
    names = GAINS + STRUCTURED
    values = dict(zip(names, unit.fmu.getReal([unit.vr(name) for name in names])))
    unit.free()
    return values


def design_values(p: Params):
    """The plant's parameters the controller's design model has: not the
    plant's own feedback, nor its accelerometer (the controller reads no
    acceleration), nor its hub's friction (unknown to the design)."""
    plant_only = ("control_enabled", "accelerometer_bandwidth", "hub_damping")
    return {k: v for k, v in p.start_values().items() if k not in plant_only}


def test_the_controller_validates_and_declares_the_spec_interface(controller_path):
    assert validate_fmu(controller_path) == []
    md = read_model_description(controller_path)
    assert md.coSimulation.modelIdentifier == "BeamController"
    assert md.coSimulation.canHandleVariableCommunicationStepSize
    variables = {v.name: v for v in md.modelVariables}
    for name, (type_, causality, variability, unit, start) in CONTRACT.items():
        v = variables[name]
        assert (v.type, v.causality, v.variability, v.unit) == (type_, causality, variability, unit), name
        if start is not None:
            assert type(start)(v.start) == start, name
    # The phase margin's degrees: radians times pi/180.
    deg = next(u for u in md.unitDefinitions if u.name == "deg").baseUnit
    assert (deg.rad, deg.m, deg.s) == (1, 0, 0) and deg.factor == pytest.approx(np.pi / 180, rel=1e-15)
    items = {t.name: [(i.name, int(i.value)) for i in t.items] for t in md.typeDefinitions}
    assert items["Design"] == [("collocated", 1), ("pole_placement", 2), ("structured", 3)]
    assert items["Shaper"] == [("none", 1), ("zv", 2), ("zvd", 3)]
    # No output depends on an input at the same communication point.
    outputs = ["tau", "tip_deflection_est", "theta_set", "payload_est", "friction_est"]
    assert {u.variable.name: u.dependencies for u in md.outputs} == {name: [] for name in outputs}
    assert [u.variable.name for u in md.initialUnknowns] == [
        *outputs, "set_point_gain", *GAINS[:3], "ki", *STRUCTURED, *GAINS[3:5], *MARGINS]


def test_the_collocated_gains_do_what_the_fmu_says(controller_path):
    # Checked here in physical coordinates, independently of the design's
    # modal search: kp = kd² / (4 zeta_c² J) (the rigid pair's damping); the
    # design loop has the first flexible mode the FMU reports (a pole at
    # omega_1 with zeta_1); the loop with its integral action meets the
    # spec's margins (gain x2 and x0.5, 30 degrees of lag) on physical
    # plants it does not know (system.md's robustness set: N up to 20,
    # payloads to 0.5 kg, both kinds of converged plant).
    for hub, filtered in ((0.0, True), (0.1, False), (0.5, False)):
        p = Params(hub_inertia=hub)
        g = gains(controller_path, p)
        kp, kd, rate_filter, omega_1, zeta_1 = (g[n] for n in GAINS[:5])
        J = p.rho * p.L**3 / 3 + p.hub_inertia
        assert kp == pytest.approx(kd**2 / (4 * 0.25 * J), rel=1e-12), hub
        assert (rate_filter > 0) == filtered, hub
        # The collocated loop's own first mode, without the integral action
        # (the gains' design does not see it).
        c = SampledController(p, ControllerParams(), {**g, "ki": 0.0})
        z = np.linalg.eigvals(c.loop_matrix(c.plant)).astype(complex)
        s = np.log(z) / STEP
        # The loop's pole nearest the reported one: the same to 1e-8
        # (eigenvalues of the same loop in other coordinates).
        want = complex(-zeta_1 * omega_1, omega_1 * np.sqrt(max(1 - zeta_1**2, 0)))
        assert np.min(np.abs(s - want)) < 1e-8 * omega_1, (hub, s, want)
        if hub == 0.5:
            # The margins allow zeta_c there.
            assert zeta_1 == pytest.approx(0.5, abs=1e-9)
        c = SampledController(p, ControllerParams(), g)
        for n, basis in ((2, "system"), (8, "system"), (20, "system"), (20, "clamped_payload")):
            for payload in (0.0, 0.2, 0.5):
                plant = SampledPlant(Params(hub_inertia=hub, n_modes=n, basis=basis, tip_mass=payload), STEP)
                g0 = c.loop_matrix(plant, 0.0)
                d = c.loop_matrix(plant, 1.0) - g0
                for k in (1.0, 2.0, 0.5, np.exp(-1j * np.radians(30.0))):
                    assert spectral_radius(g0 + d * k) < 1.0, (hub, n, basis, payload, k)


def test_the_margins_the_controller_reports_hold_on_the_reference_loop_and_in_co_simulation(
        fmu_path, controller_path):
    # BeamController's gain_margin, gain_reduction_margin and phase_margin:
    # the design loop broken at the plant's input. Checked on the
    # reference's own loop (sampled_reference.py, physical coordinates, the
    # input gain on its Gamma): stable just inside each margin, not just
    # outside; the phase lag as the complex gain exp(-i phi) there. Then
    # through the FMUs: the tests' master multiplies the command by 0.95
    # and 1.05 times the gain margin on its way to the plant.
    for hub in (0.0, 0.5):
        p = Params(hub_inertia=hub)
        unit = Unit(controller_path, "margins", design_values(p))
        margin, reduction, phase = unit.fmu.getReal(
            [unit.vr(n) for n in ("gain_margin", "gain_reduction_margin", "phase_margin")])
        unit.free()
        c = SampledController(p, ControllerParams(), gains(controller_path, p))

        def loop(k):
            plant = SampledPlant(p, STEP)
            plant.Gamma = plant.Gamma * k
            return c.loop_matrix(plant)

        g0 = loop(0.0)
        d = loop(1.0) - g0
        rho = lambda m: np.max(np.abs(np.linalg.eigvals(m)))  # noqa: E731
        # The bisection's 1e-12; 1e-6 of slack for the other coordinates.
        assert rho(g0 + d * margin * (1 - 1e-6)) < 1 <= rho(g0 + d * margin * (1 + 1e-6)), (hub, margin)
        # The integral action makes the loop conditionally stable: below
        # the gain reduction margin the rigid pair and the integral's pole
        # leave the unit circle.
        assert rho(g0 + d * reduction * (1 + 1e-6)) < 1 <= rho(g0 + d * reduction * (1 - 1e-6)), (hub, reduction)
        lag = lambda deg: rho(g0 + d * np.exp(-1j * np.radians(deg)))  # noqa: E731
        assert lag(phase - 1e-4) < 1 <= lag(phase + 1e-4), (hub, phase)
        # Measured: gain margins 49.6 and 47.1, gain reduction margins 0.07
        # and 0.07, phase margins 32.0 and 47.5 degrees (beam/tests/margins.rs);
        # the robustness set's worst in
        # `cargo run --release -p beam --example margins`.
        assert margin > 2 and reduction < 0.5 and phase > 30, (hub, margin, reduction, phase)
        late = {}
        for factor in (0.95, 1.05):
            rows = run_loop(fmu_path, controller_path, 3000, beam={"hub_inertia": hub},
                            controller={**design_values(p), "torque_limit": 1e6}, gain=factor * margin,
                            disturbance=lambda t: 0.01 if t < STEP else 0.0, warnings=[])
            t, theta = rows[:, COLUMNS["t"]], np.abs(rows[:, COLUMNS["theta"]])
            late[factor] = np.max(theta[t > 8]) / np.max(theta[t < 1])
        # Measured: 0.63 against 1.75 on the direct drive, 0.034 against
        # 1.7e6 on the hub.
        assert late[0.95] < 0.8 and late[1.05] > 1.5, (hub, late)


def test_pole_placements_set_point_gain_matches_the_reference(controller_path):
    for params in (Params(), Params(n_modes=3, tip_mass=0.5, hub_inertia=2.0)):
        c = ControllerParams(design="pole_placement")
        unit = Unit(controller_path, "gain", {**design_values(params), **c.start_values()})
        got = unit.fmu.getReal([unit.vr("set_point_gain")])[0]
        unit.free()
        want = SampledController(params, c).set_point_gain
        # Modal partial fractions against place_poles in physical coordinates:
        # 1e-12 relative measured.
        assert got == pytest.approx(want, rel=1e-10)


def ssp_schema():
    path = pathlib.Path(fmpy.__file__).parent / "ssp" / "schema" / "SystemStructureDescription.xsd"
    return etree.XMLSchema(etree.parse(str(path)))


def test_the_system_description_is_valid_ssp_and_connects_what_the_spec_says(ssp_path):
    with zipfile.ZipFile(ssp_path) as z:
        assert sorted(z.namelist()) == ["SystemStructure.ssd", "resources/BeamController.fmu",
                                        "resources/FlexibleBeam.fmu"]
        xml = z.read("SystemStructure.ssd")
    schema = ssp_schema()
    doc = etree.fromstring(xml)
    assert schema.validate(doc), schema.error_log
    ns = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
          "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
    components = {c.get("name"): c.get("source") for c in doc.iterfind(".//ssd:Component", ns)}
    assert components == {"beam": "resources/FlexibleBeam.fmu", "controller": "resources/BeamController.fmu"}
    connections = {(c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
                   for c in doc.iterfind(".//ssd:Connection", ns)}
    assert connections == {("beam", "theta", "controller", "theta"),
                           ("beam", "theta_dot", "controller", "theta_dot"),
                           ("beam", "gauge_moment", "controller", "gauge_moment"),
                           ("controller", "tau", "beam", "tau_in")}
    # No connectors of the system itself; every listed input is connected.
    assert doc.find("ssd:System/ssd:Connectors", ns) is None
    for c in doc.iterfind(".//ssd:Component", ns):
        for k in c.iterfind("ssd:Connectors/ssd:Connector", ns):
            if k.get("kind") == "input":
                assert any(e[2:] == (c.get("name"), k.get("name")) for e in connections)
    values = {(c.get("name"), p.get("name")): p[0].get("value")
              for c in doc.iterfind(".//ssd:Component", ns)
              for p in c.iterfind(".//ssv:Parameter", ns)}
    assert values[("beam", "control_enabled")] == "false"
    assert values[("controller", "theta_ref")] == "0.5" and values[("controller", "r")] == "0"
    assert values[("controller", "torque_limit")] == "1"
    assert values[("beam", "hub_inertia")] == values[("controller", "hub_inertia")] == "0.5"
    for name in ("L", "EI", "rho", "tip_mass", "n_modes", "zeta", "gauge_position"):
        assert values[("beam", name)] == values[("controller", name)], name
    # The schema is a real oracle: a connector of an unknown kind is caught.
    broken = etree.fromstring(xml)
    broken.find(".//ssd:Connector", ns).set("kind", "sometimes")
    assert not schema.validate(broken)


OBSERVED = ["theta", "tip_deflection", "tau", "tip_deflection_est", "theta_set"]


def run_libcosim(ssp_path, steps=STEPS, initial=None):
    """libcosim on the SSP (its bindings applied), with controller Real
    initial values set on top; rows of OBSERVED after each step."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_ssp_file(os.path.abspath(ssp_path))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    beam = execution.slave_index_from_instance_name("beam")
    controller = execution.slave_index_from_instance_name("controller")
    bv = {v.name.decode(): v.reference for v in execution.slave_variables(beam)}
    cv = {v.name.decode(): v.reference for v in execution.slave_variables(controller)}
    for name, value in (initial or {}).items():
        execution.real_initial_value(slave_index=controller, variable_reference=cv[name], value=value)
    rows = []
    for _ in range(steps):
        assert execution.step(step_count=1)
        rows.append(observer.last_real_values(beam, [bv["theta"], bv["tip_deflection"]])
                    + observer.last_real_values(controller, [cv[n] for n in OBSERVED[2:]]))
    # The step comes from the SSD's OSP annotation: 3 ms.
    assert execution.status().current_time == steps * 3_000_000
    return np.array(rows)


def run_fmpy(ssp_path):
    from fmpy.ssp.simulation import simulate_ssp

    class Parameter:
        def __init__(self, name, value):
            self.name, self.value = name, value

    class ParameterSet:
        # simulate_ssp ignores the SSD's bindings and takes this instead.
        parameters = [Parameter(f"{c}.hub_inertia", HUB) for c in ("beam", "controller")] + [
            Parameter("controller.theta_ref", 0.5)]

    r = simulate_ssp(ssp_path, stop_time=STEPS * STEP, step_size=STEP, parameter_set=ParameterSet())
    # simulate_ssp labels each row with the time at the start of its step.
    return np.column_stack([r["beam.theta"], r["beam.tip_deflection"], r["controller.tau"],
                            r["controller.tip_deflection_est"], r["controller.theta_set"]])[:STEPS]


def run_ecos(ssp_path):
    from ecospy.EcosSimulation import EcosSimulation
    rows = []
    with EcosSimulation(ssp_path=os.path.abspath(ssp_path), step_size=STEP) as sim:
        # Ecos applies the parameter sets of the name given to init.
        sim.init(parameter_set="default")
        for _ in range(STEPS):
            sim.step(1)
            rows.append([sim.get_real(f"{c}::{n}") for c, n in
                         [("beam", "theta"), ("beam", "tip_deflection")] + [("controller", n) for n in OBSERVED[2:]]])
        assert sim.get_time() == pytest.approx(STEPS * STEP, rel=1e-12)
        sim.terminate()
    return np.array(rows)


@pytest.fixture(scope="module")
def three_masters(ssp_path):
    return {"libcosim": run_libcosim(ssp_path), "fmpy": run_fmpy(ssp_path), "Ecos": run_ecos(ssp_path)}


@pytest.fixture(scope="module")
def system_reference(controller_path):
    p = Params(hub_inertia=HUB)
    c = ControllerParams()
    ref = SampledController(p, c, gains(controller_path, p, c))
    return ref.run(ref.plant, STEPS, theta_ref=0.5)


def test_three_masters_agree_and_match_the_independent_reference(three_masters, system_reference):
    libcosim = three_masters["libcosim"]
    peaks = np.max(np.abs(libcosim), axis=0)
    for master, rows in three_masters.items():
        # Neither unit's connected outputs see its inputs at the same
        # communication point, so every master makes the same calls with the
        # same values: the results are equal bit for bit.
        assert rows.shape == libcosim.shape, master
        assert np.array_equal(rows, libcosim), (master, np.max(np.abs(rows - libcosim) / peaks))
    ref = system_reference[1:, [1, 3, 4, 5, 6]]
    for j, name in enumerate(OBSERVED):
        err = np.max(np.abs(libcosim[:, j] - ref[:, j])) / peaks[j]
        # Modal coordinates, closed forms and Pade against physical
        # coordinates, quadrature and cont2discrete, the hub-driven estimate
        # as a first-order hold of the rate against a held acceleration:
        # 6e-13 of the peak measured at worst (the command); 1e-11 holds it.
        assert err <= 1e-11, f"{name}: {err:.2e}"


def test_the_default_slew_stays_in_the_linear_range_and_settles(system_reference, fmu_path, controller_path):
    # The system's slew on the converged plant (20 modes), 25 s: the tip
    # within 5 % of the length, the beam's rate under a quarter of the
    # hub-locked first frequency (1.0385 / 4), the command under the 1 N.m
    # limit; settled: the tip within 2 % of the slew of its place, and the
    # plant never warned.
    warnings = []
    rows = run_loop(fmu_path, controller_path, STEPS, beam={"hub_inertia": HUB, "n_modes": 20},
                    controller={"hub_inertia": HUB, "theta_ref": 0.5}, warnings=warnings)
    assert warnings == []
    L = 5.0
    tip = rows[:, COLUMNS["tip_position"]]
    deflection = np.abs(rows[:, COLUMNS["tip_deflection"]])
    command = np.abs(rows[:, COLUMNS["command"]])
    rate = np.abs(system_reference[:, 7])
    print(f"\nslew: peak |u(L)|/L {np.max(deflection) / L:.4f}, peak beam rate {np.max(rate):.4f} rad/s, "
          f"peak |tau| {np.max(command):.3f} N.m")
    assert np.max(deflection) < 0.05 * L
    assert np.max(rate) < 1.0385 / 4
    assert np.max(command) < 1.0
    settled = np.abs(tip - 0.5 * L) < 0.02 * 0.5 * L
    last_out = np.nonzero(~settled)[0][-1]
    settling = rows[last_out + 1, COLUMNS["t"]]
    print(f"      2 % settling time {settling:.2f} s")
    assert settling < 20.0


@pytest.mark.parametrize("hub", [0.0, HUB])
def test_robustness_the_co_simulation_holds_to_the_study(fmu_path, controller_path, hub):
    # The study in beam/ (the controller's documentation) on the converged
    # plant, 20 modes, with 0.5 kg the design does not know: the collocated
    # law stable (spectral radius below 1, checked here independently),
    # pole placement unstable. Co-simulated: the collocated slew settles, the
    # pole-placement loop grows until the command sits at the limit.
    plant = {"hub_inertia": hub, "n_modes": 20, "tip_mass": 0.5}
    design = Params(hub_inertia=hub)
    g = gains(controller_path, design)
    collocated = SampledController(design, ControllerParams(), g)
    converged = SampledPlant(Params(hub_inertia=hub, n_modes=20, tip_mass=0.5), STEP)
    assert spectral_radius(collocated.loop_matrix(converged)) < 1.0
    pole = SampledController(design, ControllerParams(design="pole_placement"))
    assert spectral_radius(pole.loop_matrix(converged)) > 1.0
    steps = 8333
    stable = run_loop(fmu_path, controller_path, steps, beam=plant,
                      controller={"hub_inertia": hub, "theta_ref": 0.05})
    deflection = np.abs(stable[:, COLUMNS["tip_deflection"]])
    assert np.max(deflection[-1000:]) < 0.2 * np.max(deflection), hub
    unstable = run_loop(fmu_path, controller_path, steps, beam=plant,
                        controller={"hub_inertia": hub, "theta_ref": 0.05, "design": 2})
    command = np.abs(unstable[:, COLUMNS["command"]])
    assert np.mean(command[-1000:] == 1.0) > 0.5, hub


def test_any_communication_step(controller_path):
    # fmpy's simulate_fmu shortens the last step of a run that is not a
    # whole number of periods (the case: 1.0 s at 3 ms).
    simulate_fmu(controller_path, stop_time=1.0)
    # A third of a period at a time gives the commands of one period at a
    # time at the sample points (the inputs held between samples).
    signal = np.array([(t, 0.01 * np.sin(3 * t), 0.02 * np.cos(4 * t), 0.5)
                       for t in np.arange(0, 1.2, STEP / 3)],
                      dtype=[("time", float), ("theta", float), ("theta_dot", float), ("theta_ref", float)])
    fine = simulate_fmu(controller_path, stop_time=1.2, step_size=STEP / 3, output_interval=STEP / 3,
                        input=signal, output=["tau"])
    coarse = simulate_fmu(controller_path, stop_time=1.2, step_size=STEP, output_interval=STEP,
                          input=signal[::3], output=["tau"])
    n = len(coarse) - 1
    assert np.array_equal(fine["tau"][: 3 * n : 3], coarse["tau"][:n])


def test_pole_placement_converges_to_the_continuous_closed_loop_at_first_order(fmu_path, controller_path):
    stop = 2.7
    differences = []
    for T in (0.003, 0.001, 0.0003):
        steps = int(round(stop / T))
        rows = run_loop(fmu_path, controller_path, steps, step=T,
                        controller={"r": 0.1, "sample_period": T, "design": 2, "torque_limit": 10.0})
        monolithic = simulate_fmu(fmu_path, start_values={"tau_in": 0.1, "control_enabled": True},
                                  stop_time=steps * T, output_interval=T, output=["tip_position"])
        tip = rows[:, COLUMNS["tip_position"]]
        ref = monolithic["tip_position"]
        assert len(ref) == len(tip)
        differences.append(np.max(np.abs(tip - ref)) / np.max(np.abs(ref)))
    print("co-simulated against continuous closed loop, of the peak:", differences)
    # Measured 4.3e-2, 1.4e-2, 4.2e-3: ratios 3.0 and 3.3, those of T (first order).
    assert differences[0] < 6e-2
    assert 2.5 < differences[0] / differences[1] < 3.5
    assert 2.8 < differences[1] / differences[2] < 3.8


def test_the_observer_loses_an_unknown_torque_pulse_and_recovers_at_its_rate(fmu_path, controller_path):
    # The thesis step (r = 0.1 N.m) under pole placement, with a 0.05 N.m
    # pulse the controller does not know on its way to the plant.
    pulse = lambda t: 0.05 if 1.0 <= t < 1.1 else 0.0  # noqa: E731
    # The thesis's model on both sides (its clamped-free shapes).
    controller = {"r": 0.1, "design": 2, "slew_time": 0.0, "torque_limit": 10.0, "basis": 1}
    rows = run_loop(fmu_path, controller_path, 1500, beam={"basis": 1}, controller=controller, disturbance=pulse)
    t = rows[:, COLUMNS["t"]]
    error = np.abs(rows[:, COLUMNS["estimate"]] - rows[:, COLUMNS["tip_deflection"]])
    before, during = error[t < 1.0], error[(t >= 1.0) & (t < 1.2)]
    assert np.max(before) < 1e-12, "the estimate is exact until the pulse"
    assert np.max(during) > 1e-3, "the pulse makes the estimate leave the true deflection"
    # After the pulse the error is a free response of the observer
    # (separation): a sum of its modes, the slowest of which, the rigid pair
    # at 4 omega_r (4 = observer_factor), decays as exp(-4 zeta_c omega_r t)
    # = exp(-4 t) and oscillates at 6.9 rad/s. Its envelope over windows of
    # half that period (0.45 s) falls at that rate: measured 4.26, 3.97,
    # 3.95, 3.96, 3.96, 3.96 per second.
    c = SampledController(Params(basis="clamped_free"), ControllerParams(design="pole_placement"))
    slowest = np.min(-np.log(np.abs(c.observer_poles)) / STEP)  # 1/s
    windows = [np.max(error[(t >= a) & (t < a + 0.45)]) for a in np.arange(1.2, 4.05, 0.45)]
    slopes = -np.diff(np.log(windows)) / 0.45
    assert np.all(slopes > 0.95 * slowest), (slopes, slowest)
    assert np.all(np.abs(slopes[1:] - slowest) < 0.03 * slowest), (slopes, slowest)
    assert windows[-1] < 1e-4 * np.max(during)


def test_pole_placement_through_the_gauge_matches_the_reference(fmu_path, controller_path):
    # The observer reads the gauge moment, which sees the torque directly:
    # sampled before the command changes (cosim.py reads the sensors before
    # it sets the torque), as the reference does. With the design model as
    # plant the estimate is exact, so the reference's own (place_poles)
    # observer gain gives the same loop.
    c = ControllerParams(design="pole_placement", slew_time=4.0, torque_limit=10.0)
    p = Params(hub_inertia=HUB)
    rows = run_loop(fmu_path, controller_path, 2000, beam={"hub_inertia": HUB},
                    controller={"hub_inertia": HUB, "theta_ref": 0.1, **c.start_values()})
    ref = SampledController(p, c).run(SampledPlant(p, STEP), 2000, theta_ref=0.1)
    for col, j in (("tip_deflection", 3), ("command", 4), ("estimate", 5)):
        peak = np.max(np.abs(ref[:, j]))
        err = np.max(np.abs(rows[:, COLUMNS[col]] - ref[:, j])) / peak
        # 1e-11 of the peak measured.
        assert err < 1e-9, (col, err)


def ring_about_slow_motion(t, u, start, period):
    """The residual vibration: the largest |u - ubar| on [start, end], ubar
    u's centred moving average over one period (an odd number of samples)."""
    u = u[t >= start]
    width = 2 * int(round(period / STEP / 2)) + 1
    mean = np.convolve(u, np.ones(width) / width, mode="valid")
    return np.max(np.abs(u[width // 2: width // 2 + len(mean)] - mean))


def test_the_shapers_on_a_lightly_damped_loop(fmu_path, controller_path):
    # Without a hub the collocated feedback damps the first flexible mode by
    # little: a 0.02 rad slew in 2 s rings after it. The residual vibration
    # (the ring about the slow motion, on one window for the three: from the
    # latest shaped set-point's rest, ZVD's) with each shaper, on the design
    # model and with 0.2 kg it does not know, co-simulated.
    table = {}
    for tip_mass in (0.0, 0.2):
        runs = {}
        for shaper in ("none", "zv", "zvd"):
            c = ControllerParams(slew_time=2.0, shaper=shaper)
            rows = run_loop(fmu_path, controller_path, 2500, beam={"tip_mass": tip_mass, "n_modes": 8},
                            controller={**c.start_values(), "theta_ref": 0.02})
            unit = Unit(controller_path, "probe", c.start_values())
            w1, z1 = unit.fmu.getReal([unit.vr("omega_1"), unit.vr("zeta_1")])
            unit.free()
            period = 2 * np.pi / (w1 * np.sqrt(1 - z1**2))
            impulses_end = {"none": 0.0, "zv": period / 2, "zvd": period}[shaper]
            runs[shaper] = (rows, 2.0 + impulses_end + 2 * STEP, period)
        start = max(end for _, end, _ in runs.values())
        for shaper, (rows, _, period) in runs.items():
            t = rows[:, COLUMNS["t"]]
            table[tip_mass, shaper] = ring_about_slow_motion(t, rows[:, COLUMNS["tip_deflection"]], start, period)
    print("\nresidual vibration (m):", {k: f"{v:.2e}" for k, v in table.items()})
    # Measured, of the unshaped: ZV 1.1 %, ZVD 0.33 % on the design model;
    # ZV 25 %, ZVD 7.3 % with 0.2 kg (the ZVD is robust to the payload's
    # frequency error).
    for tip_mass in (0.0, 0.2):
        none = table[tip_mass, "none"]
        assert table[tip_mass, "zvd"] < 0.15 * none, tip_mass
        assert table[tip_mass, "zv"] < 0.5 * none, tip_mass
    assert table[0.0, "zv"] < 0.03 * table[0.0, "none"]


def test_refused_input(controller_path, capfd):
    # Bad parameters, named with their value when the controller is designed.
    for name, value in (("sample_period", 0.0), ("observer_factor", -1.0), ("torque_limit", float("inf")),
                        ("zeta_flex", 1.0), ("n_modes", 0), ("slew_time", -1.0), ("gauge_position", 6.0),
                        ("integral_factor", -0.1)):
        with pytest.raises(FMICallException):
            Unit(controller_path, "bad", {name: value})
        assert f"parameter {name} = " in capfd.readouterr().out, name
    # An Enumeration value that is not an item: refused when set, naming the items.
    for name, value in (("design", 4), ("shaper", 0)):
        with pytest.raises(FMICallException):
            Unit(controller_path, "bad", {name: value})
        out = capfd.readouterr().out
        assert str(value) in out and ("collocated" in out or "zvd" in out), out


def test_a_command_beyond_the_torque_limit_is_clipped(fmu_path, controller_path):
    # A step set-point (slew_time 0) of 0.5 rad asks kp 0.5 = 0.64 N.m of the
    # collocated law (with the system's hub): clipped to 0.25, never refused.
    c = ControllerParams(torque_limit=0.25, slew_time=0.0)
    p = Params(hub_inertia=HUB)
    rows = run_loop(fmu_path, controller_path, 600, beam={"hub_inertia": HUB},
                    controller={"theta_ref": 0.5, "hub_inertia": HUB, **c.start_values()})
    command = rows[:, COLUMNS["command"]]
    assert np.max(np.abs(command)) == 0.25
    ref = SampledController(p, c, gains(controller_path, p, c)).run(SampledPlant(p, STEP), 600, theta_ref=0.5)
    assert np.max(np.abs(command - ref[:, 4])) <= 1e-12


def test_the_structured_law_in_co_simulation_matches_the_reference(fmu_path, controller_path):
    # BeamController's structured design (the direct drive's law, its
    # design model N = 4 in the system basis) slewing a plant it was not
    # designed on (the converged clamped-payload plant, 20 modes, of the
    # robustness set, 0.2 kg it does not know; on truncated clamped bases
    # the law meets their artefact modes and chatters) against
    # the independent sampled loop of sampled_reference.py with the law's
    # numbers as the FMU reports them, and its margins there: the
    # structured loop's own spectral radius below 1.
    design = Params(hub_inertia=0.0)
    c = ControllerParams(design="structured")
    controller = {**design_values(design), **c.start_values(), "n_modes": 4, "basis": 3, "theta_ref": 0.5}
    unit = Unit(controller_path, "gains", controller)
    names = GAINS + STRUCTURED
    g = dict(zip(names, unit.fmu.getReal([unit.vr(n) for n in names])))
    unit.free()
    assert g["lead_zero"] > 0 and g["ppf_gain"] > 0 and g["ki"] > 0
    plant = Params(hub_inertia=0.0, n_modes=20, tip_mass=0.2)
    steps = 5000
    rows = run_loop(fmu_path, controller_path, steps, beam={"n_modes": 20, "tip_mass": 0.2}, controller=controller)
    ref = SampledController(design, c, g)
    want = ref.run(SampledPlant(plant, STEP), steps, theta_ref=0.5)
    command = rows[:, COLUMNS["command"]]
    err = np.max(np.abs(command - want[:, 4])) / np.max(np.abs(command))
    # Modal against physical coordinates at 20 modes (the physical mass
    # and stiffness matrices' conditioning), the law sampled by the matrix
    # exponential against cont2discrete: measured 6.4e-10 of the peak.
    assert err < 2e-9, err
    theta = rows[:, COLUMNS["theta"]]
    assert np.max(np.abs(theta - want[:, 1])) < 2e-9 * np.max(np.abs(theta))
    assert spectral_radius(ref.loop_matrix(SampledPlant(plant, STEP))) < 1.0


def test_the_controller_identifies_the_payload_and_friction_in_co_simulation(fmu_path, controller_path):
    # The default slew on 12 modes with 0.3 kg and 0.01 N.m of hub friction
    # the controller does not know: payload_est and friction_est are 0
    # during the slew and, once it is over, the plant's own (the oracle is
    # the plant's parameters; measured 0.294 kg and 0.0117 N.m on the direct
    # drive in beam/tests/positioning.rs; here the FMU's clamped-payload
    # plant); the slew back uses them.
    controller = {"n_modes": 4, "basis": 3, "design": 3}
    steps = 6667  # 20 s
    rows = run_loop(fmu_path, controller_path, steps,
                    beam={"n_modes": 12, "tip_mass": 0.3, "hub_friction": 0.01},
                    controller=controller, set_point=lambda t: 0.5,
                    outputs=("payload_est", "friction_est"))
    t = rows[:, COLUMNS["t"]]
    payload, friction = rows[:, 7], rows[:, 8]
    assert np.all(payload[t < 10.0] == 0.0) and np.all(friction[t < 10.0] == 0.0)
    assert payload[-1] == pytest.approx(0.3, rel=0.03), payload[-1]
    assert friction[-1] == pytest.approx(0.01, rel=0.2), friction[-1]
