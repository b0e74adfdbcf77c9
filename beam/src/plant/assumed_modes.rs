//! The assumed-modes model: mass, stiffness and damping matrices in the
//! generalized coordinates q = (q_1 … q_N, θ), and its modes.

use nalgebra::{DMatrix, DVector};

use crate::params::{Basis, Parameters};
use crate::plant::shapes::{ClampedShape, Shape, SystemShape};
use crate::ModelError;

/// M q̈ + C q̇ + K q = e_{N+1} τ for one configuration, with its eigen-solution.
#[derive(Debug, Clone)]
pub struct AssumedModesModel {
    params: Parameters,
    shapes: Vec<Shape>,
    mass: DMatrix<f64>,
    stiffness: DMatrix<f64>,
    damping: DMatrix<f64>,
    omega: Vec<f64>,
    modes: DMatrix<f64>,
}

impl AssumedModesModel {
    /// Assembles M and K (thesis eq. 3.8 with the tip-mass erratum fixed), solves
    /// K v = ω² M v and builds the modal damping C = M V diag(2 zeta ω) Vᵀ M.
    pub fn new(params: &Parameters) -> Result<Self, ModelError> {
        params.validate()?;
        let n = params.n_modes;
        let l = params.length;
        let mt = params.tip_mass;
        let rho_l = params.rho * l;
        let shapes: Vec<Shape> = match params.basis {
            Basis::ClampedFree => (1..=n)
                .map(|i| Shape::Clamped(ClampedShape::clamped_free(i, l)))
                .collect(),
            Basis::ClampedPayload => (1..=n)
                .map(|i| Shape::Clamped(ClampedShape::clamped_payload(i, l, mt / rho_l)))
                .collect(),
            Basis::System => {
                let j = params.hub_inertia / (rho_l * l * l);
                SystemShape::modes(n, l, j, mt / rho_l)?
                    .into_iter()
                    .map(Shape::System)
                    .collect()
            }
        };
        let tip: Vec<f64> = shapes.iter().map(|s| s.tip_value()).collect();
        let rigid = params.rigid_inertia();
        // ∫ρ φ_i φ_j + m φ_i(L) φ_j(L) for i ≠ j, from each basis's orthogonality.
        let cross = |i: usize, j: usize| match (&shapes[i], &shapes[j]) {
            // φ = Y − η s with the Y's orthogonal with the system's mass,
            // the rigid mode's included ([`SystemShape`]): J s_i s_j.
            (Shape::System(a), Shape::System(b)) => rigid * a.hub_slope * b.hub_slope,
            // The uniform clamped-free shapes: ∫ρ φ_i φ_j = 0.
            _ if params.basis == Basis::ClampedFree => mt * tip[i] * tip[j],
            // The payload shapes: orthogonal with the mass of beam and tip.
            _ => 0.0,
        };

        let mut mass = DMatrix::zeros(n + 1, n + 1);
        let mut stiffness = DMatrix::zeros(n + 1, n + 1);
        for i in 0..n {
            for j in 0..n {
                mass[(i, j)] = if i == j {
                    params.rho * shapes[i].norm_squared() + mt * tip[i] * tip[j]
                } else {
                    cross(i, j)
                };
            }
            let coupling = params.rho * shapes[i].first_moment() + mt * l * tip[i];
            mass[(i, n)] = coupling;
            mass[(n, i)] = coupling;
            stiffness[(i, i)] = params.ei * shapes[i].curvature_norm_squared();
        }
        mass[(n, n)] = rigid;

        let (omega, modes) = solve_modes(&mass, &stiffness)?;

        // C = M V diag(2 ζ ω) Vᵀ M; the rigid mode (column 0) gets no damping.
        let mv = &mass * &modes;
        let mut weights = DVector::zeros(n + 1);
        for k in 0..n {
            weights[k + 1] = 2.0 * params.zeta * omega[k];
        }
        let mut damping = &mv * DMatrix::from_diagonal(&weights) * mv.transpose();
        // C e_θ = 0 exactly: M v_k ⟂ e_θ for every flexible mode (they are
        // M-orthogonal to the rigid mode e_θ/√m_θθ), which the products
        // leave at rounding level. A rigid rotation is not damped.
        damping.row_mut(n).fill(0.0);
        damping.column_mut(n).fill(0.0);

        Ok(AssumedModesModel {
            params: *params,
            shapes,
            mass,
            stiffness,
            damping,
            omega,
            modes,
        })
    }

    /// The parameters this model was built from.
    pub fn params(&self) -> &Parameters {
        &self.params
    }

    /// Number of assumed modes N.
    pub fn n_modes(&self) -> usize {
        self.params.n_modes
    }

    /// The shape functions of the basis.
    pub fn shapes(&self) -> &[Shape] {
        &self.shapes
    }

    /// φ_i(L) for i = 1..N.
    pub fn tip_shape_values(&self) -> Vec<f64> {
        self.shapes.iter().map(|s| s.tip_value()).collect()
    }

    /// φ_i''(η) for i = 1..N: each shape's curvature at η (EI times it is
    /// the mode-displacement bending moment per unit q_i, which converges
    /// slowly with N: the sensors use [`AssumedModesModel::moment_weights`]).
    pub fn curvature_values(&self, eta: f64) -> Vec<f64> {
        self.shapes.iter().map(|s| s.curvature(eta)).collect()
    }

    /// The bending moment at η by force summation (the mode-acceleration
    /// method): the moment about η of the inertial loads of the beam beyond
    /// η and of the payload, M(η) = ∫_η^L ρ (ξ − η) a(ξ) dξ + m (L − η) a(L)
    /// with a(ξ) = ξ θ̈ + Σ φ_i(ξ) q̈_i, is w(η)ᵀ q̈ with these weights (θ
    /// last), in closed form ([`Shape::moment_beyond`]). At the root
    /// w(0) is the θ row of M less the hub inertia, so M(0) = τ − J_h θ̈
    /// exactly, for any N.
    pub fn moment_weights(&self, eta: f64) -> DVector<f64> {
        let p = &self.params;
        let (l, rho, mt) = (p.length, p.rho, p.tip_mass);
        let n = self.n_modes();
        let arm = l - eta;
        let mut w = DVector::zeros(n + 1);
        for (i, s) in self.shapes.iter().enumerate() {
            w[i] = rho * s.moment_beyond(eta) + mt * arm * s.tip_value();
        }
        // ∫_η^L (ξ − η) ξ dξ = L³/3 − η L²/2 + η³/6.
        w[n] = rho * (l.powi(3) / 3.0 - eta * l * l / 2.0 + eta.powi(3) / 6.0) + mt * arm * l;
        w
    }

    /// The bending moment at η of the centrifugal loads per unit θ̇² and
    /// unit q_i, for a beam spinning at θ̇ (force summation as
    /// [`AssumedModesModel::moment_weights`], in the hub's frame): a point
    /// at ξ beyond η, deflected by u(ξ), needs the transverse force
    /// −ρ θ̇² u(ξ) (its centripetal acceleration across the beam) and the
    /// radial −ρ θ̇² ξ, whose moment about the deflected point (η, u(η)) is
    /// the arm u(ξ) − u(η). Their sum is
    /// θ̇² [ρ (η ∫_η^L u dξ − u(η) (L² − η²)/2) + m_t (η u(L) − L u(η))],
    /// these weights times q; 0 at the root (the hub's equation holds
    /// unchanged) and at the tip.
    pub fn centrifugal_moment_weights(&self, eta: f64) -> DVector<f64> {
        let p = &self.params;
        let (l, rho, mt) = (p.length, p.rho, p.tip_mass);
        DVector::from_iterator(
            self.n_modes(),
            self.shapes.iter().map(|s| {
                let at = s.value(eta);
                rho * (eta * s.integral_beyond(eta) - at * 0.5 * (l * l - eta * eta))
                    + mt * (eta * s.tip_value() - l * at)
            }),
        )
    }

    /// Mass matrix M, (N+1)×(N+1), θ last.
    pub fn mass(&self) -> &DMatrix<f64> {
        &self.mass
    }

    /// Stiffness matrix K, (N+1)×(N+1).
    pub fn stiffness(&self) -> &DMatrix<f64> {
        &self.stiffness
    }

    /// Damping matrix C = M V diag(2 zeta ω) Vᵀ M (its θ row and column exactly 0).
    pub fn damping(&self) -> &DMatrix<f64> {
        &self.damping
    }

    /// Natural frequencies ω_1 < … < ω_N (rad/s) of the flexible modes.
    pub fn frequencies(&self) -> &[f64] {
        &self.omega
    }

    /// Mass-normalised modes V (Vᵀ M V = I): column 0 is the rigid mode
    /// e_{N+1}/√m_{N+1,N+1}, column k the k-th flexible mode.
    pub fn modes(&self) -> &DMatrix<f64> {
        &self.modes
    }

    /// The hub residues of the flexible modes, V_θk² (V mass-normalised):
    /// θ/τ = Σ V_θk²/(s² + ω_k²) + the rigid mode's, how strongly the
    /// torque drives each mode and the hub sees it.
    pub fn hub_residues(&self) -> Vec<f64> {
        let n = self.n_modes();
        (1..=n).map(|k| self.modes[(n, k)].powi(2)).collect()
    }

    /// Output vector c with tip position U = cᵀ q: (φ_1(L), …, φ_N(L), L).
    pub fn tip_position_vector(&self) -> DVector<f64> {
        let n = self.n_modes();
        let mut c = DVector::zeros(n + 1);
        for (i, s) in self.shapes.iter().enumerate() {
            c[i] = s.tip_value();
        }
        c[n] = self.params.length;
        c
    }
}

/// Solves K v = ω² M v with the rigid mode (K e_{N+1} = 0) taken out exactly.
///
/// The flexible modes are M-orthogonal to e_{N+1}, so θ = −m_fθᵀ q_f / m_θθ and
/// the flexible problem is K_ff v = ω² S v with the Schur complement
/// S = M_ff − m_fθ m_fθᵀ / m_θθ (symmetric positive definite), solved through
/// its Cholesky factor.
fn solve_modes(
    mass: &DMatrix<f64>,
    stiffness: &DMatrix<f64>,
) -> Result<(Vec<f64>, DMatrix<f64>), ModelError> {
    let n = mass.nrows() - 1;
    let m_tt = mass[(n, n)];
    let m_ft = mass.view((0, n), (n, 1)).clone_owned();
    let schur = mass.view((0, 0), (n, n)) - &m_ft * m_ft.transpose() / m_tt;
    let chol = schur
        .cholesky()
        .ok_or_else(|| ModelError::Numerical("mass matrix is not positive definite".into()))?;
    let l_inv = chol
        .l()
        .solve_lower_triangular(&DMatrix::identity(n, n))
        .ok_or_else(|| ModelError::Numerical("singular Cholesky factor of the mass".into()))?;
    let k_ff = stiffness.view((0, 0), (n, n));
    let reduced = &l_inv * k_ff * l_inv.transpose();
    let reduced = (&reduced + reduced.transpose()) * 0.5;
    let eig = reduced.symmetric_eigen();

    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));

    let mut modes = DMatrix::zeros(n + 1, n + 1);
    modes[(n, 0)] = 1.0 / m_tt.sqrt();
    let mut omega = Vec::with_capacity(n);
    for (k, &idx) in order.iter().enumerate() {
        let w2 = eig.eigenvalues[idx];
        if !(w2.is_finite() && w2 > 0.0) {
            return Err(ModelError::Numerical(format!(
                "flexible mode {} has eigenvalue {w2}",
                k + 1
            )));
        }
        omega.push(w2.sqrt());
        let mut v = l_inv.tr_mul(&eig.eigenvectors.column(idx));
        // Deterministic sign: the largest component positive.
        let imax = v.iamax();
        if v[imax] < 0.0 {
            v = -v;
        }
        let theta = -(m_ft.column(0).dot(&v)) / m_tt;
        modes.view_mut((0, k + 1), (n, 1)).copy_from(&v);
        modes[(n, k + 1)] = theta;
    }
    Ok((omega, modes))
}
