"""The beam in a system: BeamSystem.ssp (FlexibleBeam as the plant with a
0.5 kg.m2 motor and hub, BeamController's collocated law with the 1 N.m
limit) at 3 ms.

1. The system's slew, 0.5 rad along the 10 s cycloid, run in libcosim as the
   SSP binds it (no shaper), and with the ZVD shaper in fmpy's simulate_ssp
   (libcosim does not set Enumerations): side by side, the set-point, the
   tip, the deflection against 5 % of the length, the beam's rate against
   the linear model's validity limit and the command against its limit;
   the residual vibration on one window for both (from the later set-point
   rest), the tip's positioning error and the overshoot in the titles.
2. The thesis step (r = 0.1 N.m, no hub, pole placement, no limit to speak
   of) co-simulated, against the monolithic continuous closed loop of
   FlexibleBeam.fmu (control_enabled).

Writes <out>/slew.csv, <out>/slew.png and <out>/thesis_step.png.
Usage: python examples/system_slew.py [path/to/BeamSystem.ssp] [path/to/FlexibleBeam.fmu] [out_dir]
"""

import pathlib
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from fmpy import simulate_fmu  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import beam_system  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
STOP = 25.0  # the system's default experiment


def main():
    ssp = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "target" / "fmu" / "BeamSystem.ssp"
    fmu = pathlib.Path(sys.argv[2]) if len(sys.argv) > 2 else ROOT / "target" / "fmu" / "FlexibleBeam.fmu"
    out = pathlib.Path(sys.argv[3]) if len(sys.argv) > 3 else ROOT / "target" / "system"
    out.mkdir(parents=True, exist_ok=True)
    values = beam_system.bindings(ssp)

    started = time.perf_counter()
    unshaped = beam_system.run_libcosim(ssp, STOP)
    wall = time.perf_counter() - started
    check = beam_system.run_fmpy(ssp, STOP)
    same = all(np.array_equal(unshaped[k], check[k]) for k in unshaped if k in check and k != "time")
    shaped = beam_system.run_fmpy(ssp, STOP, {"controller.shaper": 3})  # zvd
    runs = {"no shaper (libcosim)": unshaped, "ZVD shaper (fmpy simulate_ssp)": shaped}
    # One window for both, from the later set-point rest (the shaped one's),
    # and the design loop's first damped period to measure the ring against.
    window = beam_system.common_window(runs.values())
    period = beam_system.damped_period(*beam_system.design_mode(ssp, values))
    figures = {label: beam_system.metrics(run, values, window, period) for label, run in runs.items()}

    names = [k for k in unshaped if k != "time"]
    csv = out / "slew.csv"
    table = np.column_stack([unshaped["time"]] + [unshaped[k] for k in names] + [shaped[k] for k in names])
    header = ["time"] + [f"none:{k}" for k in names] + [f"zvd:{k}" for k in names]
    np.savetxt(csv, table, delimiter=",", header=",".join(header), comments="", fmt="%.12g")

    length = values["beam.L"]
    limit = values["controller.torque_limit"]
    rate_limit = beam_system.rate_limit(values)
    deflection_limit = beam_system.deflection_limit(values)
    fig, axes = plt.subplots(4, 2, figsize=(13, 12), sharex=True, sharey="row")
    for col, (label, run) in enumerate(runs.items()):
        t = run["time"]
        m = figures[label]
        ax = axes[0, col]
        ax.plot(t, length * run["controller::theta_set"], "k--", label="L theta_set (the set-point)")
        ax.plot(t, length * run["beam::theta"], "C2", label="L theta (hub)")
        ax.plot(t, run["beam::tip_position"], "C0", label="tip position")
        ax.set_ylabel("m")
        ax.axvline(window, color="grey", ls=":", lw=0.8)
        allowance = beam_system.settle_allowance(values)
        ax.set_title(f"{label}\nresidual vibration {m['residual_vibration'] * 1e3:.2f} mm from {window:.2f} s "
                     f"(dotted, both runs); tip error {m['worst_tip_error'] * 1e3:.1f} mm from {window + allowance:.2f} s;"
                     f"\novershoot {100 * m['overshoot']:.1f} % of the slew; settled (2 %) at {m['settling_time']:.2f} s",
                     fontsize=9)
        ax = axes[1, col]
        ax.plot(t, run["beam::tip_deflection"], "C0", label="tip deflection u(L)")
        ax.plot(t, run["controller::tip_deflection_est"], "C3:", label="controller's estimate")
        for sign in (1, -1):
            ax.axhline(sign * deflection_limit, color="grey", ls="--", lw=0.8)
        ax.set_ylabel("m")
        ax.set_title(f"peak |u(L)| = {100 * m['peak_deflection_ratio']:.2f} % of L (dashed: the validity "
                     f"limit, {100 * deflection_limit / length:.1f} %)", fontsize=10)
        ax = axes[2, col]
        ax.plot(t, run["beam::beam_rate"], "C1", label="beam's rate")
        ax.plot(t, run["beam::theta_dot"], "C2", lw=0.7, alpha=0.7, label="hub rate")
        for sign in (1, -1):
            ax.axhline(sign * rate_limit, color="grey", ls="--", lw=0.8)
        ax.set_ylabel("rad/s")
        ax.set_title(f"peak beam rate {100 * m['peak_rate_ratio']:.0f} % of the validity limit "
                     f"{rate_limit:.3f} rad/s (dashed)", fontsize=10)
        ax = axes[3, col]
        ax.step(t, run["controller::tau"], "C2", where="post", label="command tau")
        for sign in (1, -1):
            ax.axhline(sign * limit, color="grey", ls="--", lw=0.8)
        ax.set_ylabel("N.m")
        ax.set_xlabel("time (s)")
        ax.set_title(f"peak |tau| {100 * m['peak_tau_ratio']:.0f} % of the {limit:g} N.m limit (dashed)", fontsize=10)
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=7)
    fig.suptitle("BeamSystem: a 0.5 rad slew of the 5 m beam along a 10 s cycloid, collocated feedback, "
                 "0.5 kg.m2 hub, T = 3 ms")
    fig.tight_layout()
    png = out / "slew.png"
    fig.savefig(png, dpi=100)
    plt.close(fig)

    # The thesis step co-simulated: pole placement on the thesis beam.
    thesis = {"beam.hub_inertia": 0.0, "controller.hub_inertia": 0.0, "controller.design": 2,
              "controller.theta_ref": 0.0, "controller.r": 0.1, "controller.slew_time": 0.0,
              "controller.torque_limit": 10.0}
    step = beam_system.run_fmpy(ssp, 2.7, thesis)
    monolithic = simulate_fmu(str(fmu), start_values={"tau_in": 0.1, "control_enabled": True},
                              stop_time=2.7, output_interval=beam_system.STEP, output=["tip_position"])
    mono = np.interp(step["time"], monolithic["time"], monolithic["tip_position"])
    err = np.max(np.abs(step["beam::tip_position"] - mono)) / np.max(np.abs(mono))
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(step["time"], mono, "k--", label="continuous closed loop (FlexibleBeam, control_enabled)")
    ax.plot(step["time"], step["beam::tip_position"], "C1", label="co-simulated: plant + BeamController (pole_placement)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("tip position (m)")
    ax.set_title(f"Thesis step, r = 0.1 N.m: sampled controller against the monolithic loop\n"
                 f"(largest difference {err:.1e} of the peak)", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    step_png = out / "thesis_step.png"
    fig.savefig(step_png, dpi=100)
    plt.close(fig)

    for label, m in figures.items():
        print(f"{label}: peak |u(L)|/L {m['peak_deflection_ratio']:.4f}, peak beam rate "
              f"{m['peak_rate_ratio'] * rate_limit:.4f} rad/s ({100 * m['peak_rate_ratio']:.0f} % of the limit), "
              f"peak |tau| {m['peak_tau_ratio'] * limit:.3f} N.m, settling time {m['settling_time']:.2f} s, "
              f"residual vibration {m['residual_vibration']:.2e} m from {window:.2f} s, "
              f"tip error {m['tip_error']:.2e} m at {window + beam_system.settle_allowance(values):.2f} s "
              f"(worst after {m['worst_tip_error']:.2e} m), hub error {m['hub_error']:.2e} rad "
              f"(worst {m['worst_hub_error']:.2e}), overshoot {100 * m['overshoot']:.2f} %")
    print(f"fmpy's simulate_ssp gives libcosim's numbers bit for bit: {same}")
    print(f"thesis step co-simulated vs continuous closed loop: {err:.2e} of the peak (the sampling and the delay)")
    print(f"libcosim wall time: {wall / STOP * 1e3:.2f} ms per simulated second")
    print(f"wrote {csv}\nwrote {png}\nwrote {step_png}")


if __name__ == "__main__":
    main()
