"""Benchmark: fmpy's wall time for the thesis run (0.1 N.m step, two periods
of the first mode, outputs every 3 ms) with FlexibleBeam.fmu as a Model
Exchange FMU (CVode at three tolerances) beside the same run in
Co-Simulation (the exact step), the baseline measured in the same run.

Usage: .venv/bin/python tests/python/bench_model_exchange.py [path/to/FlexibleBeam.fmu]
"""

import pathlib
import sys
import time

import numpy as np
from fmpy import extract, read_model_description, simulate_fmu

ROOT = pathlib.Path(__file__).resolve().parents[2]


def best_of(repeats, run):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run()
        times.append(time.perf_counter() - t0)
    return min(times)


def main():
    fmu = str(sys.argv[1]) if len(sys.argv) > 1 else str(ROOT / "target" / "fmu" / "FlexibleBeam.fmu")
    md = read_model_description(fmu)
    unzipped = extract(fmu)  # extracted once, as a sweep would
    stop, step = float(md.defaultExperiment.stopTime), float(md.defaultExperiment.stepSize)
    print(f"fmpy, thesis run: {stop:.4f} s simulated, outputs every {step} s; best of 5")
    print(f"{'n_modes':>7} {'loop':>6} {'interface':<24} {'wall (ms)':>10} {'vs CS':>7}")
    for n in (2, 20):
        for control in (False, True):
            start = {"tau_in": 0.1, "n_modes": n, "control_enabled": control}

            def cs():
                return simulate_fmu(unzipped, model_description=md, start_values=start, stop_time=stop,
                                    output_interval=step)

            baseline = best_of(5, cs)
            loop = "closed" if control else "open"
            print(f"{n:>7} {loop:>6} {'Co-Simulation (exact)':<24} {baseline * 1e3:>10.1f} {1.0:>7.2f}")
            for rtol in (1e-5, 1e-8, 1e-10):
                if n == 20 and control and rtol < 1e-8:
                    continue  # does not converge there (see the README)

                def me():
                    return simulate_fmu(unzipped, model_description=md, fmi_type="ModelExchange", solver="CVode",
                                        relative_tolerance=rtol, start_values=start, stop_time=stop,
                                        output_interval=step, logger=lambda *a: None)

                t = best_of(5, me)
                print(f"{n:>7} {loop:>6} {f'ME, CVode rtol {rtol:g}':<24} {t * 1e3:>10.1f} {t / baseline:>7.2f}")


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
