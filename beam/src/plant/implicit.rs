//! An integrator for the rotating beam's nonlinear equations: the 3-stage
//! Radau IIA collocation method (order 5, L-stable, stiffly accurate), with
//! simplified Newton iterations on the exact Jacobian and the step size
//! controlled by step doubling.
//!
//! Why this method: the beam's assumed-modes equations are stiff (the
//! highest mode of N = 20 is some 250 times the first) and oscillatory, and
//! a Co-Simulation step of a few milliseconds spans several periods of the
//! high modes. An explicit method would be held to their stability limit;
//! an A-stable one that is not L-stable (Gauss, the trapezoidal rule)
//! keeps the unresolved high modes ringing at full amplitude, so its error
//! estimate forces steps that resolve them. Radau IIA damps what it does
//! not resolve (the high modes carry the modal damping anyway) and is
//! exact to order 5 on what it does. Step doubling (one step of h against
//! two of h/2, error = difference / (2⁵ − 1)) gives an error estimate that
//! holds for any method and needs nothing but the method itself; its cost
//! is three steps per accepted step, against which the step size grows.
//!
//! The accuracy is a relative tolerance on each state scaled by its
//! nominal (`scales`), so that a deflection of 1e-6 m and a hub angle of
//! 1 rad are held to the same relative accuracy.

use nalgebra::{DMatrix, DVector};

use crate::ModelError;

/// The equations ẋ = f(x) with their Jacobian (the input held constant
/// over the step).
pub trait System {
    /// The number of states.
    fn dimension(&self) -> usize;
    /// ẋ = f(x).
    fn rates(&self, x: &[f64], dx: &mut [f64]);
    /// ∂f/∂x.
    fn jacobian(&self, x: &[f64]) -> DMatrix<f64>;
}

const SQRT6: f64 = 2.449_489_742_783_178;

/// Radau IIA, 3 stages: the nodes and the Butcher matrix (its last row is
/// the weights: the method is stiffly accurate).
fn butcher() -> [[f64; 3]; 3] {
    [
        [
            (88.0 - 7.0 * SQRT6) / 360.0,
            (296.0 - 169.0 * SQRT6) / 1800.0,
            (-2.0 + 3.0 * SQRT6) / 225.0,
        ],
        [
            (296.0 + 169.0 * SQRT6) / 1800.0,
            (88.0 + 7.0 * SQRT6) / 360.0,
            (-2.0 - 3.0 * SQRT6) / 225.0,
        ],
        [(16.0 - SQRT6) / 36.0, (16.0 + SQRT6) / 36.0, 1.0 / 9.0],
    ]
}

/// The adaptive integrator's settings and its memory between calls (the
/// step size it last found, which an FMU state must carry to continue
/// bit-identically).
#[derive(Debug, Clone, PartialEq)]
pub struct Integrator {
    /// Relative tolerance on each state, scaled by its nominal.
    pub rel_tol: f64,
    /// The nominal size of each state.
    pub scales: Vec<f64>,
    /// The group of each state: a state's error is measured against the
    /// largest size in its group (e.g. all modal deflections: an error of
    /// 10⁻⁸ of the deflection is as small on a mode that is not excited).
    pub groups: Vec<usize>,
    /// The step size to try next (None: start from the interval).
    pub next_step: Option<f64>,
    /// Steps taken, accepted and rejected, over the integrator's life.
    pub accepted: u64,
    /// Rejected steps (error too large or Newton not converging).
    pub rejected: u64,
    /// The most internal steps, accepted and rejected, one
    /// [`Integrator::advance`] may take ([`DEFAULT_MAX_STEPS`]): an interval
    /// that needs more fails with the reason, `x` unchanged, rather than
    /// running for hours.
    pub max_steps: u64,
}

/// The default of [`Integrator::max_steps`]: some 10⁴ periods of a resolved
/// mode; a minute of work at N = 20.
pub const DEFAULT_MAX_STEPS: u64 = 100_000;

impl Integrator {
    /// An integrator to `rel_tol` for states of nominal sizes `scales`.
    pub fn new(rel_tol: f64, scales: Vec<f64>) -> Self {
        Integrator {
            rel_tol,
            groups: (0..scales.len()).collect(),
            scales,
            next_step: None,
            accepted: 0,
            rejected: 0,
            max_steps: DEFAULT_MAX_STEPS,
        }
    }

    /// The same, with the states' error measured by group.
    pub fn with_groups(mut self, groups: Vec<usize>) -> Self {
        assert_eq!(groups.len(), self.scales.len(), "one group per state");
        self.groups = groups;
        self
    }

    /// Per state, 1 / its tolerance at `y`: rel_tol times the largest
    /// nominal-plus-magnitude in its group.
    fn weights(&self, y: &[f64]) -> Vec<f64> {
        let groups = self.groups.iter().copied().max().map_or(0, |g| g + 1);
        let mut size = vec![0.0f64; groups];
        for (i, &g) in self.groups.iter().enumerate() {
            size[g] = size[g].max(self.scales[i] + y[i].abs());
        }
        self.groups
            .iter()
            .map(|&g| 1.0 / (self.rel_tol * size[g]))
            .collect()
    }

    /// Integrates `x` over `h` (> 0). On error `x` is unchanged.
    pub fn advance(
        &mut self,
        system: &impl System,
        x: &mut [f64],
        h: f64,
    ) -> Result<(), ModelError> {
        let mut t = 0.0;
        let mut y = x.to_vec();
        let mut step = self.next_step.unwrap_or(h).min(h);
        let mut rejections_in_a_row = 0;
        let mut taken = 0u64;
        while t < h {
            taken += 1;
            if taken > self.max_steps {
                return Err(ModelError::Numerical(format!(
                    "the interval of {h} s needs more than {} internal steps at rel_tol = {} (reached t = {t} s of it): a shorter communication step goes on",
                    self.max_steps, self.rel_tol
                )));
            }
            let last = t + step >= h * (1.0 - 1e-12);
            let dt = if last { h - t } else { step };
            match self.doubled_step(system, &y, dt) {
                Some((y2, err)) if err <= 1.0 => {
                    y = y2;
                    t = if last { h } else { t + dt };
                    self.accepted += 1;
                    rejections_in_a_row = 0;
                    // err ~ dt⁶: aim at 0.8 of the tolerance, grow at most 4×.
                    let factor = (0.8 * err.max(1e-12).powf(-1.0 / 6.0)).clamp(0.2, 4.0);
                    if !last || factor < 1.0 {
                        step = dt * factor;
                    }
                }
                outcome => {
                    self.rejected += 1;
                    rejections_in_a_row += 1;
                    let factor = match outcome {
                        Some((_, err)) if err.is_finite() => {
                            (0.8 * err.powf(-1.0 / 6.0)).clamp(0.1, 0.5)
                        }
                        _ => 0.25,
                    };
                    step = dt * factor;
                    if rejections_in_a_row > 60 || step < h * 1e-12 {
                        return Err(ModelError::Numerical(format!(
                            "the integrator cannot meet rel_tol = {} (step size fell to {step:e} s)",
                            self.rel_tol
                        )));
                    }
                }
            }
        }
        if let Some(bad) = y.iter().find(|v| !v.is_finite()) {
            return Err(ModelError::Numerical(format!("the state became {bad}")));
        }
        self.next_step = Some(step);
        x.copy_from_slice(&y);
        Ok(())
    }

    /// One step of `h` against two of h/2: the result of the two and the
    /// error's largest ratio to its tolerance (None when Newton did not
    /// converge).
    fn doubled_step(&self, system: &impl System, y: &[f64], h: f64) -> Option<(Vec<f64>, f64)> {
        let weights = self.weights(y);
        let jac = system.jacobian(y);
        let big = radau_step(system, &jac, y, h, &weights)?;
        let half = radau_step(system, &jac, y, 0.5 * h, &weights)?;
        let jac_half = system.jacobian(&half);
        let two = radau_step(system, &jac_half, &half, 0.5 * h, &weights)?;
        let mut worst: f64 = 0.0;
        for i in 0..y.len() {
            let e = (two[i] - big[i]) / 31.0;
            worst = worst.max((e * weights[i]).abs());
        }
        Some((two, worst))
    }
}

/// One Radau IIA step of `h` from `y`, with the Jacobian `jac` (at or near
/// `y`) for the simplified Newton iteration, which stops when its
/// correction, weighted by `weights` (1 / the tolerance of each state), is
/// below 0.03 (3 % of the tolerance) or stops shrinking within it: the new
/// state, or None when it diverges or does not converge in 10 iterations.
pub fn radau_step(
    system: &impl System,
    jac: &DMatrix<f64>,
    y: &[f64],
    h: f64,
    weights: &[f64],
) -> Option<Vec<f64>> {
    let n = y.len();
    let a = butcher();
    // (I − h A ⊗ J) for the stage increments Z_i = Y_i − y.
    let mut m = DMatrix::identity(3 * n, 3 * n);
    for (i, row) in a.iter().enumerate() {
        for (j, &aij) in row.iter().enumerate() {
            let mut block = m.view_mut((i * n, j * n), (n, n));
            block -= jac * (h * aij);
        }
    }
    let lu = m.lu();
    let mut z = DVector::zeros(3 * n);
    let mut f = vec![vec![0.0; n]; 3];
    let mut stage = vec![0.0; n];
    let mut previous = f64::INFINITY;
    for _ in 0..10 {
        for (i, fi) in f.iter_mut().enumerate() {
            for k in 0..n {
                stage[k] = y[k] + z[i * n + k];
            }
            system.rates(&stage, fi);
        }
        // G(Z) = Z − h (A ⊗ I) F(Z).
        let mut g = DVector::zeros(3 * n);
        for i in 0..3 {
            for k in 0..n {
                let af: f64 = (0..3).map(|j| a[i][j] * f[j][k]).sum();
                g[i * n + k] = z[i * n + k] - h * af;
            }
        }
        let dz = lu.solve(&g)?;
        z -= &dz;
        let norm = (0..3 * n)
            .map(|k| (dz[k] * weights[k % n]).abs())
            .fold(0.0, f64::max);
        if !norm.is_finite() {
            return None;
        }
        // Converged: the correction is below 3 % of the tolerance, or it
        // has stopped shrinking (rounding) while within the tolerance.
        if norm <= 0.03 || (norm < 1.0 && norm >= 0.5 * previous) {
            let mut out = vec![0.0; n];
            for k in 0..n {
                out[k] = y[k] + z[2 * n + k];
            }
            return Some(out);
        }
        if norm > 2.0 * previous {
            return None;
        }
        previous = norm;
    }
    None
}
