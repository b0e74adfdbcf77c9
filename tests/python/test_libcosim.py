"""A second, independent importer: Open Simulation Platform's libcosim (through
libcosimpy, on FMI Library) runs the thesis experiment and must agree with the
reference exactly as fmpy does."""

import os

import numpy as np
import pytest
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

from reference import OUTPUTS, Params, Reference

STEP_NS = 3_000_000  # libcosim counts time in nanoseconds


@pytest.mark.parametrize("params", [Params(n_modes=2), Params(n_modes=4, control_enabled=True)],
                         ids=["N2-open", "N4-closed"])
def test_libcosim_runs_the_thesis_experiment(fmu_path, params):
    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_step_size(step_size=STEP_NS)
    slave = CosimLocalSlave(fmu_path=os.path.abspath(fmu_path), instance_name="beam")
    index = execution.add_local_slave(local_slave=slave)
    assert index >= 0
    names = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
    assert {"tau_in", "tip_position", "omega[1]"} <= set(names)
    VR = names
    OUTPUT_VRS = [names[name] for name in OUTPUTS]
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    execution.real_initial_value(slave_index=index, variable_reference=VR["tau_in"], value=0.1)
    execution.boolean_initial_value(slave_index=index, variable_reference=VR["control_enabled"],
                                    value=params.control_enabled)
    execution.integer_initial_value(slave_index=index, variable_reference=VR["n_modes"], value=params.n_modes)

    steps = 919  # two periods of the first mode at 3 ms
    rows = []
    for _ in range(steps):
        assert execution.step(step_count=1)
        rows.append(observer.last_real_values(slave_index=index, variable_references=OUTPUT_VRS))
    assert execution.status().current_time == steps * STEP_NS
    got = np.array(rows)

    times = np.arange(steps + 1) * STEP_NS * 1e-9
    expected = Reference(params).simulate(0.1, times)[1:, 1:]
    for j, name in enumerate(OUTPUTS):
        peak = np.max(np.abs(expected[:, j]))
        err = np.max(np.abs(got[:, j] - expected[:, j]))
        # As for fmpy: the same FMU and reference, so the same bound (1e-9 of
        # the peak; reached here: below 1e-11).
        assert err <= 1e-9 * peak, f"{name}: {err:.3e} of {peak:.3e}"
