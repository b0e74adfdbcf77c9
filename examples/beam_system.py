"""Running BeamSystem.ssp (FlexibleBeam as the plant, BeamController as its
digital controller) and reading what a control engineer decides by, for the
main job's slew (system_slew.py) and the design study (sweep.py --system).

Two masters run the same SSP: libcosim (libcosimpy), which applies the
SSD's parameter bindings but not Enumeration variables (design, shaper,
basis keep their defaults there), and fmpy's simulate_ssp, which ignores the
bindings: `run_fmpy` hands it the SSD's own bindings, typed, with the
overrides on top, so both run the same system.
"""

import math
import os

import numpy as np

STEP = 0.003
L = 5.0


def bindings(ssp):
    """The SSD's inline parameter bindings as {"component.variable": value},
    typed (fmpy's reader gives the values as text)."""
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(str(ssp))
    values = {}
    for component in ssd.system.elements:
        for binding in component.parameterBindings:
            for parameter_set in binding.parameterValues:
                for p in parameter_set.parameters:
                    if p.type == "Real":
                        value = float(p.value)
                    elif p.type == "Boolean":
                        value = 1.0 if p.value in ("true", "1") else 0.0
                    else:
                        value = int(p.value)
                    values[f"{component.name}.{p.name}"] = value
    return values


class _Parameter:
    def __init__(self, name, value):
        self.name, self.value = name, value


class _ParameterSet:
    def __init__(self, values):
        self.parameters = [_Parameter(n, v) for n, v in values.items()]


def run_fmpy(ssp, stop_time, overrides=None):
    """fmpy's simulate_ssp on the system with its bindings and `overrides`
    ({"component.variable": value}; Enumerations by value). Rows are
    labelled with the time at the start of their step, as simulate_ssp
    does; the result is shifted to the end of each step, like libcosim's."""
    from fmpy.ssp.simulation import simulate_ssp

    values = {**bindings(ssp), **(overrides or {})}
    r = simulate_ssp(str(ssp), stop_time=stop_time, step_size=STEP, parameter_set=_ParameterSet(values))
    steps = int(round(stop_time / STEP))
    out = {name.replace("beam.", "beam::").replace("controller.", "controller::"): r[name][:steps]
           for name in r.dtype.names if name != "time"}
    out["time"] = (np.arange(steps) + 1) * STEP
    return out


def run_libcosim(ssp, stop_time, real_overrides=None):
    """libcosim on the system (bindings applied), with controller Real
    initial values set on top ({"variable": value})."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_ssp_file(os.path.abspath(str(ssp)))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    index = {name: execution.slave_index_from_instance_name(name) for name in ("beam", "controller")}
    refs = {name: {v.name.decode(): v.reference for v in execution.slave_variables(i)} for name, i in index.items()}
    for name, value in (real_overrides or {}).items():
        execution.real_initial_value(slave_index=index["controller"], variable_reference=refs["controller"][name],
                                     value=value)
    beam_names = ["theta", "theta_dot", "tip_position", "tip_deflection", "beam_rate", "envelope"]
    controller_names = ["tau", "tip_deflection_est", "theta_set"]
    steps = int(round(stop_time / STEP))
    rows = []
    for _ in range(steps):
        execution.step(step_count=1)
        rows.append(observer.last_real_values(index["beam"], [refs["beam"][n] for n in beam_names])
                    + observer.last_real_values(index["controller"], [refs["controller"][n] for n in controller_names]))
    rows = np.array(rows)
    out = {f"beam::{n}": rows[:, i] for i, n in enumerate(beam_names)}
    out.update({f"controller::{n}": rows[:, len(beam_names) + i] for i, n in enumerate(controller_names)})
    out["time"] = (np.arange(steps) + 1) * STEP
    return out


def rate_limit(values):
    """The plant's validity limit of the beam's rate (rad/s), from its
    parameters: a quarter of the hub-locked first frequency, the first root
    of 1 + cos x cosh x + mu x (cos x sinh x - sin x cosh x) = 0."""
    from scipy import optimize

    length = values.get("beam.L", L)
    rho = values.get("beam.rho", 0.27126)
    ei = values.get("beam.EI", 14.7917)
    mu = values.get("beam.tip_mass", 0.0) / (rho * length)
    f = lambda x: np.cos(x) + 1 / np.cosh(x) + mu * x * (np.cos(x) * np.tanh(x) - np.sin(x))  # noqa: E731
    lam = optimize.brentq(f, 1e-9, np.pi, xtol=1e-15)
    return lam**2 / length**2 * math.sqrt(ei / rho) / 4


def deflection_limit(values):
    """The plant's validity limit of |u(L)| (m), from its parameters: the tip
    deflection of the quasi-static shape whose tip slope psi makes the
    small-slope kinematics err by 1 % ((1 + psi^2)^(-3/2) = 0.99), psi L
    (11/120 + mu/3) / (1/8 + mu/2) (0.060 L without a payload)."""
    length = values.get("beam.L", L)
    rho = values.get("beam.rho", 0.27126)
    mu = values.get("beam.tip_mass", 0.0) / (rho * length)
    psi = math.sqrt(0.99 ** (-2 / 3) - 1)
    return psi * length * (11 / 120 + mu / 3) / (1 / 8 + mu / 2)


def design_mode(ssp, values):
    """The design loop's first flexible mode (omega_1 rad/s, zeta_1) of the
    system's controller under `values` ({"component.variable": value}: the
    bindings and any overrides): BeamController's calculated parameters,
    read through fmpy from the FMU inside the SSP."""
    import tempfile
    import zipfile

    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    with zipfile.ZipFile(ssp) as z, tempfile.TemporaryDirectory() as tmp:
        fmu = z.extract("resources/BeamController.fmu", tmp)
        md = read_model_description(fmu)
        unit = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu), modelIdentifier=md.coSimulation.modelIdentifier,
                         instanceName="design")
        variables = {v.name: v for v in md.modelVariables}
        unit.instantiate()
        try:
            unit.setupExperiment(startTime=0.0)
            for key, value in values.items():
                component, _, name = key.partition(".")
                v = variables.get(name)
                if component != "controller" or v is None or v.causality != "parameter":
                    continue
                if v.type == "Real":
                    unit.setReal([v.valueReference], [float(value)])
                elif v.type == "Boolean":
                    unit.setBoolean([v.valueReference], [bool(value)])
                else:
                    unit.setInteger([v.valueReference], [int(value)])
            unit.enterInitializationMode()
            omega, zeta = unit.getReal([variables["omega_1"].valueReference, variables["zeta_1"].valueReference])
        finally:
            unit.freeInstance()
    return omega, zeta


def damped_period(omega, zeta):
    """2 pi / (omega sqrt(1 - zeta^2)): the period the residual vibration
    is measured against."""
    return 2 * math.pi / (omega * math.sqrt(max(1 - zeta * zeta, 1e-12)))


def rest_time(run):
    """When the run's set-point came to rest: the first sample after its
    last change."""
    t, set_point = run["time"], run["controller::theta_set"]
    moving = np.nonzero(np.diff(set_point) != 0)[0]
    return float(t[moving[-1] + 1]) if len(moving) else float(t[0])


def common_window(runs):
    """Where runs compared are measured from: the latest set-point rest
    among them (each run's own rest would measure the earlier ones while
    their slow deflection still decays)."""
    return max(rest_time(r) for r in runs)


def residual_vibration(t, u, start, period):
    """The amplitude of u's oscillation about its slow motion on [start,
    end]: the largest |u - ubar|, ubar its moving average over one `period`
    (an odd number of samples, centred; a sinusoid of that period averages
    to nought, a slow motion passes), at the samples whose averaging window
    lies in the window. NaN when the window holds less than a period (the
    same measure as beam::closed_loop::residual_vibration)."""
    u = np.asarray(u)[np.asarray(t) >= start]
    width = 2 * int(round(period / STEP / 2)) + 1
    if len(u) < width:
        return math.nan
    mean = np.convolve(u, np.ones(width) / width, mode="valid")
    return float(np.max(np.abs(u[width // 2: width // 2 + len(mean)] - mean)))


def settle_allowance(values):
    """How long after the set-point's rest the position is judged: 5 s on a
    hub, 10 s on the direct drive, where the position loop is slower."""
    return 5.0 if values.get("beam.hub_inertia", 0.0) > 0 else 10.0


def metrics(run, values, window, period):
    """What the slew does, measured from `window` (the common window's
    start, common_window of the runs compared) with `period` (the design
    loop's first damped period): settling time (the tip within 2 % of the
    slew of its target L theta_ref, for good); residual vibration (the
    oscillation of u(L) about its slow motion on the window); the tip's and
    the hub's positioning error settle_allowance after the window's start,
    and the worst from then to the end; the overshoot (how far the tip went
    past its target, of the slew); peak |u(L)| / L and the validity limit's
    deflection_limit / L, peak |beam rate| over the validity limit, peak
    |tau| over the torque limit; the peak of the plant's `envelope` (above 1
    the run left the linear model's range)."""
    t = run["time"]
    length = values.get("beam.L", L)
    theta_ref = values.get("controller.theta_ref", 0.0)
    target = length * theta_ref
    tip = run["beam::tip_position"]
    deflection = run["beam::tip_deflection"]
    band = 0.02 * abs(target)
    outside = np.nonzero(np.abs(tip - target) > band)[0]
    if len(outside) == 0:
        settling = 0.0
    elif outside[-1] == len(t) - 1:
        settling = math.nan  # not settled by the end of the run
    else:
        settling = float(t[outside[-1] + 1])
    later = t >= window + settle_allowance(values)
    tip_error = np.abs(tip - target)
    hub_error = np.abs(run["beam::theta"] - theta_ref)
    at = np.argmax(later) if np.any(later) else None
    past = (tip - target) * np.sign(target) if target != 0 else np.abs(tip)
    return {
        "settling_time": settling,
        "residual_vibration": residual_vibration(t, deflection, window, period),
        "tip_error": float(tip_error[at]) if at is not None else math.nan,
        "worst_tip_error": float(np.max(tip_error[later])) if at is not None else math.nan,
        "hub_error": float(hub_error[at]) if at is not None else math.nan,
        "worst_hub_error": float(np.max(hub_error[later])) if at is not None else math.nan,
        "overshoot": float(max(np.max(past), 0.0) / abs(target)) if target != 0 else math.nan,
        "peak_deflection_ratio": float(np.max(np.abs(deflection)) / length),
        "deflection_limit_ratio": deflection_limit(values) / length,
        "peak_rate_ratio": float(np.max(np.abs(run["beam::beam_rate"])) / rate_limit(values)),
        "peak_tau_ratio": float(np.max(np.abs(run["controller::tau"])) / values.get("controller.torque_limit", 1.0)),
        "peak_envelope": float(np.max(run["beam::envelope"])),
    }
