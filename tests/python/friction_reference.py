"""Independent reference for FlexibleBeam's hub friction (system.md): the
beam of reference.py (its M, C, K by quadrature, in physical coordinates)
with Coulomb friction F on the hub, integrated by scipy's DOP853 to 1e-12
with its event location, from Lagrange's equations directly:

- slip (direction s): M z'' + C z' + K z = e_theta (tau - s F), until theta'
  reaches 0;
- stick: theta = const, theta' = 0, and the clamped beam
  M_qq q'' + C_qq q' + K_qq q = 0, while the torque that holds the hub,
  f = m_theta,q q'' + C_theta,q q' - tau (the theta row of the equations with
  theta'' = theta' = 0), stays within F; beyond it the hub slips the way the
  net torque pushes, s = -sign f.

Shares no code with the Rust model (which steps the scaled modal system's
exact transition and holds the hub by a feedback)."""

import numpy as np
from scipy import integrate, linalg

from reference import Reference


class FrictionReference:
    def __init__(self, ref: Reference, coulomb):
        self.ref, self.F = ref, coulomb
        p = ref.p
        self.n = p.n_modes + 1
        n = self.n
        self.K_fb = np.zeros(2 * n)
        if p.control_enabled:
            self.K_fb, _ = ref.gains(*ref.state_space(design=True))
        self.Minv = linalg.inv(ref.M)
        self.Mqq_inv = linalg.inv(ref.M[:-1, :-1])

    def torque(self, z, u):
        return u - self.K_fb @ z

    def slip_rates(self, z, u, s):
        n = self.n
        q, qd = z[:n], z[n:]
        force = -self.ref.C @ qd - self.ref.K @ q
        force[-1] += self.torque(z, u) - s * self.F
        return np.concatenate([qd, self.Minv @ force])

    def stick_qdd(self, z):
        n = self.n
        q, qd = z[:n], z[n:]
        return self.Mqq_inv @ (-self.ref.C[:-1, :-1] @ qd[:-1] - self.ref.K[:-1, :-1] @ q[:-1])

    def holding(self, z, u):
        n = self.n
        qd = z[n:]
        qdd = self.stick_qdd(z)
        return self.ref.M[-1, :-1] @ qdd + self.ref.C[-1, :-1] @ qd[:-1] - self.torque(z, u)

    def stick_rates(self, z, u):
        n = self.n
        dz = np.zeros(2 * n)
        dz[:n - 1] = z[n:2 * n - 1]
        dz[n:2 * n - 1] = self.stick_qdd(z)
        return dz

    def accelerations(self, z, u, phase):
        """z'' of the generalized coordinates in the phase."""
        if phase == 0:
            return np.concatenate([self.stick_qdd(z), [0.0]])
        return self.slip_rates(z, u, phase)[self.n:]

    def phase_at_rest(self, z, u):
        f = self.holding(z, u)
        return 0 if abs(f) <= self.F else -np.sign(f)

    def simulate(self, times, inputs):
        """The state z = (q, theta, q', theta') and the phase at `times`
        (from rest at times[0]), the input held at inputs[k] over
        [times[k], times[k + 1])."""
        n = self.n
        z = np.zeros(2 * n)
        phase = 0
        states, phases, events = [z.copy()], [phase], []
        for k in range(len(times) - 1):
            t, end, u = times[k], times[k + 1], inputs[k]
            for _ in range(1000):
                if phase == 0:
                    phase = self.phase_at_rest(z, u)
                if phase == 0:
                    rates = lambda _t, y: self.stick_rates(y, u)
                    event = lambda _t, y: self.F - abs(self.holding(y, u))
                else:
                    s = phase
                    rates = lambda _t, y, s=s: self.slip_rates(y, u, s)
                    event = lambda _t, y, s=s: s * y[-1]
                event.terminal, event.direction = True, -1
                sol = integrate.solve_ivp(rates, (t, end), z, method="DOP853", rtol=1e-12,
                                          atol=1e-14, events=event)
                z = sol.y[:, -1].copy()
                if sol.status == 1 and sol.t_events[0].size and sol.t_events[0][0] < end - 1e-12:
                    t = sol.t_events[0][0]
                    z = sol.y_events[0][0].copy()
                    events.append((t, phase))
                    if phase == 0:
                        phase = -np.sign(self.holding(z, u))
                    else:
                        z[-1] = 0.0
                        phase = self.phase_at_rest(z, u)
                    continue
                break
            states.append(z.copy())
            phases.append(phase)
        return np.array(states), np.array(phases), events

    def outputs(self, z, u, phase):
        """theta, theta_dot, tip_deflection, tip_position, root_moment at z
        under u: a hub at rest that the torque breaks free already slips."""
        n, p, ref = self.n, self.ref.p, self.ref
        if phase == 0:
            phase = self.phase_at_rest(z, u)
        q = z[:n]
        qdd = self.accelerations(z, u, phase)
        deflection = ref.tip @ q[:-1]
        return np.array([q[-1], z[-1], deflection, p.L * q[-1] + deflection, ref.root_weights @ qdd])


OUTPUTS = ["theta", "theta_dot", "tip_deflection", "tip_position", "root_moment"]
