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

    def run(self, motion, times, rtol):
        n = self.n
        theta0, _, _ = motion(0.0)
        y0 = np.concatenate((np.full(n, theta0), np.zeros(n)))
        sol = solve_ivp(self.rates, (0.0, times[-1]), y0, method="Radau", t_eval=times,
                        rtol=rtol, atol=rtol * 1e-3, args=(motion,))
        assert sol.success, sol.message
        theta = np.array([motion(t)[0] for t in sol.t])
        along, across = self.tip_in_hub_frame(sol.y[:n], theta)
        return across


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
