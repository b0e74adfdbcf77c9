"""Rotation effects through the FMU: FlexibleBeam with and without
`stiffening` (the consistent first-order rotating-beam model against the
thesis's linear one).

- Kane, Ryan and Banerjee's spin-up (L = 10 m, EI = 1.4e4 N.m2, rho =
  1.2 kg/m, N = 4): the hub, with `drive = motion`, is spun up to
  omega_s = 4 and 10 rad/s over 15 s and held; the tip's deflection in the
  hub's frame. The linear model, which lacks the centrifugal stiffening,
  bends too far: 0.42 against 0.40 m and 1.05 against 0.86 m.
- The thesis beam on the system's 0.5 kg.m2 hub, torque-driven rest to rest
  to 1 rad/s (four times the linear model's rate limit) and back over 50 s:
  the tip's deflection and the hub's rate.

Writes <out>/spin_up.csv, <out>/spin_up.png, <out>/slew.csv, <out>/slew.png.
Usage: python examples/rotation_effects.py [path/to/FlexibleBeam.fmu] [out_dir]
"""

import pathlib
import sys

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from thesis_figures import plt

ROOT = pathlib.Path(__file__).resolve().parents[1]
STEP = 0.01
KRB = {"L": 10.0, "EI": 1.4e4, "rho": 1.2, "zeta": 0.0, "n_modes": 4, "drive": 2}
T_S = 15.0
# The slew: torque T (1 - cos(2 pi t / T_A)) for T_A, then its mirror, with
# T T_A / J = 1 rad/s at the middle.
THESIS = {"hub_inertia": 0.5, "n_modes": 4, "zeta": 0.0}
T_A = 25.0
J_RIGID = 0.27126 * 5.0**3 / 3 + 0.5


def run(fmu, start, input_name, signal, stop, outputs):
    """One Co-Simulation run through fmpy's FMI 2.0 API: the input sampled
    at each step's middle and held over it; the outputs after each step."""
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    types = {v.name: v.type for v in md.modelVariables}
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(fmu)), modelIdentifier="FlexibleBeam",
                      instanceName="rotation")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    for name, value in start.items():
        {"Real": slave.setReal, "Boolean": slave.setBoolean}.get(types[name], slave.setInteger)([vr[name]], [value])
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    rows = []
    for k in range(int(round(stop / STEP))):
        slave.setReal([vr[input_name]], [signal((k + 0.5) * STEP)])
        slave.doStep(k * STEP, STEP)
        rows.append(slave.getReal([vr[o] for o in outputs]))
    slave.terminate()
    slave.freeInstance()
    return np.array(rows)


def spin_up(omega_s):
    def acceleration(t):
        return omega_s / T_S * (1 - np.cos(2 * np.pi * t / T_S)) if t < T_S else 0.0
    return acceleration


def slew_torque(t):
    torque = J_RIGID / T_A
    if t < T_A:
        return torque * (1 - np.cos(2 * np.pi * t / T_A))
    if t < 2 * T_A:
        return -torque * (1 - np.cos(2 * np.pi * (t - T_A) / T_A))
    return 0.0


def save(path, t, columns):
    names = ["time"] + list(columns)
    np.savetxt(path, np.column_stack([t] + list(columns.values())), delimiter=",", header=",".join(names),
               comments="", fmt="%.12g")


def main():
    fmu = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "target" / "fmu" / "FlexibleBeam.fmu"
    out = pathlib.Path(sys.argv[2]) if len(sys.argv) > 2 else ROOT / "target" / "rotation"
    out.mkdir(parents=True, exist_ok=True)

    stop = 30.0
    t = np.arange(1, int(round(stop / STEP)) + 1) * STEP
    columns = {}
    fig, axes = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    for ax, omega_s in zip(axes, (4, 10)):
        for stiffening, style in ((False, "C3--"), (True, "C0")):
            u = run(fmu, {**KRB, "stiffening": stiffening}, "theta_ddot_in", spin_up(omega_s), stop,
                    ["tip_deflection"])[:, 0]
            label = "stiffening" if stiffening else "linear"
            columns[f"omega{omega_s}_{label}_tip_deflection"] = u
            ax.plot(t, u, style, label=f"{label}: peak {np.max(np.abs(u)):.3f} m")
            print(f"spin-up to {omega_s} rad/s, {label}: largest |u(L)| {np.max(np.abs(u)):.4f} m")
        ax.set_ylabel("tip deflection (m)")
        ax.set_title(f"Spin-up to {omega_s} rad/s over {T_S:.0f} s (Kane, Ryan and Banerjee's beam)", fontsize=10)
        ax.legend(loc="lower left")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    fig.tight_layout()
    fig.savefig(out / "spin_up.png", dpi=110)
    plt.close(fig)
    save(out / "spin_up.csv", t, columns)

    stop = 55.0
    t = np.arange(1, int(round(stop / STEP)) + 1) * STEP
    columns = {}
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    for stiffening, style in ((False, "C3--"), (True, "C0")):
        r = run(fmu, {**THESIS, "stiffening": stiffening}, "tau_in", slew_torque, stop,
                ["tip_deflection", "beam_rate"])
        label = "stiffening" if stiffening else "linear"
        columns[f"{label}_tip_deflection"] = r[:, 0]
        columns[f"{label}_beam_rate"] = r[:, 1]
        top.plot(t, r[:, 0], style, label=label)
        bottom.plot(t, r[:, 1], style, label=label)
        print(f"slew, {label}: largest |u(L)| {np.max(np.abs(r[:, 0])):.4f} m, rate {np.max(r[:, 1]):.4f} rad/s")
    top.set_ylabel("tip deflection (m)")
    top.set_title("Thesis beam on a 0.5 kg.m2 hub, slewed rest to rest to 1 rad/s", fontsize=10)
    top.legend(loc="upper right")
    bottom.set_ylabel("beam rate (rad/s)")
    bottom.set_xlabel("time (s)")
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "slew.png", dpi=110)
    plt.close(fig)
    save(out / "slew.csv", t, columns)


if __name__ == "__main__":
    main()
