"""Rotation effects (issue 18): FlexibleBeam with `stiffening` (the
consistent first-order rotating-beam model) and `drive = motion`, through
fmpy, against the independent geometrically exact chain of rigid links
(`rotating_reference.py`): the Kane-Ryan-Banerjee spin-up (tip deflection
and a strain gauge's bending moment), the thesis beam in a fast
torque-driven slew on a hub, the thesis experiment with and without
stiffening, convergence under halving of rel_tol, the spinning beam's
frequencies from the Model Exchange Jacobian against the spec's table, and
the FMU's conformance with the new equations (FMU state, serialization,
FMI 3.0, bad input, the envelope's warning). The conventional model (not an
FMU option) runs through the core's example to show why it is not used.
"""

import ctypes
import os
import subprocess

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.fmi3 import FMU3Slave

from conftest import ROOT
from rotating_reference import Chain, response, spin_up_motion

# Kane, Ryan and Banerjee's beam: no tip mass, no hub, undamped.
# In the clamped shapes (basis 2), as issue 18 verified the spin-up.
KRB = {"L": 10.0, "EI": 1.4e4, "rho": 1.2, "zeta": 0.0, "gauge_position": 5.0, "basis": 2}
T_S = 15.0
STEP = 0.01
TIMES = np.round(np.arange(1, 3001) * STEP, 10)

# The thesis beam on the system's 0.5 kg.m2 hub, undamped (the chain has no
# damping), slewed rest to rest: torque T (1 - cos(2 pi t / T_A)) for T_A,
# then its mirror, so that the hub's rate peaks at T T_A / J = 1 rad/s
# (four times the linear model's rate limit, the hub-locked first
# frequency) while the tip's deflection stays below 0.1 L, 0.5 m (past the
# envelope's 1 % deflection, 0.30 m: the stiffened model's error there is
# 0.26 % of the tip, below what that standard allows).
THESIS = {"zeta": 0.0, "hub_inertia": 0.5, "gauge_position": 2.5}
THESIS_BEAM = (5.0, 14.7917, 0.27126)
T_A = 25.0
J_RIGID = 0.27126 * 5.0**3 / 3 + 0.5
SLEW_STEPS = 5500


def slew_torque(t):
    torque = J_RIGID / T_A
    if t < T_A:
        return torque * (1 - np.cos(2 * np.pi * t / T_A))
    if t < 2 * T_A:
        return -torque * (1 - np.cos(2 * np.pi * (t - T_A) / T_A))
    return 0.0


def spin_up_acceleration(omega_s):
    def acceleration(t):
        return omega_s / T_S * (1 - np.cos(2 * np.pi * t / T_S)) if t < T_S else 0.0
    return acceleration


class Beam:
    """FlexibleBeam in Co-Simulation through fmpy's FMI 2.0 API, with its
    start values by name (typed by the model description)."""

    def __init__(self, fmu_path, logger=None, **start):
        self.md = read_model_description(fmu_path)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        types = {v.name: v.type for v in self.md.modelVariables}
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=extract(fmu_path),
                             modelIdentifier="FlexibleBeam", instanceName="rotating")
        self.fmu.instantiate(loggingOn=logger is not None)
        self.fmu.setupExperiment(startTime=0.0)
        for name, value in start.items():
            kind = types[name]
            if kind == "Real":
                self.fmu.setReal([self.vr[name]], [value])
            elif kind == "Boolean":
                self.fmu.setBoolean([self.vr[name]], [value])
            else:
                self.fmu.setInteger([self.vr[name]], [value])
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def run(self, input_name, signal, steps, outputs, k0=0, h=STEP):
        """Steps k0..k0+steps of h, the input sampled at each step's middle
        (held over the step); the outputs after each."""
        rows = []
        vrs = [self.vr[o] for o in outputs]
        for k in range(k0, k0 + steps):
            self.fmu.setReal([self.vr[input_name]], [signal((k + 0.5) * h)])
            self.fmu.doStep(k * h, h)
            rows.append(self.fmu.getReal(vrs))
        return np.array(rows)

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def spin_up_run(fmu_path, stiffening, omega_s, n_modes=4, rel_tol=1e-8, outputs=("tip_deflection",)):
    beam = Beam(fmu_path, **KRB, n_modes=n_modes, drive=2, stiffening=stiffening, rel_tol=rel_tol)
    try:
        return beam.run("theta_ddot_in", spin_up_acceleration(omega_s), len(TIMES), outputs)
    finally:
        beam.free()


@pytest.fixture(scope="module")
def spin_up_reference():
    cache = {}

    def get(omega_s):
        if omega_s not in cache:
            cache[omega_s] = response(KRB["L"], KRB["EI"], KRB["rho"], 0.0, TIMES,
                                      motion=spin_up_motion(float(omega_s), T_S), gauge=KRB["gauge_position"],
                                      links=(24, 48))
        return cache[omega_s]
    return get


@pytest.fixture(scope="module")
def conventional_spin_up():
    cargo = os.environ.get("CARGO", "cargo")
    r = subprocess.run([cargo, "build", "-q", "--release", "-p", "beam", "--example", "spin_up"],
                       cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    exe = ROOT / "target" / "release" / "examples" / "spin_up"

    def run(omega_s):
        r = subprocess.run([str(exe), "conventional", str(omega_s)], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        rows = np.genfromtxt(r.stdout.splitlines(), delimiter=",", names=True)
        assert np.allclose(rows["t"], TIMES[:len(rows)])
        return rows["tip_deflection"]
    return run


def test_the_chain_converges_as_its_links_are_doubled():
    # The extrapolation from 12 and 24 links against the one from 24 and
    # 48, over the spin-up to 4 rad/s: the reference is good to well below
    # the differences the tests below resolve.
    times = TIMES[:1500]
    motion = spin_up_motion(4.0, T_S)
    a, _ = response(KRB["L"], KRB["EI"], KRB["rho"], 0.0, times, motion=motion, links=(12, 24))
    b, _ = response(KRB["L"], KRB["EI"], KRB["rho"], 0.0, times, motion=motion, links=(24, 48))
    # Reached 1.6e-5 m against a 0.4 m peak.
    assert np.max(np.abs(a["tip_deflection"] - b["tip_deflection"])) < 5e-5


def test_the_chain_without_rotation_has_the_cantilevers_first_frequency():
    # Linearised at rest with the hub held, 24 links: 3.5160 sqrt(EI/(rho L^4))
    # within the chain's n^-2 error (0.1 % at 24 links).
    L, EI, RHO = KRB["L"], KRB["EI"], KRB["rho"]
    chain = Chain(L, EI, RHO, 0.0, 24)
    i = np.arange(24)
    stiffness = np.diag(chain.k + np.concatenate((chain.k[1:], [0.0])))
    stiffness[i[1:], i[:-1]] = -chain.k[1:]
    stiffness[i[:-1], i[1:]] = -chain.k[1:]
    w = np.sqrt(np.min(np.linalg.eigvals(np.linalg.solve(chain.c, stiffness)).real))
    exact = 1.875104068711961**2 * np.sqrt(EI / (RHO * L**4))
    assert abs(w / exact - 1) < 1e-3, (w, exact)


@pytest.mark.parametrize("omega_s,tip_bound,gauge_bound,linear_tip,linear_gauge", [
    # Reached (N = 4): tip 2.1e-4 m (0.05 % of the 0.40 m peak), gauge
    # 0.028 N.m (0.05 % of 61 N.m); at 10 rad/s 1.7e-3 m (0.2 % of
    # 0.86 m) and 0.16 N.m (0.13 % of 119 N.m): first order in the
    # deflection, (u/L)^2 ~ 0.7 %. The chains' own 24/48 spread is
    # 5e-4 m / 0.05 N.m and 2.7e-3 m / 0.17 N.m before extrapolation.
    (4, 4e-4, 0.06, 0.03, 10.0),
    (10, 3e-3, 0.3, 0.3, 80.0),
])
def test_the_stiffened_fmu_follows_the_exact_beam_and_the_linear_one_does_not(
        fmu_path, spin_up_reference, omega_s, tip_bound, gauge_bound, linear_tip, linear_gauge):
    exact, _ = spin_up_reference(omega_s)
    outputs = ("tip_deflection", "gauge_moment", "theta_dot")
    stiffened = spin_up_run(fmu_path, True, omega_s, outputs=outputs)
    linear = spin_up_run(fmu_path, False, omega_s, outputs=outputs)
    assert np.max(np.abs(stiffened[:, 0] - exact["tip_deflection"])) < tip_bound
    assert np.max(np.abs(stiffened[:, 1] - exact["gauge_moment"])) < gauge_bound
    # The linear model (no stiffening) errs by 10 % and 41 % of the tip's
    # peak, and by 20 % and 82 % of the gauge's.
    assert np.max(np.abs(linear[:, 0] - exact["tip_deflection"])) > linear_tip
    assert np.max(np.abs(linear[:, 1] - exact["gauge_moment"])) > linear_gauge
    # The motion drive: the hub's rate is the integral of theta_ddot_in
    # (the midpoint samples of the spin-up's acceleration: O(h^2)).
    assert stiffened[-1, 2] == pytest.approx(omega_s, rel=1e-12)


@pytest.mark.parametrize("omega_s", [4, 10])
def test_the_conventional_model_diverges_past_the_first_frequency(conventional_spin_up, omega_s):
    # Both spin-ups end above the hub-locked first frequency (3.80 rad/s),
    # where K - theta'^2 M_qq is indefinite: the deflection grows without
    # bound (1e10 m and 1e86 m at 30 s), where the exact beam stays below 1 m.
    u = conventional_spin_up(omega_s)
    assert np.max(np.abs(u)) > 1e3


@pytest.fixture(scope="module")
def slew_reference():
    times = np.round(np.arange(1, SLEW_STEPS + 1) * STEP, 10)
    return response(*THESIS_BEAM, 0.0, times, torque=slew_torque, hub_inertia=THESIS["hub_inertia"],
                    gauge=THESIS["gauge_position"], links=(24, 48))


def slew_run(fmu_path, stiffening, n_modes=4, basis=2):
    beam = Beam(fmu_path, **THESIS, n_modes=n_modes, stiffening=stiffening, basis=basis)
    try:
        return beam.run("tau_in", slew_torque, SLEW_STEPS, ("tip_deflection", "gauge_moment", "theta", "beam_rate"))
    finally:
        beam.free()


def test_in_a_fast_slew_of_the_thesis_beam_the_stiffened_fmu_follows_the_exact_beam(fmu_path, slew_reference):
    exact, spread = slew_reference
    stiffened = slew_run(fmu_path, True)
    linear = slew_run(fmu_path, False)
    # The hub's rate peaks at 1 rad/s (four times the linear model's rate
    # limit), the tip's deflection at 0.41 m (below 0.1 L, past the 0.30 m
    # of the envelope's 1 %).
    assert np.max(stiffened[:, 3]) == pytest.approx(1.0, abs=0.01)
    assert 0.35 < np.max(np.abs(exact["tip_deflection"])) < 0.5
    tip = np.max(np.abs(stiffened[:, 0] - exact["tip_deflection"]))
    gauge = np.max(np.abs(stiffened[:, 1] - exact["gauge_moment"]))
    theta = np.max(np.abs(stiffened[:, 2] - exact["theta"]))
    # Reached: tip 1.0e-3 m (0.26 % of 0.40 m), gauge 6.6e-4 N.m (0.25 %
    # of 0.26 N.m), hub angle 7.6e-5 rad (of 25 rad): the model's
    # first-order error, (u/L)^2 ~ 0.7 %; the chains' 12/24 and 24/48
    # extrapolations agree to 2.6e-5 m. The linear model errs by 3.8e-2 m
    # (9 %), 4.8e-2 N.m (18 %) and 1.0e-2 rad: 36 to 135 times as much.
    assert tip < 2e-3 and gauge < 1.5e-3 and theta < 2e-4, (tip, gauge, theta, spread)
    assert np.max(np.abs(linear[:, 0] - exact["tip_deflection"])) > 10 * tip
    assert np.max(np.abs(linear[:, 1] - exact["gauge_moment"])) > 10 * gauge
    assert np.max(np.abs(linear[:, 2] - exact["theta"])) > 10 * theta


def test_the_system_basis_with_stiffening_follows_the_exact_beam_in_the_fast_slew(fmu_path, slew_reference):
    # The rotation terms (K_G, the centrifugal softening, the hub's
    # deflection-dependent inertia, the gauge's centrifugal moment) in the
    # free system's modes: the same first-order agreement with the chain
    # as the clamped basis (reached: tip 9.6e-4 m, gauge 6.6e-4 N.m, hub
    # 7.9e-5 rad), and the two bases agree to 8.2e-5 m at N = 4.
    exact, _ = slew_reference
    system = slew_run(fmu_path, True, basis=3)
    clamped = slew_run(fmu_path, True)
    tip = np.max(np.abs(system[:, 0] - exact["tip_deflection"]))
    gauge = np.max(np.abs(system[:, 1] - exact["gauge_moment"]))
    theta = np.max(np.abs(system[:, 2] - exact["theta"]))
    assert tip < 2e-3 and gauge < 1.5e-3 and theta < 2e-4, (tip, gauge, theta)
    assert np.max(np.abs(system[:, 0] - clamped[:, 0])) < 1e-4


@pytest.mark.parametrize("start", [{"hub_inertia": 0.5}, {"hub_inertia": 0.5, "n_modes": 8},
                                   {"hub_inertia": 0.5, "control_enabled": True}])
def test_where_the_linear_model_holds_stiffening_changes_nothing_that_matters(fmu_path, start):
    # The thesis experiment (0.1 N.m step, 3 ms steps, two periods of the
    # first mode) on the system's hub, open and closed loop: the beam turns
    # at 0.023 rad/s, 2 % of the hub-locked first frequency, so the
    # centrifugal terms are (0.023 / 1.04)^2 ~ 5e-4 of the elastic ones;
    # what is left is the hub's first-order term q'Dq (see
    # beam::rotating::HUB_SHARE_MARGIN). Reached: 7.9e-4 of the peak open
    # loop, 1.8e-5 closed loop. (The thesis's own massless hub is refused
    # with stiffening under the torque drive: test below.)
    steps = 900
    outputs = ("tip_deflection", "theta", "gauge_moment", "root_moment")
    runs = []
    for stiffening in (False, True):
        beam = Beam(fmu_path, **start, stiffening=stiffening)
        runs.append(beam.run("tau_in", lambda t: 0.1, steps, outputs, h=0.003))
        beam.free()
    linear, stiffened = runs
    for i, name in enumerate(outputs):
        peak = np.max(np.abs(linear[:, i]))
        assert np.max(np.abs(stiffened[:, i] - linear[:, i])) < 1.5e-3 * peak, name


def test_tightening_rel_tol_converges_co_simulation_and_bounds_its_error(fmu_path):
    # KRB's beam (N = 4) under a constant theta'' = 0.5 rad/s2 for 10 s:
    # it spins to 5 rad/s, past its hub-locked first frequency, the same
    # problem for any communication step. The tip's deflection at
    # t = 2, 4, .. 10 s with steps of 1 s and of 0.01 s at rel_tol 1e-6,
    # 1e-8, 1e-10, against 0.01 s at 1e-12: rel_tol bounds the error of each
    # internal step (step doubling), so the global error stays within
    # 50 rel_tol of the 0.73 m peak (reached 3.3, 12, 26 times) and falls as
    # rel_tol^(5/6) (order 5 with local control: reached 27 and 44 per two
    # decades); at rel_tol 1e-6 and 0.01 s steps the communication step,
    # not the tolerance, sets it (1.4e-7).
    def run(rel_tol, h):
        beam = Beam(fmu_path, **KRB, n_modes=4, drive=2, stiffening=True, rel_tol=rel_tol)
        u = beam.run("theta_ddot_in", lambda t: 0.5, int(round(10 / h)), ("tip_deflection",), h=h)[:, 0]
        beam.free()
        every = int(round(2 / h))
        return u[every - 1::every]
    finest = run(1e-12, 0.01)
    peak = np.max(np.abs(finest))
    for h in (1.0, 0.01):
        errors = []
        for rel_tol in (1e-6, 1e-8, 1e-10):
            errors.append(np.max(np.abs(run(rel_tol, h) - finest)))
            assert errors[-1] < 50 * rel_tol * peak, (h, rel_tol, errors)
        if h == 1.0:
            assert errors[0] > 10 * errors[1] > 100 * errors[2], errors


class Me:
    """FlexibleBeam in Model Exchange through fmpy's FMI 2.0 API, in
    continuous-time mode."""

    def __init__(self, fmu_path, **start):
        self.md = read_model_description(fmu_path)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        types = {v.name: v.type for v in self.md.modelVariables}
        self.fmu = FMU2Model(guid=self.md.guid, unzipDirectory=extract(fmu_path),
                             modelIdentifier="FlexibleBeam", instanceName="rotating-me")
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        for name, value in start.items():
            setter = {"Real": self.fmu.setReal, "Boolean": self.fmu.setBoolean}.get(types[name],
                                                                                      self.fmu.setInteger)
            setter([self.vr[name]], [value])
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.fmu.newDiscreteStates()
        self.fmu.enterContinuousTimeMode()
        self.nx = len(self.md.derivatives)
        self.states = [d.variable.derivative.valueReference for d in self.md.derivatives]
        self.derivatives = [d.variable.valueReference for d in self.md.derivatives]
        self.index = {v.name: i for i, v in enumerate(d.variable.derivative for d in self.md.derivatives)}

    def set_x(self, x):
        self.fmu.setContinuousStates((ctypes.c_double * self.nx)(*x), self.nx)

    def dx(self):
        buf = (ctypes.c_double * self.nx)()
        self.fmu.getDerivatives(buf, self.nx)
        return np.array(buf[:])

    def jacobian(self):
        return np.array([self.fmu.getDirectionalDerivative(self.derivatives, [s], [1.0])
                         for s in self.states]).T

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def first_frequency(a):
    """The smallest flexible frequency of the Jacobian: the smallest |Im| of
    the eigenvalues that are not the rigid body's zeros."""
    w = np.abs(np.linalg.eigvals(a).imag)
    return np.min(w[w > 1e-6])


def spinning(me, rate):
    """The state of a steady spin at `rate`: undeflected (an equilibrium
    without damping or torque), theta' = rate."""
    x = np.zeros(me.nx)
    x[me.index["theta_dot"]] = rate
    return x


def test_the_spinning_beams_frequencies_from_the_jacobian_err_as_the_spec_tabulates(fmu_path):
    # shared/spec/system.md, "Validity of the linear model": the linear
    # model's first frequency against the consistent model's, %, for the
    # thesis beam (no hub, no tip mass), N = 10, hub locked: the motion
    # drive (theta'' given). The frequencies are the eigenvalues of the
    # FMU's exact Jacobian at a steady spin. (The table's free hub is the
    # thesis's massless one, which the torque drive refuses with
    # stiffening; beam/tests/rotating.rs checks that row on the core.)
    table = {0.1: -0.09, 0.25: -0.55, 0.5: -2.1, 1.0: -7.5, 2.0: -20.0}
    start = {"n_modes": 10, "zeta": 0.0, "drive": 2, "basis": 2}
    linear = Me(fmu_path, **start)
    stiffened = Me(fmu_path, **start, stiffening=True)
    try:
        w0 = first_frequency(linear.jacobian())
        # The hub-locked first frequency of the spec: 1.0385 rad/s.
        assert w0 == pytest.approx(1.0385, abs=5e-5)
        for rate, expected in table.items():
            stiffened.set_x(spinning(stiffened, rate))
            error = 100 * (w0 / first_frequency(stiffened.jacobian()) - 1)
            # The table's values are rounded to the digits shown.
            digits = 0.005 if abs(expected) < 1 else 0.05 if abs(expected) < 15 else 0.5
            assert abs(error - expected) <= digits * 1.0001, (rate, error, expected)
    finally:
        linear.free()
        stiffened.free()


@pytest.mark.parametrize("drive", [1, 2])
def test_the_model_exchange_jacobian_is_the_derivatives_derivative_in_a_deflected_spin(fmu_path, drive):
    # Central differences of fmi2GetDerivatives at a deflected, spinning
    # state of the stiffened beam with a tip mass and a hub: h^2 f''' ~
    # 1e-8 of an entry's scale at h = 1e-4 of the state's, rounding 1e-12.
    me = Me(fmu_path, n_modes=4, tip_mass=0.2, hub_inertia=0.5, stiffening=True, drive=drive)
    try:
        me.fmu.setReal([me.vr["tau_in"], me.vr["theta_ddot_in"]], [0.3, 0.2])
        x = np.zeros(me.nx)
        x[me.index["theta_dot"]] = 0.8
        x[me.index["theta"]] = 0.4
        for k in range(4):
            x[me.index["q[%d]" % (k + 1)]] = 0.05 / (k + 1) ** 2
            x[me.index["q_dot[%d]" % (k + 1)]] = 0.02 / (k + 1)
        me.set_x(x)
        a = me.jacobian()
        for j in range(me.nx):
            h = 1e-4 * max(1.0, abs(x[j]))
            xp, xm = x.copy(), x.copy()
            xp[j] += h
            xm[j] -= h
            me.set_x(xp)
            fp = me.dx()
            me.set_x(xm)
            fm = me.dx()
            fd = (fp - fm) / (2 * h)
            assert np.allclose(a[:, j], fd, rtol=1e-6, atol=1e-6 * np.max(np.abs(a)) + 1e-12), j
    finally:
        me.free()


def test_model_exchange_with_cvode_follows_co_simulation_past_the_first_frequency(fmu_path):
    # The spin-up under a constant theta'' = 0.5 rad/s2 for 10 s: KRB's
    # beam spins to 5 rad/s, past its hub-locked first frequency 3.8 rad/s.
    # fmpy's CVode on the FMU's derivatives (rtol 1e-10) against the
    # FMU's own Radau (rel_tol 1e-10): two integrators of the same
    # equations, agreeing to 1e-6 of the peaks (reached 3e-9 on the
    # deflection, 1e-7 on the torque).
    from fmpy import simulate_fmu
    start = {**KRB, "n_modes": 4, "drive": 2, "stiffening": True, "rel_tol": 1e-10, "theta_ddot_in": 0.5}
    kw = dict(start_values=start, stop_time=10.0, output_interval=0.05, output=["tip_deflection", "tau"])
    cs = simulate_fmu(fmu_path, fmi_type="CoSimulation", **kw)
    me = simulate_fmu(fmu_path, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10, **kw)
    peak = np.max(np.abs(cs["tip_deflection"]))
    assert peak > 0.01
    assert np.max(np.abs(me["tip_deflection"] - cs["tip_deflection"])) < 1e-6 * peak
    assert np.max(np.abs(me["tau"] - cs["tau"])) < 1e-6 * np.max(np.abs(cs["tau"]))


def test_fmu_state_and_serialization_continue_bit_identically_with_stiffening(fmu_path):
    def accel(t):
        return 0.3 * np.sin(t)
    a = Beam(fmu_path, n_modes=6, hub_inertia=0.5, stiffening=True, drive=2)
    outputs = ("tip_deflection", "tau", "gauge_moment", "q[3]")
    a.run("theta_ddot_in", accel, 150, outputs)
    state = a.fmu.getFMUstate()
    data = a.fmu.serializeFMUstate(state)
    first = a.run("theta_ddot_in", accel, 150, outputs, k0=150)
    a.fmu.setFMUstate(state)
    again = a.run("theta_ddot_in", accel, 150, outputs, k0=150)
    a.fmu.freeFMUstate(state)
    a.free()
    assert np.array_equal(first, again)

    b = Beam(fmu_path)  # fresh: the linear model, torque drive
    restored = b.fmu.deSerializeFMUstate(data)
    b.fmu.setFMUstate(restored)
    b.fmu.freeFMUstate(restored)
    assert b.fmu.getBoolean([b.vr["stiffening"]]) == [True]
    assert np.array_equal(b.run("theta_ddot_in", accel, 150, outputs, k0=150), first)
    b.free()


def test_fmi3_co_simulation_gives_the_fmi2_numbers_with_stiffening(fmu_path, fmu3_path):
    md = read_model_description(fmu3_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=extract(fmu3_path), modelIdentifier="FlexibleBeam",
                    instanceName="rotating3")
    fmu.instantiate()
    fmu.enterConfigurationMode()
    fmu.setUInt64([vr["n_modes"]], [4])
    fmu.exitConfigurationMode()
    reals = {k: v for k, v in KRB.items() if k != "basis"}
    fmu.setFloat64([vr[k] for k in reals], list(reals.values()))
    fmu.setInt64([vr["drive"], vr["basis"]], [2, KRB["basis"]])
    fmu.setBoolean([vr["stiffening"]], [True])
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    accel = spin_up_acceleration(4.0)
    steps = 1000
    got = []
    for k in range(steps):
        fmu.setFloat64([vr["theta_ddot_in"]], [accel((k + 0.5) * STEP)])
        fmu.doStep(k * STEP, STEP)
        got.append(fmu.getFloat64([vr["tip_deflection"], vr["tau"]]))
    fmu.terminate()
    fmu.freeInstance()
    beam = Beam(fmu_path, **KRB, n_modes=4, drive=2, stiffening=True)
    expected = beam.run("theta_ddot_in", accel, steps, ("tip_deflection", "tau"))
    beam.free()
    assert np.array_equal(np.array(got), expected)


@pytest.mark.parametrize("start,message", [
    ({"rel_tol": 0.0}, "rel_tol = 0 is outside 1e-12 <= rel_tol <= 1e-3"),
    ({"rel_tol": 0.1}, "rel_tol = 0.1 is outside"),
    ({"drive": 2, "control_enabled": True}, "drive = motion with control_enabled = true"),
    ({"drive": 3}, "drive = 3 is not an item of Drive: allowed torque (1), motion (2)"),
    # The thesis's massless hub: its own share of the inertia (0.052
    # kg.m2 at N = 2) is less than 10 times what the envelope's deflection
    # (0.30 m) takes from it (0.0059 kg.m2).
    ({"stiffening": True, "basis": 2}, "stiffening with drive = torque needs a hub: the hub's own share of the inertia"),
    ({"stiffening": True, "hub_inertia": 0.05, "n_modes": 8}, "must be at least 10 times"),
])
def test_bad_rotation_settings_are_refused_naming_them(fmu_path, capfd, start, message):
    with pytest.raises(FMICallException):
        Beam(fmu_path, logger=True, **start)
    assert message in capfd.readouterr().out


def test_with_stiffening_the_envelope_watches_the_deflection_alone(fmu_path, capfd):
    # The spin-ups: the linear model warns of the beam's rate (at 10 rad/s
    # 0.95 rad/s passes its 0.95 limit at 3.8 s); the stiffened one holds
    # the rate and watches the deflection, against 0.060 L = 0.60 m: the
    # spin-up to 4 rad/s (0.40 m) says nothing, the one to 10 rad/s (0.86 m,
    # a tip slope of 0.12 rad) is told it left the small-slope range.
    for omega_s, stiffening, warned in ((10.0, False, "the beam's rate"), (4.0, True, None),
                                        (10.0, True, "the tip deflection u(L) =")):
        beam = Beam(fmu_path, logger=True, **KRB, n_modes=4, drive=2, stiffening=stiffening)
        beam.run("theta_ddot_in", spin_up_acceleration(omega_s), 1500, ("tip_deflection",))
        beam.free()
        out = capfd.readouterr().out
        if warned:
            assert warned in out and out.count("[WARNING] fmi2DoStep: the") == 1, out
        else:
            assert "[WARNING]" not in out, out
    # A torque the thesis beam bends past its 0.30 m under (1.5 N.m on the
    # system's hub: 0.7 m quasi-static): the deflection's warning, once.
    beam = Beam(fmu_path, logger=True, hub_inertia=0.5, stiffening=True)
    beam.run("tau_in", lambda t: 1.5, 1000, ("tip_deflection",))
    beam.free()
    out = capfd.readouterr().out
    assert out.count("the tip deflection u(L) =") == 1, out


def test_a_step_too_long_for_the_integrator_is_discarded_with_the_reason_and_changes_nothing(fmu_path, capfd):
    # KRB's undamped beam set ringing by a short push of the hub, then held
    # for 1e6 s: some 6e5 periods of its first mode to resolve, more than
    # the integrator's budget of 1e5 internal steps per communication step.
    # fmi2Discard, the reason logged, the state as before the call.
    beam = Beam(fmu_path, logger=True, **KRB, n_modes=4, drive=2, stiffening=True)
    vr = beam.vr
    beam.fmu.setReal([vr["theta_ddot_in"]], [1.0])
    beam.fmu.doStep(0.0, 0.5)
    before = beam.fmu.getReal([vr["theta"], vr["tip_deflection"], vr["q_dot[1]"]])
    beam.fmu.setReal([vr["theta_ddot_in"]], [0.0])
    with pytest.raises(FMICallException) as e:
        beam.fmu.doStep(0.5, 1e6)
    assert "status 2" in str(e.value)  # fmi2Discard
    assert "needs more than 100000 internal steps" in capfd.readouterr().out
    assert beam.fmu.getReal([vr["theta"], vr["tip_deflection"], vr["q_dot[1]"]]) == before
    beam.fmu.terminate()
    beam.fmu.freeInstance()


def test_fmi3_directional_and_adjoint_derivatives_are_the_stiffened_jacobian(fmu_path, fmu3_path):
    # FMI 3.0 Model Exchange with stiffening, at a deflected, spinning state:
    # the directional derivatives (by columns) and the adjoint ones (by
    # rows, seed^T J) are the same matrix, and that of FMI 2.0 at the same
    # state (the FMI 2.0 one is checked against differences above).
    from fmpy.fmi3 import FMU3Model
    md = read_model_description(fmu3_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    n, nx = 4, 12
    fmu = FMU3Model(guid=md.guid, unzipDirectory=extract(fmu3_path), modelIdentifier="FlexibleBeam",
                    instanceName="rotating3-me")
    fmu.instantiate()
    fmu.enterConfigurationMode()
    fmu.setUInt64([vr["n_modes"]], [n])
    fmu.exitConfigurationMode()
    fmu.setFloat64([vr["tip_mass"], vr["hub_inertia"]], [0.2, 0.5])
    fmu.setBoolean([vr["stiffening"]], [True])
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    fmu.updateDiscreteStates()
    fmu.enterContinuousTimeMode()
    # The FMI 3.0 state layout: theta, q[1..n], q_dot[1..n], theta_dot, the
    # accelerometer's reading and its rate.
    x = np.zeros(nx)
    x[0], x[2 * n + 1] = 0.4, 0.8
    x[1:n + 1] = [0.05 / (k + 1) ** 2 for k in range(n)]
    x[n + 1:2 * n + 1] = [0.02 / (k + 1) for k in range(n)]
    x[2 * n + 2:] = [1.5, -20.0]
    fmu.setContinuousStates((ctypes.c_double * nx)(*x), nx)
    fmu.setFloat64([vr["tau_in"]], [0.3])
    states = [vr[s] for s in ("theta", "q", "q_dot", "theta_dot", "tip_acceleration", "der(tip_acceleration)")]
    derivatives = [vr[s] for s in ("theta_dot", "q_dot", "der(q_dot)", "der(theta_dot)", "der(tip_acceleration)",
                                   "der(tip_acceleration,2)")]
    columns, rows = [], []
    for j in range(nx):
        seed = [0.0] * nx
        seed[j] = 1.0
        columns.append(fmu.getDirectionalDerivative(derivatives, states, seed, nx))
        rows.append(fmu.getAdjointDerivative(derivatives, states, seed, nx))
    fmu.freeInstance()
    a3 = np.array(columns).T
    assert np.array_equal(np.array(rows), a3)
    # FMI 2.0 at the same state: its 44 states hold the n = 4 model's in
    # theta, q[1..4], q_dot[1..4], theta_dot and the accelerometer's.
    me = Me(fmu_path, n_modes=n, tip_mass=0.2, hub_inertia=0.5, stiffening=True)
    try:
        me.fmu.setReal([me.vr["tau_in"]], [0.3])
        names = (["theta"] + [f"q[{k + 1}]" for k in range(n)] + [f"q_dot[{k + 1}]" for k in range(n)]
                 + ["theta_dot", "tip_acceleration", "der(tip_acceleration)"])
        idx = [me.index[name] for name in names]
        x2 = np.zeros(me.nx)
        x2[idx] = x
        me.set_x(x2)
        a2 = me.jacobian()[np.ix_(idx, idx)]
    finally:
        me.free()
    assert np.array_equal(a3, a2)
