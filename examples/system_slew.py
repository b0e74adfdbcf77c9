"""The beam in a system: BeamSystem.ssp (FlexibleBeam as the plant, the
sampled observer-based BeamController) run in Open Simulation Platform's
libcosim at 3 ms.

1. A 0.5 rad slew (the system's own parameter bindings): the tip against the
   hub angle times L, the observer's estimate against the true deflection,
   and the command with its limit.
2. The thesis step (r = 0.1 N.m, theta_ref = 0) co-simulated, against the
   monolithic continuous closed loop of FlexibleBeam.fmu (control_enabled).

Writes <out>/slew.csv, <out>/slew.png.
Usage: python examples/system_slew.py [path/to/BeamSystem.ssp] [path/to/FlexibleBeam.fmu] [out_dir]
"""

import os
import pathlib
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from fmpy import simulate_fmu  # noqa: E402
from libcosimpy.CosimExecution import CosimExecution  # noqa: E402
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level  # noqa: E402
from libcosimpy.CosimObserver import CosimObserver  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
STEP = 0.003
L = 5.0


def run(ssp, seconds, overrides=None):
    """libcosim on the SSP; `overrides` are controller inputs set on top of
    the SSD's bindings. Returns the time, the beam's and the controller's
    outputs per step, and the wall time."""
    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_ssp_file(os.path.abspath(ssp))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    beam = execution.slave_index_from_instance_name("beam")
    controller = execution.slave_index_from_instance_name("controller")
    bv = {v.name.decode(): v.reference for v in execution.slave_variables(beam)}
    cv = {v.name.decode(): v.reference for v in execution.slave_variables(controller)}
    for name, value in (overrides or {}).items():
        execution.real_initial_value(slave_index=controller, variable_reference=cv[name], value=value)
    beam_names = ["theta", "tip_position", "tip_deflection"]
    controller_names = ["tau", "tip_deflection_est"]
    steps = int(round(seconds / STEP))
    rows = []
    start = time.perf_counter()
    for k in range(steps):
        execution.step(step_count=1)
        rows.append([(k + 1) * STEP]
                    + observer.last_real_values(beam, [bv[n] for n in beam_names])
                    + observer.last_real_values(controller, [cv[n] for n in controller_names]))
    wall = time.perf_counter() - start
    return np.array(rows), beam_names + controller_names, wall


def main():
    ssp = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "target" / "fmu" / "BeamSystem.ssp"
    fmu = pathlib.Path(sys.argv[2]) if len(sys.argv) > 2 else ROOT / "target" / "fmu" / "FlexibleBeam.fmu"
    out = pathlib.Path(sys.argv[3]) if len(sys.argv) > 3 else ROOT / "target" / "system"
    out.mkdir(parents=True, exist_ok=True)

    slew, names, wall = run(ssp, 8.0)
    step, _, _ = run(ssp, 2.7, {"r": 0.1, "theta_ref": 0.0})
    monolithic = simulate_fmu(str(fmu), start_values={"tau_in": 0.1, "control_enabled": True},
                              stop_time=step[-1, 0], output_interval=STEP, output=["tip_position"])
    col = {n: i + 1 for i, n in enumerate(names)}

    csv = out / "slew.csv"
    np.savetxt(csv, slew, delimiter=",", header=",".join(["time"] + names), comments="", fmt="%.12g")

    t = slew[:, 0]
    fig, axes = plt.subplots(4, 1, figsize=(8, 13))
    axes[0].plot(t, L * slew[:, col["theta"]], "k--", label="L theta (hub angle times L)")
    axes[0].plot(t, slew[:, col["tip_position"]], "C0", label="tip position")
    axes[0].set_ylabel("m")
    axes[0].set_title("0.5 rad slew under the sampled controller (libcosim, T = 3 ms)")
    axes[1].plot(t, slew[:, col["tip_deflection"]], "C0", label="tip deflection (plant)")
    axes[1].plot(t, slew[:, col["tip_deflection_est"]], "C3:", label="observer's estimate")
    axes[1].set_ylabel("m")
    axes[1].set_title("What the observer sees: theta, theta_dot and the root moment only")
    limit = 10.0
    axes[2].step(t, slew[:, col["tau"]], "C2", where="post", label="command tau")
    axes[2].axhline(limit, color="grey", ls="--", label="torque limit")
    axes[2].axhline(-limit, color="grey", ls="--")
    axes[2].set_ylabel("N.m")
    axes[2].set_title("Command, clipped to the torque limit")
    ts = step[:, 0]
    mono = np.interp(ts, monolithic["time"], monolithic["tip_position"])
    axes[3].plot(ts, mono, "k--", label="continuous closed loop (FlexibleBeam, control_enabled)")
    axes[3].plot(ts, step[:, col["tip_position"]], "C1", label="co-simulated: plant + BeamController")
    axes[3].set_ylabel("tip position (m)")
    axes[3].set_title("Thesis step r = 0.1 N.m: sampled controller against the monolithic closed loop")
    axes[3].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    png = out / "slew.png"
    fig.savefig(png, dpi=110)

    err = np.max(np.abs(step[:, col["tip_position"]] - mono)) / np.max(np.abs(mono))
    print(f"slew: theta {slew[-1, col['theta']]:.5f} rad at t = {t[-1]:.1f} s, largest deflection "
          f"{np.max(np.abs(slew[:, col['tip_deflection']])):.3f} m, command at the limit for "
          f"{STEP * np.sum(np.abs(slew[:, col['tau']]) >= limit):.2f} s")
    print(f"thesis step co-simulated vs continuous closed loop: {err:.2e} of the peak (the sampling and the delay)")
    print(f"libcosim wall time: {wall / t[-1] * 1e3:.2f} ms per simulated second")
    print(f"wrote {csv}\nwrote {png}")


if __name__ == "__main__":
    main()
