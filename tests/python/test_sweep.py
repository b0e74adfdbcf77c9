"""examples/sweep.py: a parameter study of FlexibleBeam.fmu on Dask. The same
numbers as serial fmpy runs on a local cluster and on a real scheduler with
worker processes, nothing lost when a worker is killed, bad grids reported."""

import csv
import json
import math
import os
import pathlib
import signal
import subprocess
import sys
import time

import pytest
from distributed import Client, LocalCluster
from fmpy import read_model_description, simulate_fmu

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "examples"))
# The worker processes import the example as this process does.
os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT / "examples"), os.environ.get("PYTHONPATH")]))
import sweep  # noqa: E402

SMALL = ["zeta_c=0.3,0.7", "tip_mass=0,0.2"]
STOP = 2.0


def serial(fmu_path, grid_points, stop_time):
    """The same runs, one after the other, straight through fmpy."""
    rows = []
    for point in grid_points:
        start = {"control_enabled": True, "tau_in": sweep.TAU, **point}
        result = simulate_fmu(fmu_path, start_values=start, stop_time=stop_time,
                              output_interval=sweep.OUTPUT_INTERVAL, output=sweep.OUTPUTS + ["omega[1]"])
        rows.append({**point, **sweep.metrics(result, float(result["omega[1]"][-1]))})
    return rows


def same(rows, expected):
    assert len(rows) == len(expected)
    for row, want in zip(rows, expected):
        assert row["error"] == ""
        for key, value in want.items():
            # Bit for bit: the same computation in another process.
            assert row[key] == value or (math.isnan(row[key]) and math.isnan(value)), (key, row, want)


def grid_points(fmu_path, specs):
    return sweep.points(sweep.parse_grid(specs, read_model_description(fmu_path)))


def test_a_local_cluster_gives_the_numbers_of_serial_runs(fmu_path):
    points = grid_points(fmu_path, SMALL)
    assert len(points) == 4
    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster, Client(cluster) as client:
        rows = sweep.run_sweep(client, fmu_path, points, STOP)
    same(rows, serial(fmu_path, points, STOP))


@pytest.fixture
def dask_cluster(tmp_path):
    """A real `dask scheduler` and two `dask worker` processes on localhost."""
    dask = pathlib.Path(sys.executable).parent / "dask"
    scheduler_file = tmp_path / "scheduler.json"
    env = dict(os.environ, DASK_DISTRIBUTED__WORKER__DAEMON="False")
    procs = [subprocess.Popen([str(dask), "scheduler", "--host", "127.0.0.1", "--port", "0",
                               "--dashboard-address", ":0", "--scheduler-file", str(scheduler_file)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)]
    deadline = time.time() + 60
    while not scheduler_file.exists() and time.time() < deadline:
        time.sleep(0.1)
    address = json.loads(scheduler_file.read_text())["address"]
    workers = [subprocess.Popen([str(dask), "worker", address, "--nworkers", "1", "--nthreads", "1",
                                 "--no-dashboard", "--host", "127.0.0.1"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
               for _ in range(2)]
    procs += workers
    with Client(address) as client:
        client.wait_for_workers(2, timeout=60)
    try:
        yield address, workers
    finally:
        for p in procs:
            p.kill()
            p.wait()


def test_a_real_scheduler_and_two_workers_give_the_same_through_the_command_line(fmu_path, dask_cluster, tmp_path):
    address, _ = dask_cluster
    out = tmp_path / "out"
    args = [sys.executable, str(ROOT / "examples" / "sweep.py"), "--fmu", fmu_path, "--out", str(out),
            "--stop-time", str(STOP), "--scheduler", address]
    for spec in SMALL:
        args += ["--grid", spec]
    r = subprocess.run(args, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "4 runs" in r.stdout and "0 failed" in r.stdout
    with open(out / "results.csv") as f:
        table = list(csv.DictReader(f))
    assert (out / "sweep.png").stat().st_size > 10_000
    expected = serial(fmu_path, grid_points(fmu_path, SMALL), STOP)
    assert len(table) == len(expected)
    for row, want in zip(table, expected):
        assert row["error"] == ""
        for key, value in want.items():
            # Written with repr: the float reads back bit for bit.
            assert float(row[key]) == value or (math.isnan(float(row[key])) and math.isnan(value)), (key, row)


def test_a_worker_killed_mid_sweep_loses_nothing(fmu_path, dask_cluster):
    address, workers = dask_cluster
    points = grid_points(fmu_path, ["zeta_c=0.2,0.4,0.6,0.8", "omega_r=1,2,3,4,5", "tip_mass=0,0.3"])
    assert len(points) == 40
    killed = []

    def on_row(row, done):
        if done == 3 and not killed:
            workers[0].send_signal(signal.SIGKILL)
            killed.append(done)

    with Client(address) as client:
        rows = sweep.run_sweep(client, fmu_path, points, 6.0, on_row=on_row)
        # The kill took: one worker is left.
        assert killed and workers[0].wait(timeout=30) == -signal.SIGKILL
    assert [r["index"] for r in rows] == list(range(40))
    same(rows, serial(fmu_path, points, 6.0))


def run_cli(fmu_path, tmp_path, *grid):
    args = [sys.executable, str(ROOT / "examples" / "sweep.py"), "--fmu", fmu_path, "--out", str(tmp_path),
            "--stop-time", "0.5", "--workers", "1"]
    for spec in grid:
        args += ["--grid", spec]
    return subprocess.run(args, capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("spec, message", [
    ("stiffness=1,2", "'stiffness' is not a parameter of FlexibleBeam (parameters: EI, L, accelerometer_bandwidth, basis"),
    ("n_modes=2.5", "n_modes = '2.5' is not an Integer"),
    ("control_enabled=maybe", "control_enabled = 'maybe' is not a Boolean"),
    ("basis=triangle", "basis = 'triangle' is not an item of Basis: allowed clamped_free (1), clamped_payload (2), system (3)"),
    ("zeta_c", "--grid 'zeta_c': expected NAME=v1,v2,..."),
    ("L=inf", "L = 'inf' is not a Real"),
])
def test_a_bad_grid_is_refused_before_any_run(fmu_path, tmp_path, spec, message):
    r = run_cli(fmu_path, tmp_path, spec)
    assert r.returncode == 2
    assert message in r.stderr, r.stderr
    assert not (tmp_path / "results.csv").exists()


def test_a_value_out_of_range_is_a_row_with_the_fmus_message(fmu_path, tmp_path):
    r = run_cli(fmu_path, tmp_path, "zeta_c=0.5,1.5", "n_modes=2,0")
    assert r.returncode == 0, r.stderr
    assert "4 runs" in r.stdout and "3 failed" in r.stdout
    with open(tmp_path / "results.csv") as f:
        table = list(csv.DictReader(f))
    by = {(row["zeta_c"], row["n_modes"]): row for row in table}
    assert by[("0.5", "2")]["error"] == "" and float(by[("0.5", "2")]["peak_tau"]) > 0
    assert "zeta_c = 1.5 is out of range: allowed 0 < value < 1" in by[("1.5", "2")]["error"]
    assert "n_modes = 0 is out of range: allowed 1 <= n_modes <= 20" in by[("0.5", "0")]["error"]
    assert math.isnan(float(by[("1.5", "0")]["peak_tau"]))


# --- --system: BeamSystem.ssp -----------------------------------------------

import beam_system  # noqa: E402

SYSTEM_GRID = ["controller.shaper=none,zvd", "hub_inertia=0", "controller.slew_time=8"]
SYSTEM_STOP = 12.0


def test_a_system_sweep_on_a_local_cluster_gives_the_numbers_of_serial_runs(ssp_path):
    descriptions = sweep.system_descriptions(ssp_path)
    grid = sweep.parse_system_grid(SYSTEM_GRID, descriptions)
    assert grid == {"controller.shaper": [1, 3], "hub_inertia": [0.0], "controller.slew_time": [8.0]}
    points = sweep.points(grid)
    # A bare name sets every component that has it: the plant's hub and the
    # design model's.
    assert sweep.overrides(points[0], descriptions) == {
        "controller.shaper": 1, "beam.hub_inertia": 0.0, "controller.hub_inertia": 0.0, "controller.slew_time": 8.0}
    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster, Client(cluster) as client:
        rows = sweep.run_sweep(client, ssp_path, points, SYSTEM_STOP, task=sweep.run_system_point)
    window = sweep.finish_system_rows(rows)
    # The runs share one window, from the latest set-point rest: the ZVD
    # run's, a damped period of the design loop's first mode after the
    # unshaped one's.
    serial = [beam_system.run_fmpy(ssp_path, SYSTEM_STOP, sweep.overrides(p, descriptions)) for p in points]
    rests = [beam_system.rest_time(run) for run in serial]
    assert window == max(rests) == rests[1] and rests[1] - rests[0] == pytest.approx(rows[1]["first_mode_period"], abs=0.004)
    for point, row, run in zip(points, rows, serial):
        values = {**beam_system.bindings(ssp_path), **sweep.overrides(point, descriptions)}
        period = beam_system.damped_period(*beam_system.design_mode(ssp_path, values))
        want = beam_system.metrics(run, values, window, period)
        assert row["error"] == "" and "_run" not in row and row["window"] == window
        for key, value in want.items():
            assert row[key] == value or (math.isnan(row[key]) and math.isnan(value)), (key, row, want)
    # On the direct drive the loop damps the first mode lightly and the ZVD
    # shaper takes out most of the ring (measured: 15 mm against 0.19 mm);
    # the slew stays in the linear range.
    assert rows[1]["residual_vibration"] < 0.1 * rows[0]["residual_vibration"], rows
    assert all(r["peak_envelope"] < 1 and r["peak_deflection_ratio"] < r["deflection_limit_ratio"]
               and r["peak_rate_ratio"] < 1 for r in rows)


@pytest.mark.parametrize("tip_mass", [0.0, 0.3])
def test_the_plotted_validity_limits_are_the_plants(fmu_path, tip_mass):
    # The dashed limits of slew.png and the system sweep, computed by the
    # examples from the parameters, against FlexibleBeam's calculated
    # parameters (the same closed forms: to rounding).
    from fmpy import simulate_fmu

    r = simulate_fmu(fmu_path, start_values={"tip_mass": tip_mass}, stop_time=0.003, output_interval=0.003,
                     output=["rate_limit", "deflection_limit"])
    values = {"beam.tip_mass": tip_mass}
    assert beam_system.deflection_limit(values) == pytest.approx(r["deflection_limit"][0], rel=1e-13)
    assert beam_system.rate_limit(values) == pytest.approx(r["rate_limit"][0], rel=1e-12)


def run_system_cli(ssp_path, tmp_path, *grid):
    args = [sys.executable, str(ROOT / "examples" / "sweep.py"), "--system", "--ssp", ssp_path,
            "--out", str(tmp_path), "--stop-time", "0.3", "--workers", "1"]
    for spec in grid:
        args += ["--grid", spec]
    return subprocess.run(args, capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("spec, message", [
    ("controler.slew_time=1", "'controler' is not a component of the system (components: beam, controller)"),
    ("controller.stiffness=1", "'controller.stiffness' is not a parameter of BeamController"),
    ("controller.shaper=zzz", "shaper = 'zzz' is not an item of Shaper: allowed none (1), zv (2), zvd (3)"),
    ("mass=1", "'mass' is a parameter of no component"),
])
def test_a_bad_system_grid_is_refused_before_any_run(ssp_path, tmp_path, spec, message):
    r = run_system_cli(ssp_path, tmp_path, spec)
    assert r.returncode == 2
    assert message in r.stderr, r.stderr
    assert not (tmp_path / "results.csv").exists()


def test_a_system_value_out_of_range_is_a_row_with_the_fmus_message(ssp_path, tmp_path):
    r = run_system_cli(ssp_path, tmp_path, "controller.slew_time=-1,10")
    assert r.returncode == 0, r.stderr
    assert "2 runs" in r.stdout and "1 failed" in r.stdout
    with open(tmp_path / "results.csv") as f:
        table = {row["controller.slew_time"]: row for row in csv.DictReader(f)}
    assert table["10.0"]["error"] == ""
    assert "parameter slew_time = -1 is out of range: allowed 0 <= slew_time <= 1000" in table["-1.0"]["error"]
    assert (tmp_path / "sweep.png").stat().st_size > 10_000
