"""Benchmark of examples/sweep.py: simulations per second for the default grid
(125 runs, 8 s each) on a local Dask cluster of 1 and 2 workers, and where
the time of one run goes: fmpy's extraction (once per worker), its
instantiation, initialization and result handling, and the FMU's own steps
(the fmi2DoStep calls, timed around fmpy's call of the C function: an upper
bound of the FMU's share, since ctypes's overhead is inside it).

Usage: .venv/bin/python tests/python/bench_sweep.py [path/to/FlexibleBeam.fmu]
"""

import pathlib
import sys
import time

from distributed import Client, LocalCluster
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "examples"))
import sweep  # noqa: E402


def sweep_rate(fmu, workers, points):
    with LocalCluster(n_workers=workers, threads_per_worker=1, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        sweep.run_sweep(client, fmu, points[:4], sweep.DEFAULT_STOP_TIME)  # warm the workers
        t = time.perf_counter()
        rows = sweep.run_sweep(client, fmu, points, sweep.DEFAULT_STOP_TIME)
        elapsed = time.perf_counter() - t
    assert not any(r["error"] for r in rows)
    return len(rows) / elapsed


def one_run(fmu):
    t = time.perf_counter()
    unzipdir = extract(fmu)
    md = read_model_description(unzipdir)
    extraction = time.perf_counter() - t
    start = {"control_enabled": True, "tau_in": sweep.TAU}
    run = lambda: simulate_fmu(unzipdir, model_description=md, start_values=start,
                               stop_time=sweep.DEFAULT_STOP_TIME, output_interval=sweep.OUTPUT_INTERVAL,
                               output=sweep.OUTPUTS + ["omega[1]"])
    run()
    stepping = [0.0]
    original = FMU2Slave.doStep

    def timed(self, *args, **kwargs):
        t = time.perf_counter()
        try:
            return original(self, *args, **kwargs)
        finally:
            stepping[0] += time.perf_counter() - t

    total = []
    for _ in range(5):
        stepping[0] = 0.0
        FMU2Slave.doStep = timed
        try:
            t = time.perf_counter()
            run()
            total.append((time.perf_counter() - t, stepping[0]))
        finally:
            FMU2Slave.doStep = original
    return extraction, min(total)


def main():
    fmu = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "target" / "fmu" / "FlexibleBeam.fmu")
    points = sweep.points(sweep.DEFAULT_GRID)
    steps = round(sweep.DEFAULT_STOP_TIME / sweep.OUTPUT_INTERVAL)
    print(f"default grid: {len(points)} runs of {sweep.DEFAULT_STOP_TIME} s ({steps} steps of "
          f"{sweep.OUTPUT_INTERVAL} s each)")
    rates = {w: sweep_rate(fmu, w, points) for w in (1, 2)}
    for w, rate in rates.items():
        print(f"  {w} worker{'s' if w > 1 else ' '}: {rate:6.1f} simulations per second "
              f"({rate / rates[1]:.2f} x one worker)")
    extraction, (total, stepping) = one_run(fmu)
    print(f"one run: {total * 1e3:.1f} ms; in fmi2DoStep {stepping * 1e3:.1f} ms ({stepping / total:.1%}, "
          f"{stepping / steps * 1e6:.2f} us per step with ctypes), outside it {1 - stepping / total:.1%}")
    print(f"extraction and model description, once per worker: {extraction * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
