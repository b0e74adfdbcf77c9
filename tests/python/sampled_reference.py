"""Independent reference for BeamController.fmu and BeamSystem.ssp, from
shared/spec/system.md and shared/spec/beam-model.md only.

Written in physical coordinates (q, q') on the plant of reference.py: the
sampled plant by scipy.signal.cont2discrete (zero-order hold), the sensors
theta, theta_dot and the gauge's bending moment by force summation (its
weights by quadrature, its feedthrough of the torque included), the
set-point profile (cycloid, rigid-body feedforward, ZV/ZVD shapers) from the
formulas, and the loop stepped sample by sample with the command clipped.

Three laws:
- collocated: the gains are the FMU's (its calculated parameters kp, kd,
  rate_filter); the tests check independently what the FMU claims of them.
  The deflection estimate is the design model's flexible rows driven by the
  hub acceleration, held constant between samples (the rate linear);
- structured: the FMU's numbers (kp, lead_zero, lead_pole, kd, rate_filter,
  ppf_gain, ppf_frequency, ppf_damping, gauge_feedthrough), the continuous
  filter sampled by scipy's zero-order hold, on the samples (theta, theta_dot,
  the gauge, the command before);
- pole placement: the delay-aware feedback by scipy.signal.place_poles on the
  sampled plant, the observer by place_poles on the dual of the current
  estimator.
With both, the integral action of the FMU's ki (conditional integration
at the torque limit) and the set-point's sensors' reference: the rigid
motion and the quasi-static bending of a clamped Euler-Bernoulli beam under
its inertial load, derived here by hand (the hub leads the beam's
inertia-weighted mean angle by c/J^2 per unit torque; the gauge bends by the
load outboard of it). The payload identification changes the commands from
the slew after the first only; these runs have one.
Shares no code with the Rust design (modal coordinates, partial fractions,
Kautsky-Nichols-Van Dooren with Tits-Yang pairs, Pade exponentials).
"""

import dataclasses
import warnings
from dataclasses import dataclass

import numpy as np
from scipy import linalg, signal

from reference import Params, Reference

# The Enumeration items of BeamController (system.md).
DESIGN_ITEMS = {"collocated": 1, "pole_placement": 2, "structured": 3}
SHAPER_ITEMS = {"none": 1, "zv": 2, "zvd": 3}


@dataclass
class ControllerParams:
    design: str = "collocated"
    sample_period: float = 0.003
    observer_factor: float = 4.0
    torque_limit: float = 1.0
    zeta_flex: float = 0.5
    slew_time: float = 10.0
    shaper: str = "none"
    integral_factor: float = 0.05
    identify: bool = True

    def start_values(self):
        values = dataclasses.asdict(self)
        values["design"] = DESIGN_ITEMS[self.design]
        values["shaper"] = SHAPER_ITEMS[self.shaper]
        return values


class SampledPlant:
    """The beam of `p` (open loop) in physical coordinates, its sensors and
    other outputs, sampled every T with a held input."""

    def __init__(self, p: Params, T: float):
        self.p = dataclasses.replace(p, control_enabled=False)
        self.ref = Reference(self.p)
        self.n = self.p.n_modes + 1
        A, B = self.ref.state_space()
        self.A, self.B = A, B
        n = self.n
        theta = np.zeros(2 * n)
        theta[n - 1] = 1.0
        theta_dot = np.zeros(2 * n)
        theta_dot[2 * n - 1] = 1.0
        deflection = np.zeros(2 * n)
        deflection[: n - 1] = self.ref.tip
        # The gauge moment w^T q'' = w^T (A x + B u) at the accelerations.
        gauge = self.ref.gauge_weights @ A[n:, :]
        self.gauge_feedthrough = self.ref.gauge_weights @ B[n:]
        self.rows = {"theta": theta, "theta_dot": theta_dot, "gauge_moment": gauge,
                     "tip_deflection": deflection, "tip_position": deflection + self.p.L * theta}
        Phi, Gamma, _, _, _ = signal.cont2discrete((A, B.reshape(-1, 1), np.eye(2 * n), np.zeros((2 * n, 1))), T,
                                                   method="zoh")
        self.Phi, self.Gamma = Phi, Gamma.ravel()
        self.C = np.vstack([theta, theta_dot, gauge])
        self.D = np.array([0.0, 0.0, self.gauge_feedthrough])

    def rigid_rate(self, x):
        """The beam's rate: its angular momentum over its rigid inertia."""
        n = self.n
        M = self.ref.M
        return M[-1, :] @ x[n:] / M[-1, -1]


def design_poles(omega_flex, p: Params, zeta_flex: float):
    """The continuous poles of system.md: the rigid pair at omega_r with
    damping zeta_c, each flexible mode at its own omega with zeta_flex."""
    poles = []
    for w, z in [(p.omega_r, p.zeta_c)] + [(w, zeta_flex) for w in omega_flex]:
        s = complex(-z * w, w * np.sqrt(1 - z * z))
        poles += [s, s.conjugate()]
    return np.array(poles)


def cycloid(t, slew_time):
    """The unit rest-to-rest profile, its rate, acceleration and jerk (a step
    for slew_time 0)."""
    if t < 0:
        return 0.0, 0.0, 0.0, 0.0
    if slew_time == 0 or t >= slew_time:
        return 1.0, 0.0, 0.0, 0.0
    s = t / slew_time
    w = 2 * np.pi / slew_time
    return (s - np.sin(2 * np.pi * s) / (2 * np.pi), (1 - np.cos(2 * np.pi * s)) / slew_time,
            w * np.sin(w * t) / slew_time, w * w * np.cos(w * t) / slew_time)


def quasi_static(p: Params, m):
    """The hub's lead over the mean angle per unit accelerating torque and the
    bending moment at the gauge per unit torque, for the beam of `p` with tip
    mass m, bent quasi-statically as a cantilever under its inertial load.
    By hand: with alpha = tau / J the moment is M(x) = -alpha (rho (L^3/3 -
    x L^2/2 + x^3/6) + m L (L - x)); EI w'' = M twice integrated from the
    clamp; D = int rho x w dx + m L w(L) = -(alpha/EI) (11 rho^2 L^7/420 +
    11 rho m L^6/60 + m^2 L^5/3); the lead is -D/(J alpha) per torque J alpha."""
    L, rho, EI = p.L, p.rho, p.EI
    J = rho * L**3 / 3 + m * L**2 + p.hub_inertia
    c = (11 * rho**2 * L**7 / 420 + 11 * rho * m * L**6 / 60 + m**2 * L**5 / 3) / EI
    xg = p.gauge_position
    moment = (rho * (L**3 / 3 - xg * L**2 / 2 + xg**3 / 6) + m * L * (L - xg)) / J
    return c / J**2, moment


def shaper_impulses(shaper, omega, zeta):
    """(delay, amplitude) of the ZV / ZVD shapers for a mode (omega, zeta)
    (Singer and Seering): K = exp(-zeta pi / sqrt(1 - zeta^2)), impulses
    half a damped period apart."""
    if shaper == "none" or zeta >= 1:
        return [(0.0, 1.0)]
    k = np.exp(-zeta * np.pi / np.sqrt(1 - zeta**2))
    half = np.pi / (omega * np.sqrt(1 - zeta**2))
    if shaper == "zv":
        return [(0.0, 1 / (1 + k)), (half, k / (1 + k))]
    return [(0.0, 1 / (1 + k) ** 2), (half, 2 * k / (1 + k) ** 2), (2 * half, k**2 / (1 + k) ** 2)]


class SetPoint:
    """theta_ref's changes, each reached along the shaped cycloid from the
    sample after it is seen; the first sample starts from the measured angle."""

    def __init__(self, slew_time, impulses):
        self.slew_time, self.impulses = slew_time, impulses
        self.changes = []
        self.last = None

    def sample(self, theta_ref, theta, start):
        if self.last is None:
            self.origin = theta
            self.last = theta
        if theta_ref != self.last:
            self.changes.append((start, theta_ref - self.last))
            self.last = theta_ref

    def at(self, t):
        return self.motion(t)[:2]

    def motion(self, t):
        """Value, rate, acceleration and jerk at t."""
        out = np.array([self.origin, 0.0, 0.0, 0.0])
        for t0, delta in self.changes:
            for d, a in self.impulses:
                out += delta * a * np.array(cycloid(t - t0 - d, self.slew_time))
        return tuple(out)


class SampledController:
    """The controller of system.md designed on `p` (the design model). For the
    collocated and structured laws, `gains` = the FMU's calculated
    parameters by name (kp, kd, rate_filter (0: none), omega_1, zeta_1, ki,
    and for structured lead_zero, lead_pole, ppf_gain, ppf_frequency,
    ppf_damping, gauge_feedthrough)."""

    def __init__(self, p: Params, c: ControllerParams = ControllerParams(), gains=None):
        self.p, self.c = p, c
        T = c.sample_period
        self.plant = SampledPlant(p, T)
        Phi, Gamma = self.plant.Phi, self.plant.Gamma
        self.inertia = p.rho * p.L**3 / 3 + p.tip_mass * p.L**2 + p.hub_inertia
        self.ki = 0.0
        if c.design in ("collocated", "structured"):
            g = gains
            self.kp, self.kd, self.rate_filter = g["kp"], g["kd"], g["rate_filter"]
            omega_1, zeta_1, self.ki = g["omega_1"], g["zeta_1"], g["ki"]
            self.lead, self.bend = quasi_static(p, p.tip_mass)
            self._hub_driven(p, T)
            if c.design == "structured":
                self._structured(g, T)
                self.bend -= g["gauge_feedthrough"]
        else:
            s = design_poles(self.plant.ref.omega, p, c.zeta_flex)
            self.feedback_poles = np.exp(s * T)
            self.observer_poles = np.exp(c.observer_factor * s * T)
            self.K = signal.place_poles(Phi, Gamma.reshape(-1, 1), self.feedback_poles).gain_matrix.ravel()
            # Current estimator: the error obeys (Phi - L C Phi); place its
            # dual. With three sensors the gain is not unique; place_poles
            # iterates towards the most robust one, and every iterate places
            # the poles exactly: its "convergence not reached" is about the
            # robustness measure only.
            with warnings.catch_warnings():
                warnings.filterwarnings("ignore", message="Convergence was not reached")
                dual = signal.place_poles(Phi.T, (self.plant.C @ Phi).T, self.observer_poles, maxiter=100)
            self.L = dual.gain_matrix.T
            n = self.plant.n
            rest = np.zeros(2 * n)
            rest[n - 1] = 1.0
            self.set_point_gain = self.K @ rest
            rate = np.zeros(2 * n)
            rate[2 * n - 1] = 1.0
            self.rate_gain = self.K @ rate
            omega_1, zeta_1 = self.plant.ref.omega[0], c.zeta_flex
        self.impulses = shaper_impulses(c.shaper, omega_1, zeta_1)

    def _structured(self, g, T):
        """The law u = -kp (1 + s/z)/(1 + s/p) theta - kd w/(s + w) theta_dot
        + g wg^2/(s^2 + 2 zg wg s + wg^2) (M - D u_prev) as one state space on
        the samples (theta, theta_dot, M, u_prev), zero-order hold."""
        z, pl, kp, kd, wf = g["lead_zero"], g["lead_pole"], self.kp, self.kd, self.rate_filter
        gain, wg, zg, dg = g["ppf_gain"], g["ppf_frequency"], g["ppf_damping"], g["gauge_feedthrough"]
        A = np.zeros((4, 4))
        B = np.zeros((4, 4))
        C = np.zeros(4)
        D = np.zeros(4)
        # Lead: (1 + s/z)/(1 + s/p) = p/z + (1 - p/z) p/(s + p).
        A[0, 0], B[0, 0], C[0], D[0] = -pl, pl, -kp * (1 - pl / z), -kp * pl / z
        A[1, 1], B[1, 1], C[1] = -wf, wf, -kd
        A[2, 3], A[3, 2], A[3, 3] = 1.0, -wg * wg, -2 * zg * wg
        B[3, 2], B[3, 3] = wg * wg, -dg * wg * wg
        C[2] = gain
        Ad, Bd, _, _, _ = signal.cont2discrete((A, B, np.eye(4), np.zeros((4, 4))), T, method="zoh")
        self.law_A, self.law_B, self.law_C, self.law_D = Ad, Bd, C, D

    def _hub_driven(self, p, T):
        """The design model's flexible rows M_ff q'' + C_ff q' + K_ff q =
        -m_ftheta theta'' with theta'' held over a sample: ZOH of (q, q')."""
        ref = self.plant.ref
        n = p.n_modes
        Mff, Kff, Cff = ref.M[:n, :n], ref.K[:n, :n], ref.C[:n, :n]
        mft = ref.M[:n, n]
        Minv = linalg.inv(Mff)
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ Kff, -Minv @ Cff]])
        B = np.concatenate([np.zeros(n), -Minv @ mft])
        self.hub_Phi, self.hub_Gamma, _, _, _ = [np.asarray(m) for m in signal.cont2discrete(
            (A, B.reshape(-1, 1), np.eye(2 * n), np.zeros((2 * n, 1))), T, method="zoh")]
        self.hub_Gamma = self.hub_Gamma.ravel()
        self.hub_tip = np.concatenate([ref.tip, np.zeros(n)])

    def run(self, plant: SampledPlant, steps, r=0.0, theta_ref=0.0, disturbance=lambda t: 0.0):
        """The sampled loop from rest: the controller samples the plant's
        sensors at t_k (the gauge under the command before t_k) and applies
        the command from t_{k+1}; `disturbance(t)` is added to the command
        on its way to the plant. Rows: t, theta, tip_position, tip_deflection,
        command, estimated deflection, set-point, beam's rate."""
        c = self.c
        T = c.sample_period
        Phi, Gamma = self.plant.Phi, self.plant.Gamma
        x = np.zeros(plant.Phi.shape[0])
        u_prev, u = 0.0, 0.0
        limit = c.torque_limit
        sp = SetPoint(c.slew_time, self.impulses)
        design = c.design
        if design in ("collocated", "structured"):
            a = np.exp(-self.rate_filter * T) if self.rate_filter > 0 else 0.0
            w = 0.0
            xh = np.zeros(len(self.hub_tip))
            xc = np.zeros(4)
            last_rate = None
            est_now, est_next = 0.0, 0.0
        else:
            xhat = np.zeros(Phi.shape[0])
            est_now, est_next = 0.0, 0.0
        integral = 0.0
        rows = []
        for k in range(steps + 1):
            t = k * T
            rows.append((t, plant.rows["theta"] @ x, plant.rows["tip_position"] @ x,
                         plant.rows["tip_deflection"] @ x, u, est_now, sp.at(t)[0] if sp.last is not None else 0.0,
                         plant.rigid_rate(x)))
            y = plant.C @ x + plant.D * u_prev
            theta, theta_dot = y[0], y[1]
            sp.sample(theta_ref, theta, t + T)
            ff = 0.0
            if c.slew_time > 0:
                ff = self.inertia * (sp.at(t + 2 * T)[1] - sp.at(t + T)[1]) / T
            if design in ("collocated", "structured"):
                # The sensors' reference: the rigid motion and the quasi-static
                # bending under the torque that accelerates it.
                angle, rate, accel, jerk = sp.motion(t)
                torque, torque_rate = (self.inertia * accel, self.inertia * jerk) if c.slew_time > 0 else (0.0, 0.0)
                angle, rate = angle + self.lead * torque, rate + self.lead * torque_rate
                if last_rate is not None:
                    xh = self.hub_Phi @ xh + self.hub_Gamma * (theta_dot - last_rate) / T
                held = 0.0 if last_rate is None else (theta_dot - last_rate) / T
                predicted = self.hub_Phi @ xh + self.hub_Gamma * held
                last_rate = theta_dot
                estimate = self.hub_tip @ predicted
                if design == "collocated":
                    e_rate = rate - theta_dot
                    w = a * w + (1 - a) * e_rate if self.rate_filter > 0 else e_rate
                    feedback = self.kp * (angle - theta) + self.kd * w
                else:
                    samples = np.array([theta - angle, theta_dot - rate, y[2] - self.bend * torque, u_prev])
                    feedback = self.law_C @ (self.law_A @ xc + self.law_B @ samples) + self.law_D @ samples
                    xc = self.law_A @ xc + self.law_B @ samples
                raw = r + ff + feedback
                # The integral, not taken where it would clip the command
                # further.
                step = self.ki * T * (angle - theta)
                if not (abs(raw + integral + step) > limit and np.sign(raw + integral + step) == np.sign(step)):
                    integral += step
                raw += integral
            else:
                xbar = xhat + self.L @ (y - self.plant.C @ xhat - self.plant.D * u_prev)
                angle, rate = sp.at(t + T)
                raw = (r + ff + self.set_point_gain * angle + self.rate_gain * rate
                       - self.K @ (Phi @ xbar + Gamma * u))
                xhat = Phi @ xbar + Gamma * u
                estimate = self.plant.rows["tip_deflection"] @ xhat
            u_next = float(np.clip(raw, -limit, limit))
            x = plant.Phi @ x + plant.Gamma * (u + disturbance(t))
            u_prev, u = u, u_next
            est_now, est_next = estimate, None
        return np.array(rows)

    def _with_integral(self, G, theta, command):
        """G with the integral of -theta: I' = I - ki T theta, the command
        row plus I'."""
        if self.ki == 0.0:
            return G
        n = G.shape[0]
        kt = self.ki * self.c.sample_period
        H = np.zeros((n + 1, n + 1))
        H[:n, :n] = G
        m = len(theta)
        H[n, :m] = -kt * theta
        H[n, n] = 1.0
        H[command, :m] -= kt * theta
        H[command, n] = 1.0
        return H

    def loop_matrix(self, plant: SampledPlant, k=1.0):
        """The sampled loop of `plant` and this controller, no reference,
        with the gain k between the command and the plant (structured: the
        plant and the gauge see k u): collocated w = (x, u[, filter][, I]);
        structured w = (x, u_prev, u, law[, I]); pole placement w = (x,
        u_prev, u, x_hat)."""
        n = plant.Phi.shape[0]
        T = self.c.sample_period
        th, td = plant.rows["theta"], plant.rows["theta_dot"]
        if self.c.design == "collocated":
            if self.rate_filter > 0:
                a = np.exp(-self.rate_filter * T)
                G = np.zeros((n + 2, n + 2))
                G[:n, :n], G[:n, n] = plant.Phi, plant.Gamma * k
                G[n + 1, :n], G[n + 1, n + 1] = -(1 - a) * td, a
                G[n, :n] = -self.kp * th - self.kd * (1 - a) * td
                G[n, n + 1] = self.kd * a
            else:
                G = np.zeros((n + 1, n + 1))
                G[:n, :n], G[:n, n] = plant.Phi, plant.Gamma * k
                G[n, :n] = -self.kp * th - self.kd * td
            return self._with_integral(G, th, n)
        if self.c.design == "structured":
            # w = (x, u_prev, u, xc); the samples (theta, theta_dot, gauge with
            # the command before, u_prev).
            gauge = plant.C[2]
            Y = np.zeros((4, n + 2))
            Y[0, :n], Y[1, :n], Y[2, :n] = th, td, gauge
            Y[2, n] = plant.D[2] * k
            Y[3, n] = 1.0
            G = np.zeros((n + 6, n + 6))
            G[:n, :n], G[:n, n + 1] = plant.Phi, plant.Gamma * k
            G[n, n + 1] = 1.0
            G[n + 1, :n + 2] = self.law_C @ self.law_B @ Y + self.law_D @ Y
            G[n + 1, n + 2:] = self.law_C @ self.law_A
            G[n + 2:, :n + 2] = self.law_B @ Y
            G[n + 2:, n + 2:] = self.law_A
            return self._with_integral(G, th, n + 1)
        d = self.plant.Phi.shape[0]
        Phi, Gamma, C, D, L, K = self.plant.Phi, self.plant.Gamma, self.plant.C, self.plant.D, self.L, self.K
        correct = np.eye(d) - L @ C
        G = np.zeros((n + 2 + d, n + 2 + d))
        prev, cur, est = n, n + 1, n + 2
        G[:n, :n], G[:n, cur] = plant.Phi, plant.Gamma
        G[prev, cur] = 1.0
        lcp, ld = L @ plant.C, L @ (plant.D - D)
        G[cur, :n] = -K @ Phi @ lcp
        G[cur, prev] = -K @ Phi @ ld
        G[cur, cur] = -K @ Gamma
        G[cur, est:] = -K @ Phi @ correct
        G[est:, :n] = Phi @ lcp
        G[est:, prev] = Phi @ ld
        G[est:, cur] = Gamma
        G[est:, est:] = Phi @ correct
        return G


def spectral_radius(G):
    return float(np.max(np.abs(np.linalg.eigvals(G))))
