"""The main job's thesis figures: each example writes its figures, named after
them, and its data, and the data say what the thesis says."""

import pathlib
import re
import subprocess
import sys

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def run(script, fmu_path, out):
    r = subprocess.run([sys.executable, str(ROOT / "examples" / script), fmu_path, str(out)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return r.stdout


def table(path):
    return np.genfromtxt(path, delimiter=",", names=True)


def test_figures_3_and_4_show_the_tip_converging_to_the_rigid_link_with_stiffness(fmu_path, tmp_path):
    run("thesis_stiffness.py", fmu_path, tmp_path)
    for n in (3, 4):
        assert (tmp_path / f"figure{n}.png").stat().st_size > 10_000
    t = table(tmp_path / "stiffness.csv")
    # Figure 3: EI = 14.7917 N.m2; Figure 4: EI = 100.
    lag = {n: np.max(np.abs(t[f"figure{n}_tip_position"] - t[f"figure{n}_rigid_tip_position"])) for n in (3, 4)}
    # The rigid link is the same (the stiffness does not enter it) ...
    assert np.array_equal(t["figure3_rigid_tip_position"], t["figure4_rigid_tip_position"])
    # ... and the stiffer beam follows it closely: 2.1 mm against 14.4 mm.
    assert lag[4] < lag[3] / 5


def test_figures_8_9_and_11_from_the_thesis_experiment(fmu_path, tmp_path):
    run("thesis_step_response.py", fmu_path, tmp_path)
    for n in (8, 9, 11):
        assert (tmp_path / f"figure{n}.png").stat().st_size > 10_000
    t = table(tmp_path / "step_response.csv")
    # Open loop the torque is the step; closed loop the feedback shapes it.
    assert np.all(t["open_tau"] == 0.1)
    assert np.ptp(t["closed_tau"]) > 0.05


def test_the_main_jobs_slew_stays_in_the_linear_range_and_settles(ssp_path, fmu_path, tmp_path):
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "system_slew.py"), ssp_path, fmu_path, str(tmp_path)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    for name in ("slew.png", "thesis_step.png"):
        assert (tmp_path / name).stat().st_size > 10_000
    # The two masters run the same system: fmpy's simulate_ssp, given the
    # SSD's bindings, gives libcosim's numbers.
    assert "gives libcosim's numbers bit for bit: True" in r.stdout
    t = table(tmp_path / "slew.csv")
    for shaper in ("none", "zvd"):
        deflection = np.abs(t[f"{shaper}beamtip_deflection"])
        rate = np.abs(t[f"{shaper}beambeam_rate"])
        tau = np.abs(t[f"{shaper}controllertau"])
        tip = t[f"{shaper}beamtip_position"]
        assert np.max(deflection) < 0.05 * 5.0, shaper
        assert np.max(rate) < 1.0385 / 4, shaper
        assert np.max(tau) < 1.0, shaper
        # Settled: the last 5 s within 2 % of the slew of the target.
        assert np.all(np.abs(tip[t["time"] > 20.0] - 2.5) < 0.05), shaper
    # On one window from the later set-point rest (the shaped run's) the
    # ring about the slow motion is below a millimetre with and without the
    # shaper (measured 0.29 and 0.15 mm): the loop on the 0.5 kg.m2 hub
    # damps the first mode, and a shaper has nothing left to take out.
    # What remains is the slow motion, the tip's positioning error, which
    # the figure puts beside it: within the 2 mm target from 5 s after the
    # rest (measured 0.22 mm; 23 mm before the sensors' reference had the
    # beam's quasi-static bending in it).
    rests = []
    for shaper in ("none", "zvd"):
        moving = np.nonzero(np.diff(t[f"{shaper}controllertheta_set"]) != 0)[0]
        rests.append(t["time"][moving[-1] + 1])
    start = rests[1]
    # The ZVD shaper lasts one damped period of the design loop's first mode.
    period = rests[1] - rests[0]
    windows = [float(x) for x in re.findall(r"residual vibration [0-9.e+-]+ m from ([0-9.]+) s", r.stdout)]
    # Printed to 0.01 s (0.005 of rounding), the rest taken there a sample
    # (3 ms) from where it is read here: 11.76 against 11.754 measured.
    assert windows == [pytest.approx(start, abs=0.008)] * 2, windows
    printed = [float(x) for x in re.findall(r"residual vibration ([0-9.e+-]+) m from", r.stdout)]
    for shaper, value in zip(("none", "zvd"), printed):
        # The ring about a one-period moving average, computed here.
        u = t[f"{shaper}beamtip_deflection"][t["time"] >= start]
        width = 2 * int(round(period / 0.003 / 2)) + 1
        mean = np.convolve(u, np.ones(width) / width, mode="valid")
        ring = np.max(np.abs(u[width // 2: width // 2 + len(mean)] - mean))
        # The period read off the rests is the design's to a sample; at
        # 0.3 mm the measure holds the slow motion's curvature over the
        # averaging (P^2 u''/24), which moves with the width: 2 % measured.
        assert value == pytest.approx(ring, rel=0.05), (shaper, value, ring)
        assert ring < 1e-3, shaper
    tip_errors = [float(x) for x in re.findall(r"\(worst after ([0-9.e+-]+) m\)", r.stdout)]
    assert len(tip_errors) == 2 and all(0.0 < x < 2e-3 for x in tip_errors), tip_errors


def test_the_rotation_example_shows_the_stiffened_beam_bending_less(fmu_path, tmp_path):
    out = run("rotation_effects.py", fmu_path, tmp_path)
    for name in ("spin_up.png", "slew.png"):
        assert (tmp_path / name).stat().st_size > 10_000
    t = table(tmp_path / "spin_up.csv")
    # The largest tip deflections of tests/python/test_rotating.py (the
    # exact beam: 0.4001 and 0.8579 m).
    peak = {c: np.max(np.abs(t[c])) for c in t.dtype.names if c != "time"}
    assert abs(peak["omega4_stiffening_tip_deflection"] - 0.4003) < 5e-4
    assert abs(peak["omega10_stiffening_tip_deflection"] - 0.8595) < 5e-4
    assert peak["omega4_linear_tip_deflection"] > 0.419 and peak["omega10_linear_tip_deflection"] > 1.04
    s = table(tmp_path / "slew.csv")
    # The slew peaks at 1 rad/s, the tip below 0.1 L = 0.5 m either way
    # (past the envelope's 0.30 m: the FMU warns, once per run).
    assert abs(np.max(s["stiffening_beam_rate"]) - 1.0) < 1e-3
    assert np.max(np.abs(s["stiffening_tip_deflection"])) < np.max(np.abs(s["linear_tip_deflection"])) < 0.5
    assert "spin-up to 10 rad/s, stiffening: largest |u(L)| 0.8595 m" in out
