//! Pole placement by full state feedback τ = u − K x (thesis ch. VI).
//!
//! The gains are computed in modal coordinates from the partial-fraction
//! residues of a'(s)/a(s) − 1 = K (sI − A)⁻¹ B: each modal block's gain follows
//! from the residue at its own open-loop pole, as a product of O(1) ratios of
//! pole distances. This is well conditioned for any number of modes, unlike the
//! control-canonical (Ackermann) route, whose coefficients span ~90 decades at
//! N = 20. The canonical gains K_1 … K_{2N+2} of thesis eq. 6.19–6.23 are given
//! too, for comparison; they are not used to control.

use nalgebra::{Complex, DVector};

use crate::plant::assumed_modes::AssumedModesModel;
use crate::plant::state_space::{modal_from_physical, StateSpace};
use crate::plant::transfer::Polynomial;
use crate::ModelError;

/// A modal input weight below this fraction of the largest counts as uncontrollable.
const CONTROLLABILITY_FLOOR: f64 = 1e-10;

/// The feedback law and what it was designed for.
#[derive(Debug, Clone)]
pub struct PolePlacement {
    /// Requested closed-loop poles: the rigid pair, then each flexible pair
    /// (upper half-plane first).
    pub desired_poles: Vec<Complex<f64>>,
    /// Open-loop poles in the same order.
    pub open_loop_poles: Vec<Complex<f64>>,
    /// K in the modal coordinates of [`StateSpace`].
    pub modal_gains: DVector<f64>,
    /// K in physical coordinates x = (q_1 … q_N, θ, q̇_1 … q̇_N, θ̇).
    pub physical_gains: DVector<f64>,
    /// K_1 … K_{2N+2} in the control-canonical coordinates of thesis eq. 6.12:
    /// K_i = a'_i − a_i.
    pub canonical_gains: Vec<f64>,
    /// a(s), the open-loop characteristic polynomial (monic, descending powers).
    pub open_loop_polynomial: Polynomial,
    /// a'(s), the requested closed-loop characteristic polynomial.
    pub closed_loop_polynomial: Polynomial,
}

/// The upper pole −ζω + iω√(1 − ζ²) of s² + 2ζωs + ω².
pub(crate) fn underdamped_pair(omega: f64, zeta: f64) -> Complex<f64> {
    Complex::new(-zeta * omega, omega * (1.0 - zeta * zeta).sqrt())
}

/// The closed-loop poles of the design: the rigid pair at `omega_r` with
/// damping `zeta_c`, then each flexible mode at its own ω_k with damping
/// `flexible_damping` (the spec's choice: `zeta_c`); each pair upper
/// half-plane first.
pub fn design_poles(model: &AssumedModesModel, flexible_damping: f64) -> Vec<Complex<f64>> {
    let p = model.params();
    let mut poles = Vec::with_capacity(2 * model.n_modes() + 2);
    for (w, z) in std::iter::once((p.omega_r, p.zeta_c))
        .chain(model.frequencies().iter().map(|&w| (w, flexible_damping)))
    {
        let s = underdamped_pair(w, z);
        poles.extend([s, s.conj()]);
    }
    poles
}

/// The open-loop poles in the same order: 0 twice (the rigid mode), then
/// each flexible pair with its structural damping `zeta`.
pub fn open_loop_poles(model: &AssumedModesModel) -> Vec<Complex<f64>> {
    let zeta = model.params().zeta;
    let mut poles = vec![Complex::new(0.0, 0.0); 2];
    for &w in model.frequencies() {
        let s = underdamped_pair(w, zeta);
        poles.extend([s, s.conj()]);
    }
    poles
}

/// s² + 2ζωs + ω².
fn quadratic(omega: f64, zeta: f64) -> Polynomial {
    Polynomial::new(vec![1.0, 2.0 * zeta * omega, omega * omega])
}

/// Designs K so that each flexible mode keeps ω_k with damping `zeta_c` and the
/// rigid pair goes to `omega_r` with damping `zeta_c` (the spec's control law).
pub fn place_poles(
    model: &AssumedModesModel,
    open: &StateSpace,
) -> Result<PolePlacement, ModelError> {
    let p = model.params();
    let omega = model.frequencies();
    let n_modes = model.n_modes();
    let (zeta, zeta_c) = (p.zeta, p.zeta_c);

    let mu_r = underdamped_pair(p.omega_r, zeta_c);
    let mu: Vec<Complex<f64>> = omega.iter().map(|&w| underdamped_pair(w, zeta_c)).collect();
    let lam: Vec<Complex<f64>> = omega.iter().map(|&w| underdamped_pair(w, zeta)).collect();

    let b_max = open.b.amax();
    for k in 1..=n_modes {
        if open.b[2 * k + 1].abs() <= CONTROLLABILITY_FLOOR * b_max {
            return Err(ModelError::Uncontrollable { mode: k });
        }
    }

    let mut gains = DVector::zeros(open.order());

    // Rigid block (p₀, ṗ₀), input b₀: K(sI−A)⁻¹B has r₂/s² + r₁/s there, with
    // r₂ = a'(0)/(a(s)/s²)(0) = ω_r² Π |μ_k|²/ω_k² and
    // r₁ = r₂ (Σ_i 1/λ_i − Σ_j 1/μ_j) (log-derivative of a'/(a/s²) at 0).
    let ratio: f64 = mu
        .iter()
        .zip(omega)
        .map(|(m, &w)| m.norm_sqr() / (w * w))
        .product();
    let r2 = p.omega_r * p.omega_r * ratio;
    let inv_sum = |z: &Complex<f64>| 2.0 * z.re / z.norm_sqr(); // 1/z + 1/z̄
    let r1 = r2
        * (lam.iter().map(inv_sum).sum::<f64>()
            - inv_sum(&mu_r)
            - mu.iter().map(inv_sum).sum::<f64>());
    let b0 = open.b[1];
    gains[0] = r2 / b0;
    gains[1] = r1 / b0;

    // Flexible block k: residue ρ_k of a'/a at λ_k, as a product of ratios.
    for k in 0..n_modes {
        let l = lam[k];
        let mut rho = (l - mu[k]) * (l - mu[k].conj()) / (l - l.conj());
        rho *= (l - mu_r) * (l - mu_r.conj()) / (l * l);
        for i in (0..n_modes).filter(|&i| i != k) {
            rho *= (l - mu[i]) * (l - mu[i].conj()) / ((l - lam[i]) * (l - lam[i].conj()));
        }
        // Block [[0, ω], [−ω, −2ζω]], input (0, b'): eigenvector (ω, λ) for λ,
        // first row of W⁻¹ = (λ̄, −ω)/(ω(λ̄ − λ)), modal input weight b'/(λ − λ̄).
        let w = omega[k];
        let bk = open.b[2 * k + 3];
        let kappa = rho * (l - l.conj()) / bk;
        let denom = Complex::new(w, 0.0) * (l.conj() - l);
        let g_pos = 2.0 * (kappa * l.conj() / denom).re;
        let g_vel = 2.0 * (kappa * Complex::new(-w, 0.0) / denom).re;
        gains[2 * k + 2] = g_pos;
        gains[2 * k + 3] = g_vel;
    }

    // (q, q̇) = T x, so K x = K T⁻¹ (q, q̇); T⁻¹ is formed directly from Vᵀ M.
    let physical_gains = (gains.transpose() * modal_from_physical(model)).transpose();

    let mut open_poly = Polynomial::new(vec![1.0, 0.0, 0.0]);
    let mut closed_poly = quadratic(p.omega_r, zeta_c);
    let mut desired_poles = vec![mu_r, mu_r.conj()];
    let mut open_loop_poles = vec![Complex::new(0.0, 0.0); 2];
    for k in 0..n_modes {
        open_poly = open_poly.mul(&quadratic(omega[k], zeta));
        closed_poly = closed_poly.mul(&quadratic(omega[k], zeta_c));
        desired_poles.extend([mu[k], mu[k].conj()]);
        open_loop_poles.extend([lam[k], lam[k].conj()]);
    }
    let canonical_gains = closed_poly.coeffs()[1..]
        .iter()
        .zip(&open_poly.coeffs()[1..])
        .map(|(c, o)| c - o)
        .collect();

    Ok(PolePlacement {
        desired_poles,
        open_loop_poles,
        modal_gains: gains,
        physical_gains,
        canonical_gains,
        open_loop_polynomial: open_poly,
        closed_loop_polynomial: closed_poly,
    })
}
