"""FlexibleBeam's bending moments and accelerometer (shared/spec/system.md): force summation
through fmpy against a converged finite-element model (fem_reference.py,
which shares no code with the model or with reference.py), and against the
mode-displacement sum it replaces, on the thesis step; the root moment is
the torque when there is no hub inertia."""

import numpy as np
import pytest
from fmpy import simulate_fmu

from fem_reference import BeamFEM
from reference import Params, Reference, exact_frequencies

STEP = 0.003
STEPS = 919  # the thesis run, 2.756 s
TAU = 0.1
TIMES = np.arange(STEPS) * STEP


def rms(a, b):
    return float(np.sqrt(np.mean((np.asarray(a) - np.asarray(b)) ** 2)))


@pytest.fixture(scope="module")
def fem():
    """The FEM's moments on the thesis step, at 100 and 200 elements, for
    the thesis's direct drive and the system's 0.5 kg.m² hub."""
    out = {}
    for hub in (0.0, 0.5):
        for elements in (100, 200):
            f = BeamFEM(Params(hub_inertia=hub), elements)
            q, _ = f.simulate(TAU, TIMES)
            out[hub, elements] = {
                "omega": f.omega[:3],
                "root": f.modal_force_summation(0.0),
                "gauge": f.modal_force_summation(0.5),
                "root_curvature": np.array([f.curvature_moment(x, 0.0) for x in q]),
            }
    return out


def test_the_fem_is_converged(fem):
    for hub in (0.0, 0.5):
        exact = exact_frequencies(Params(hub_inertia=hub), 3)
        # Cubic elements converge as h^4 from above (100 elements: 2e-8); at
        # 200 the eigensolver's rounding of the stiff, fine matrices is what
        # is left: 1.3e-6 measured at worst.
        assert np.allclose(fem[hub, 200]["omega"], exact, rtol=3e-6), hub
        for name in ("root", "gauge"):
            a, b = fem[hub, 100][name], fem[hub, 200][name]
            # 100 against 200 elements: 2.1e-4 of the peak at worst (the
            # gauge without hub, 2.9e-5 N.m RMS), 2e-6 otherwise.
            assert rms(a, b) < 3e-4 * np.max(np.abs(b)), (hub, name, rms(a, b))


def test_force_summation_converges_to_the_fem_and_the_mode_displacement_sum_does_not(fmu_path, fem):
    rows = []
    errors = {}
    for hub in (0.0, 0.5):
        truth = fem[hub, 200]
        for n in (2, 4, 8, 16):
            # The spec's study's clamped shapes (the system basis: the next test).
            p = Params(n_modes=n, hub_inertia=hub, basis="clamped_payload")
            r = simulate_fmu(fmu_path, start_values={**p.start_values(), "tau_in": TAU},
                             stop_time=TIMES[-1], output_interval=STEP, output=["tau", "root_moment", "gauge_moment"])
            assert len(r) == STEPS
            ref = Reference(p)
            z = ref.open_loop_states(TAU, TIMES)
            md = np.array([ref.mode_displacement_moments(x[: n + 1]) for x in z])
            e = {
                "root FS": rms(r["root_moment"], truth["root"]),
                "root MD": rms(md[:, 0], truth["root"]),
                "gauge FS": rms(r["gauge_moment"], truth["gauge"]),
                "gauge MD": rms(md[:, 1], truth["gauge"]),
            }
            errors[hub, n] = e
            rows.append(f"hub {hub} N {n:2d}: " + ", ".join(f"{k} {v:.2e}" for k, v in e.items()))
            if hub == 0.0:
                # Without hub inertia the root moment is the torque, exactly.
                assert np.array_equal(r["root_moment"], r["tau"])
    print("\nRMS error against the 200-element FEM, thesis step (N.m):\n" + "\n".join(rows))
    # The thesis beam: the mode-displacement root moment errs by 0.051 N.m
    # at N = 2, 0.015 at 8, 0.008 at 16 (the spec's study: 0.051, 0.015,
    # 0.007 against 80 elements); force summation is exact there.
    assert errors[0.0, 2]["root MD"] == pytest.approx(0.051, rel=0.05)
    assert errors[0.0, 8]["root MD"] == pytest.approx(0.015, rel=0.05)
    assert errors[0.0, 16]["root MD"] < 0.01
    assert all(errors[0.0, n]["root FS"] < 1e-7 for n in (2, 4, 8, 16))
    # With the hub: force summation converges fast (5e-3, 3e-4, 1.5e-5, 1e-6
    # N.m at the root, of a 0.17 N.m peak), the mode-displacement sum stalls
    # at 7.8e-4: the curvature misses the moment of the modal damping's
    # forces, which the inertial loads include (the FEM's own curvature
    # differs from its force summation by as much).
    for where in ("root", "gauge"):
        fs = [errors[0.5, n][f"{where} FS"] for n in (2, 4, 8, 16)]
        md = [errors[0.5, n][f"{where} MD"] for n in (2, 4, 8, 16)]
        assert all(b < a / 5 for a, b in zip(fs, fs[1:])), (where, fs)
        assert fs[3] < 1e-5 and all(f < m for f, m in zip(fs, md)), (where, fs, md)
        assert md[3] > 5e-4, (where, md)
    # Without a hub the gauge, 0.5 m from the hub, sits where the massless
    # hub's ringing of the high modes loads the beam: both sums converge
    # slowly there (force summation 3.4e-2 to 2.4e-3 N.m from N = 2 to 16,
    # of a 0.14 N.m peak).
    fs = [errors[0.0, n]["gauge FS"] for n in (2, 4, 8, 16)]
    assert fs[3] < 0.1 * fs[0] and fs[3] < 5e-3, fs


def test_the_system_basis_converges_to_the_fem_at_the_sensors(fmu_path, fem):
    """The `system` basis (the free system's modes, exact at every N) on the
    thesis step, against the FEM and beside the default clamped basis."""
    rows, errors = [], {}
    for hub in (0.0, 0.5):
        truth = fem[hub, 200]
        for basis in ("clamped_payload", "system"):
            for n in (2, 4, 8, 16):
                p = Params(n_modes=n, hub_inertia=hub, basis=basis)
                r = simulate_fmu(fmu_path, start_values={**p.start_values(), "tau_in": TAU},
                                 stop_time=TIMES[-1], output_interval=STEP, output=["tau", "root_moment", "gauge_moment"])
                e = {"root": rms(r["root_moment"], truth["root"]), "gauge": rms(r["gauge_moment"], truth["gauge"])}
                errors[hub, basis, n] = e
                rows.append(f"hub {hub} {basis:>15} N {n:2d}: root {e['root']:.2e}, gauge {e['gauge']:.2e}")
    print("\nRMS error against the 200-element FEM, thesis step (N.m):\n" + "\n".join(rows))
    ns = (2, 4, 8, 16)
    # Without a hub the free system's modes carry the massless hub's
    # ringing that the clamped shapes must build from many modes: the
    # gauge's error falls from 1.2e-2 to 6.3e-4 N.m (of a 0.14 N.m peak),
    # 0.23-0.39 of the clamped basis's at each N; the root moment is the
    # torque in both.
    for n in ns:
        system, clamped = errors[0.0, "system", n], errors[0.0, "clamped_payload", n]
        assert system["gauge"] < 0.5 * clamped["gauge"], (n, system, clamped)
        assert system["root"] < 1e-7
    # On the 0.5 kg.m2 hub both bases converge alike (1.4e-3 to 5.2e-7 N.m
    # at the gauge, 4.6e-3 to 9.8e-7 at the root, of peaks of 0.15, 0.17).
    for n in ns:
        system, clamped = errors[0.5, "system", n], errors[0.5, "clamped_payload", n]
        assert all(system[k] <= 1.001 * clamped[k] for k in ("root", "gauge")), (n, system, clamped)
    assert errors[0.5, "system", 16]["root"] < 2e-6 and errors[0.5, "system", 16]["gauge"] < 1e-6


def test_the_accelerometer_converges_to_the_fem_and_the_raw_acceleration_does_not(fmu_path):
    """tip_acceleration is the tip's acceleration through the accelerometer's
    second-order Butterworth filter (system.md, default 20 Hz): on the
    thesis step, against the 200-element FEM's acceleration through the
    same filter (fem_reference.py, mode by mode, exact), it converges in N
    at both hubs; the raw acceleration (a 100 kHz filter: its lag, 2 us, is
    below the 3 ms sampling) does not converge at the direct drive, where
    every mode's hub residue is alike."""
    ns = (2, 4, 8, 16)
    errors, rows = {}, []
    for hub in (0.0, 0.5):
        fine = BeamFEM(Params(hub_inertia=hub), 200)
        truth = fine.tip_acceleration(TAU, TIMES, 20.0)
        coarse = BeamFEM(Params(hub_inertia=hub), 100).tip_acceleration(TAU, TIMES, 20.0)
        # The FEM itself: 100 against 200 elements, 1.7e-4 m/s2 RMS at hub
        # 0 (of a 1.9 m/s2 peak), 5.5e-7 at hub 0.5 (of 0.31).
        assert rms(coarse, truth) < (3e-4 if hub == 0.0 else 1e-6), (hub, rms(coarse, truth))
        for basis in ("clamped_payload", "system"):
            for n in ns:
                p = Params(n_modes=n, hub_inertia=hub, basis=basis)
                r = simulate_fmu(fmu_path, start_values={**p.start_values(), "tau_in": TAU},
                                 stop_time=TIMES[-1], output_interval=STEP, output=["tip_acceleration"])
                errors[hub, basis, n] = rms(r["tip_acceleration"], truth)
            rows.append(f"hub {hub} {basis:>15}: " + ", ".join(f"N {n} {errors[hub, basis, n]:.2e}" for n in ns))
        raw = fine.tip_acceleration(TAU, TIMES)
        for n in (2, 16):
            p = Params(n_modes=n, hub_inertia=hub, basis="system", accelerometer_bandwidth=1e5)
            r = simulate_fmu(fmu_path, start_values={**p.start_values(), "tau_in": TAU},
                             stop_time=TIMES[-1], output_interval=STEP, output=["tip_acceleration"])
            # From the first step on: at t = 0 the raw acceleration has
            # jumped and the filter has not yet moved.
            errors[hub, "raw", n] = rms(r["tip_acceleration"][1:], raw[1:])
        rows.append(f"hub {hub}             raw: N 2 {errors[hub, 'raw', 2]:.2e}, N 16 {errors[hub, 'raw', 16]:.2e}"
                    f" (peak {np.max(np.abs(raw)):.1f}; filtered peak {np.max(np.abs(truth)):.2f})")
    print("\nRMS error of tip_acceleration against the 200-element FEM, thesis step (m/s2):\n" + "\n".join(rows))
    for hub in (0.0, 0.5):
        for basis in ("clamped_payload", "system"):
            e = [errors[hub, basis, n] for n in ns]
            assert all(b < a for a, b in zip(e, e[1:])), (hub, basis, e)
    # Measured at N = 16: 9.1e-3 (clamped_payload) and 7.0e-3 (system) m/s2
    # at hub 0, of a 1.9 m/s2 peak (from 0.56 and 0.45 at N = 2); 5.1e-6
    # at hub 0.5, of 0.31 (both bases).
    assert errors[0.0, "clamped_payload", 16] < 1e-2 and errors[0.0, "system", 16] < 8e-3
    assert all(errors[0.5, b, 16] < 6e-6 for b in ("clamped_payload", "system"))
    # The raw acceleration at the direct drive: 1.7 and 1.5 m/s2 at N = 2
    # and 16, of a 27 m/s2 peak: no convergence. With the hub it converges
    # (4.1e-2 to 2.5e-4), but slower than through the filter.
    assert errors[0.0, "raw", 16] > 0.8 * errors[0.0, "raw", 2] > 1.0
    assert errors[0.5, "raw", 16] < 1e-3 < errors[0.5, "raw", 2]
