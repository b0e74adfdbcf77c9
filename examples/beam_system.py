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
    beam_names = ["theta", "theta_dot", "tip_position", "tip_deflection", "beam_rate"]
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


def metrics(run, values):
    """What the slew does: settling time (the tip within 2 % of the slew of
    its target L theta_ref, for good), residual vibration (the largest
    |u(L)| once the set-point is at rest), peak |u(L)| / L, peak |beam rate|
    over the validity limit, peak |tau| over the torque limit."""
    t = run["time"]
    length = values.get("beam.L", L)
    target = length * values.get("controller.theta_ref", 0.0)
    tip = run["beam::tip_position"]
    deflection = run["beam::tip_deflection"]
    set_point = run["controller::theta_set"]
    moving = np.nonzero(np.diff(set_point) != 0)[0]
    rest = t[moving[-1] + 1] if len(moving) else t[0]
    band = 0.02 * abs(target)
    outside = np.nonzero(np.abs(tip - target) > band)[0]
    if len(outside) == 0:
        settling = 0.0
    elif outside[-1] == len(t) - 1:
        settling = math.nan  # not settled by the end of the run
    else:
        settling = float(t[outside[-1] + 1])
    return {
        "settling_time": settling,
        "residual_vibration": float(np.max(np.abs(deflection[t >= rest]))) if np.any(t >= rest) else math.nan,
        "peak_deflection_ratio": float(np.max(np.abs(deflection)) / length),
        "peak_rate_ratio": float(np.max(np.abs(run["beam::beam_rate"])) / rate_limit(values)),
        "peak_tau_ratio": float(np.max(np.abs(run["controller::tau"])) / values.get("controller.torque_limit", 1.0)),
    }
