"""A parameter study on Dask, every grid point one simulation run as a Dask
task on a local cluster or on an existing one: of FlexibleBeam.fmu, or with
--system of BeamSystem.ssp (plant and controller).

FlexibleBeam: each run is the thesis experiment (a 0.1 N.m step of tau_in
from rest, outputs every 3 ms) with the feedback on and the grid's values set
on top; per run it reports what a control engineer reads: the peak
|tip_deflection|, the residual vibration (RMS of tip_deflection over the
last period of the first flexible mode), the 2 % settling time of
tip_position and the peak |tau|.

--system: each run is the system's slew (fmpy's simulate_ssp with the SSD's
bindings, the grid's values on top: `controller.slew_time`, `beam.tip_mass`;
a bare name such as `hub_inertia` sets every component that has it; an
Enumeration by item name, `controller.shaper=none,zv,zvd`); per run: the 2 %
settling time of the tip, the residual vibration (the oscillation of u(L)
about its slow motion, on one window for every run: from the latest
set-point rest among them), the tip's and the hub's positioning errors 5 s
(hub) or 10 s (direct drive) after that and the worst to the end, the
overshoot, the peak |u(L)| / L, the peak beam rate over the linear model's
validity limit and the peak |tau| over the torque limit.

Writes DIR/results.csv (a row per grid point: its parameters, the metrics,
an `error` column) and DIR/sweep.png.

Usage:
    python examples/sweep.py [--system [--ssp PATH]] [--grid NAME=v1,v2,...]...
                             [--stop-time S] [--out DIR] [--fmu PATH]
                             [--scheduler ADDRESS | --workers N]

Without --grid: zeta_c x omega_r x tip_mass (125 runs), or with --system
controller.slew_time x controller.shaper x hub_inertia (30 runs). Without
--scheduler: a distributed.LocalCluster of --workers processes (default:
one per core). A run that fails (a value out of range, a refused call) is a
row with the message; a worker lost mid-sweep costs only its tasks, which
Dask runs again, and every grid point is in the results once.
"""

import argparse
import contextlib
import csv
import hashlib
import io
import itertools
import math
import pathlib
import sys
import tempfile
import time
import uuid

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import beam_system  # noqa: E402

TAU = 0.1
OUTPUT_INTERVAL = 0.003
DEFAULT_STOP_TIME = 8.0
METRICS = ["peak_tip_deflection", "residual_vibration", "settling_time", "peak_tau"]
OUTPUTS = ["tip_position", "tip_deflection", "tau"]
DEFAULT_GRID = {
    "zeta_c": [0.1, 0.3, 0.5, 0.7, 0.9],
    "omega_r": [0.5, 1.0, 2.0, 3.0, 4.0],
    "tip_mass": [0.0, 0.1, 0.25, 0.5, 1.0],
}
# Long enough for the direct drive's positioning error, read 10 s after the
# latest set-point rest (15.8 s with a 14 s slew and ZVD).
SYSTEM_STOP_TIME = 40.0
SYSTEM_METRICS = ["settling_time", "residual_vibration", "tip_error", "worst_tip_error", "hub_error",
                  "worst_hub_error", "overshoot", "peak_deflection_ratio", "deflection_limit_ratio",
                  "peak_rate_ratio", "peak_tau_ratio", "peak_envelope", "window", "first_mode_period"]
# What sweep.png shows of them.
SYSTEM_PLOTTED = ["settling_time", "residual_vibration", "worst_tip_error", "peak_deflection_ratio",
                  "peak_rate_ratio", "peak_tau_ratio"]
DEFAULT_SYSTEM_GRID = ["controller.slew_time=3,5,7,10,14", "controller.shaper=none,zv,zvd", "hub_inertia=0,0.5"]


class GridError(Exception):
    """A grid the FMU cannot take: an unknown name or a value of the wrong type."""


def parameters(model_description):
    """The FMU's parameters by name (causality parameter)."""
    return {v.name: v for v in model_description.modelVariables if v.causality == "parameter"}


def parse_value(variable, text):
    """A grid value typed as the model description declares its variable."""
    kind = variable.type
    try:
        if kind == "Real":
            value = float(text)
            if not math.isfinite(value):
                raise ValueError
            return value
        if kind == "Integer":
            return int(text)
        if kind == "Boolean":
            if text.lower() not in ("true", "false", "1", "0"):
                raise ValueError
            return text.lower() in ("true", "1")
        if kind == "Enumeration":
            items = {item.name: int(item.value) for item in variable.declaredType.items}
            if text in items:
                return items[text]
            if text.lstrip("-").isdigit() and int(text) in items.values():
                return int(text)
            raise GridError(f"{variable.name} = {text!r} is not an item of {variable.declaredType.name}: "
                            f"allowed {', '.join(f'{k} ({v})' for k, v in items.items())}")
    except ValueError:
        article = "an" if kind[0] in "AEIOU" else "a"
        raise GridError(f"{variable.name} = {text!r} is not {article} {kind}") from None
    raise GridError(f"{variable.name} is of type {kind}, which a grid cannot set")


def split_spec(spec, grid):
    """(name, [value texts]) of a NAME=v1,v2,... specification not yet in `grid`."""
    name, sep, values = spec.partition("=")
    name = name.strip()
    if not sep or not values.strip():
        raise GridError(f"--grid {spec!r}: expected NAME=v1,v2,...")
    if name in grid:
        raise GridError(f"--grid: {name} is given twice")
    return name, [v.strip() for v in values.split(",")]


def parse_grid(specs, model_description):
    """{name: [values]} from NAME=v1,v2,... specifications, typed and checked
    against the model description; GridError says what is wrong."""
    known = parameters(model_description)
    grid = {}
    for spec in specs:
        name, values = split_spec(spec, grid)
        if name not in known:
            raise GridError(f"--grid: {name!r} is not a parameter of {model_description.modelName} "
                            f"(parameters: {', '.join(sorted(known))})")
        grid[name] = [parse_value(known[name], v) for v in values]
    return grid


def points(grid):
    """Every combination of the grid's values, in order, as dicts."""
    names = list(grid)
    return [dict(zip(names, combination)) for combination in itertools.product(*(grid[n] for n in names))]


def metrics(result, omega_1):
    """The control engineer's numbers of one run."""
    t = result["time"]
    deflection, tip, tau = result["tip_deflection"], result["tip_position"], result["tau"]
    period = 2 * math.pi / omega_1
    last = t >= t[-1] - period
    final = tip[-1]
    band = 0.02 * abs(final)
    outside = np.nonzero(np.abs(tip - final) > band)[0]
    # Settled if the last period stays in the band; the settling time is the
    # first sample after the last one outside it.
    settled = band > 0 and not np.any(outside >= np.argmax(last))
    settling = float(t[outside[-1] + 1]) if settled and len(outside) else (0.0 if settled else math.nan)
    return {
        "peak_tip_deflection": float(np.max(np.abs(deflection))),
        "residual_vibration": float(np.sqrt(np.mean(deflection[last] ** 2))),
        "settling_time": settling,
        "peak_tau": float(np.max(np.abs(tau))),
    }


# Per worker process: the FMU extracted once, by content.
_EXTRACTED = {}


def _unzipped(fmu_bytes):
    from fmpy import extract, read_model_description

    key = hashlib.sha256(fmu_bytes).hexdigest()
    if key not in _EXTRACTED:
        directory = tempfile.mkdtemp(prefix="flexible-beam-sweep-")
        path = pathlib.Path(directory) / "FlexibleBeam.fmu"
        path.write_bytes(fmu_bytes)
        unzipdir = extract(str(path))
        _EXTRACTED[key] = (unzipdir, read_model_description(unzipdir))
    return _EXTRACTED[key]


def run_point(index, point, fmu_bytes, stop_time):
    """One grid point: the thesis experiment with `point` on top. Returns the
    row: its index, parameters, metrics (NaN on failure) and error."""
    from fmpy import simulate_fmu

    unzipdir, md = _unzipped(fmu_bytes)
    errors = []

    def logger(component, instance, status, category, message):
        if status >= 3:  # fmi2Error, fmi2Fatal
            errors.append(message.decode(errors="replace"))

    start = {"control_enabled": True, "tau_in": TAU, **point}
    row = {"index": index, **point, **{m: math.nan for m in METRICS}, "error": ""}
    try:
        result = simulate_fmu(unzipdir, model_description=md, start_values=start, stop_time=stop_time,
                              output_interval=OUTPUT_INTERVAL, output=OUTPUTS + ["omega[1]"], logger=logger)
        row.update(metrics(result, float(result["omega[1]"][-1])))
    except Exception as e:  # the FMU's refusal, or fmpy's
        row["error"] = errors[-1] if errors else f"{type(e).__name__}: {e}"
    return row


def run_sweep(client, fmu_path, grid_points, stop_time, on_row=None, progress=False, task=None):
    """Every grid point as a task on `client` (`task`, by default
    run_point, with the file's bytes); the rows in grid order. `on_row(row,
    done)` is called as each arrives."""
    import cloudpickle
    from distributed import as_completed

    # Run as a script, this file's functions travel to the workers by value;
    # imported as a module, the workers import it (PYTHONPATH), as any Dask
    # code. Its helper module travels by value either way.
    cloudpickle.register_pickle_by_value(beam_system)
    task = task or run_point
    fmu_bytes = pathlib.Path(fmu_path).read_bytes()
    # One copy of the file per worker, not per task.
    data = client.scatter(fmu_bytes, broadcast=True, hash=False)
    sweep_id = uuid.uuid4().hex[:8]
    futures = [client.submit(task, i, p, data, stop_time, pure=False, key=f"run-{sweep_id}-{i}")
               for i, p in enumerate(grid_points)]
    if progress:
        from distributed import progress as show_progress

        show_progress(futures)
        print(file=sys.stderr)
    rows = {}
    for done, future in enumerate(as_completed(futures), start=1):
        row = future.result()
        # Each grid point once, whatever the workers did.
        assert row["index"] not in rows
        rows[row["index"]] = row
        if on_row is not None:
            on_row(row, done)
    return [rows[i] for i in range(len(grid_points))]


def write_csv(path, names, rows, metric_names=METRICS):
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=names + metric_names + ["error"])
        writer.writeheader()
        for row in rows:
            writer.writerow({k: row[k] for k in names + metric_names + ["error"]})


# --- the system: BeamSystem.ssp -------------------------------------------

def system_descriptions(ssp_path):
    """The model description of each component of the SSP, by component name."""
    import zipfile

    from fmpy import read_model_description
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(str(ssp_path))
    out = {}
    with zipfile.ZipFile(ssp_path) as z, tempfile.TemporaryDirectory() as d:
        for component in ssd.system.elements:
            path = pathlib.Path(d) / pathlib.Path(component.source).name
            path.write_bytes(z.read(component.source))
            out[component.name] = read_model_description(str(path))
    return out


def parse_system_grid(specs, descriptions):
    """{"component.variable" or bare name: [values]}, typed and checked
    against the components' model descriptions (a bare name must be a
    parameter of every component that has it, with one type)."""
    grid = {}
    for spec in specs:
        name, values = split_spec(spec, grid)
        component, dot, variable = name.partition(".")
        if dot:
            if component not in descriptions:
                raise GridError(f"--grid: {component!r} is not a component of the system "
                                f"(components: {', '.join(sorted(descriptions))})")
            targets = [(component, variable)]
        else:
            variable = name
            targets = [(c, variable) for c, md in descriptions.items() if variable in parameters(md)]
            if not targets:
                raise GridError(f"--grid: {name!r} is a parameter of no component "
                                f"(name one as component.variable)")
        known = [parameters(descriptions[c]).get(v) for c, v in targets]
        if any(k is None for k in known):
            raise GridError(f"--grid: {name!r} is not a parameter of {descriptions[targets[0][0]].modelName} "
                            f"(parameters: {', '.join(sorted(parameters(descriptions[targets[0][0]])))})")
        grid[name] = [parse_value(known[0], v) for v in values]
    return grid


def overrides(point, descriptions):
    """The grid point as {"component.variable": value}, bare names expanded."""
    out = {}
    for name, value in point.items():
        if "." in name:
            out[name] = value
        else:
            for c, md in descriptions.items():
                if name in parameters(md):
                    out[f"{c}.{name}"] = value
    return out


# Per worker process: the SSP written once, by content.
_WRITTEN = {}


def run_system_point(index, point, ssp_bytes, stop_time):
    """One grid point: the system's slew with `point` on top. Returns the row."""
    key = hashlib.sha256(ssp_bytes).hexdigest()
    if key not in _WRITTEN:
        directory = tempfile.mkdtemp(prefix="beam-system-sweep-")
        path = pathlib.Path(directory) / "BeamSystem.ssp"
        path.write_bytes(ssp_bytes)
        _WRITTEN[key] = (path, system_descriptions(path))
    path, descriptions = _WRITTEN[key]
    row = {"index": index, **point, **{m: math.nan for m in SYSTEM_METRICS}, "error": ""}
    # fmpy's simulate_ssp logs through its default logger, which prints:
    # what the FMUs say is on standard output.
    log = io.StringIO()
    try:
        values = {**beam_system.bindings(path), **overrides(point, descriptions)}
        with contextlib.redirect_stdout(log):
            run = beam_system.run_fmpy(path, stop_time, overrides(point, descriptions))
            period = beam_system.damped_period(*beam_system.design_mode(path, values))
        # The metrics need the window every run shares: finish_system_rows.
        row["_run"] = {k: run[k] for k in SYSTEM_SERIES}
        row["_values"] = values
        row["first_mode_period"] = period
    except Exception as e:  # the FMU's refusal, or fmpy's
        errors = [line for line in log.getvalue().splitlines() if line.startswith("[ERROR]")]
        row["error"] = errors[-1].removeprefix("[ERROR] ") if errors else f"{type(e).__name__}: {e}"
    return row


# What finish_system_rows reads of each run.
SYSTEM_SERIES = ["time", "beam::tip_position", "beam::tip_deflection", "beam::theta", "beam::beam_rate",
                 "beam::envelope", "controller::tau", "controller::theta_set"]


def finish_system_rows(rows):
    """The metrics of the system's runs, on the window they share (from the
    latest set-point rest among the runs that ran); the runs' series
    dropped. Returns the window's start (NaN when no run ran)."""
    ran = [r for r in rows if "_run" in r]
    window = beam_system.common_window([r["_run"] for r in ran]) if ran else math.nan
    for r in ran:
        r.update(beam_system.metrics(r.pop("_run"), r.pop("_values"), window, r["first_mode_period"]))
        r["window"] = window
    return window


def grid_units(grid, descriptions):
    """The unit of each grid parameter, from the model descriptions ("" for
    none): "controller.slew_time" -> "s"."""
    units = {}
    for name in grid:
        component, _, variable = name.rpartition(".")
        mds = [descriptions[component]] if component else list(descriptions.values())
        found = [parameters(md)[variable] for md in mds if variable in parameters(md)]
        units[name] = (found[0].unit or "") if found else ""
    return units


def plot_system(path, grid, rows, units=None):
    """Each plotted metric against the first parameter, a line per value of
    the second, a column per value of the third (further ones: their first
    value); the limits dashed (u/L's the plant's deflection_limit / L);
    runs outside the linear model's envelope (the plant's `envelope` output
    past 1 at some time) ringed in red; a metric a run
    has not (it failed, or never settled) left out and counted in the
    footnote."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    units = units or {}
    names = list(grid)
    x = names[0]
    lines = names[1] if len(names) > 1 else None
    facets = grid[names[2]] if len(names) > 2 else [None]
    fixed = {n: grid[n][0] for n in names[3:]}
    keep = [r for r in rows if all(r[n] == v for n, v in fixed.items())]
    labels = {"settling_time": "2 % settling time (s)", "residual_vibration": "residual vibration (m)",
              "worst_tip_error": "tip error from rest + 5/10 s (m)",
              "peak_deflection_ratio": "peak |u(L)| / L (1)", "peak_rate_ratio": "peak beam rate / validity limit (1)",
              "peak_tau_ratio": "peak |tau| / torque limit (1)"}
    limits = {"peak_rate_ratio": 1.0, "peak_tau_ratio": 1.0}
    outside = lambda r: r["peak_envelope"] > 1.0  # noqa: E731
    fig, axes = plt.subplots(len(SYSTEM_PLOTTED), len(facets),
                             figsize=(4.5 * len(facets) + 1, 2.5 * len(SYSTEM_PLOTTED) + 0.6), squeeze=False, sharex=True)
    for j, facet in enumerate(facets):
        for i, m in enumerate(SYSTEM_PLOTTED):
            ax = axes[i, j]
            for value in (grid[lines] if lines else [None]):
                sel = [r for r in keep if (facet is None or r[names[2]] == facet) and (value is None or r[lines] == value)]
                sel.sort(key=lambda r: r[x])
                item = _item_name(lines, value, rows) if lines else ""
                ax.plot([r[x] for r in sel], [r[m] for r in sel], "o-", ms=3, label=f"{lines} = {item}" if lines else None)
                out = [r for r in sel if not r["error"] and outside(r)]
                ax.plot([r[x] for r in out], [r[m] for r in out], "o", ms=8, mfc="none", mec="red")
            if m in limits:
                ax.axhline(limits[m], color="grey", ls="--", lw=0.8)
            if m == "peak_deflection_ratio":
                # The validity limit's deflection_limit / L (one line per tip mass).
                for limit in sorted({r["deflection_limit_ratio"] for r in keep if not r["error"]}):
                    ax.axhline(limit, color="grey", ls="--", lw=0.8)
            if m in ("residual_vibration", "worst_tip_error"):
                ax.set_yscale("log")
            ax.grid(True, alpha=0.3)
            if j == 0:
                ax.set_ylabel(labels[m], fontsize=8)
            if i == 0 and facet is not None:
                ax.set_title(f"{names[2]} = {facet:g} {units.get(names[2], '')}", fontsize=9)
            if i == len(SYSTEM_PLOTTED) - 1:
                ax.set_xlabel(f"{x} ({units[x]})" if units.get(x) else x)
        if lines:
            axes[0, j].legend(fontsize=7)
    title = "BeamSystem.ssp: the slew of the system against its parameters"
    if fixed:
        title += " (" + ", ".join(f"{n} = {v}" for n, v in fixed.items()) + ")"
    fig.suptitle(title)
    failed = sum(1 for r in keep if r["error"])
    unsettled = sum(1 for r in keep if not r["error"] and math.isnan(r["settling_time"]))
    windows = {r["window"] for r in keep if not r["error"]}
    note = (f"Residual vibration and tip error on one window for every run, from {min(windows):.2f} s (the latest "
            f"set-point rest); red rings: outside the linear model's envelope.\nMissing points: {failed} runs "
            f"failed, {unsettled} never settled within 2 % (no settling time), a tip error past the run's end "
            f"(none).") if windows else "No run ran."
    fig.text(0.5, 0.005, note, ha="center", fontsize=8)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    fig.savefig(path, dpi=100)
    plt.close(fig)


_ITEM_NAMES = {}


def _item_name(name, value, rows):
    """An Enumeration value by its item name where the grid came from names."""
    return _ITEM_NAMES.get((name, value), f"{value:g}" if isinstance(value, float) else str(value))


def plot(path, grid, rows, units=None):
    """Heat maps of each metric over the first two varying parameters, one
    column per value of a third (further ones: their first value); lines for
    a single one. Axes carry the parameters' units; a metric with one value
    in every run is said in the footnote instead of drawn; a run that never
    settled is marked "n.s." where its settling time would be."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    units = units or {}
    named = lambda n: f"{n} ({units[n]})" if units.get(n) else n  # noqa: E731
    varying = [n for n in grid if len(grid[n]) > 1]
    labels = {"peak_tip_deflection": "peak |tip deflection| (m)", "residual_vibration": "residual vibration (m RMS)",
              "settling_time": "2 % settling time (s)", "peak_tau": "peak |tau| (N.m)"}
    fixed = {n: grid[n][0] for n in varying[3:]}
    keep = [r for r in rows if all(r[n] == v for n, v in fixed.items())]
    notes = []
    shown = []
    for m in METRICS:
        finite = np.array([r[m] for r in keep if math.isfinite(r[m])])
        if len(finite) > 1 and np.ptp(finite) <= 1e-9 * np.max(np.abs(finite)):
            notes.append(f"{labels[m]} is {finite[0]:.4g} in every run (not drawn)")
        else:
            shown.append(m)
    unsettled = sum(1 for r in keep if not r["error"] and math.isnan(r["settling_time"]))
    failed = sum(1 for r in keep if r["error"])
    if unsettled:
        notes.append(f"{unsettled} runs never settled within 2 % by the end of the run (n.s.)")
    if failed:
        notes.append(f"{failed} runs failed (blank)")
    if len(varying) < 2:
        fig, axes = plt.subplots(len(shown), 1, figsize=(7, 2.6 * len(shown) + 0.8), squeeze=False)
        x = varying[0] if varying else None
        for ax, m in zip(axes[:, 0], shown):
            xs = [r[x] for r in keep] if x else list(range(len(keep)))
            ax.plot(xs, [r[m] for r in keep], "o-")
            ax.set_ylabel(labels[m], fontsize=8)
            ax.grid(True, alpha=0.3)
        axes[-1, 0].set_xlabel(named(x) if x else "run")
    else:
        a, b = varying[0], varying[1]
        facets = grid[varying[2]] if len(varying) > 2 else [None]
        fig, axes = plt.subplots(len(shown), len(facets), figsize=(3.2 * len(facets) + 1, 2.7 * len(shown) + 0.8),
                                 squeeze=False)
        for i, m in enumerate(shown):
            values = np.array([r[m] for r in keep], dtype=float)
            vmin, vmax = np.nanmin(values) if np.any(np.isfinite(values)) else 0, np.nanmax(values) if np.any(np.isfinite(values)) else 1
            for j, facet in enumerate(facets):
                ax = axes[i, j]
                z = np.full((len(grid[b]), len(grid[a])), np.nan)
                for r in keep:
                    if facet is None or r[varying[2]] == facet:
                        z[grid[b].index(r[b]), grid[a].index(r[a])] = r[m]
                        if m == "settling_time" and not r["error"] and math.isnan(r[m]):
                            ax.text(grid[a].index(r[a]), grid[b].index(r[b]), "n.s.", ha="center", va="center",
                                    fontsize=6, color="red")
                image = ax.imshow(z, origin="lower", aspect="auto", vmin=vmin, vmax=vmax, cmap="viridis")
                ax.set_xticks(range(len(grid[a])), [f"{v:g}" for v in grid[a]], fontsize=7)
                ax.set_yticks(range(len(grid[b])), [f"{v:g}" for v in grid[b]], fontsize=7)
                if i == len(shown) - 1:
                    ax.set_xlabel(named(a))
                if j == 0:
                    ax.set_ylabel(f"{named(b)}\n{labels[m]}", fontsize=8)
                if i == 0 and facet is not None:
                    ax.set_title(f"{varying[2]} = {facet:g} {units.get(varying[2], '')}", fontsize=9)
            fig.colorbar(image, ax=axes[i, :].tolist(), shrink=0.9)
    title = ("FlexibleBeam.fmu with control_enabled: the thesis's continuous full-state feedback\n"
             "(the model's own, not BeamController), a 0.1 N.m step of the reference")
    if fixed:
        title += " (" + ", ".join(f"{n} = {v}" for n, v in fixed.items()) + ")"
    fig.suptitle(title, fontsize=10)
    if notes:
        fig.text(0.5, 0.005, "; ".join(notes) + ".", ha="center", fontsize=8)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--grid", action="append", default=[], metavar="NAME=v1,v2,...",
                        help="a parameter and its values (repeatable); default: zeta_c x omega_r x tip_mass")
    parser.add_argument("--stop-time", type=float, default=None,
                        help=f"seconds per run (default {DEFAULT_STOP_TIME}, with --system {SYSTEM_STOP_TIME})")
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "target" / "sweep")
    parser.add_argument("--fmu", type=pathlib.Path, default=ROOT / "target" / "fmu" / "FlexibleBeam.fmu")
    parser.add_argument("--system", action="store_true", help="study BeamSystem.ssp (plant and controller)")
    parser.add_argument("--ssp", type=pathlib.Path, default=ROOT / "target" / "fmu" / "BeamSystem.ssp")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler (tcp://host:8786)")
    where.add_argument("--workers", type=int, help="worker processes of the local cluster (default: one per core)")
    args = parser.parse_args(argv)

    from distributed import Client, LocalCluster
    from fmpy import read_model_description

    stop_time = args.stop_time if args.stop_time is not None else (
        SYSTEM_STOP_TIME if args.system else DEFAULT_STOP_TIME)
    if not (math.isfinite(stop_time) and stop_time > 0):
        parser.error(f"--stop-time {stop_time}: a positive number of seconds")
    if args.system:
        if not args.ssp.exists():
            parser.error(f"{args.ssp} does not exist: build it with `cargo run --release -p build-fmu`")
        descriptions = system_descriptions(args.ssp)
        try:
            grid = parse_system_grid(args.grid or DEFAULT_SYSTEM_GRID, descriptions)
        except GridError as e:
            parser.error(str(e))
        for name, values in grid.items():
            for spec in args.grid or DEFAULT_SYSTEM_GRID:
                if spec.split("=")[0].strip() == name:
                    for text, value in zip(spec.partition("=")[2].split(","), values):
                        _ITEM_NAMES[name, value] = text.strip()
        path, task, metric_names = args.ssp, run_system_point, SYSTEM_METRICS
    else:
        if not args.fmu.exists():
            parser.error(f"{args.fmu} does not exist: build it with `cargo run --release -p build-fmu`")
        md = read_model_description(str(args.fmu))
        try:
            grid = parse_grid(args.grid, md) if args.grid else dict(DEFAULT_GRID)
        except GridError as e:
            parser.error(str(e))
        path, task, metric_names = args.fmu, run_point, METRICS
    grid_points = points(grid)
    args.out.mkdir(parents=True, exist_ok=True)

    started = time.perf_counter()
    if args.scheduler:
        client = Client(args.scheduler)
        cluster = None
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, dashboard_address=None)
        client = Client(cluster)
    try:
        print(f"{len(grid_points)} runs on {len(client.scheduler_info()['workers'])} workers "
              f"({args.scheduler or 'local cluster'})", file=sys.stderr)
        rows = run_sweep(client, path, grid_points, stop_time, progress=True, task=task)
        if args.system:
            finish_system_rows(rows)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    elapsed = time.perf_counter() - started

    names = list(grid)
    csv_path, png_path = args.out / "results.csv", args.out / "sweep.png"
    write_csv(csv_path, names, rows, metric_names)
    if args.system:
        plot_system(png_path, grid, rows, grid_units(grid, descriptions))
    else:
        plot(png_path, grid, rows, {n: (v.unit or "") for n, v in parameters(md).items()})
    failed = [r for r in rows if r["error"]]
    print(f"{len(rows)} runs in {elapsed:.1f} s ({len(rows) / elapsed:.1f} per second), {len(failed)} failed")
    for r in failed[:5]:
        print(f"  {', '.join(f'{n} = {r[n]}' for n in names)}: {r['error']}")
    print(f"wrote {csv_path}\nwrote {png_path}")


if __name__ == "__main__":
    main()
