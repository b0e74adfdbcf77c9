//! First-order state-space form ẋ = A x + B u, y = C x + D u in scaled modal
//! coordinates.
//!
//! State order: x = (p₀, ṗ₀, ω₁p₁, ṗ₁, …, ω_N p_N, ṗ_N), where q = V p and p₀ is
//! the rigid-mode coordinate. Scaling the flexible positions by ω_k makes each
//! flexible block [[0, ω], [−ω, −2ζω]] of norm ω rather than ω², which keeps the
//! matrix exponential and the pole placement well conditioned, and makes
//! ½|x_flex|² the elastic-plus-kinetic energy of the flexible modes.

use nalgebra::{DMatrix, DVector};

use crate::plant::assumed_modes::AssumedModesModel;

/// The outputs of the model, in the order of the interface contract.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Output {
    /// L θ + u(L, t) (m).
    TipPosition,
    /// u(L, t) (m).
    TipDeflection,
    /// Hub angle θ (rad).
    Theta,
    /// Hub rate θ̇ (rad/s).
    ThetaDot,
    /// Applied joint torque τ (N·m).
    Tau,
    /// L θ_r of the equivalent rigid link under the same τ (m).
    RigidTipPosition,
    /// Bending moment at the clamped root (N·m), by force summation
    /// ([`AssumedModesModel::moment_weights`]): τ − J_h θ̈, what a strain
    /// gauge at the hub reads. It sees the torque directly.
    RootMoment,
    /// Absolute tangential acceleration of the tip, d²/dt² (L θ + u(L, t))
    /// (m/s²): what a tip accelerometer reads. It sees the torque directly.
    TipAcceleration,
    /// Bending moment at `gauge_position` (N·m), by force summation: what a
    /// strain gauge on the beam reads. It sees the torque directly.
    GaugeMoment,
    /// The beam's rate θ̇_r (rad/s): its angular momentum over its rigid
    /// inertia, (M q̇)_θ / m_θθ, the rate of the rigid link of the same
    /// momentum ([`Output::RigidTipPosition`] / L); what the validity
    /// envelope watches ([`crate::plant::validity`]).
    BeamRate,
}

impl Output {
    /// All outputs, in row order of [`StateSpace::c`].
    pub const ALL: [Output; 10] = [
        Output::TipPosition,
        Output::TipDeflection,
        Output::Theta,
        Output::ThetaDot,
        Output::Tau,
        Output::RigidTipPosition,
        Output::RootMoment,
        Output::TipAcceleration,
        Output::GaugeMoment,
        Output::BeamRate,
    ];

    /// Row index in the output matrices.
    pub const fn index(self) -> usize {
        self as usize
    }
}

/// A linear time-invariant single-input system with the outputs of [`Output`].
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// System matrix, n×n with n = 2N + 2.
    pub a: DMatrix<f64>,
    /// Input vector (torque, or reference input in closed loop).
    pub b: DVector<f64>,
    /// Output matrix, one row per output, in [`Output::ALL`] order.
    pub c: DMatrix<f64>,
    /// Feedthrough, one entry per output.
    pub d: DVector<f64>,
}

impl StateSpace {
    /// The open-loop system ẋ = A x + B τ of `model`.
    pub fn open_loop(model: &AssumedModesModel) -> Self {
        let n_modes = model.n_modes();
        let n = 2 * n_modes + 2;
        let v = model.modes();
        let omega = model.frequencies();
        let l = model.params().length;
        let theta_row = n_modes;
        let tip = model.tip_shape_values();
        // u(L) = Σ_i φ_i(L) q_i = Σ_j t_j p_j with t_j = Σ_i φ_i(L) V_ij.
        let tip_modal: Vec<f64> = (0..=n_modes)
            .map(|j| (0..n_modes).map(|i| tip[i] * v[(i, j)]).sum())
            .collect();

        let mut a = DMatrix::zeros(n, n);
        let mut b = DVector::zeros(n);
        let mut c = DMatrix::zeros(Output::ALL.len(), n);
        let mut d = DVector::zeros(Output::ALL.len());

        a[(0, 1)] = 1.0;
        b[1] = v[(theta_row, 0)];
        let rows = |o: Output| o.index();
        c[(rows(Output::Theta), 0)] = v[(theta_row, 0)];
        c[(rows(Output::ThetaDot), 1)] = v[(theta_row, 0)];
        c[(rows(Output::TipPosition), 0)] = l * v[(theta_row, 0)];
        c[(rows(Output::RigidTipPosition), 0)] = l * v[(theta_row, 0)];
        // (M q̇)_θ = √m_θθ ṗ₀: the flexible modes, M-orthogonal to the rigid
        // one, carry no angular momentum.
        c[(rows(Output::BeamRate), 1)] = v[(theta_row, 0)];
        for k in 1..=n_modes {
            let w = omega[k - 1];
            let (ip, iv) = (2 * k, 2 * k + 1);
            a[(ip, iv)] = w;
            a[(iv, ip)] = -w;
            a[(iv, iv)] = -2.0 * model.params().zeta * w;
            b[iv] = v[(theta_row, k)];
            c[(rows(Output::Theta), ip)] = v[(theta_row, k)] / w;
            c[(rows(Output::ThetaDot), iv)] = v[(theta_row, k)];
            c[(rows(Output::TipDeflection), ip)] = tip_modal[k] / w;
            c[(rows(Output::TipPosition), ip)] = (l * v[(theta_row, k)] + tip_modal[k]) / w;
        }
        d[rows(Output::Tau)] = 1.0;
        let mut system = StateSpace { a, b, c, d };
        // The accelerations q̈ = V p̈, and p̈_j is the row of ẋ = A x + B u
        // at the rate of mode j (odd indices): an output wᵀ q̈ weighs those
        // rows with (Vᵀ w)_j.
        let rates: Vec<usize> = (0..=n_modes).map(|j| 2 * j + 1).collect();
        for (output, weights) in acceleration_outputs(model) {
            system.set_acceleration_row(output, &(v.transpose() * weights), &rates);
        }
        system.d[Output::RootMoment.index()] += 1.0;
        system
    }

    /// Sets the row of `output` to Σ_j g_j ẋ_{rates[j]}: a weighted sum of
    /// the rows of ẋ = A x + B u, with its feedthrough.
    fn set_acceleration_row(&mut self, output: Output, g: &DVector<f64>, rates: &[usize]) {
        let row = output.index();
        let n = self.order();
        for col in 0..n {
            self.c[(row, col)] = rates
                .iter()
                .zip(g.iter())
                .map(|(&r, &gj)| gj * self.a[(r, col)])
                .sum();
        }
        self.d[row] = rates
            .iter()
            .zip(g.iter())
            .map(|(&r, &gj)| gj * self.b[r])
            .sum();
    }

    /// The open-loop system in physical coordinates z = (q₁ … q_N, θ, q̇₁ …
    /// q̇_N, θ̇), assembled from M q̈ + C q̇ + K q = e_θ τ directly (not by
    /// transforming [`StateSpace::open_loop`]), so that what is exact
    /// stays exact: q' = q̇ is a copy, θ and θ̇ are outputs with weight 1, a
    /// rigid rotation feels no stiffness and no damping (the θ columns of K
    /// and C are zero).
    pub fn physical_open_loop(model: &AssumedModesModel) -> Self {
        let n_modes = model.n_modes();
        let nq = n_modes + 1;
        let n = 2 * nq;
        let lu = model.mass().clone().lu();
        let solve = |m: &DMatrix<f64>| lu.solve(m).expect("M is positive definite");
        let minv_k = solve(model.stiffness());
        let minv_c = solve(model.damping());
        let mut e_theta = DMatrix::zeros(nq, 1);
        e_theta[(n_modes, 0)] = 1.0;
        let minv_b = solve(&e_theta);

        let mut a = DMatrix::zeros(n, n);
        let mut b = DVector::zeros(n);
        for i in 0..nq {
            a[(i, nq + i)] = 1.0;
            for j in 0..nq {
                a[(nq + i, j)] = -minv_k[(i, j)];
                a[(nq + i, nq + j)] = -minv_c[(i, j)];
            }
            b[nq + i] = minv_b[(i, 0)];
        }

        let l = model.params().length;
        let tip = model.tip_shape_values();
        let m = model.mass();
        let mut c = DMatrix::zeros(Output::ALL.len(), n);
        let mut d = DVector::zeros(Output::ALL.len());
        let row = |o: Output| o.index();
        c[(row(Output::Theta), n_modes)] = 1.0;
        c[(row(Output::ThetaDot), nq + n_modes)] = 1.0;
        c[(row(Output::TipPosition), n_modes)] = l;
        // θ_r = θ + Σ m_kθ q_k / m_θθ: the rigid link's momentum is the beam's.
        c[(row(Output::RigidTipPosition), n_modes)] = l;
        for k in 0..n_modes {
            c[(row(Output::TipDeflection), k)] = tip[k];
            c[(row(Output::TipPosition), k)] = tip[k];
            c[(row(Output::RigidTipPosition), k)] = l * m[(k, n_modes)] / m[(n_modes, n_modes)];
            c[(row(Output::BeamRate), nq + k)] = m[(k, n_modes)] / m[(n_modes, n_modes)];
        }
        c[(row(Output::BeamRate), nq + n_modes)] = 1.0;
        d[row(Output::Tau)] = 1.0;
        let mut system = StateSpace { a, b, c, d };
        // An output wᵀ q̈ weighs the acceleration rows (nq + i) of ż = A z + B u.
        let rates: Vec<usize> = (nq..n).collect();
        for (output, weights) in acceleration_outputs(model) {
            system.set_acceleration_row(output, &weights, &rates);
        }
        system.d[Output::RootMoment.index()] += 1.0;
        system
    }

    /// The closed loop under τ = u − K x (K in the coordinates of this system).
    pub fn with_feedback(&self, gains: &DVector<f64>) -> Self {
        let mut closed = self.clone();
        closed.a -= &self.b * gains.transpose();
        // y = C x + D τ = (C − D K) x + D u: every output that sees the torque
        // directly (τ itself, the tip acceleration) sees the feedback as well.
        closed.c -= &self.d * gains.transpose();
        closed
    }

    /// The same plant with a viscous friction torque −c θ̇ on the hub (c ≥ 0,
    /// N·m·s/rad): it acts as the torque does, on the accelerations and on
    /// every output that sees the torque (the moments, the tip's
    /// acceleration), but it is not the drive's torque, so [`Output::Tau`]
    /// is unchanged. c = 0 is this system, bit for bit.
    pub fn with_hub_damping(&self, c: f64) -> Self {
        if c == 0.0 {
            return self.clone();
        }
        let rate = self.c.row(Output::ThetaDot.index()).transpose() * c;
        let mut damped = self.with_feedback(&rate);
        let tau = Output::Tau.index();
        damped.c.row_mut(tau).copy_from(&self.c.row(tau));
        damped
    }

    /// Number of states.
    pub fn order(&self) -> usize {
        self.a.nrows()
    }

    /// Whether A is block diagonal in 2×2 blocks (states 2k, 2k + 1), as
    /// the open loop in modal coordinates is: every entry outside the
    /// blocks exactly zero.
    pub fn is_block_diagonal(&self) -> bool {
        self.downstream_tail() == Some(0)
    }

    /// Whether A is block diagonal in 2×2 blocks but for a tail of its
    /// last two states that may depend on every state and drives none of
    /// the others (a sensor's filter downstream of the plant,
    /// [`crate::plant::accelerometer`]): Some(0) when it is block diagonal,
    /// Some(2) with such a tail, None otherwise.
    pub fn downstream_tail(&self) -> Option<usize> {
        let n = self.order();
        if !n.is_multiple_of(2) {
            return None;
        }
        let head_is_diagonal =
            |m: usize| (0..n).all(|j| (0..m).all(|i| i / 2 == j / 2 || self.a[(i, j)] == 0.0));
        if head_is_diagonal(n) {
            Some(0)
        } else if n >= 2 && head_is_diagonal(n - 2) {
            Some(2)
        } else {
            None
        }
    }

    /// The same system in the coordinates z = T x (T invertible):
    /// ż = T A T⁻¹ z + T B u, y = C T⁻¹ z + D u.
    pub fn transformed(&self, t: &DMatrix<f64>, t_inv: &DMatrix<f64>) -> Self {
        StateSpace {
            a: t * &self.a * t_inv,
            b: t * &self.b,
            c: &self.c * t_inv,
            d: self.d.clone(),
        }
    }

    /// y_o = C_o x + D_o u.
    pub fn output(&self, which: Output, x: &DVector<f64>, u: f64) -> f64 {
        let i = which.index();
        self.c.row(i).transpose().dot(x) + self.d[i] * u
    }
}

/// The outputs that are weighted sums wᵀ q̈ of the accelerations of the
/// physical coordinates (q₁ … q_N, θ), with their weights: the tip
/// acceleration, w = (φ_1(L), …, φ_N(L), L), the bending moment at the
/// gauge by force summation, and the root moment less the torque: by force
/// summation the root moment is w(0)ᵀ q̈ with w(0) the θ row of M less the
/// hub inertia, that is τ − J_h θ̈ (the θ row of M q̈ = τ), so its weights
/// are −J_h e_θ and the torque is added ([`StateSpace::add_torque`]): exact,
/// the torque itself when J_h = 0.
pub(crate) fn acceleration_outputs(model: &AssumedModesModel) -> [(Output, DVector<f64>); 3] {
    let n = model.n_modes();
    let mut hub = DVector::zeros(n + 1);
    hub[n] = -model.params().hub_inertia;
    [
        (Output::TipAcceleration, model.tip_position_vector()),
        (Output::RootMoment, hub),
        (
            Output::GaugeMoment,
            model.moment_weights(model.params().gauge_position),
        ),
    ]
}

/// The system in physical coordinates (q₁ … q_N, θ, q̇₁ … q̇_N, θ̇): the
/// generalized coordinates of the assumed modes and the hub angle, with
/// their rates.
pub fn in_physical_coordinates(system: &StateSpace, model: &AssumedModesModel) -> StateSpace {
    system.transformed(&physical_from_modal(model), &modal_from_physical(model))
}

/// Typical magnitudes of the physical coordinates (q₁ … q_N, θ, q̇₁ … q̇_N,
/// θ̇), for a solver's error weights: q_k is the quasi-static amplitude of
/// assumed mode k while the hub accelerates at 1 rad/s² (row k of
/// M q̈ + K q = 0 with q̈ = θ̈ e_θ: |m_kθ| / k_kk), q̇_k that amplitude at the
/// mode's own frequency √(k_kk / m_kk); the hub angle 1 rad and its rate
/// 1 rad/s.
pub fn physical_scales(model: &AssumedModesModel) -> Vec<f64> {
    let n = model.n_modes();
    let (m, k) = (model.mass(), model.stiffness());
    let mut scales = vec![1.0; 2 * n + 2];
    for i in 0..n {
        let q = m[(i, n)].abs() / k[(i, i)];
        let rate = q * (k[(i, i)] / m[(i, i)]).sqrt();
        // A coupling that vanishes (it does not for the clamped-free shapes)
        // would leave the unit scale.
        if q.is_finite() && q > 0.0 && rate.is_finite() && rate > 0.0 {
            scales[i] = q;
            scales[n + 1 + i] = rate;
        }
    }
    scales
}

/// Matrix T with (q, q̇) = T x: maps the scaled modal state to physical coordinates.
pub fn physical_from_modal(model: &AssumedModesModel) -> DMatrix<f64> {
    let n_modes = model.n_modes();
    let nq = n_modes + 1;
    let v = model.modes();
    let omega = model.frequencies();
    let mut t = DMatrix::zeros(2 * nq, 2 * nq);
    for i in 0..nq {
        t[(i, 0)] = v[(i, 0)];
        t[(nq + i, 1)] = v[(i, 0)];
        for k in 1..=n_modes {
            t[(i, 2 * k)] = v[(i, k)] / omega[k - 1];
            t[(nq + i, 2 * k + 1)] = v[(i, k)];
        }
    }
    t
}

/// Inverse of [`physical_from_modal`]: x = T⁻¹ (q, q̇), using p = Vᵀ M q.
pub fn modal_from_physical(model: &AssumedModesModel) -> DMatrix<f64> {
    let n_modes = model.n_modes();
    let nq = n_modes + 1;
    let vtm = model.modes().transpose() * model.mass();
    let omega = model.frequencies();
    let mut t = DMatrix::zeros(2 * nq, 2 * nq);
    for i in 0..nq {
        t[(0, i)] = vtm[(0, i)];
        t[(1, nq + i)] = vtm[(0, i)];
        for k in 1..=n_modes {
            t[(2 * k, i)] = omega[k - 1] * vtm[(k, i)];
            t[(2 * k + 1, nq + i)] = vtm[(k, i)];
        }
    }
    t
}
