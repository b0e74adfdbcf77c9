"""An independent, geometrically exact reference for a beam on a spinning
hub: a chain of n rigid links joined by rotational springs (Hencky's bar
chain), in the inertial frame, no small-deflection or first-order
assumption; the hub's angle prescribed (a motion drive).

Each link is a uniform rod of length l = L/n and mass rho l; joint k joins
link k-1 to link k with a spring EI/l (the root's, at the hub, 2 EI/l: the
clamped end's half segment). With the links' absolute angles a_k the
kinetic energy is 1/2 sum c_ij cos(a_i - a_j) a_i' a_j', so

    sum_j c_ij cos(a_i - a_j) a_j'' + sum_j c_ij sin(a_i - a_j) a_j'^2 + dV/da_i = 0,

with c_ij = rho l^3 (n - 1 - max(i, j) + 1/2) for i != j,
c_ii = rho l^3 (n - 1 - i + 1/3), plus m_t l^2 for every pair (the tip
mass at the last link's end). It converges to the continuous beam as
n^-2; `spin_up` integrates two chains and extrapolates.

Written for the tests from the physics alone; it shares nothing with the
Rust model (no shapes, no modes, no linearisation).
"""

import numpy as np
from scipy.integrate import solve_ivp


class Chain:
    def __init__(self, length, ei, rho, tip_mass, links):
        n = links
        l = length / n
        self.n, self.l = n, l
        i = np.arange(n)
        big = np.maximum.outer(i, i)
        c = rho * l**3 * (n - 1 - big + 0.5)
        c[i, i] = rho * l**3 * (n - 1 - i + 1.0 / 3.0)
        self.c = c + tip_mass * l**2
        self.k = np.full(n, ei / l)
        self.k[0] = 2.0 * ei / l

    def spring_forces(self, a, theta):
        """dV/da for V = 1/2 sum k_j (a_j - a_{j-1})^2, a_{-1} = theta."""
        rel = np.diff(np.concatenate(([theta], a)))
        m = self.k * rel
        f = m.copy()
        f[:-1] -= m[1:]
        return f

    def stiffness(self):
        """K_s of the springs' forces f = K_s a - k_0 theta e_0: tridiagonal."""
        n = self.n
        k_next = np.concatenate((self.k[1:], [0.0]))
        ks = np.diag(self.k + k_next)
        i = np.arange(n - 1)
        ks[i, i + 1] = -self.k[1:]
        ks[i + 1, i] = -self.k[1:]
        return ks

    def accelerations(self, a, w, theta):
        """The links' accelerations and what their Jacobian needs."""
        d = a[:, None] - a[None, :]
        mass, s = self.c * np.cos(d), self.c * np.sin(d)
        rhs = -s @ (w * w) - self.spring_forces(a, theta)
        return np.linalg.solve(mass, rhs), mass, s

    def acceleration_jacobian(self, a, w, theta):
        """d(links' accelerations)/d(a, w) in closed form: with M_ij =
        c_ij cos(a_i - a_j), S_ij = c_ij sin(a_i - a_j), M acc = -S w^2 - f,
        d/da = M^-1 (-diag(M w^2) - K_s + diag(S acc) - S diag(acc)) +
        diag(w^2), d/dw = -2 M^-1 S diag(w); and d/dtheta = M^-1 k_0 e_0."""
        acc, mass, s = self.accelerations(a, w, theta)
        w2 = w * w
        inner = -np.diag(mass @ w2) - self.stiffness() + np.diag(s @ acc) - s * acc[None, :]
        d_a = np.linalg.solve(mass, inner) + np.diag(w2)
        d_w = np.linalg.solve(mass, -2.0 * s * w[None, :])
        e0 = np.zeros(self.n)
        e0[0] = self.k[0]
        return acc, d_a, d_w, np.linalg.solve(mass, e0)

    def motion_jacobian(self, t, y, motion):
        n = self.n
        a, w = y[:n], y[n:]
        theta, _, _ = motion(t)
        _, d_a, d_w, _ = self.acceleration_jacobian(a, w, theta)
        jac = np.zeros((2 * n, 2 * n))
        jac[:n, n:] = np.eye(n)
        jac[n:, :n], jac[n:, n:] = d_a, d_w
        return jac

    def torque_jacobian(self, t, y, torque, hub_inertia):
        n = self.n
        theta, a, w = y[0], y[1:n + 1], y[n + 2:]
        _, d_a, d_w, d_theta = self.acceleration_jacobian(a, w, theta)
        jac = np.zeros((2 * n + 2, 2 * n + 2))
        jac[:n + 1, n + 1:] = np.eye(n + 1)
        jac[n + 1, 0] = -self.k[0] / hub_inertia
        jac[n + 1, 1] = self.k[0] / hub_inertia
        jac[n + 2:, 0] = d_theta
        jac[n + 2:, 1:n + 1] = d_a
        jac[n + 2:, n + 2:] = d_w
        return jac

    def rates(self, t, y, motion):
        n = self.n
        a, w = y[:n], y[n:]
        theta, _, _ = motion(t)
        d = a[:, None] - a[None, :]
        mass = self.c * np.cos(d)
        rhs = -(self.c * np.sin(d)) @ (w * w) - self.spring_forces(a, theta)
        return np.concatenate((w, np.linalg.solve(mass, rhs)))

    def tip_in_hub_frame(self, a, theta):
        """The tip's position in the hub's frame: (along, across)."""
        x = self.l * np.cos(a).sum(axis=0)
        y = self.l * np.sin(a).sum(axis=0)
        c, s = np.cos(theta), np.sin(theta)
        return c * x + s * y, -s * x + c * y

    def joint_moment(self, a, theta, j):
        """The bending moment at joint j (j l from the hub), signed as the
        beam model signs it (positive when the hub leads the beam):
        k_j (a_{j-1} - a_j), a_{-1} = theta."""
        previous = theta if j == 0 else a[j - 1]
        return self.k[j] * (previous - a[j])

    def run_motion(self, motion, times, rtol):
        """The links' angles (n x len(times)) and the hub's angle under the
        prescribed motion. The absolute tolerance is rtol on angles (rad)
        and rates (rad/s): far below the 1e-6 m the tests resolve at the
        tip; a thousandth of it made Radau's steps collapse to 1e-8 s once
        the hub had turned by some 20 rad, with no gain in accuracy
        (measured: 1.4e-10 m either way at rtol 1e-10)."""
        n = self.n
        theta0, _, _ = motion(0.0)
        y0 = np.concatenate((np.full(n, theta0), np.zeros(n)))
        sol = solve_ivp(self.rates, (0.0, times[-1]), y0, method="Radau", t_eval=times,
                        rtol=rtol, atol=rtol, args=(motion,),
                        jac=self.motion_jacobian)
        assert sol.success, sol.message
        return sol.y[:n], np.array([motion(t)[0] for t in sol.t])

    def torque_rates(self, t, y, torque, hub_inertia):
        """The chain on a free hub of inertia J_h under the torque tau(t):
        J_h theta'' = tau - dV/dtheta, dV/dtheta = -k_0 (a_0 - theta)."""
        n = self.n
        theta, a, w_hub, w = y[0], y[1:n + 1], y[n + 1], y[n + 2:]
        d = a[:, None] - a[None, :]
        rhs = -(self.c * np.sin(d)) @ (w * w) - self.spring_forces(a, theta)
        links = np.linalg.solve(self.c * np.cos(d), rhs)
        hub = (torque(t) + self.k[0] * (a[0] - theta)) / hub_inertia
        return np.concatenate(([w_hub], w, [hub], links))

    def run_torque(self, torque, hub_inertia, times, rtol):
        """The links' angles and the hub's angle, from rest, under the torque."""
        n = self.n
        sol = solve_ivp(self.torque_rates, (0.0, times[-1]), np.zeros(2 * n + 2), method="Radau",
                        t_eval=times, rtol=rtol, atol=rtol, args=(torque, hub_inertia),
                        jac=self.torque_jacobian)
        assert sol.success, sol.message
        return sol.y[1:n + 1], sol.y[0]

    def run(self, motion, times, rtol):
        """The tip's deflection across the hub's frame under the motion."""
        a, theta = self.run_motion(motion, times, rtol)
        along, across = self.tip_in_hub_frame(a, theta)
        return across


def response(length, ei, rho, tip_mass, times, motion=None, torque=None, hub_inertia=0.0,
             gauge=None, links=(24, 48), rtol=1e-9):
    """Under a prescribed motion or a torque on a hub of inertia
    hub_inertia: the tip's deflection across the hub's frame, the hub's
    angle and (gauge: a position that is a joint of both chains) the
    bending moment there, each extrapolated from two chains (n^-2), with
    the two chains' largest difference per quantity (the extrapolation's
    size)."""
    results = []
    for n in links:
        chain = Chain(length, ei, rho, tip_mass, n)
        if motion is not None:
            a, theta = chain.run_motion(motion, times, rtol)
        else:
            a, theta = chain.run_torque(torque, hub_inertia, times, rtol)
        r = {"tip_deflection": chain.tip_in_hub_frame(a, theta)[1], "theta": theta}
        if gauge is not None:
            j = gauge / chain.l
            assert abs(j - round(j)) < 1e-9, f"gauge {gauge} m is not a joint of {n} links"
            r["gauge_moment"] = chain.joint_moment(a, theta, int(round(j)))
        results.append(r)
    ratio = (links[1] / links[0])**2
    coarse, fine = results
    extrapolated = {k: (ratio * fine[k] - coarse[k]) / (ratio - 1) for k in fine}
    spread = {k: np.max(np.abs(fine[k] - coarse[k])) for k in fine}
    return extrapolated, spread


def spin_up_motion(omega_s, t_s):
    """Kane, Ryan and Banerjee's spin-up: (theta, theta', theta'')."""
    def motion(t):
        if t < t_s:
            w = omega_s / t_s * (t - t_s / (2 * np.pi) * np.sin(2 * np.pi * t / t_s))
            theta = omega_s / t_s * (t * t / 2 + (t_s / (2 * np.pi))**2 * (np.cos(2 * np.pi * t / t_s) - 1))
            acc = omega_s / t_s * (1 - np.cos(2 * np.pi * t / t_s))
        else:
            theta_s = omega_s / t_s * (t_s * t_s / 2)
            theta, w, acc = theta_s + omega_s * (t - t_s), omega_s, 0.0
        return theta, w, acc
    return motion


def tip_deflection(length, ei, rho, tip_mass, motion, times, links=(24, 48), rtol=1e-9):
    """The tip's deflection across the hub's frame, extrapolated from two
    chains (n^-2), and the two chains' difference (the extrapolation's
    size)."""
    coarse, fine = (Chain(length, ei, rho, tip_mass, n).run(motion, times, rtol) for n in links)
    ratio = (links[1] / links[0])**2
    extrapolated = (ratio * fine - coarse) / (ratio - 1)
    return extrapolated, np.max(np.abs(fine - coarse))
