//! Rotation effects: the beam's equations when the hub spins fast.
//!
//! The thesis's model is linear: it has no centrifugal effects. The
//! consistent first-order model keeps them. A point at η on the beam sits,
//! in the hub's frame, at (η − s(η), u(η)), where s(η) = ½ ∫₀^η u'² dξ is
//! the axial foreshortening of an inextensible beam (second order in the
//! deflection). Its velocity in the inertial frame has the components
//! (−ṡ − θ̇ u, u̇ + θ̇ (η − s)), so the kinetic energy, to second order in
//! the deflection (q, q̇), is
//!
//! ```text
//! T = ½ J_r θ̇² + θ̇ mᵀ q̇ + ½ q̇ᵀ M_qq q̇ + ½ θ̇² qᵀ (M_qq − K_G) q
//! K_G,ij = ∫₀ᴸ N(η) φ_i' φ_j' dη,  N(η) = ρ (L² − η²)/2 + m_t L
//! ```
//!
//! (J_r the rigid inertia with the hub, m the θ–q coupling of the linear
//! mass matrix): −θ̇² K_G comes from the foreshortening ∫ρ η s dη + m_t L
//! s(L), the centrifugal tension N θ̇² acting through the slopes; θ̇² M_qq
//! from the transverse displacement's own share of the rotation, ½θ̇²∫ρu².
//! V = ½ qᵀ K q as before. Lagrange's equations (θ is cyclic):
//!
//! ```text
//! M_qq q̈ + m θ̈ + C_qq q̇ + (K − θ̇² D) q = 0
//! (J_r + qᵀ D q) θ̈ + mᵀ q̈ + 2 θ̇ qᵀ D q̇ = τ,     D = M_qq − K_G
//! ```
//!
//! The hub sees an inertia that depends on the deflection and a Coriolis
//! torque; the beam a stiffness K + θ̇² (K_G − M_qq). It is first order:
//! every term of the equations is kept to first order in the deflection
//! (the energy to second); what is dropped is O(q²) in the beam's equation
//! (θ̇ ṡ u-type Coriolis terms, the foreshortening's own inertia) and
//! O(q³) in the hub's. Without K_G (D = M_qq, the "conventional" model)
//! the stiffness K − θ̇² M_qq loses definiteness once θ̇ passes the
//! hub-locked first frequency, and the deflection diverges (Kane, Ryan and
//! Banerjee 1987); with K_G alone (no −θ̇² M_qq) the beam is over-stiffened.
//! The damping is the linear model's modal C (a rigid rotation undamped).
//! The equations conserve E = T + V up to the damping: dE/dt = θ̇ τ −
//! żᵀ C ż.
//!
//! [`RotationModel::Linear`] (D = 0) is the thesis's model, bit for bit the
//! same matrices.
//!
//! The model needs a hub for the torque drive. K_G outweighs M_qq on the
//! beam's shapes (the foreshortening pulls mass inwards), so J(q) falls
//! with the deflection; the hub's own share of the inertia, the Schur
//! complement J_r − mᵀ M_qq⁻¹ m, tends to J_h as N grows (4.6e-4 kg·m² at
//! N = 10 on the thesis's massless hub). When −qᵀ D q reaches it the
//! truncated mass matrix is no longer positive definite: on the thesis's
//! direct drive (J_h = 0) this happens in the 0.1 N·m step for N ≥ 10. The
//! motion drive (θ̈ given) has no such limit; with the system's 0.5 kg·m²
//! hub the torque drive holds at any N.

use nalgebra::{DMatrix, DVector};

use crate::params::interface_enum;
use crate::plant::accelerometer::Accelerometer;
use crate::plant::assumed_modes::AssumedModesModel;
use crate::plant::state_space::{acceleration_outputs, Output, StateSpace};
use crate::ModelError;

/// Which rotation effects the equations keep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RotationModel {
    /// None: the thesis's linear model (D = 0).
    Linear,
    /// Centrifugal softening only (D = M_qq): diverges near the hub-locked
    /// first frequency; kept to show why it is not used.
    Conventional,
    /// The consistent first-order model (D = M_qq − K_G).
    Consistent,
}

interface_enum! {
    /// How the hub is driven.
    pub enum Drive {
        parameter: "drive",
        about: "How the hub is driven: by a torque, or along a prescribed motion",
        allowed: "torque (1), motion (2)",
        /// The torque τ is the input; θ̈ follows.
        Torque = 1, "torque", "The joint torque is the input (tau_in); the hub's motion follows";
        /// The hub's acceleration θ̈ is the input (the hub follows a
        /// prescribed motion); τ is what that motion needs.
        Motion = 2, "motion", "The hub follows the prescribed acceleration theta_ddot_in; tau is the torque that motion needs";
    }
}

/// The rotating beam's equations for one configuration: the state is
/// x = (q₁ … q_N, θ, q̇₁ … q̇_N, θ̇), the physical coordinates z = (q, θ)
/// and their rates.
#[derive(Debug, Clone)]
pub struct RotatingBeam {
    n: usize,
    model: RotationModel,
    m_qq: DMatrix<f64>,
    m_tq: DVector<f64>,
    j_rigid: f64,
    k_qq: DMatrix<f64>,
    c_qq: DMatrix<f64>,
    /// The hub bearing's viscous friction: a torque −c θ̇ on the hub.
    hub_damping: f64,
    /// The geometric stiffness per unit θ̇², K_G.
    k_g: DMatrix<f64>,
    /// D = M_qq − K_G (consistent), M_qq (conventional), 0 (linear).
    d: DMatrix<f64>,
    /// The Cholesky factor of M_qq (the motion drive's solve).
    m_qq_chol: nalgebra::Cholesky<f64, nalgebra::Dyn>,
    /// LU of the linear mass matrix M₀ and M₀⁻¹ e_θ (the torque drive's
    /// solve: M(q) = M₀ + e_θ e_θᵀ qᵀDq, by Sherman–Morrison).
    m0_lu: nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
    m0_inv_e: DVector<f64>,
    /// State feedback of the torque drive: τ = input − gᵀ x (None: open loop).
    gains: Option<DVector<f64>>,
    /// The sensors ([`RotatingBeam::outputs`]).
    sensors: Sensors,
}

/// What the outputs of [`Output`] are made of: the rows of those that are
/// the state's linear functions, the weights of those that weigh the
/// accelerations, the gauge's centrifugal weights.
#[derive(Debug, Clone)]
struct Sensors {
    /// Rows C z of the kinematic outputs (0 for τ and the acceleration
    /// outputs), of [`StateSpace::physical_open_loop`].
    kinematic: DMatrix<f64>,
    /// Per acceleration output, its weights on z̈ = (q̈, θ̈).
    accelerations: [(Output, DVector<f64>); 3],
    /// The gauge's moment per θ̇² and q ([`AssumedModesModel::centrifugal_moment_weights`];
    /// 0 for the linear model).
    gauge_centrifugal: DVector<f64>,
}

/// How many times the deflection's loss at the envelope's limit the hub's
/// share of the inertia must be under the torque drive
/// ([`RotatingBeam::torque_drive_holds`]): at the limit the hub keeps nine
/// tenths of it. The first-order hub equation keeps qᵀDq θ̈ but drops the
/// foreshortening's own momentum, ∫ρ (ṡ u − s u̇), whose rate is of the
/// same order when the vibration's accelerations dominate the hub's; the
/// two matter only against a small hub share. Measured on the thesis step
/// (0.1 N·m, N = 8, undamped) against the exact chain of
/// `tests/python/rotating_reference.py`: J_h = 0.5 kg·m² (30 times the
/// loss) errs by 5.9e-4 of the tip's peak (the linear model 1.6e-4),
/// J_h = 0.1 (6 times) by 3.3e-3 (5.4e-4); on the thesis's massless hub
/// (3.2 times at N = 2, 0.4 at N = 4) the consistent model leaves the
/// linear one by 1.3 % and 6 %, and at N ≥ 10 its mass matrix loses
/// definiteness.
pub const HUB_SHARE_MARGIN: f64 = 10.0;

/// The accelerations and the torque at one state.
#[derive(Debug, Clone, PartialEq)]
pub struct Accelerations {
    /// q̈ (N entries).
    pub q: DVector<f64>,
    /// θ̈.
    pub theta: f64,
    /// τ: what the torque drive applies (the input, less the feedback) or
    /// what the motion needs (motion drive).
    pub tau: f64,
}

impl RotatingBeam {
    /// The equations of `model`'s beam under the rotation effects `which`.
    pub fn new(model: &AssumedModesModel, which: RotationModel) -> Result<Self, ModelError> {
        let p = model.params();
        let n = model.n_modes();
        let (l, rho, mt) = (p.length, p.rho, p.tip_mass);
        let mass = model.mass();
        let m_qq = mass.view((0, 0), (n, n)).clone_owned();
        let m_tq = mass.view((0, n), (n, 1)).column(0).clone_owned();
        // N(η) = ρ (L² − η²)/2 + m_t L: w₀ + w₂ η².
        let (w0, w2) = (0.5 * rho * l * l + mt * l, -0.5 * rho);
        let shapes = model.shapes();
        let k_g = DMatrix::from_fn(n, n, |i, j| {
            let (a, b) = if i <= j { (i, j) } else { (j, i) };
            shapes[a].weighted_slope_product(&shapes[b], w0, w2)
        });
        let d = match which {
            RotationModel::Linear => DMatrix::zeros(n, n),
            RotationModel::Conventional => m_qq.clone(),
            RotationModel::Consistent => &m_qq - &k_g,
        };
        let m_qq_chol = m_qq
            .clone()
            .cholesky()
            .ok_or_else(|| ModelError::Numerical("M_qq is not positive definite".into()))?;
        let m0_lu = mass.clone().lu();
        let mut e = DVector::zeros(n + 1);
        e[n] = 1.0;
        let m0_inv_e = m0_lu
            .solve(&e)
            .ok_or_else(|| ModelError::Numerical("the mass matrix is singular".into()))?;
        let mut kinematic = StateSpace::physical_open_loop(model).c;
        let accelerations = acceleration_outputs(model);
        for o in [Output::Tau]
            .into_iter()
            .chain(accelerations.iter().map(|(o, _)| *o))
        {
            kinematic.row_mut(o.index()).fill(0.0);
        }
        let gauge_centrifugal = match which {
            RotationModel::Linear => DVector::zeros(n),
            _ => model.centrifugal_moment_weights(p.gauge_position),
        };
        Ok(RotatingBeam {
            gains: None,
            sensors: Sensors {
                kinematic,
                accelerations,
                gauge_centrifugal,
            },
            n,
            model: which,
            m_qq,
            m_tq,
            j_rigid: mass[(n, n)],
            k_qq: model.stiffness().view((0, 0), (n, n)).clone_owned(),
            c_qq: model.damping().view((0, 0), (n, n)).clone_owned(),
            hub_damping: p.hub_damping,
            k_g,
            d,
            m_qq_chol,
            m0_lu,
            m0_inv_e,
        })
    }

    /// The same equations under the state feedback τ = input − gᵀ x of the
    /// torque drive (`gains` in the state's coordinates, 2N + 2 entries;
    /// the motion drive ignores it).
    pub fn with_feedback(mut self, gains: &DVector<f64>) -> Self {
        assert_eq!(gains.len(), 2 * self.n + 2, "one gain per state");
        self.gains = Some(gains.clone());
        self
    }

    /// The torque the drive applies at `x`: the input, less the feedback.
    fn torque(&self, x: &[f64], input: f64) -> f64 {
        match &self.gains {
            None => input,
            Some(g) => input - g.iter().zip(x).map(|(g, x)| g * x).sum::<f64>(),
        }
    }

    /// The hub's own share of the inertia at deflection `q`: the Schur
    /// complement of M(q), 1 / (M(q)⁻¹)_θθ (kg·m²). The torque drive's mass
    /// matrix is positive definite while it is positive; it falls with the
    /// deflection when K_G outweighs M_qq (see the module's notes).
    pub fn hub_share(&self, q: &[f64]) -> f64 {
        let qv = DVector::from_column_slice(&q[..self.n]);
        let delta = qv.dot(&(&self.d * &qv));
        let e = self.m0_inv_e[self.n];
        (1.0 + delta * e) / e
    }

    /// What a deflection of the tip by `tip_deflection` along the first
    /// assumed shape takes from the hub's share of the inertia
    /// ([`RotatingBeam::hub_share`]), −qᵀDq (kg·m²; positive when the
    /// share falls): the torque drive's measure of how far the first-order
    /// model's hub holds. The first shape is the beam's quasi-static
    /// deflection under a hub acceleration to within a few per cent.
    pub fn hub_share_loss(&self, tip_deflection: f64, tip_values: &[f64]) -> f64 {
        let mut q = DVector::zeros(self.n);
        q[0] = tip_deflection / tip_values[0];
        -q.dot(&(&self.d * &q))
    }

    /// Whether the torque drive's hub holds up to a tip deflection of
    /// `deflection_limit` (the validity envelope's): the hub's share of the
    /// inertia must be at least [`HUB_SHARE_MARGIN`] times what that
    /// deflection takes from it ([`RotatingBeam::hub_share_loss`]). Else
    /// the error says by how much, and what to do.
    pub fn torque_drive_holds(
        &self,
        deflection_limit: f64,
        tip_values: &[f64],
        hub_inertia: f64,
    ) -> Result<(), ModelError> {
        let share = self.hub_share(&vec![0.0; self.n]);
        let loss = self.hub_share_loss(deflection_limit, tip_values);
        if share >= HUB_SHARE_MARGIN * loss {
            return Ok(());
        }
        Err(ModelError::Unsupported(format!(
            "stiffening with drive = torque needs a hub: the hub's own share of the inertia ({share:.4e} kg.m2 with hub_inertia = {hub_inertia} and n_modes = {}) must be at least {HUB_SHARE_MARGIN} times what a tip deflection of {deflection_limit} m takes from it ({loss:.4e} kg.m2), else the first-order model's hub does not hold; a hub inertia of some {:.3e} kg.m2 more, or drive = motion, does",
            self.n,
            (HUB_SHARE_MARGIN * loss - share).max(0.0) * 1.05
        )))
    }

    /// The outputs of [`Output`] at `x` with the accelerations `acc` there
    /// (from [`RotatingBeam::accelerations`]): the kinematic ones as in the
    /// linear model (C z), τ, the root moment τ − J_h θ̈, the tip's
    /// tangential acceleration, and the gauge's moment by force summation
    /// with the centrifugal loads (θ̇² hᵀ q, not in the linear model).
    pub fn outputs(&self, x: &[f64], acc: &Accelerations) -> [f64; Output::ALL.len()] {
        let n = self.n;
        let mut y = self.kinematic_outputs(x);
        y[Output::Tau.index()] = acc.tau;
        for (o, w) in &self.sensors.accelerations {
            let weighted = w.rows(0, n).dot(&acc.q) + w[n] * acc.theta;
            y[o.index()] = weighted;
        }
        let rate = x[2 * n + 1];
        // What the hub passes on to the beam: the drive's torque less the
        // bearing's friction, less what accelerates the hub itself.
        y[Output::RootMoment.index()] += acc.tau - self.hub_damping * rate;
        let centrifugal: f64 = self
            .sensors
            .gauge_centrifugal
            .iter()
            .zip(&x[..n])
            .map(|(h, q)| h * q)
            .sum();
        y[Output::GaugeMoment.index()] += rate * rate * centrifugal;
        y
    }

    /// The outputs that are functions of the state alone (the tip's
    /// position and deflection, θ, θ̇, the rigid link's tip, the beam's
    /// rate), as in the linear model; 0 for the others.
    pub fn kinematic_outputs(&self, x: &[f64]) -> [f64; Output::ALL.len()] {
        let mut y = [0.0; Output::ALL.len()];
        for (j, &xj) in x.iter().enumerate() {
            for (yi, c) in y.iter_mut().zip(self.sensors.kinematic.column(j).iter()) {
                *yi += c * xj;
            }
        }
        y
    }

    /// The Jacobian of [`RotatingBeam::outputs`]: ∂y/∂x (one row per
    /// output) and ∂y/∂input, from [`RotatingBeam::jacobian`].
    pub fn output_jacobian(
        &self,
        x: &[f64],
        drive: Drive,
        input: f64,
    ) -> (DMatrix<f64>, DVector<f64>) {
        let (_, _, c, d) = self.linearization(x, drive, input);
        (c, d)
    }

    /// ẋ and the outputs linearized at `x`: (∂ẋ/∂x, ∂ẋ/∂input, ∂y/∂x,
    /// ∂y/∂input), [`RotatingBeam::jacobian`] and
    /// [`RotatingBeam::output_jacobian`] from one evaluation.
    pub fn linearization(
        &self,
        x: &[f64],
        drive: Drive,
        input: f64,
    ) -> (DMatrix<f64>, DVector<f64>, DMatrix<f64>, DVector<f64>) {
        let n = self.n;
        let (a, b, dtau, dtau_du) = self.jacobian(x, drive, input);
        let mut c = self.sensors.kinematic.clone();
        let mut d = DVector::zeros(Output::ALL.len());
        let tau = Output::Tau.index();
        c.row_mut(tau).copy_from(&dtau.transpose());
        d[tau] = dtau_du;
        for (o, w) in &self.sensors.accelerations {
            let i = o.index();
            // The rows n + 1 … 2N + 1 of ẋ are z̈.
            let rows = a.rows(n + 1, n + 1);
            c.row_mut(i).copy_from(&(w.transpose() * rows));
            d[i] = w.dot(&b.rows(n + 1, n + 1));
        }
        let root = Output::RootMoment.index();
        let root_row = c.row(root) + dtau.transpose();
        c.row_mut(root).copy_from(&root_row);
        c[(root, 2 * n + 1)] -= self.hub_damping;
        d[root] += dtau_du;
        let gauge = Output::GaugeMoment.index();
        let rate = x[2 * n + 1];
        let h = &self.sensors.gauge_centrifugal;
        for k in 0..n {
            c[(gauge, k)] += rate * rate * h[k];
        }
        c[(gauge, 2 * n + 1)] +=
            2.0 * rate * h.iter().zip(&x[..n]).map(|(h, q)| h * q).sum::<f64>();
        (a, b, c, d)
    }

    /// The tip's tangential acceleration with the accelerations `acc`.
    pub fn tip_acceleration(&self, acc: &Accelerations) -> f64 {
        let n = self.n;
        self.sensors
            .accelerations
            .iter()
            .find(|(o, _)| *o == Output::TipAcceleration)
            .map(|(_, w)| w.rows(0, n).dot(&acc.q) + w[n] * acc.theta)
            .expect("the tip acceleration is an acceleration output")
    }

    /// Number of modes N.
    pub fn n_modes(&self) -> usize {
        self.n
    }

    /// The rotation effects kept.
    pub fn rotation_model(&self) -> RotationModel {
        self.model
    }

    /// The geometric stiffness per unit θ̇², K_G (N × N).
    pub fn geometric_stiffness(&self) -> &DMatrix<f64> {
        &self.k_g
    }

    /// D: the deflection's share of the centrifugal terms.
    pub fn centrifugal(&self) -> &DMatrix<f64> {
        &self.d
    }

    /// The accelerations at state `x` (length 2N + 2) under `input`: τ for
    /// [`Drive::Torque`], θ̈ for [`Drive::Motion`].
    pub fn accelerations(&self, x: &[f64], drive: Drive, input: f64) -> Accelerations {
        let n = self.n;
        let q = DVector::from_column_slice(&x[..n]);
        let qd = DVector::from_column_slice(&x[n + 1..2 * n + 1]);
        let w = x[2 * n + 1];
        let dq = &self.d * &q;
        // The beam's forces other than inertia: −C q̇ − (K − θ̇² D) q.
        let f_q = -(&self.c_qq * &qd) - &self.k_qq * &q + &dq * (w * w);
        match drive {
            Drive::Torque => {
                // [M_qq m; mᵀ J_r + qᵀDq] z̈ = (f_q, τ − c_h θ̇ − 2θ̇ qᵀ D q̇).
                let mut r = DVector::zeros(n + 1);
                r.rows_mut(0, n).copy_from(&f_q);
                let tau = self.torque(x, input);
                r[n] = tau - self.hub_damping * w - 2.0 * w * dq.dot(&qd);
                let y = self.m0_lu.solve(&r).expect("factored at build");
                let delta = q.dot(&dq);
                let zdd = if delta == 0.0 {
                    y
                } else {
                    let factor = delta * y[n] / (1.0 + delta * self.m0_inv_e[n]);
                    &y - &self.m0_inv_e * factor
                };
                Accelerations {
                    q: zdd.rows(0, n).clone_owned(),
                    theta: zdd[n],
                    tau,
                }
            }
            Drive::Motion => {
                let qdd = self.m_qq_chol.solve(&(f_q - &self.m_tq * input));
                let tau = (self.j_rigid + q.dot(&dq)) * input
                    + self.m_tq.dot(&qdd)
                    + 2.0 * w * dq.dot(&qd)
                    + self.hub_damping * w;
                Accelerations {
                    q: qdd,
                    theta: input,
                    tau,
                }
            }
        }
    }

    /// ẋ at `x`: (q̇, θ̇, q̈, θ̈), with the torque.
    pub fn rates(&self, x: &[f64], drive: Drive, input: f64, dx: &mut [f64]) -> f64 {
        let n = self.n;
        let acc = self.accelerations(x, drive, input);
        dx[..n + 1].copy_from_slice(&x[n + 1..]);
        dx[n + 1..2 * n + 1].copy_from_slice(acc.q.as_slice());
        dx[2 * n + 1] = acc.theta;
        acc.tau
    }

    /// The exact Jacobian of ẋ and of τ at `x`: (∂ẋ/∂x, ∂ẋ/∂input,
    /// ∂τ/∂x, ∂τ/∂input). For the torque drive τ is the input.
    pub fn jacobian(
        &self,
        x: &[f64],
        drive: Drive,
        input: f64,
    ) -> (DMatrix<f64>, DVector<f64>, DVector<f64>, f64) {
        let n = self.n;
        let s = 2 * n + 2;
        let q = DVector::from_column_slice(&x[..n]);
        let qd = DVector::from_column_slice(&x[n + 1..2 * n + 1]);
        let w = x[2 * n + 1];
        let dq = &self.d * &q;
        let dqd = &self.d * &qd;
        let acc = self.accelerations(x, drive, input);
        let mut a = DMatrix::zeros(s, s);
        for i in 0..n + 1 {
            a[(i, n + 1 + i)] = 1.0;
        }
        // ∂f_q/∂(q, q̇, θ̇) of f_q = −C q̇ − (K − θ̇² D) q.
        let df_q_dq = -&self.k_qq + &self.d * (w * w);
        let df_q_dqd = -&self.c_qq;
        let df_q_dw = &dq * (2.0 * w);
        let mut b = DVector::zeros(s);
        let mut dtau = DVector::zeros(s);
        let dtau_du;
        match drive {
            Drive::Torque => {
                // M(q) z̈ = r: ∂z̈ = M(q)⁻¹ (∂r − (∂M) z̈), ∂M/∂q_k = 2 (Dq)_k e eᵀ.
                let mut dr = DMatrix::zeros(n + 1, s);
                dr.view_mut((0, 0), (n, n)).copy_from(&df_q_dq);
                dr.view_mut((0, n + 1), (n, n)).copy_from(&df_q_dqd);
                dr.view_mut((0, 2 * n + 1), (n, 1)).copy_from(&df_q_dw);
                for k in 0..n {
                    // r_θ = τ − 2θ̇ qᵀDq̇, less (∂M/∂q_k) z̈.
                    dr[(n, k)] = -2.0 * w * dqd[k] - 2.0 * dq[k] * acc.theta;
                    dr[(n, n + 1 + k)] = -2.0 * w * dq[k];
                }
                dr[(n, 2 * n + 1)] = -2.0 * q.dot(&dqd) - self.hub_damping;
                let mm = self.mass_at(&q);
                let lu = mm.lu();
                // A singular M(q) (the hub's share of inertia used up, see
                // the module's notes) gives non-finite entries, not a panic.
                let dzdd = lu
                    .solve(&dr)
                    .unwrap_or_else(|| DMatrix::from_element(n + 1, s, f64::NAN));
                a.view_mut((n + 1, 0), (n + 1, s)).copy_from(&dzdd);
                let mut e = DVector::zeros(n + 1);
                e[n] = 1.0;
                let bz = lu
                    .solve(&e)
                    .unwrap_or_else(|| DVector::from_element(n + 1, f64::NAN));
                b.rows_mut(n + 1, n + 1).copy_from(&bz);
                dtau_du = 1.0;
                if let Some(g) = &self.gains {
                    // τ = input − gᵀ x: ∂ẋ/∂x gains −b gᵀ, ∂τ/∂x = −g.
                    a -= &b * g.transpose();
                    dtau.copy_from(&(-g));
                }
            }
            Drive::Motion => {
                // M_qq q̈ = f_q − m θ̈; θ̈ = input.
                let inv = |m: &DMatrix<f64>| self.m_qq_chol.solve(m);
                let dqdd_dq = inv(&df_q_dq);
                let dqdd_dqd = inv(&df_q_dqd);
                let dqdd_dw = self.m_qq_chol.solve(&df_q_dw);
                let dqdd_du = -self.m_qq_chol.solve(&self.m_tq);
                a.view_mut((n + 1, 0), (n, n)).copy_from(&dqdd_dq);
                a.view_mut((n + 1, n + 1), (n, n)).copy_from(&dqdd_dqd);
                a.view_mut((n + 1, 2 * n + 1), (n, 1)).copy_from(&dqdd_dw);
                b.rows_mut(n + 1, n).copy_from(&dqdd_du);
                b[2 * n + 1] = 1.0;
                // τ = (J_r + qᵀDq) a + mᵀ q̈ + 2 θ̇ qᵀ D q̇ + c_h θ̇.
                let u = input;
                for k in 0..n {
                    dtau[k] =
                        2.0 * dq[k] * u + self.m_tq.dot(&dqdd_dq.column(k)) + 2.0 * w * dqd[k];
                    dtau[n + 1 + k] = self.m_tq.dot(&dqdd_dqd.column(k)) + 2.0 * w * dq[k];
                }
                dtau[2 * n + 1] = self.m_tq.dot(&dqdd_dw) + 2.0 * q.dot(&dqd) + self.hub_damping;
                dtau_du = self.j_rigid + q.dot(&dq) + self.m_tq.dot(&dqdd_du);
            }
        }
        (a, b, dtau, dtau_du)
    }

    /// M(q) = M₀ + e_θ e_θᵀ qᵀ D q.
    pub fn mass_at(&self, q: &DVector<f64>) -> DMatrix<f64> {
        let n = self.n;
        let mut m = DMatrix::zeros(n + 1, n + 1);
        m.view_mut((0, 0), (n, n)).copy_from(&self.m_qq);
        m.view_mut((0, n), (n, 1)).copy_from(&self.m_tq);
        m.view_mut((n, 0), (1, n)).copy_from(&self.m_tq.transpose());
        m[(n, n)] = self.j_rigid + q.dot(&(&self.d * q));
        m
    }

    /// E = T + V at `x` (the energy the equations conserve without damping
    /// and torque).
    pub fn energy(&self, x: &[f64]) -> f64 {
        let n = self.n;
        let q = DVector::from_column_slice(&x[..n]);
        let zd = DVector::from_column_slice(&x[n + 1..]);
        let kinetic = 0.5 * zd.dot(&(self.mass_at(&q) * &zd));
        kinetic + 0.5 * q.dot(&(&self.k_qq * &q))
    }

    /// The natural frequencies (rad/s, ascending) of small vibrations about
    /// a steady spin at `rate`: the beam's stiffness K + rate² (K_G − M_qq)
    /// (for the model kept: K − rate² D), with the hub locked or free. A
    /// frequency whose square is negative (the conventional model past its
    /// limit) is returned as −√|ω²|: an unstable, growing mode.
    pub fn spinning_frequencies(&self, rate: f64, hub_locked: bool) -> Vec<f64> {
        let n = self.n;
        let k = &self.k_qq - &self.d * (rate * rate);
        let m = if hub_locked {
            self.m_qq.clone()
        } else {
            // The free hub: θ = −mᵀ q / J_r in every flexible mode; the
            // Schur complement of the hub's inertia.
            &self.m_qq - &self.m_tq * self.m_tq.transpose() / self.j_rigid
        };
        let chol = m.cholesky().expect("the mass is positive definite");
        let l_inv = chol
            .l()
            .solve_lower_triangular(&DMatrix::identity(n, n))
            .expect("a Cholesky factor is regular");
        let reduced = &l_inv * k * l_inv.transpose();
        let reduced = (&reduced + reduced.transpose()) * 0.5;
        let mut w2: Vec<f64> = reduced
            .symmetric_eigen()
            .eigenvalues
            .iter()
            .copied()
            .collect();
        w2.sort_by(f64::total_cmp);
        w2.into_iter()
            .map(|x| x.signum() * x.abs().sqrt())
            .collect()
    }
}

/// The hub's acceleration in Kane, Ryan and Banerjee's spin-up (J.
/// Guidance 10(2), 1987) at time `t`: θ̇ = ω_s/T_s (t − T_s/(2π)
/// sin(2πt/T_s)) up to T_s, then ω_s, so θ̈ = ω_s/T_s (1 − cos(2πt/T_s))
/// up to T_s, then 0.
pub fn spin_up_acceleration(omega_s: f64, t_s: f64, t: f64) -> f64 {
    if t < t_s {
        omega_s / t_s * (1.0 - (2.0 * std::f64::consts::PI * t / t_s).cos())
    } else {
        0.0
    }
}

/// The integrator for `model`'s rotating beam at `rel_tol`: the states'
/// nominals ([`crate::plant::state_space::physical_scales`]), the deflections,
/// the hub angle, the deflection rates and the hub rate each a group.
pub fn integrator(model: &AssumedModesModel, rel_tol: f64) -> crate::plant::implicit::Integrator {
    let n = model.n_modes();
    let groups = (0..2 * n + 2)
        .map(|i| match i {
            i if i < n => 0,
            i if i == n => 1,
            i if i < 2 * n + 1 => 2,
            _ => 3,
        })
        .collect();
    crate::plant::implicit::Integrator::new(
        rel_tol,
        crate::plant::state_space::physical_scales(model),
    )
    .with_groups(groups)
}

/// The rotating beam under an input held over a step, as the integrator
/// ([`crate::plant::implicit`]) sees it.
pub struct Driven<'a> {
    /// The equations.
    pub beam: &'a RotatingBeam,
    /// What the input is.
    pub drive: Drive,
    /// τ or θ̈, held.
    pub input: f64,
}

impl crate::plant::implicit::System for Driven<'_> {
    fn dimension(&self) -> usize {
        2 * self.beam.n + 2
    }

    fn rates(&self, x: &[f64], dx: &mut [f64]) {
        self.beam.rates(x, self.drive, self.input, dx);
    }

    fn jacobian(&self, x: &[f64]) -> DMatrix<f64> {
        self.beam.jacobian(x, self.drive, self.input).0
    }
}

/// The rotating beam with the tip accelerometer downstream: the state
/// (q, θ, q̇, θ̇, a_m, ȧ_m), the last two the filter's
/// ([`crate::plant::accelerometer`]), which puts out a_m as
/// [`Output::TipAcceleration`].
pub struct Measured<'a> {
    /// The beam under its input.
    pub driven: Driven<'a>,
    /// The sensor.
    pub accelerometer: Accelerometer,
}

impl Measured<'_> {
    /// The beam's own states: 2N + 2.
    fn plant(&self) -> usize {
        2 * self.driven.beam.n + 2
    }

    /// The outputs at `x` (the reading for the tip acceleration).
    pub fn outputs(&self, x: &[f64]) -> [f64; Output::ALL.len()] {
        let (beam, m) = (self.driven.beam, self.plant());
        let acc = beam.accelerations(&x[..m], self.driven.drive, self.driven.input);
        let mut y = beam.outputs(&x[..m], &acc);
        y[Output::TipAcceleration.index()] = x[m];
        y
    }

    /// (∂ẋ/∂x, ∂ẋ/∂input, ∂y/∂x, ∂y/∂input) at `x`.
    pub fn linearization(
        &self,
        x: &[f64],
    ) -> (DMatrix<f64>, DVector<f64>, DMatrix<f64>, DVector<f64>) {
        let (beam, m) = (self.driven.beam, self.plant());
        let (a, b, c, d) = beam.linearization(&x[..m], self.driven.drive, self.driven.input);
        let (f, g) = self.accelerometer.matrices(1.0);
        let row = Output::TipAcceleration.index();
        let mut aa = DMatrix::zeros(m + 2, m + 2);
        aa.view_mut((0, 0), (m, m)).copy_from(&a);
        for j in 0..m {
            aa[(m + 1, j)] = g[1] * c[(row, j)];
        }
        for (i, fi) in f.iter().enumerate() {
            for (j, &fij) in fi.iter().enumerate() {
                aa[(m + i, m + j)] = fij;
            }
        }
        let mut bb = DVector::zeros(m + 2);
        bb.rows_mut(0, m).copy_from(&b);
        bb[m + 1] = g[1] * d[row];
        let mut cc = DMatrix::zeros(c.nrows(), m + 2);
        cc.view_mut((0, 0), (c.nrows(), m)).copy_from(&c);
        cc.row_mut(row).fill(0.0);
        cc[(row, m)] = 1.0;
        let mut dd = d;
        dd[row] = 0.0;
        (aa, bb, cc, dd)
    }
}

impl crate::plant::implicit::System for Measured<'_> {
    fn dimension(&self) -> usize {
        self.plant() + 2
    }

    fn rates(&self, x: &[f64], dx: &mut [f64]) {
        let (beam, m) = (self.driven.beam, self.plant());
        let n = beam.n;
        let acc = beam.accelerations(&x[..m], self.driven.drive, self.driven.input);
        dx[..n + 1].copy_from_slice(&x[n + 1..m]);
        dx[n + 1..2 * n + 1].copy_from_slice(acc.q.as_slice());
        dx[2 * n + 1] = acc.theta;
        let reading = self
            .accelerometer
            .rates([x[m], x[m + 1]], beam.tip_acceleration(&acc));
        dx[m..m + 2].copy_from_slice(&reading);
    }

    fn jacobian(&self, x: &[f64]) -> DMatrix<f64> {
        self.linearization(x).0
    }
}

/// [`integrator`] for [`Measured`]: the filter's reading and its rate
/// each a group of their own, of nominal 1 m/s² and ω m/s³.
pub fn measured_integrator(
    model: &AssumedModesModel,
    accelerometer: &Accelerometer,
    rel_tol: f64,
) -> crate::plant::implicit::Integrator {
    let plant = integrator(model, rel_tol);
    let mut scales = plant.scales.clone();
    scales.extend([1.0, accelerometer.omega()]);
    let mut groups = plant.groups.clone();
    groups.extend([4, 5]);
    crate::plant::implicit::Integrator::new(rel_tol, scales).with_groups(groups)
}
