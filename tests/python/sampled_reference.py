"""Independent reference for BeamController.fmu and BeamSystem.ssp, from
shared/spec/system.md and shared/spec/beam-model.md only.

Written in physical coordinates (q, q') on the plant of reference.py: the
sampled plant by scipy.signal.cont2discrete (zero-order hold), the
delay-aware feedback by scipy.signal.place_poles on the sampled plant, the
observer by place_poles on the dual of the current estimator, the set-point
gain from the steady state of the sampled loop, and the loop stepped sample by
sample with the command clipped. Shares no code with the Rust design (modal
coordinates, partial fractions, Kautsky-Nichols-Van Dooren with Tits-Yang
pairs, Pade exponentials).
"""

import dataclasses
import warnings
from dataclasses import dataclass

import numpy as np
from scipy import linalg, signal

from reference import Params, Reference


@dataclass
class ControllerParams:
    sample_period: float = 0.003
    observer_factor: float = 4.0
    torque_limit: float = 10.0
    zeta_flex: float = 0.5
    use_root_moment: bool = True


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
        moment = np.zeros(2 * n)
        moment[: n - 1] = self.p.EI * self.ref.root_curvature
        deflection = np.zeros(2 * n)
        deflection[: n - 1] = self.ref.tip
        self.rows = {"theta": theta, "theta_dot": theta_dot, "root_moment": moment,
                     "tip_deflection": deflection,
                     "tip_position": deflection + self.p.L * theta}
        C = np.vstack([theta, theta_dot, moment])
        Phi, Gamma, _, _, _ = signal.cont2discrete((A, B.reshape(-1, 1), C, np.zeros((3, 1))), T,
                                                   method="zoh")
        self.Phi, self.Gamma = Phi, Gamma.ravel()

    def sensors(self, use_root_moment=True):
        names = ["theta", "theta_dot"] + (["root_moment"] if use_root_moment else [])
        return np.vstack([self.rows[name] for name in names])


def design_poles(omega_flex, p: Params, zeta_flex: float):
    """The continuous poles of system.md: the rigid pair at omega_r with
    damping zeta_c, each flexible mode at its own omega with zeta_flex."""
    poles = []
    for w, z in [(p.omega_r, p.zeta_c)] + [(w, zeta_flex) for w in omega_flex]:
        s = complex(-z * w, w * np.sqrt(1 - z * z))
        poles += [s, s.conjugate()]
    return np.array(poles)


class SampledController:
    """The controller of system.md designed on `p` (the design model)."""

    def __init__(self, p: Params, c: ControllerParams = ControllerParams()):
        self.p, self.c = p, c
        T = c.sample_period
        self.plant = SampledPlant(p, T)
        Phi, Gamma = self.plant.Phi, self.plant.Gamma
        s = design_poles(self.plant.ref.omega, p, c.zeta_flex)
        self.feedback_poles = np.exp(s * T)
        self.observer_poles = np.exp(c.observer_factor * s * T)
        self.K = signal.place_poles(Phi, Gamma.reshape(-1, 1), self.feedback_poles).gain_matrix.ravel()
        self.C = self.plant.sensors(c.use_root_moment)
        # Current estimator: the error obeys (Phi - L C Phi); place its dual.
        # With three sensors the gain is not unique; place_poles iterates
        # towards the most robust one, and every iterate places the poles
        # exactly: its "convergence not reached" (payload designs) is about
        # the robustness measure only.
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="Convergence was not reached")
            dual = signal.place_poles(Phi.T, (self.C @ Phi).T, self.observer_poles, maxiter=100)
        self.L = dual.gain_matrix.T
        # The loop of (x, u) with u_{k+1} = v - K (Phi x_k + Gamma u_k):
        n = Phi.shape[0]
        G = np.zeros((n + 1, n + 1))
        G[:n, :n] = Phi
        G[:n, n] = Gamma
        G[n, :n] = -self.K @ Phi
        G[n, n] = -self.K @ Gamma
        e = np.zeros(n + 1)
        e[n] = 1.0
        steady = linalg.solve(np.eye(n + 1) - G, e)
        self.set_point_gain = 1.0 / (self.plant.rows["theta"] @ steady[:n])

    def run(self, plant: SampledPlant, steps, r=0.0, theta_ref=0.0, disturbance=lambda t: 0.0):
        """The sampled loop from rest: the controller samples the plant's
        sensors at t_k and applies the command from t_{k+1}; `disturbance(t)`
        is added to the command on its way to the plant. Rows: t, theta,
        tip_position, tip_deflection, command, estimated deflection."""
        T = self.c.sample_period
        Phi, Gamma = self.plant.Phi, self.plant.Gamma
        x = np.zeros(plant.Phi.shape[0])
        xhat = np.zeros(Phi.shape[0])
        u = 0.0
        limit = self.c.torque_limit
        Cp = plant.sensors(self.c.use_root_moment)
        rows = []
        for k in range(steps + 1):
            t = k * T
            rows.append((t, plant.rows["theta"] @ x, plant.rows["tip_position"] @ x,
                         plant.rows["tip_deflection"] @ x, u,
                         self.plant.rows["tip_deflection"] @ xhat))
            y = Cp @ x
            xbar = xhat + self.L @ (y - self.C @ xhat)
            raw = r + self.set_point_gain * theta_ref - self.K @ (Phi @ xbar + Gamma * u)
            u_next = float(np.clip(raw, -limit, limit))
            xhat = Phi @ xbar + Gamma * u
            x = plant.Phi @ x + plant.Gamma * (u + disturbance(t))
            u = u_next
        return np.array(rows)
