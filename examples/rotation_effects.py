"""Rotation effects through the FMU: FlexibleBeam with and without
`stiffening` (the consistent first-order rotating-beam model against the
thesis's linear one).

- Kane, Ryan and Banerjee's spin-up (L = 10 m, EI = 1.4e4 N.m2, rho =
  1.2 kg/m, N = 4): the hub, with `drive = motion`, is spun up to
  omega_s = 4 and 10 rad/s over 15 s and held; the tip's deflection in the
  hub's frame, against the geometrically exact beam (a chain of rigid
  links, Richardson-extrapolated). The linear model, which lacks the
  centrifugal stiffening, bends too far: 0.42 against 0.40 m and 1.05
  against 0.86 m; the conventional model (the centrifugal softening
  without the stiffening, beam's `spin_up` example) diverges past the
  hub-locked first frequency (3.80 rad/s): Kane, Ryan and Banerjee's
  point.
- The thesis beam on the system's 0.5 kg.m2 hub, torque-driven rest to rest
  to 1 rad/s (four times the linear model's rate limit) and back over 50 s:
  the tip's deflection and the hub's rate.

Writes <out>/spin_up.csv, <out>/spin_up.png, <out>/slew.csv, <out>/slew.png.
Usage: python examples/rotation_effects.py [path/to/FlexibleBeam.fmu] [out_dir]
"""

import pathlib
import subprocess
import sys

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from thesis_figures import plt

ROOT = pathlib.Path(__file__).resolve().parents[1]
# The geometrically exact beam: the tests' independent chain of rigid links
# (tests/python/rotating_reference.py), drawn beside the FMU.
sys.path.insert(0, str(ROOT / "tests" / "python"))
from rotating_reference import response, spin_up_motion  # noqa: E402
STEP = 0.01
# In the clamped shapes (basis 2), as issue 18 verified them: the motion drive
# turns the beam clamped to a hub whose angle is given.
KRB = {"L": 10.0, "EI": 1.4e4, "rho": 1.2, "zeta": 0.0, "n_modes": 4, "drive": 2, "basis": 2}
T_S = 15.0
# The slew: torque T (1 - cos(2 pi t / T_A)) for T_A, then its mirror, with
# T T_A / J = 1 rad/s at the middle.
THESIS = {"hub_inertia": 0.5, "n_modes": 4, "zeta": 0.0, "basis": 2}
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


def conventional_spin_ups():
    """The conventional model's spin-ups (beam's `spin_up` example, built
    here): its tip deflection per omega_s, to where it leaves 1e3 m."""
    cargo = ["cargo", "run", "-q", "--release", "-p", "beam", "--example", "spin_up", "--"]
    out = {}
    for omega_s in (4, 10):
        r = subprocess.run(cargo + ["conventional", str(omega_s)], cwd=ROOT, capture_output=True, text=True, check=True)
        rows = np.genfromtxt(r.stdout.splitlines(), delimiter=",", names=True)
        u = rows["tip_deflection"]
        out[omega_s] = u[: np.argmax(np.abs(u) > 1e3) + 1] if np.any(np.abs(u) > 1e3) else u
    return out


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
    conventional = conventional_spin_ups()
    for ax, omega_s in zip(axes, (4, 10)):
        exact, _ = response(KRB["L"], KRB["EI"], KRB["rho"], 0.0, t, motion=spin_up_motion(float(omega_s), T_S))
        columns[f"omega{omega_s}_exact_tip_deflection"] = exact["tip_deflection"]
        ax.plot(t, exact["tip_deflection"], "k", lw=2.5, alpha=0.35,
                label=f"geometrically exact (chain of links): peak {np.max(np.abs(exact['tip_deflection'])):.3f} m")
        u = conventional[omega_s]
        shown = np.abs(u) < 2.0
        ax.plot(t[: len(u)][shown], u[shown], "C1:",
                label=f"conventional: diverges (|u(L)| > 1e3 m at {t[len(u) - 1]:.1f} s)")
        for stiffening, style in ((False, "C3--"), (True, "C0")):
            u = run(fmu, {**KRB, "stiffening": stiffening}, "theta_ddot_in", spin_up(omega_s), stop,
                    ["tip_deflection"])[:, 0]
            label = "stiffening" if stiffening else "linear"
            columns[f"omega{omega_s}_{label}_tip_deflection"] = u
            ax.plot(t, u, style, label=f"{label}: peak {np.max(np.abs(u)):.3f} m")
            print(f"spin-up to {omega_s} rad/s, {label}: largest |u(L)| {np.max(np.abs(u)):.4f} m")
        ax.set_ylabel("tip deflection (m)")
        ax.set_title(f"Spin-up to {omega_s} rad/s over {T_S:.0f} s (Kane, Ryan and Banerjee's beam, N = 4):\n"
                     f"past the hub-locked first frequency, 3.80 rad/s, only the stiffened model stays with the "
                     f"exact beam", fontsize=9)
        ax.set_ylim(-1.6, 0.6)
        ax.legend(loc="lower left", fontsize=8)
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
                ["tip_deflection", "beam_rate", "rate_limit", "deflection_limit"])
        rate_limit, deflection_limit = r[0, 2], r[0, 3]
        label = "stiffening" if stiffening else "linear"
        columns[f"{label}_tip_deflection"] = r[:, 0]
        columns[f"{label}_beam_rate"] = r[:, 1]
        top.plot(t, r[:, 0], style, label=label)
        bottom.plot(t, r[:, 1], style, label=label)
        print(f"slew, {label}: largest |u(L)| {np.max(np.abs(r[:, 0])):.4f} m, rate {np.max(r[:, 1]):.4f} rad/s")
    top.set_ylabel("tip deflection (m)")
    top.set_title("Thesis beam on a 0.5 kg.m2 hub, slewed rest to rest to 1 rad/s: past the linear model's rate\n"
                  f"limit ({rate_limit:.3f} rad/s) and both models' deflection limit ({deflection_limit:.3f} m), dashed",
                  fontsize=10)
    for sign in (1, -1):
        top.axhline(sign * deflection_limit, color="grey", ls="--", lw=0.8)
    top.legend(loc="upper right")
    bottom.axhline(rate_limit, color="grey", ls="--", lw=0.8)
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
