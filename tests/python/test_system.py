"""BeamController.fmu and BeamSystem.ssp (shared/spec/system.md): the
controller's contract, the SSD against the SSP 1.0 schema that fmpy ships,
three masters (libcosim, fmpy, Ecos) against each other and against the
independent sampled-data reference, convergence to the continuous closed loop
as the sample period shrinks, the slew, the observer at work, robustness as
the study in beam/ predicts it, and refused input."""

import os
import pathlib
import shutil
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
from sampled_reference import ControllerParams, SampledController

STEP = 0.003
STEPS = 2000  # 6 s, the system's default experiment

# The controller's interface (system.md): name -> (type, causality, variability, unit, start).
CONTRACT = {
    "L": ("Real", "parameter", "fixed", "m", 5.0),
    "EI": ("Real", "parameter", "fixed", "N.m2", 14.7917),
    "rho": ("Real", "parameter", "fixed", "kg/m", 0.27126),
    "tip_mass": ("Real", "parameter", "fixed", "kg", 0.0),
    "hub_inertia": ("Real", "parameter", "fixed", "kg.m2", 0.0),
    "n_modes": ("Integer", "parameter", "fixed", None, 2),
    "zeta": ("Real", "parameter", "fixed", "1", 0.01),
    "zeta_c": ("Real", "parameter", "fixed", "1", 0.5),
    "omega_r": ("Real", "parameter", "fixed", "rad/s", 2.0),
    "sample_period": ("Real", "parameter", "fixed", "s", 0.003),
    "observer_factor": ("Real", "parameter", "fixed", "1", 4.0),
    "torque_limit": ("Real", "parameter", "fixed", "N.m", 10.0),
    "theta": ("Real", "input", "continuous", "rad", 0.0),
    "theta_dot": ("Real", "input", "continuous", "rad/s", 0.0),
    "root_moment": ("Real", "input", "continuous", "N.m", 0.0),
    "r": ("Real", "input", "continuous", "N.m", 0.0),
    "theta_ref": ("Real", "input", "continuous", "rad", 0.0),
    "tau": ("Real", "output", "discrete", "N.m", None),
    "tip_deflection_est": ("Real", "output", "discrete", "m", None),
}


def test_the_controller_validates_and_declares_the_spec_interface(controller_path):
    assert validate_fmu(controller_path) == []
    md = read_model_description(controller_path)
    assert md.coSimulation.modelIdentifier == "BeamController"
    variables = {v.name: v for v in md.modelVariables}
    for name, (type_, causality, variability, unit, start) in CONTRACT.items():
        v = variables[name]
        assert (v.type, v.causality, v.variability, v.unit) == (type_, causality, variability, unit), name
        if start is not None:
            assert type(start)(v.start) == start, name
    # No output depends on an input at the same communication point.
    assert {u.variable.name: u.dependencies for u in md.outputs} == {"tau": [], "tip_deflection_est": []}
    assert [u.variable.name for u in md.initialUnknowns] == ["tau", "tip_deflection_est", "set_point_gain"]


def test_the_controllers_set_point_gain_matches_the_reference(controller_path):
    for params in (Params(), Params(n_modes=3, tip_mass=0.5, hub_inertia=2.0)):
        unit = Unit(controller_path, "gain", {k: v for k, v in params.start_values().items()
                                              if k != "control_enabled"})
        got = unit.fmu.getReal([unit.vr("set_point_gain")])[0]
        unit.free()
        want = SampledController(params).set_point_gain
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
                           ("beam", "root_moment", "controller", "root_moment"),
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
    for name in ("L", "EI", "rho", "tip_mass", "hub_inertia", "n_modes", "zeta"):
        assert values[("beam", name)] == values[("controller", name)], name
    # The schema is a real oracle: a connector of an unknown kind is caught.
    broken = etree.fromstring(xml)
    broken.find(".//ssd:Connector", ns).set("kind", "sometimes")
    assert not schema.validate(broken)


def run_libcosim(ssp_path):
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
    rows = []
    for _ in range(STEPS):
        assert execution.step(step_count=1)
        rows.append(observer.last_real_values(beam, [bv["theta"], bv["tip_deflection"]])
                    + observer.last_real_values(controller, [cv["tau"], cv["tip_deflection_est"]]))
    # The step comes from the SSD's OSP annotation: 3 ms.
    assert execution.status().current_time == STEPS * 3_000_000
    return np.array(rows)


def run_fmpy(ssp_path):
    from fmpy.ssp.simulation import simulate_ssp

    class Parameter:
        def __init__(self, name, value):
            self.name, self.value = name, value

    class ParameterSet:
        # simulate_ssp ignores the SSD's bindings and takes this instead.
        parameters = [Parameter("controller.theta_ref", 0.5)]

    r = simulate_ssp(ssp_path, stop_time=STEPS * STEP, step_size=STEP, parameter_set=ParameterSet())
    # simulate_ssp labels each row with the time at the start of its step.
    return np.column_stack([r["beam.theta"], r["beam.tip_deflection"], r["controller.tau"],
                            r["controller.tip_deflection_est"]])[:STEPS]


def run_ecos(ssp_path):
    from ecospy.EcosSimulation import EcosSimulation
    rows = []
    with EcosSimulation(ssp_path=os.path.abspath(ssp_path), step_size=STEP) as sim:
        # Ecos applies the parameter sets of the name given to init.
        sim.init(parameter_set="default")
        for _ in range(STEPS):
            sim.step(1)
            rows.append([sim.get_real(name) for name in ("beam::theta", "beam::tip_deflection",
                                                          "controller::tau", "controller::tip_deflection_est")])
        assert sim.get_time() == pytest.approx(STEPS * STEP, rel=1e-12)
        sim.terminate()
    return np.array(rows)


@pytest.fixture(scope="module")
def three_masters(ssp_path):
    return {"libcosim": run_libcosim(ssp_path), "fmpy": run_fmpy(ssp_path), "Ecos": run_ecos(ssp_path)}


def test_three_masters_agree_and_match_the_independent_reference(three_masters):
    names = ["theta", "tip_deflection", "tau", "tip_deflection_est"]
    libcosim = three_masters["libcosim"]
    peaks = np.max(np.abs(libcosim), axis=0)
    for master, rows in three_masters.items():
        # Neither unit's connected outputs see its inputs at the same
        # communication point, so every master makes the same calls with the
        # same values: the results are equal bit for bit.
        assert rows.shape == libcosim.shape, master
        assert np.array_equal(rows, libcosim), (master, np.max(np.abs(rows - libcosim) / peaks))
    c = SampledController(Params())
    ref = c.run(c.plant, STEPS, theta_ref=0.5)[1:, [1, 3, 4, 5]]
    for j, name in enumerate(names):
        err = np.max(np.abs(libcosim[:, j] - ref[:, j])) / peaks[j]
        # Modal coordinates, Pade and partial fractions against physical
        # coordinates, cont2discrete and place_poles: 3e-13 of the peak
        # measured, with the command at the torque limit for the first
        # second; 1e-11 holds it.
        assert err <= 1e-11, f"{name}: {err:.2e}"
    # The slew starts at the torque limit: clipped, never refused.
    assert np.max(np.abs(libcosim[:, 2])) == 10.0


def test_theta_settles_at_theta_ref_and_the_vibration_is_damped(fmu_path, controller_path):
    rows = run_loop(fmu_path, controller_path, 5000, controller={"theta_ref": 0.5})  # 15 s
    theta, deflection = rows[:, COLUMNS["theta"]], rows[:, COLUMNS["tip_deflection"]]
    # The rigid pair decays as exp(-zeta_c omega_r t) = exp(-t): e^-15 left after 15 s.
    assert abs(theta[-1] - 0.5) < 1e-5
    peak = np.max(np.abs(deflection))
    assert np.max(np.abs(deflection[-500:])) < 1e-5 * peak


def test_the_thesis_step_converges_to_the_continuous_closed_loop_at_first_order(fmu_path, controller_path):
    stop = 2.7
    differences = []
    for T in (0.003, 0.001, 0.0003):
        steps = int(round(stop / T))
        rows = run_loop(fmu_path, controller_path, steps, step=T, controller={"r": 0.1, "sample_period": T})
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
    pulse = lambda t: 0.05 if 1.0 <= t < 1.1 else 0.0  # noqa: E731
    rows = run_loop(fmu_path, controller_path, 1500, controller={"theta_ref": 0.5}, disturbance=pulse)
    t = rows[:, COLUMNS["t"]]
    error = np.abs(rows[:, COLUMNS["estimate"]] - rows[:, COLUMNS["tip_deflection"]])
    before, during = error[t < 1.0], error[(t >= 1.0) & (t < 1.2)]
    assert np.max(before) < 1e-12, "the estimate is exact until the pulse"
    assert np.max(during) > 1e-3, "the pulse makes the estimate leave the true deflection"
    # After the pulse the error is a free response of the observer
    # (separation): a sum of its modes, the slowest of which, the rigid pair
    # at 4 omega_r (4 = observer_factor), decays as exp(-4 zeta_c omega_r t),
    # and shows in the deflection through the observer's coupled eigenvectors.
    # The envelope over 0.25 s windows falls at least at that rate, and at
    # that rate once the faster modes are gone (measured 6.2, 6.2, 3.8, 4.2
    # per second against 4.0).
    c = SampledController(Params())
    slowest = np.min(-np.log(np.abs(c.observer_poles)) / STEP)  # 1/s
    windows = [np.max(error[(t >= a) & (t < a + 0.25)]) for a in np.arange(1.25, 2.5, 0.25)]
    slopes = -np.diff(np.log(windows)) / 0.25
    assert np.all(slopes > 0.9 * slowest), (slopes, slowest)
    assert abs(slopes[-1] - slowest) < 0.15 * slowest, (slopes, slowest)
    assert windows[-1] < 1e-2 * np.max(during)


def test_robustness_a_stable_case_settles_and_an_unstable_one_grows_to_the_torque_limit(fmu_path, controller_path):
    # From the study in beam/robustness.rs (the controller's documentation):
    # the default design against a plant with one more mode: spectral radius
    # 1.40; collocated sensors, observer x0.25, zeta_flex 0.1 against three
    # more modes: 0.99966.
    nominal = run_loop(fmu_path, controller_path, 2000, controller={"theta_ref": 0.5})
    unstable = run_loop(fmu_path, controller_path, 2000, beam={"n_modes": 3},
                        controller={"theta_ref": 0.5})
    command = unstable[:, COLUMNS["command"]]
    deflection = np.abs(unstable[:, COLUMNS["tip_deflection"]])
    # It grows (by 1.40 a sample) until the command saturates, then keeps the
    # torque at the limit with a deflection many times the nominal slew's,
    # while the nominal loop is settling (its command under 2 % of the limit).
    assert np.mean(np.abs(command[-500:]) == 10.0) > 0.9, "saturated"
    assert np.max(deflection[-500:]) > 10 * np.max(np.abs(nominal[:, COLUMNS["tip_deflection"]]))
    assert np.max(np.abs(nominal[-500:, COLUMNS["command"]])) < 0.02 * 10.0

    robust = {"theta_ref": 0.5, "use_root_moment": False, "observer_factor": 0.25, "zeta_flex": 0.1}
    stable = run_loop(fmu_path, controller_path, 10000, beam={"n_modes": 5}, controller=robust)  # 30 s
    theta = stable[:, COLUMNS["theta"]]
    deflection = np.abs(stable[:, COLUMNS["tip_deflection"]])
    assert abs(theta[-1] - 0.5) < 1e-3
    assert np.max(deflection[-1000:]) < 1e-2 * np.max(deflection)
    assert np.max(np.abs(stable[:, COLUMNS["command"]][-1000:])) < 0.01


def test_refused_input(controller_path, capfd):
    # A step that is not a whole number of sample periods: refused, naming both.
    unit = Unit(controller_path, "steps")
    with pytest.raises(FMICallException):
        unit.fmu.doStep(0.0, 0.004)
    out = capfd.readouterr().out
    assert "communicationStepSize = 0.004 is not a whole multiple of sample_period = 0.003" in out
    unit.fmu.doStep(0.0, 0.006)  # two samples: fine
    unit.free()
    # Bad parameters, named with their value when the controller is designed.
    for name, value in (("sample_period", 0.0), ("observer_factor", -1.0), ("torque_limit", float("inf")),
                        ("zeta_flex", 1.0), ("n_modes", 0)):
        with pytest.raises(FMICallException):
            Unit(controller_path, "bad", {name: value})
        assert f"parameter {name} = " in capfd.readouterr().out, name


def test_a_command_beyond_the_torque_limit_is_clipped(fmu_path, controller_path):
    rows = run_loop(fmu_path, controller_path, 300, controller={"theta_ref": 0.5, "torque_limit": 0.25})
    command = rows[:, COLUMNS["command"]]
    assert np.max(np.abs(command)) == 0.25
    c = SampledController(Params(), ControllerParams(torque_limit=0.25))
    ref = c.run(c.plant, 300, theta_ref=0.5)
    assert np.max(np.abs(command - ref[:, 4])) <= 1e-12
