"""Thesis Figure 10 from the FMU: the open-loop poles of the thesis beam and
the poles the feedback relocates them to, in the s-plane.

The poles are the eigenvalues of the Jacobian that FlexibleBeam.fmu returns
through fmi2GetDirectionalDerivative, read with fmpy's low-level API as a
Model Exchange FMU (d derivatives / d states, one unit seed per state), not
computed by the Rust crate. The entries of the modes beyond n_modes are inert
(zero rows and columns) and are left out.

Writes <out>/poles.csv and <out>/figure10.png.
Usage: python examples/thesis_poles.py [path/to/FlexibleBeam.fmu] [out_dir] [n_modes]
"""

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Model  # noqa: E402

# The thesis's assumed shapes (FlexibleBeam's basis item 1; its default is
# the free system's modes).
CLAMPED_FREE = 1

ROOT = pathlib.Path(__file__).resolve().parents[1]


def jacobian_poles(fmu, n_modes, control):
    """The eigenvalues of d(derivatives)/d(states) of the configured model,
    its natural frequencies, omega_r and zeta_c."""
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    model = FMU2Model(guid=md.guid, unzipDirectory=extract(str(fmu)),
                      modelIdentifier=md.modelExchange.modelIdentifier, instanceName="poles")
    model.instantiate()
    try:
        model.setupExperiment(startTime=0.0)
        model.setInteger([vr["n_modes"], vr["basis"]], [n_modes, CLAMPED_FREE])
        model.setBoolean([vr["control_enabled"]], [control])
        model.enterInitializationMode()
        model.exitInitializationMode()
        model.newDiscreteStates()
        model.enterContinuousTimeMode()
        states = [d.variable.derivative for d in md.derivatives]
        derivatives = [d.variable.valueReference for d in md.derivatives]
        # The states of the configured model: theta, theta_dot, q[k] and q_dot[k] for k <= n_modes.
        names = {"theta", "theta_dot"} | {f"{s}[{k}]" for s in ("q", "q_dot") for k in range(1, n_modes + 1)}
        keep = [i for i, s in enumerate(states) if s.name in names]
        columns = [model.getDirectionalDerivative(derivatives, [states[i].valueReference], [1.0]) for i in keep]
        a = np.array(columns).T[keep, :]
        omega = model.getReal([vr[f"omega[{k}]"] for k in range(1, n_modes + 1)])
        omega_r, zeta_c = model.getReal([vr["omega_r"], vr["zeta_c"]])
        model.terminate()
    finally:
        model.freeInstance()
    return np.linalg.eigvals(a), np.array(omega), omega_r, zeta_c


def main():
    fmu = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "target" / "fmu" / "FlexibleBeam.fmu"
    out = pathlib.Path(sys.argv[2]) if len(sys.argv) > 2 else ROOT / "target" / "thesis"
    n_modes = int(sys.argv[3]) if len(sys.argv) > 3 else 2
    out.mkdir(parents=True, exist_ok=True)
    open_poles, omega, omega_r, zeta_c = jacobian_poles(fmu, n_modes, False)
    closed_poles, *_ = jacobian_poles(fmu, n_modes, True)

    order = lambda p: p[np.lexsort((p.real, p.imag))]
    open_poles, closed_poles = order(open_poles), order(closed_poles)
    csv = out / "poles.csv"
    rows = [("open", z) for z in open_poles] + [("closed", z) for z in closed_poles]
    with open(csv, "w") as f:
        f.write("loop,real,imag\n")
        for label, z in rows:
            f.write(f"{label},{z.real:.12g},{z.imag:.12g}\n")

    fig, ax = plt.subplots(figsize=(7, 6))
    ax.plot(open_poles.real, open_poles.imag, "x", color="C3", markersize=10, mew=2,
            label="open loop (Jacobian, control off)")
    ax.plot(closed_poles.real, closed_poles.imag, "o", color="C0", markersize=8, mfc="none", mew=2,
            label="closed loop (Jacobian, control on)")
    # Each flexible mode keeps its natural frequency: its poles move along the
    # circle |s| = omega_k; the rigid pair leaves 0 (twice) for |s| = omega_r.
    ax.annotate("0 (twice)", (0, 0), textcoords="offset points", xytext=(8, -14))
    for w in list(omega) + [omega_r]:
        phi = np.linspace(np.pi / 2, 3 * np.pi / 2, 200)
        ax.plot(w * np.cos(phi), w * np.sin(phi), ":", color="0.6", lw=1)
    ax.axhline(0, color="k", lw=0.5)
    ax.axvline(0, color="k", lw=0.5)
    ax.set_xlabel("Re s (1/s)")
    ax.set_ylabel("Im s (rad/s)")
    ax.set_title(f"Pole relocation (thesis Fig. 10): N = {n_modes}, zeta_c = {zeta_c:g}, "
                 f"omega_r = {omega_r:g} rad/s", fontsize=10)
    ax.legend(loc="upper left")
    ax.grid(True, alpha=0.3)
    ax.set_aspect("equal", adjustable="datalim")
    fig.tight_layout()
    png = out / "figure10.png"
    fig.savefig(png, dpi=110)

    for label, poles in (("open", open_poles), ("closed", closed_poles)):
        print(f"{label:>6} loop poles: " + ", ".join(f"{z.real:.4f}{z.imag:+.4f}j" for z in poles))
    print(f"wrote {csv}\nwrote {png}")


if __name__ == "__main__":
    main()
