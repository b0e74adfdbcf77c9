"""Independent reference for the FlexibleBeam FMU, from shared/spec/beam-model.md
and shared/spec/system.md.

Written from the specification only: physical coordinates (q, q'), mass and
stiffness by numerical quadrature of the shape functions (the clamped beam's
modes, or, for the `system` basis, the free system's modes from the null
vector of its own boundary determinant, seen from the hub), scipy.linalg.eigh
for the modes, scipy.signal.place_poles for the feedback, scipy.linalg.expm
for the held-input transition. Shares no code with the Rust implementation.
"""

from dataclasses import dataclass, field

import numpy as np
from scipy import integrate, linalg, optimize, signal


@dataclass
class Params:
    L: float = 5.0
    EI: float = 14.7917
    rho: float = 0.27126
    tip_mass: float = 0.0
    hub_inertia: float = 0.0
    hub_damping: float = 0.0
    n_modes: int = 2
    zeta: float = 0.01
    control_enabled: bool = False
    zeta_c: float = 0.5
    omega_r: float = 2.0
    # The FMUs' default (system.md): the free system's modes; the thesis's
    # figures and checks ask for clamped_free.
    basis: str = "system"
    gauge_position: float = 0.5
    accelerometer_bandwidth: float = 20.0

    def start_values(self):
        values = {k: getattr(self, k) for k in self.__dataclass_fields__}
        values["basis"] = BASIS_ITEMS[self.basis]
        return values


# The items of the FMU's Enumeration type Basis (shared/spec: fmu-interface).
BASIS_ITEMS = {"clamped_free": 1, "clamped_payload": 2, "system": 3}


def clamped_free_roots(n):
    """First n roots of cos x cosh x = -1, by brentq in [(i-1)pi, i pi]."""
    return clamped_mass_roots(n, 0.0)


def clamped_mass_roots(n, mu):
    """First n roots for the clamped beam with a point mass mu rho L at its
    end: with phi''(L) = 0, the shear condition EI d3phi/dx3(L) = -m w^2 phi(L)
    gives 1 + cos x cosh x + mu x (cos x sinh x - sin x cosh x) = 0, here
    divided by cosh x; brentq in [(i-1)pi, i pi]."""
    f = lambda x: np.cos(x) + 1.0 / np.cosh(x) + mu * x * (np.cos(x) * np.tanh(x) - np.sin(x))
    return np.array([optimize.brentq(f, max((i - 1) * np.pi, 1e-9), i * np.pi, xtol=1e-15, rtol=1e-15)
                     for i in range(1, n + 1)])


def shape(beta, L):
    """phi(x) and phi''(x) of one clamped-free mode.

    cosh(bx) - sigma sinh(bx) is evaluated as
    [sinh(b(L - x)) + sin(bL) cosh(bx) - cos(bL) sinh(bx)] / (sinh(bL) + sin(bL)),
    which avoids the cancellation of the textbook form for large bL.
    """
    bl = beta * L
    sigma = (np.cosh(bl) + np.cos(bl)) / (np.sinh(bl) + np.sin(bl))
    hyper = lambda x: (np.sinh(beta * (L - x)) + np.sin(bl) * np.cosh(beta * x)
                       - np.cos(bl) * np.sinh(beta * x)) / (np.sinh(bl) + np.sin(bl))
    phi = lambda x: hyper(x) - np.cos(beta * x) + sigma * np.sin(beta * x)
    ddphi = lambda x: beta**2 * (hyper(x) + np.cos(beta * x) - sigma * np.sin(beta * x))
    return phi, ddphi


def quad(f, L, scale=1.0):
    """Adaptive quadrature to 1e-12 of `scale`, the size of the integrand times L
    (off-diagonal integrals are zero, so a relative tolerance alone cannot be met)."""
    value, _ = integrate.quad(f, 0.0, L, limit=200, epsabs=1e-12 * scale, epsrel=1e-12)
    return value


@dataclass
class Reference:
    p: Params
    M: np.ndarray = field(init=False)
    K: np.ndarray = field(init=False)
    C: np.ndarray = field(init=False)
    omega: np.ndarray = field(init=False)

    def __post_init__(self):
        p, n = self.p, self.p.n_modes
        # The assumed shapes: the clamped-free beam's modes, or those of the
        # clamped beam carrying the tip mass (the same form, other roots), or
        # (system) the free system's flexible modes seen from the hub: with the
        # hub's rotation they span the system's rigid mode and N flexible
        # modes, so Rayleigh-Ritz on them returns those modes exactly.
        if p.basis == "system":
            roots = system_roots(p, n)
            betas = roots / p.L
            shapes = [system_shape(p, x) for x in roots]
        else:
            mu = p.tip_mass / (p.rho * p.L) if p.basis == "clamped_payload" else 0.0
            betas = clamped_mass_roots(n, mu) / p.L
            shapes = [shape(b, p.L) for b in betas]
        tip = np.array([phi(p.L) for phi, _ in shapes])
        M = np.zeros((n + 1, n + 1))
        K = np.zeros((n + 1, n + 1))
        for i, (phi_i, dd_i) in enumerate(shapes):
            for j, (phi_j, dd_j) in enumerate(shapes):
                M[i, j] = p.rho * quad(lambda x: phi_i(x) * phi_j(x), p.L, 4 * p.L) + p.tip_mass * tip[i] * tip[j]
                curvature_scale = 4 * p.L * (betas[i] * betas[j]) ** 2
                K[i, j] = p.EI * quad(lambda x: dd_i(x) * dd_j(x), p.L, curvature_scale)
            M[i, n] = M[n, i] = p.rho * quad(lambda x: x * phi_i(x), p.L, 2 * p.L**2) + p.tip_mass * p.L * tip[i]
        M[n, n] = p.rho * p.L**3 / 3 + p.tip_mass * p.L**2 + p.hub_inertia
        self.root_curvature = np.array([dd(0.0) for _, dd in shapes])
        self.gauge_curvature = np.array([dd(p.gauge_position) for _, dd in shapes])
        # Force summation (system.md): M(eta) = int_eta^L rho (xi - eta) a(xi)
        # dxi + tip_mass (L - eta) a(L), a = xi theta'' + sum phi_i q_i'': the
        # weights of (q'', theta'') by quadrature of the shapes.
        def moment_weights(eta):
            arm = p.L - eta
            w = [p.rho * integrate.quad(lambda x: (x - eta) * phi(x), eta, p.L, limit=200,
                                        epsabs=1e-13 * p.L**2, epsrel=1e-12)[0] + p.tip_mass * arm * phi(p.L)
                 for phi, _ in shapes]
            w.append(p.rho * integrate.quad(lambda x: (x - eta) * x, eta, p.L)[0] + p.tip_mass * arm * p.L)
            return np.array(w)
        self.root_weights = moment_weights(0.0)
        self.gauge_weights = moment_weights(p.gauge_position)
        w2, V = linalg.eigh(K, M)           # V^T M V = I, ascending
        w2[0] = 0.0                          # the rigid mode (round-off ~1e-12)
        omega = np.sqrt(w2)
        damping = 2.0 * p.zeta * omega
        damping[0] = 0.0
        self.C = M @ V @ np.diag(damping) @ V.T @ M
        # The hub's bearing: a viscous torque -hub_damping theta' on the hub
        # (system.md), which the pole placement's design does not know.
        self.C_design = self.C.copy()
        self.C[-1, -1] += p.hub_damping
        self.M, self.K, self.omega = M, K, omega[1:]
        self.tip = tip

    def state_space(self, design=False):
        """x = (q, q'), inputs tau: the plant, or (design) the model the pole
        placement is designed on, without the hub's friction."""
        n = self.p.n_modes + 1
        Minv = linalg.inv(self.M)
        C = self.C_design if design else self.C
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ self.K, -Minv @ C]])
        e = np.zeros(n)
        e[-1] = 1.0
        B = np.concatenate([np.zeros(n), Minv @ e])
        return A, B

    def tip_acceleration_feedthrough(self):
        """d(tip acceleration)/d(torque): c^T M^-1 e with c = (phi_i(L), L)."""
        return self.feedthrough(np.concatenate([self.tip, [self.p.L]]))

    def feedthrough(self, weights):
        """d(w^T q'')/d(torque) at any state: w^T M^-1 e."""
        n = self.p.n_modes + 1
        e = np.zeros(n)
        e[-1] = 1.0
        return weights @ linalg.solve(self.M, e)

    def gains(self, A, B):
        p = self.p
        wd = lambda w: w * np.sqrt(1 - p.zeta_c**2)
        poles = [complex(-p.zeta_c * p.omega_r, s * wd(p.omega_r)) for s in (1, -1)]
        for w in self.omega:
            poles += [complex(-p.zeta_c * w, s * wd(w)) for s in (1, -1)]
        result = signal.place_poles(A, B.reshape(-1, 1), np.array(poles))
        return result.gain_matrix.ravel(), np.array(poles)

    def simulate(self, tau, times):
        """Outputs at the given times (from rest at times[0]) under a held input tau."""
        p = self.p
        n = p.n_modes + 1
        A, B = self.state_space()
        K = np.zeros(2 * n)
        if p.control_enabled:
            K, _ = self.gains(*self.state_space(design=True))
        J = p.rho * p.L**3 / 3 + p.tip_mass * p.L**2 + p.hub_inertia
        # Extended state (x, theta_r, theta_r', a_m, a_m'), input u: tau =
        # u - K x; the accelerometer (system.md) a second-order Butterworth
        # low-pass of the tip's acceleration a = c^T q'', c = (phi_i(L), L):
        # a_m'' = w^2 (a - a_m) - sqrt(2) w a_m', w = 2 pi bandwidth.
        m = 2 * n + 4
        Az = np.zeros((m, m))
        Az[:2 * n, :2 * n] = A - np.outer(B, K)
        Az[2 * n, 2 * n + 1] = 1.0
        # The rigid link of the same momentum: J theta_r'' = tau - c theta'.
        Az[2 * n + 1, :2 * n] = -K / J
        Az[2 * n + 1, 2 * n - 1] -= p.hub_damping / J
        Bz = np.zeros(m)
        Bz[:2 * n] = B
        Bz[2 * n + 1] = 1.0 / J
        w = 2.0 * np.pi * p.accelerometer_bandwidth
        c = np.concatenate([self.tip, [p.L]])
        a, ia = 2 * n + 2, 2 * n + 3
        Az[a, ia] = 1.0
        Az[ia, :2 * n] = w * w * (c @ Az[n:2 * n, :2 * n])
        Az[ia, a] = -w * w
        Az[ia, ia] = -np.sqrt(2.0) * w
        Bz[ia] = w * w * (c @ Bz[n:2 * n])
        transitions = {}

        def transition(h):
            key = round(h, 12)
            if key not in transitions:
                aug = np.zeros((m + 1, m + 1))
                aug[:m, :m] = Az * h
                aug[:m, m] = Bz * h
                E = linalg.expm(aug)
                transitions[key] = (E[:m, :m], E[:m, m])
            return transitions[key]

        z = np.zeros(m)
        rows = []
        for k, t in enumerate(times):
            if k > 0:
                Phi, Gamma = transition(t - times[k - 1])
                z = Phi @ z + Gamma * tau
            q, qd = z[:n], z[n:2 * n]
            qdd = (Az @ z + Bz * tau)[n:2 * n]
            deflection = self.tip @ q[:-1]
            rows.append((t, p.L * q[-1] + deflection, deflection, q[-1], qd[-1],
                         tau - K @ z[:2 * n], p.L * z[2 * n],
                         self.root_weights @ qdd,
                         z[a],
                         self.gauge_weights @ qdd,
                         self.M[-1, :] @ qd / self.M[-1, -1]))
        return np.array(rows)

    def open_loop_states(self, tau, times):
        """The physical state (q, q') at equally spaced `times` from rest
        under a held torque `tau`, open loop."""
        A, B = self.state_space()
        m = len(B)
        dt = times[1] - times[0]
        aug = np.zeros((m + 1, m + 1))
        aug[:m, :m] = A * dt
        aug[:m, m] = B * dt
        E = linalg.expm(aug)
        z = np.zeros(m)
        out = [z]
        for _ in times[1:]:
            z = E[:m, :m] @ z + E[:m, m] * tau
            out.append(z)
        return np.array(out)

    def mode_displacement_moments(self, q):
        """The moments at the root and the gauge by the mode-displacement sum
        -EI sum phi_i''(eta) q_i (the sign of force summation's convention):
        the curvature of the truncated expansion, for comparison."""
        return (-self.p.EI * self.root_curvature @ q[:-1], -self.p.EI * self.gauge_curvature @ q[:-1])


OUTPUTS = ["tip_position", "tip_deflection", "theta", "theta_dot", "tau", "rigid_tip_position",
           "root_moment", "tip_acceleration", "gauge_moment", "beam_rate"]


def boundary_matrix(p: Params, x: float):
    """The 4x4 boundary conditions at x = beta L on the coefficients (A, B, G, F)
    of Y = A cos(beta eta) + B sin(beta eta) + G exp(beta (eta - L)) +
    F exp(-beta eta): Y(0) = 0, EI Y''(0) + hub_inertia w^2 Y'(0) = 0,
    Y''(L) = 0, EI Y'''(L) + tip_mass w^2 Y(L) = 0, rows scaled to O(1) (no
    entry grows with x, so high modes keep their digits; with cosh and sinh
    columns, which become parallel there, mode 8 with a hub was 3e-8 off)."""
    jx = p.hub_inertia / (p.rho * p.L**3) * x**3
    mx = p.tip_mass / (p.rho * p.L) * x
    c, s, e = np.cos(x), np.sin(x), np.exp(-x)
    return np.array([
        [1.0, 0.0, e, 1.0],
        [-1.0 / (1 + jx), jx / (1 + jx), e, (1.0 - jx) / (1 + jx)],
        [-c, -s, 1.0, e],
        [(s + mx * c) / (1 + mx), (-c + mx * s) / (1 + mx), 1.0, (mx - 1.0) * e / (1 + mx)],
    ])


def system_roots(p: Params, count: int):
    """The first `count` roots x = beta L of the boundary determinant (the free
    system's flexible modes), found by a scan and brentq."""
    # Consecutive roots are about pi apart: a step of 0.01 brackets each.
    det = lambda x: np.linalg.det(boundary_matrix(p, x))
    roots, x, step = [], 1e-3, 1e-2
    while len(roots) < count:
        if det(x) * det(x + step) < 0:
            roots.append(optimize.brentq(det, x, x + step, xtol=1e-15, rtol=1e-15))
        x += step
    return np.array(roots)


def exact_frequencies(p: Params, count: int):
    """The continuous beam's flexible natural frequencies (shared/spec/beam-model.md
    and system.md): omega = (x / L)^2 sqrt(EI / rho) at the roots x of
    `boundary_matrix`'s determinant."""
    return (system_roots(p, count) / p.L) ** 2 * np.sqrt(p.EI / p.rho)


def system_shape(p: Params, x: float):
    """psi(eta) and psi''(eta) of the free system's flexible mode at the root x:
    its shape Y (the null vector of `boundary_matrix`, by SVD) seen from the
    hub, psi = Y - eta Y'(0), so that psi(0) = psi'(0) = 0 and the hub angle is
    its own coordinate; scaled to a largest |psi| of about 1 on the beam."""
    beta = x / p.L
    A, B, G, F = np.linalg.svd(boundary_matrix(p, x))[2][-1]
    slope = beta * (B + G * np.exp(-x) - F)
    Y = lambda eta: (A * np.cos(beta * eta) + B * np.sin(beta * eta)
                     + G * np.exp(beta * (eta - p.L)) + F * np.exp(-beta * eta))
    ddY = lambda eta: beta**2 * (-A * np.cos(beta * eta) - B * np.sin(beta * eta)
                                 + G * np.exp(beta * (eta - p.L)) + F * np.exp(-beta * eta))
    size = np.max(np.abs([Y(e) - e * slope for e in np.linspace(0.0, p.L, 401)]))
    return (lambda eta: (Y(eta) - eta * slope) / size), (lambda eta: ddY(eta) / size)
