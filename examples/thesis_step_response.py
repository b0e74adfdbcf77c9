"""The thesis experiment (ch. VII) through the FMU: a 0.1 N.m step torque from
rest for two periods of the first flexible mode, sampled every 3 ms, open loop
(thesis Fig. 8) and with pole placement to damping 0.5 (Fig. 9 and 11).

Writes <out>/step_response.csv and <out>/figure8.png, figure9.png (tip position
against the rigid-link trajectory, open and closed loop) and figure11.png (the
applied torque).
Usage: python examples/thesis_step_response.py [path/to/FlexibleBeam.fmu] [out_dir]
"""

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from fmpy import read_model_description, simulate_fmu  # noqa: E402

from thesis_figures import tip_against_rigid_link, write_csv  # noqa: E402

# The thesis's assumed shapes (FlexibleBeam's basis item 1; its default is
# the free system's modes).
CLAMPED_FREE = 1

ROOT = pathlib.Path(__file__).resolve().parents[1]
OUTPUTS = ["tip_position", "tip_deflection", "theta", "tau", "rigid_tip_position"]


def main():
    fmu = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "target" / "fmu" / "FlexibleBeam.fmu"
    out = pathlib.Path(sys.argv[2]) if len(sys.argv) > 2 else ROOT / "target" / "thesis"
    out.mkdir(parents=True, exist_ok=True)
    exp = read_model_description(str(fmu)).defaultExperiment
    stop, step = float(exp.stopTime), float(exp.stepSize)

    runs = {}
    for label, control in (("open", False), ("closed", True)):
        runs[label] = simulate_fmu(str(fmu), stop_time=stop, output_interval=step, output=OUTPUTS,
                                   start_values={"tau_in": 0.1, "control_enabled": control,
                                                 "basis": CLAMPED_FREE})
    t = runs["open"]["time"]
    assert np.array_equal(t, runs["closed"]["time"])

    csv = out / "step_response.csv"
    write_csv(csv, t, runs, OUTPUTS)

    figures = []
    for number, label, title in ((8, "open", "Open loop (thesis Fig. 8)"),
                                 (9, "closed", "Pole placement, damping 0.5 (thesis Fig. 9)")):
        figures.append(out / f"figure{number}.png")
        tip_against_rigid_link(figures[-1], t, runs[label],
                               f"{title}: 0.1 N.m step, thesis beam (L = 5 m, N = 2 modes)")
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(t, runs["open"]["tau"], "C1", label="open loop")
    ax.plot(t, runs["closed"]["tau"], "C2", label="closed loop")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("applied torque (N.m)")
    ax.set_title("Control effort (thesis Fig. 11)")
    ax.legend()
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    figures.append(out / "figure11.png")
    fig.savefig(figures[-1], dpi=110)
    plt.close(fig)

    for label, r in runs.items():
        lag = r["tip_position"] - r["rigid_tip_position"]
        print(f"{label:>6} loop: tip {r['tip_position'][-1]:.5f} m at t = {t[-1]:.4f} s, "
              f"rigid link {r['rigid_tip_position'][-1]:.5f} m, largest lag {-lag.min():.5f} m")
    print(f"wrote {csv}")
    for png in figures:
        print(f"wrote {png}")


if __name__ == "__main__":
    main()
