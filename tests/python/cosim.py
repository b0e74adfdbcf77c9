"""The tests' own co-simulation master over fmpy's low-level FMU2Slave: the
beam and the controller stepped side by side at a fixed step (Jacobi: each
unit's inputs are the other's outputs at the start of the step), with an
optional torque added to the command on its way to the plant."""

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


class Unit:
    """One FMU instance, initialized with `params` (by variable name)."""

    def __init__(self, path, name, params=None, start_time=0.0):
        md = read_model_description(path)
        self.unzipdir = extract(path)
        self.variables = {v.name: v for v in md.modelVariables}
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=self.unzipdir,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=start_time)
        for key, value in (params or {}).items():
            self.set(key, value)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def vr(self, name):
        return self.variables[name].valueReference

    def set(self, name, value):
        v = self.variables[name]
        if v.type == "Real":
            self.fmu.setReal([v.valueReference], [float(value)])
        elif v.type in ("Integer", "Enumeration"):
            self.fmu.setInteger([v.valueReference], [int(value)])
        else:
            self.fmu.setBoolean([v.valueReference], [bool(value)])

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


SENSORS = ["theta", "theta_dot", "gauge_moment"]
BEAM_OUT = ["theta", "tip_position", "tip_deflection", "tau"]


def run_loop(beam_path, controller_path, steps, step=0.003, beam=None, controller=None,
             disturbance=lambda t: 0.0, warnings=None, gain=1.0, set_point=None, outputs=()):
    """Rows per communication point t_k, k = 0..steps: t, beam theta, tip
    position, tip deflection, applied torque, controller command, estimated
    deflection. The sensors are read before the torque is set (Jacobi). The
    beam's steps that return fmi2Warning are appended to `warnings` (their
    start times). `gain` multiplies the command on its way to the plant
    (the loop gain, for the margins). `set_point(t)`, when given, is set
    as theta_ref at each t_k; the controller's `outputs` (names) follow the
    columns."""
    b = Unit(beam_path, "beam", {"control_enabled": False, **(beam or {})})
    c = Unit(controller_path, "controller", controller or {})
    sensors = [b.vr(n) for n in SENSORS]
    beam_out = [b.vr(n) for n in BEAM_OUT]
    ctrl_in = [c.vr(n) for n in SENSORS]
    ctrl_out = [c.vr("tau"), c.vr("tip_deflection_est")]
    extra = [c.vr(n) for n in outputs]
    tau_in = [b.vr("tau_in")]
    rows = []
    try:
        for k in range(steps + 1):
            t = k * step
            y = b.fmu.getReal(sensors)
            command, estimate = c.fmu.getReal(ctrl_out)
            b.fmu.setReal(tau_in, [gain * command + disturbance(t)])
            rows.append([t, *b.fmu.getReal(beam_out), command, estimate,
                         *(c.fmu.getReal(extra) if extra else [])])
            if k == steps:
                break
            c.fmu.setReal(ctrl_in, y)
            if set_point is not None:
                c.fmu.setReal([c.vr("theta_ref")], [set_point(t)])
            c.fmu.doStep(t, step)
            # fmpy raises above fmi2Warning; the status itself tells the warning.
            if b.fmu.fmi2DoStep(b.fmu.component, t, step, 1) == 1 and warnings is not None:
                warnings.append(t)
    finally:
        b.free()
        c.free()
    return np.array(rows)


COLUMNS = {"t": 0, "theta": 1, "tip_position": 2, "tip_deflection": 3, "tau": 4, "command": 5,
           "estimate": 6}
