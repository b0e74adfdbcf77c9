"""FlexibleBeam.fmu as a Model Exchange FMU in fmpy: its own solvers (CVode,
forward Euler) against the exact Co-Simulation result, the Jacobian of
fmi2GetDirectionalDerivative against the independent reference's matrices
and the model's poles, and FMU states through fmpy's low-level API."""

import ctypes
import pathlib
import subprocess
import sys

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Model

from reference import BASIS_ITEMS, OUTPUTS, Params, Reference

TAU = 0.1
STEP = 0.003
MAX_MODES = 20
NX = 2 * MAX_MODES + 4
# Where theta_dot and the accelerometer's two states are.
THETA_DOT = 2 * MAX_MODES + 1
ACCELEROMETER = [2 * MAX_MODES + 2, 2 * MAX_MODES + 3]

# In a clamped basis the FMU's states are the reference's physical
# coordinates, so the Jacobians compare entry by entry.
CASES = [Params(n_modes=n, tip_mass=m, control_enabled=c, basis="clamped_payload")
         for n in (2, 6, 20) for m in (0.0, 0.1) for c in (False, True)]
# The hub's bearing's viscous friction (open loop: the closed loop's poles
# are then not the design's, which does not know it).
CASES.append(Params(n_modes=6, tip_mass=0.1, hub_inertia=0.5, hub_damping=0.3, basis="clamped_payload"))


def case_id(p):
    friction = f"-c{p.hub_damping}" if p.hub_damping else ""
    return f"N{p.n_modes}-tip{p.tip_mass}{friction}-{'closed' if p.control_enabled else 'open'}"


def start_values(p):
    start = p.start_values()
    start["tau_in"] = TAU
    return start


def relative_error(a, b):
    """The largest difference over the outputs, each relative to its largest value."""
    return max(np.max(np.abs(a[o] - b[o])) / max(np.max(np.abs(b[o])), 1e-300) for o in OUTPUTS)


def test_the_model_description_declares_both_interfaces(fmu_path):
    md = read_model_description(fmu_path)
    me, cs = md.modelExchange, md.coSimulation
    assert me is not None and me.modelIdentifier == cs.modelIdentifier == "FlexibleBeam"
    assert me.providesDirectionalDerivative and me.canGetAndSetFMUstate and me.canSerializeFMUstate
    # fmpy reads completedIntegratorStepNotNeeded="true" as this flag.
    assert not me.needsCompletedIntegratorStep
    # One: stick_slip, the hub friction's (1 without friction, never crossing).
    assert md.numberOfEventIndicators == 1
    # The states, in the order of the derivatives: theta, q[1..20], q_dot[1..20], theta_dot, and the
    # accelerometer's reading and its rate.
    states = [d.variable.derivative.name for d in md.derivatives]
    assert states == (["theta"] + [f"q[{k}]" for k in range(1, 21)]
                      + [f"q_dot[{k}]" for k in range(1, 21)] + ["theta_dot", "tip_acceleration",
                                                                  "der(tip_acceleration)"])
    nominal = {v.name: v.nominal for v in md.modelVariables}
    assert all(float(nominal[s]) > 0 for s in states if nominal[s] is not None)


@pytest.mark.parametrize("p", CASES, ids=case_id)
def test_cvode_agrees_with_the_exact_co_simulation_to_its_tolerance(fmu_path, p):
    stop = 4 * np.pi / Reference(p).omega[0]
    cs = simulate_fmu(fmu_path, start_values=start_values(p), stop_time=stop, output_interval=STEP,
                      output=OUTPUTS)
    # The closed loop of 20 modes places every flexible pole at damping 0.5
    # with physical gains up to 1e12 (the high modes are weakly
    # controllable): its derivative sums terms 1e9 times larger than itself
    # (in nominal units), so its rounding, ~1e-7, is the floor CVode meets;
    # tighter tolerances than 1e-8 do not converge there.
    stiff = p.n_modes == 20 and p.control_enabled
    tolerances = (1e-6, 1e-8) if stiff else (1e-8, 1e-10)
    errors = []
    for rtol in tolerances:
        me = simulate_fmu(fmu_path, fmi_type="ModelExchange", solver="CVode", relative_tolerance=rtol,
                          start_values=start_values(p), stop_time=stop, output_interval=STEP, output=OUTPUTS)
        assert np.array_equal(me["time"], cs["time"])
        errors.append(relative_error(me, cs))
    loose, tight = errors
    # CVode controls the local error (rtol, and rtol times the nominal
    # value absolutely); over the ~1000 output intervals the global error
    # reaches up to 6e3 rtol (5.9e-7 at 1e-10, N = 2 open loop, where the
    # absolute part, 1e-10 rad/s of theta_dot, dominates). The stiff case
    # reaches 1.7e-4 at 1e-8 (6e-6 with the tip mass).
    assert tight <= (3e-4 if stiff else 1e-6), (loose, tight)
    # And the result converges to the exact one as the tolerance shrinks.
    assert tight < loose / (5 if stiff else 10), (loose, tight)


@pytest.mark.parametrize("p", CASES, ids=case_id)
def test_forward_euler_agrees_at_first_order_in_the_step(fmu_path, p):
    reference = Reference(p)
    # The fastest motion: the top mode, or the accelerometer's filter
    # (damping 1/sqrt(2)) when it is faster (at N = 2, 126 rad/s).
    w = max(reference.omega.max(), 2 * np.pi * p.accelerometer_bandwidth)
    # Forward Euler is stable for |1 + h lambda| < 1: h < 2 zeta / omega for
    # the lightly damped open loop (zeta = 0.01), h < 1 / omega at zeta_c =
    # 0.5; first order shows once h omega is small (1/200 and 1/20 of 1).
    h = (0.005 if not p.control_enabled else 0.05) / w
    stop = 4000 * h
    every = 20
    cs = simulate_fmu(fmu_path, start_values=start_values(p), stop_time=stop, output_interval=every * h,
                      output=OUTPUTS)
    errors = []
    for step in (h, h / 2):
        # fmpy's Euler takes one step per output interval.
        me = simulate_fmu(fmu_path, fmi_type="ModelExchange", solver="Euler", step_size=step,
                          start_values=start_values(p), stop_time=stop, output_interval=step, output=OUTPUTS)
        me = me[::round(every * h / step)]
        assert np.allclose(me["time"], cs["time"], rtol=0, atol=1e-9 * stop)
        errors.append(relative_error(me, cs))
    # Halving the step halves the error (2.02 to 2.12 is reached).
    assert 1.9 < errors[0] / errors[1] < 2.2, errors
    # An error of order h omega over the run: 3.6e-2 at h omega = 1/200 over
    # 4000 steps, 0.28 at 1/20 (the high modes' phase).
    assert errors[1] < (0.03 if not p.control_enabled else 0.2), errors


class MeInstance:
    """A Model Exchange instance through fmpy's low-level API, in continuous-time mode."""

    def __init__(self, fmu_path, p):
        self.md = read_model_description(fmu_path)
        self.dir = extract(fmu_path)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.fmu = FMU2Model(guid=self.md.guid, unzipDirectory=self.dir, modelIdentifier="FlexibleBeam",
                             instanceName="jacobian")
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.setInteger([self.vr["n_modes"], self.vr["basis"]], [p.n_modes, BASIS_ITEMS[p.basis]])
        self.fmu.setReal([self.vr["tip_mass"], self.vr["hub_inertia"], self.vr["hub_damping"]],
                         [p.tip_mass, p.hub_inertia, p.hub_damping])
        self.fmu.setBoolean([self.vr["control_enabled"]], [p.control_enabled])
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.fmu.newDiscreteStates()
        self.fmu.enterContinuousTimeMode()
        self.states = [d.variable.derivative.valueReference for d in self.md.derivatives]
        self.derivatives = [d.variable.valueReference for d in self.md.derivatives]

    def jacobian(self):
        """d(derivatives)/d(states) and d(derivatives)/d(tau_in), one seed per known."""
        columns = [self.fmu.getDirectionalDerivative(self.derivatives, [s], [1.0]) for s in self.states]
        b = self.fmu.getDirectionalDerivative(self.derivatives, [self.vr["tau_in"]], [1.0])
        return np.array(columns).T, np.array(b)

    def x(self):
        buf = (ctypes.c_double * NX)()
        self.fmu.getContinuousStates(buf, NX)
        return np.array(buf[:])

    def dx(self):
        buf = (ctypes.c_double * NX)()
        self.fmu.getDerivatives(buf, NX)
        return np.array(buf[:])

    def set_x(self, x):
        self.fmu.setContinuousStates((ctypes.c_double * NX)(*x), NX)

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def reference_order(n):
    """Where the reference's coordinates (q_1 .. q_N, theta, q'_1 .. q'_N, theta') are in the FMU's state vector."""
    return ([1 + k for k in range(n)] + [0] + [1 + MAX_MODES + k for k in range(n)] + [THETA_DOT])


def design_poles(p, omega):
    """The poles the spec asks for: the rigid pair at omega_r, every flexible
    mode at its own omega_k, all with damping zeta_c."""
    pair = lambda w, z: [complex(-z * w, s * w * np.sqrt(1 - z * z)) for s in (1, -1)]
    poles = pair(p.omega_r, p.zeta_c)
    for w in omega:
        poles += pair(w, p.zeta_c)
    return np.array(poles)


def match(computed, expected):
    """The largest distance of an expected pole to the nearest computed one, relative to its size."""
    return max(np.min(np.abs(computed - z)) / max(abs(z), 1.0) for z in expected)


@pytest.mark.parametrize("p", CASES, ids=case_id)
def test_the_jacobian_is_the_models_and_its_eigenvalues_are_its_poles(fmu_path, p):
    inst = MeInstance(fmu_path, p)
    try:
        j, b = inst.jacobian()
        n = p.n_modes
        keep = reference_order(n)
        a = j[np.ix_(keep, keep)]
        # The entries of modes beyond n_modes are inert: zero rows and columns.
        inert = [i for i in range(NX) if i not in keep + ACCELEROMETER]
        assert not np.any(j[inert, :]) and not np.any(j[:, inert]) and not np.any(b[inert])
        reference = Reference(p)
        a_ref, b_ref = reference.state_space()
        poles = np.linalg.eigvals(a)
        omega = np.array(inst.fmu.getReal([inst.vr[f"omega[{k}]"] for k in range(1, n + 1)]))
        if not p.control_enabled:
            # The independent reference's matrices (its mass and stiffness by
            # quadrature, to 1e-12, against the closed forms): relative to the
            # largest entry, 4e-13 is reached with 2 modes, 1.1e-11 with 6,
            # 4.2e-10 with 20.
            scale = np.max(np.abs(a_ref))
            assert np.max(np.abs(a - a_ref)) <= 1e-9 * scale
            assert np.max(np.abs(b[keep] - b_ref)) <= 1e-9 * np.max(np.abs(b_ref))
            if p.hub_damping:
                # The bearing's friction couples the modes: the poles are the
                # reference's matrix's (4e-15 reached), one of them 0 (the
                # hub's angle is free: exactly 0 here), none unstable.
                assert match(poles, np.linalg.eigvals(a_ref)) < 1e-12
                assert min(abs(z) for z in poles) < 1e-12 and max(z.real for z in poles) < 1e-12
            else:
                # Open loop: 0 twice, and each flexible pair at omega_k with damping zeta.
                rigid = sorted(poles, key=abs)[:2]
                assert max(abs(z) for z in rigid) < 1e-7
                flexible = []
                for w in reference.omega:
                    flexible += [complex(-p.zeta * w, s * w * np.sqrt(1 - p.zeta**2)) for s in (1, -1)]
                # Against the reference's own frequencies (quadrature, eigh):
                # 1.9e-13 is reached with 2 modes, 1.8e-10 with 20.
                assert match(poles, flexible) < 1e-9
            # The frequencies the FMU reports, the same way (1.5e-10 reached, N = 20).
            assert np.allclose(omega, reference.omega, rtol=1e-9)
            # The accelerometer (system.md): a_m' is its state's copy, and
            # a_m'' = w^2 (c^T q'' - a_m) - sqrt(2) w a_m' with c = (phi_i(L), L)
            # and q'' the reference's acceleration rows, to their accuracy.
            w = 2 * np.pi * p.accelerometer_bandwidth
            reading, rate = ACCELEROMETER
            assert j[reading, rate] == 1.0 and np.count_nonzero(j[reading]) == 1
            assert j[rate, reading] == pytest.approx(-w * w, rel=1e-15)
            assert j[rate, rate] == pytest.approx(-np.sqrt(2) * w, rel=1e-15)
            c = np.concatenate([reference.tip, [p.L]])
            m = n + 1
            row = w * w * (c @ a_ref[m:])
            assert np.max(np.abs(j[rate, keep] - row)) <= 1e-9 * np.max(np.abs(row))
            assert b[rate] == pytest.approx(w * w * (c @ b_ref[m:]), rel=1e-9)
        else:
            # Closed loop: the placed poles. Their sensitivity to rounding
            # grows with the gains: 5.3e-11 is reached with 6 modes, 2.3e-5
            # with 20 (gains up to 1e12).
            assert match(poles, design_poles(p, omega)) < (1e-4 if n == 20 else 1e-9)
    finally:
        inst.free()


def test_fmu_states_continue_bit_identically_in_model_exchange(fmu_path):
    p = Params(n_modes=6, tip_mass=0.1, control_enabled=True)
    inst = MeInstance(fmu_path, p)
    try:
        fmu = inst.fmu
        fmu.setReal([inst.vr["tau_in"]], [TAU])

        def euler(steps, t0, h=1e-4):
            t = t0
            for _ in range(steps):
                x, dx = inst.x(), inst.dx()
                t += h
                fmu.setTime(t)
                inst.set_x(x + h * dx)
                fmu.completedIntegratorStep()
            return np.concatenate([inst.x(), fmu.getReal([inst.vr[o] for o in OUTPUTS])])

        euler(100, 0.0)
        state = fmu.getFMUstate()
        serialized = fmu.serializeFMUstate(state)
        continued = euler(100, 0.01)
        fmu.setFMUstate(state)
        assert np.array_equal(euler(100, 0.01), continued)
        restored = fmu.deSerializeFMUstate(serialized)
        fmu.setFMUstate(restored)
        assert np.array_equal(euler(100, 0.01), continued)
        fmu.freeFMUstate(state)
        fmu.freeFMUstate(restored)
    finally:
        inst.free()


def test_the_poles_example_writes_the_placed_poles(fmu_path, tmp_path):
    # The main job's target/thesis/figure10.png: the example reads the poles from
    # the FMU's Jacobian; its CSV holds the open-loop poles of the reference
    # and the poles the spec places.
    script = pathlib.Path(__file__).resolve().parents[2] / "examples" / "thesis_poles.py"
    r = subprocess.run([sys.executable, str(script), fmu_path, str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "figure10.png").stat().st_size > 10_000
    rows = np.genfromtxt(tmp_path / "poles.csv", delimiter=",", names=True, dtype=None, encoding=None)
    poles = {label: np.array([complex(x["real"], x["imag"]) for x in rows if x["loop"] == label])
             for label in ("open", "closed")}
    # The thesis's shapes, which the example asks for.
    p = Params(basis="clamped_free")
    reference = Reference(p)
    flexible = [complex(-p.zeta * w, s * w * np.sqrt(1 - p.zeta**2)) for w in reference.omega for s in (1, -1)]
    assert len(poles["open"]) == len(poles["closed"]) == 6
    # Written to 12 digits.
    assert match(poles["open"], flexible + [0, 0]) < 1e-10
    assert match(poles["closed"], design_poles(p, reference.omega)) < 1e-10
