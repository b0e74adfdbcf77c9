"""What the thesis-figure examples share: a figure of the tip position against
the rigid link's, and the CSV of a set of runs."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def tip_against_rigid_link(path, t, run, title):
    """Writes `path`: the tip position of `run` against its rigid link's, over `t`."""
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(t, run["rigid_tip_position"], "k--", label="rigid-link trajectory")
    ax.plot(t, run["tip_position"], "C0", label="tip position")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("tip position (m)")
    ax.set_title(title, fontsize=10)
    ax.legend(loc="upper left")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_csv(path, t, runs, outputs):
    """Writes `path`: time, then `<label>_<output>` of every run of `runs` ({label: result})."""
    columns = ["time"] + [f"{label}_{name}" for label in runs for name in outputs]
    table = np.column_stack([t] + [runs[label][name] for label in runs for name in outputs])
    np.savetxt(path, table, delimiter=",", header=",".join(columns), comments="", fmt="%.12g")
