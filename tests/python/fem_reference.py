"""Independent finite-element reference for the slewing beam's bending
moments (shared/spec/system.md), from the spec only.

Euler-Bernoulli beam elements with cubic Hermite shapes, the deflection w
relative to the rotating frame, clamped to the hub (w = w' = 0 at the root),
the hub angle theta a degree of freedom, a point mass at the tip and the hub
inertia: consistent mass and stiffness by Gauss quadrature, the spec's modal
damping on the FEM's own modes, the held-input transition by expm. Shares no
code with the Rust model or with reference.py (no assumed shapes).

The bending moment at eta two ways: the curvature of the element through
eta, EI w''(eta) (the sign flipped to force summation's convention), and
force summation with the FEM's accelerations. Converged, they agree.
"""

from dataclasses import dataclass

import numpy as np
from scipy import linalg

from reference import Params

# 4-point Gauss-Legendre rule on [0, 1]: exact for degree 7 (cubic x cubic
# times xi).
_G, _W = np.polynomial.legendre.leggauss(4)
GAUSS_X, GAUSS_W = 0.5 * (_G + 1.0), 0.5 * _W


def hermite(s, h):
    """Cubic Hermite shapes on an element of length h at s in [0, 1]: values,
    second derivatives (d2/dx2), for the dofs (w0, w0', w1, w1')."""
    n = np.array([1 - 3 * s**2 + 2 * s**3, h * (s - 2 * s**2 + s**3), 3 * s**2 - 2 * s**3, h * (s**3 - s**2)])
    dd = np.array([-6 + 12 * s, h * (-4 + 6 * s), 6 - 12 * s, h * (6 * s - 2)]) / h**2
    return n, dd


@dataclass
class BeamFEM:
    p: Params
    elements: int = 100

    def __post_init__(self):
        p, ne = self.p, self.elements
        h = p.L / ne
        self.h = h
        nw = 2 * ne  # (w, w') at nodes 1..ne; node 0 is clamped
        n = nw + 1   # theta last
        M = np.zeros((n, n))
        K = np.zeros((n, n))
        for e in range(ne):
            dofs = [2 * e - 2, 2 * e - 1, 2 * e, 2 * e + 1]
            for s, wgt in zip(GAUSS_X, GAUSS_W):
                N, dd = hermite(s, h)
                x = (e + s) * h
                me = p.rho * np.outer(N, N) * wgt * h
                ke = p.EI * np.outer(dd, dd) * wgt * h
                mt = p.rho * x * N * wgt * h
                for a, i in enumerate(dofs):
                    if i < 0:
                        continue
                    M[i, n - 1] += mt[a]
                    M[n - 1, i] += mt[a]
                    for b, j in enumerate(dofs):
                        if j >= 0:
                            M[i, j] += me[a, b]
                            K[i, j] += ke[a, b]
        tip = nw - 2  # w at node ne
        M[tip, tip] += p.tip_mass
        M[tip, n - 1] += p.tip_mass * p.L
        M[n - 1, tip] += p.tip_mass * p.L
        M[n - 1, n - 1] = p.rho * p.L**3 / 3 + p.tip_mass * p.L**2 + p.hub_inertia
        w2, V = linalg.eigh(K, M)
        w2[0] = 0.0
        omega = np.sqrt(np.maximum(w2, 0.0))
        damping = 2.0 * p.zeta * omega
        damping[0] = 0.0
        C = M @ V @ np.diag(damping) @ V.T @ M
        self.M, self.K, self.C, self.omega = M, K, C, omega[1:]
        self.V, self.modes_omega = V, omega
        self.n, self.tip = n, tip

    def simulate(self, tau, times):
        """(generalized coordinates, their accelerations) at `times` from rest
        under a held torque `tau`, in the FEM's own modal coordinates: each
        mode p_j'' + 2 zeta w_j p_j' + w_j^2 p_j = V_theta,j tau stepped by its
        exact 2x2 transition, and q = V p, q'' = V p'' (the accelerations of
        the high modes stay exact where -M^-1 K q would lose them to
        rounding). Also kept: p'' per mode, for the moments."""
        V, omega = self.V, self.modes_omega
        zeta = self.p.zeta
        force = V[-1, :] * tau
        dt = times[1] - times[0]
        x = np.zeros((len(omega), 2))
        qs, qdds, pdds = [], [], []
        transitions = []
        for j, w in enumerate(omega):
            c = 0.0 if j == 0 else 2 * zeta * w
            a = np.array([[0.0, 1.0], [-w * w, -c]])
            aug = np.zeros((3, 3))
            aug[:2, :2] = a * dt
            aug[1, 2] = force[j] * dt
            transitions.append(linalg.expm(aug))
        for k, _ in enumerate(times):
            if k > 0:
                for j, E in enumerate(transitions):
                    x[j] = E[:2, :2] @ x[j] + E[:2, 2]
            c = np.where(np.arange(len(omega)) == 0, 0.0, 2 * zeta * omega)
            pdd = force - c * x[:, 1] - omega**2 * x[:, 0]
            qs.append(V @ x[:, 0])
            qdds.append(V @ pdd)
            pdds.append(pdd)
        self.pdds = np.array(pdds)
        return np.array(qs), np.array(qdds)

    def tip_acceleration(self, tau, times, bandwidth=None):
        """The tip's tangential acceleration L theta'' + w''(L) at equally
        spaced `times` from rest under a held torque `tau`, raw (bandwidth
        None) or as the accelerometer of system.md reads it: through
        a_m'' + sqrt(2) w a_m' + w^2 a_m = w^2 a, w = 2 pi bandwidth. Mode
        by mode: the tip's share of mode j, c_j p_j'', drives a filter of
        its own, each (p_j, p_j', a_m, a_m') stepped by its exact 4x4
        transition; a_m is their sum (the filter is linear)."""
        if bandwidth is None:
            _, qdds = self.simulate(tau, times)
            return qdds[:, self.tip] + self.p.L * qdds[:, -1]
        V, omega = self.V, self.modes_omega
        c = V[self.tip, :] + self.p.L * V[-1, :]
        force = V[-1, :] * tau
        damping = np.where(np.arange(len(omega)) == 0, 0.0, 2 * self.p.zeta * omega)
        dt = times[1] - times[0]
        wa = 2 * np.pi * bandwidth
        transitions = np.zeros((len(omega), 5, 5))
        for j, w in enumerate(omega):
            a = np.zeros((5, 5))
            a[0, 1] = 1.0
            a[1, 0], a[1, 1], a[1, 4] = -w * w, -damping[j], force[j]
            # The filter's input c_j p_j'' = c_j (f_j - d_j p_j' - w_j^2 p_j).
            a[2, 3] = 1.0
            a[3, 0], a[3, 1], a[3, 4] = -wa * wa * c[j] * w * w, -wa * wa * c[j] * damping[j], wa * wa * c[j] * force[j]
            a[3, 2], a[3, 3] = -wa * wa, -np.sqrt(2.0) * wa
            transitions[j] = linalg.expm(a * dt)
        x = np.zeros((len(omega), 5))
        x[:, 4] = 1.0
        out = []
        for k, _ in enumerate(times):
            if k > 0:
                x = np.einsum("jab,jb->ja", transitions, x)
            out.append(np.sum(x[:, 2]))
        return np.array(out)

    def moment_weights(self, eta):
        """The force-summation weights of the generalized accelerations at eta
        (eta at a node): int_eta^L rho (xi - eta) N_i dxi (+ the tip mass's),
        and of theta''."""
        p = self.p
        w = np.zeros(self.n)
        e0, s0 = self._element(eta)
        for e in range(e0, self.elements):
            lo = s0 if e == e0 else 0.0
            for s, wgt in zip(GAUSS_X, GAUSS_W):
                ss = lo + (1.0 - lo) * s
                x = (e + ss) * self.h
                N, _ = hermite(ss, self.h)
                for a, i in enumerate(self._dofs(e)):
                    if i >= 0:
                        w[i] += p.rho * (x - eta) * N[a] * wgt * (1.0 - lo) * self.h
                w[-1] += p.rho * (x - eta) * x * wgt * (1.0 - lo) * self.h
        w[self.tip] += p.tip_mass * (p.L - eta)
        w[-1] += p.tip_mass * (p.L - eta) * p.L
        return w

    def modal_force_summation(self, eta):
        """The force-summation moment at eta along the last simulate(), summed
        mode by mode (each mode's weight (w . v_j) times its p_j'')."""
        return self.pdds @ (self.moment_weights(eta) @ self.V)

    def _element(self, eta):
        e = min(int(eta / self.h), self.elements - 1)
        return e, (eta - e * self.h) / self.h

    def _dofs(self, e):
        return [2 * e - 2, 2 * e - 1, 2 * e, 2 * e + 1]

    def _w(self, q, e, s, second=False):
        N, dd = hermite(s, self.h)
        shape = dd if second else N
        return sum(shape[a] * q[i] for a, i in enumerate(self._dofs(e)) if i >= 0)

    def curvature_moment(self, q, eta):
        """-EI w''(eta): the element's curvature (the sign of force summation)."""
        e, s = self._element(eta)
        return -self.p.EI * self._w(q, e, s, second=True)

    def force_summation_moment(self, qdd, eta):
        """int_eta^L rho (xi - eta) a(xi) dxi + m (L - eta) a(L), a = xi theta''
        + w''(t) (the FEM's accelerations), by Gauss quadrature on the
        elements beyond eta (eta at a node)."""
        p = self.p
        theta_dd = qdd[-1]
        e0, s0 = self._element(eta)
        total = 0.0
        for e in range(e0, self.elements):
            lo = s0 if e == e0 else 0.0
            for s, wgt in zip(GAUSS_X, GAUSS_W):
                ss = lo + (1.0 - lo) * s
                x = (e + ss) * self.h
                a = x * theta_dd + self._w(qdd, e, ss)
                total += p.rho * (x - eta) * a * wgt * (1.0 - lo) * self.h
        a_tip = p.L * theta_dd + qdd[self.tip]
        return total + p.tip_mass * (p.L - eta) * a_tip
