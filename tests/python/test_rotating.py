"""Rotation effects in the beam core (issue 18, first part): the
Kane-Ryan-Banerjee spin-up computed by the core's rotating-beam equations
(`beam/examples/spin_up.rs`: linear, conventional and consistent models)
against the independent geometrically exact chain of rigid links
(`rotating_reference.py`). Not yet through an FMU: FlexibleBeam does not
expose the rotating model yet.
"""

import os
import subprocess

import numpy as np
import pytest

from conftest import ROOT
from rotating_reference import Chain, spin_up_motion, tip_deflection

L, EI, RHO = 10.0, 1.4e4, 1.2
STEP = 0.01
TIMES = np.round(np.arange(1, 3001) * STEP, 10)


@pytest.fixture(scope="module")
def spin_up():
    cargo = os.environ.get("CARGO", "cargo")
    r = subprocess.run([cargo, "build", "-q", "--release", "-p", "beam", "--example", "spin_up"],
                       cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    exe = ROOT / "target" / "release" / "examples" / "spin_up"

    def run(model, omega_s):
        r = subprocess.run([str(exe), model, str(omega_s)], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        rows = np.genfromtxt(r.stdout.splitlines(), delimiter=",", names=True)
        assert np.allclose(rows["t"], TIMES[:len(rows)])
        return rows["tip_deflection"]
    return run


@pytest.fixture(scope="module")
def reference():
    cache = {}

    def get(omega_s):
        if omega_s not in cache:
            cache[omega_s] = tip_deflection(L, EI, RHO, 0.0, spin_up_motion(float(omega_s), 15.0), TIMES,
                                            links=(12, 24))
        return cache[omega_s]
    return get


def test_the_chain_converges_as_its_links_are_doubled():
    # The extrapolation from 12 and 24 links against the one from 24 and
    # 48, over the spin-up to 4 rad/s: the reference is good to well below
    # the differences the tests below resolve.
    times = TIMES[:1500]
    motion = spin_up_motion(4.0, 15.0)
    a, _ = tip_deflection(L, EI, RHO, 0.0, motion, times, links=(12, 24))
    b, _ = tip_deflection(L, EI, RHO, 0.0, motion, times, links=(24, 48))
    # Reached 1.6e-5 m against a 0.4 m peak.
    assert np.max(np.abs(a - b)) < 5e-5


def test_the_chain_without_rotation_has_the_cantilevers_first_frequency():
    # Linearised at rest with the hub held, 24 links: 3.5160 sqrt(EI/(rho L^4))
    # within the chain's n^-2 error (0.1 % at 24 links).
    chain = Chain(L, EI, RHO, 0.0, 24)
    i = np.arange(24)
    stiffness = np.diag(chain.k + np.concatenate((chain.k[1:], [0.0])))
    stiffness[i[1:], i[:-1]] = -chain.k[1:]
    stiffness[i[:-1], i[1:]] = -chain.k[1:]
    w = np.sqrt(np.min(np.linalg.eigvals(np.linalg.solve(chain.c, stiffness)).real))
    exact = 1.875104068711961**2 * np.sqrt(EI / (RHO * L**4))
    assert abs(w / exact - 1) < 1e-3, (w, exact)


@pytest.mark.parametrize("omega_s,bound,linear_error", [
    # Reached: 2.1e-4 m (0.05 % of the 0.40 m peak) and 5.0e-3 m (0.6 % of
    # 0.86 m; first-order in the deflection, (u/L)^2 ~ 0.7 %).
    (4, 4e-4, 0.03),
    (10, 7e-3, 0.3),
])
def test_the_consistent_model_follows_the_exact_beam_and_the_linear_does_not(spin_up, reference, omega_s,
                                                                           bound, linear_error):
    exact, _ = reference(omega_s)
    consistent = spin_up("consistent", omega_s)
    linear = spin_up("linear", omega_s)
    assert np.max(np.abs(consistent - exact)) < bound
    # The linear model (no stiffening) errs by 10 % (4 rad/s) and 41 %
    # (10 rad/s) of the peak.
    assert np.max(np.abs(linear - exact)) > linear_error


@pytest.mark.parametrize("omega_s", [4, 10])
def test_the_conventional_model_diverges_past_the_first_frequency(spin_up, omega_s):
    # Both spin-ups end above the hub-locked first frequency (3.80 rad/s),
    # where K - theta'^2 M_qq is indefinite: the deflection grows without
    # bound (1e10 m and 1e86 m at 30 s), where the exact beam stays below 1 m.
    u = spin_up("conventional", omega_s)
    assert np.max(np.abs(u)) > 1e3
