"""A parameter study of FlexibleBeam.fmu on Dask: every grid point one fmpy
simulation, run as a Dask task on a local cluster or on an existing one.

Each run is the thesis experiment (a 0.1 N.m step of tau_in from rest,
outputs every 3 ms) with the feedback on and the grid's values set on top;
per run it reports what a control engineer reads: the peak |tip_deflection|,
the residual vibration (RMS of tip_deflection over the last period of the
first flexible mode), the 2 % settling time of tip_position and the peak
|tau|. Writes DIR/results.csv (a row per grid point: its parameters under
their FMU names, the metrics, an `error` column) and DIR/sweep.png.

Usage:
    python examples/sweep.py [--grid NAME=v1,v2,...]... [--stop-time S]
                             [--out DIR] [--fmu PATH]
                             [--scheduler ADDRESS | --workers N]

Without --grid: zeta_c x omega_r x tip_mass (125 runs). Without
--scheduler: a distributed.LocalCluster of --workers processes (default:
one per core). A run that fails (a value out of range, a refused call) is a
row with the FMU's message; a worker lost mid-sweep costs only its tasks,
which Dask runs again, and every grid point is in the results once.
"""

import argparse
import csv
import hashlib
import itertools
import math
import pathlib
import sys
import tempfile
import time
import uuid

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]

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


def parse_grid(specs, model_description):
    """{name: [values]} from NAME=v1,v2,... specifications, typed and checked
    against the model description; GridError says what is wrong."""
    known = parameters(model_description)
    grid = {}
    for spec in specs:
        name, sep, values = spec.partition("=")
        name = name.strip()
        if not sep or not values.strip():
            raise GridError(f"--grid {spec!r}: expected NAME=v1,v2,...")
        if name not in known:
            raise GridError(f"--grid: {name!r} is not a parameter of {model_description.modelName} "
                            f"(parameters: {', '.join(sorted(known))})")
        if name in grid:
            raise GridError(f"--grid: {name} is given twice")
        grid[name] = [parse_value(known[name], v.strip()) for v in values.split(",")]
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


def run_sweep(client, fmu_path, grid_points, stop_time, on_row=None, progress=False):
    """Every grid point as a task on `client`; the rows in grid order.
    `on_row(row, done)` is called as each arrives."""
    from distributed import as_completed

    # Run as a script, this file's functions travel to the workers by value;
    # imported as a module, the workers import it (PYTHONPATH), as any Dask code.
    fmu_bytes = pathlib.Path(fmu_path).read_bytes()
    # One copy of the FMU per worker, not per task.
    data = client.scatter(fmu_bytes, broadcast=True, hash=False)
    sweep_id = uuid.uuid4().hex[:8]
    futures = [client.submit(run_point, i, p, data, stop_time, pure=False, key=f"run-{sweep_id}-{i}")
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


def write_csv(path, names, rows):
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=names + METRICS + ["error"])
        writer.writeheader()
        for row in rows:
            writer.writerow({k: row[k] for k in names + METRICS + ["error"]})


def plot(path, grid, rows):
    """Heat maps of each metric over the first two varying parameters, one
    column per value of a third (further ones: their first value); lines for
    a single one."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    varying = [n for n in grid if len(grid[n]) > 1]
    labels = {"peak_tip_deflection": "peak |tip deflection| (m)", "residual_vibration": "residual vibration (m RMS)",
              "settling_time": "2 % settling time (s)", "peak_tau": "peak |tau| (N.m)"}
    fixed = {n: grid[n][0] for n in varying[3:]}
    keep = [r for r in rows if all(r[n] == v for n, v in fixed.items())]
    if len(varying) < 2:
        fig, axes = plt.subplots(len(METRICS), 1, figsize=(7, 2.6 * len(METRICS)), squeeze=False)
        x = varying[0] if varying else None
        for ax, m in zip(axes[:, 0], METRICS):
            xs = [r[x] for r in keep] if x else list(range(len(keep)))
            ax.plot(xs, [r[m] for r in keep], "o-")
            ax.set_ylabel(labels[m], fontsize=8)
            ax.grid(True, alpha=0.3)
        axes[-1, 0].set_xlabel(x or "run")
    else:
        a, b = varying[0], varying[1]
        facets = grid[varying[2]] if len(varying) > 2 else [None]
        fig, axes = plt.subplots(len(METRICS), len(facets), figsize=(3.2 * len(facets) + 1, 2.7 * len(METRICS)),
                                 squeeze=False)
        for i, m in enumerate(METRICS):
            values = np.array([r[m] for r in keep], dtype=float)
            vmin, vmax = np.nanmin(values) if np.any(np.isfinite(values)) else 0, np.nanmax(values) if np.any(np.isfinite(values)) else 1
            for j, facet in enumerate(facets):
                ax = axes[i, j]
                z = np.full((len(grid[b]), len(grid[a])), np.nan)
                for r in keep:
                    if facet is None or r[varying[2]] == facet:
                        z[grid[b].index(r[b]), grid[a].index(r[a])] = r[m]
                image = ax.imshow(z, origin="lower", aspect="auto", vmin=vmin, vmax=vmax, cmap="viridis")
                ax.set_xticks(range(len(grid[a])), [f"{v:g}" for v in grid[a]], fontsize=7)
                ax.set_yticks(range(len(grid[b])), [f"{v:g}" for v in grid[b]], fontsize=7)
                if i == len(METRICS) - 1:
                    ax.set_xlabel(a)
                if j == 0:
                    ax.set_ylabel(f"{b}\n{labels[m]}", fontsize=8)
                if i == 0 and facet is not None:
                    ax.set_title(f"{varying[2]} = {facet:g}", fontsize=9)
            fig.colorbar(image, ax=axes[i, :].tolist(), shrink=0.9)
    title = "FlexibleBeam.fmu, closed loop, 0.1 N.m step"
    if fixed:
        title += " (" + ", ".join(f"{n} = {v}" for n, v in fixed.items()) + ")"
    fig.suptitle(title)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--grid", action="append", default=[], metavar="NAME=v1,v2,...",
                        help="a parameter and its values (repeatable); default: zeta_c x omega_r x tip_mass")
    parser.add_argument("--stop-time", type=float, default=DEFAULT_STOP_TIME)
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "target" / "sweep")
    parser.add_argument("--fmu", type=pathlib.Path, default=ROOT / "target" / "fmu" / "FlexibleBeam.fmu")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler (tcp://host:8786)")
    where.add_argument("--workers", type=int, help="worker processes of the local cluster (default: one per core)")
    args = parser.parse_args(argv)

    from distributed import Client, LocalCluster
    from fmpy import read_model_description

    if not args.fmu.exists():
        parser.error(f"{args.fmu} does not exist: build it with `cargo run --release -p build-fmu`")
    if not (math.isfinite(args.stop_time) and args.stop_time > 0):
        parser.error(f"--stop-time {args.stop_time}: a positive number of seconds")
    md = read_model_description(str(args.fmu))
    try:
        grid = parse_grid(args.grid, md) if args.grid else dict(DEFAULT_GRID)
    except GridError as e:
        parser.error(str(e))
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
        rows = run_sweep(client, args.fmu, grid_points, args.stop_time, progress=True)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    elapsed = time.perf_counter() - started

    names = list(grid)
    csv_path, png_path = args.out / "results.csv", args.out / "sweep.png"
    write_csv(csv_path, names, rows)
    plot(png_path, grid, rows)
    failed = [r for r in rows if r["error"]]
    print(f"{len(rows)} runs in {elapsed:.1f} s ({len(rows) / elapsed:.1f} per second), {len(failed)} failed")
    for r in failed[:5]:
        print(f"  {', '.join(f'{n} = {r[n]}' for n in names)}: {r['error']}")
    print(f"wrote {csv_path}\nwrote {png_path}")


if __name__ == "__main__":
    main()
