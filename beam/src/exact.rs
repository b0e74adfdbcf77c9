//! Exact natural frequencies of the continuous beam with hub inertia and tip
//! mass, and a report of how far the assumed-modes model is from them.
//!
//! Y(x) = A cos βx + B sin βx + C cosh βx + D sinh βx, β⁴ = rho ω²/EI, with
//! Y(0) = 0, EI Y''(0) + J ω² Y'(0) = 0, Y''(L) = 0, EI Y'''(L) + m ω² Y(L) = 0.
//! With λ = βL, j = J/(rho L³), μ = m/(rho L) and C = −A, the remaining 3×3
//! determinant in (A, B, D) is a function of λ alone; its positive roots give
//! ω = λ² √(EI/rho) / L².

use std::fmt;

use nalgebra::Matrix3;

use crate::assumed_modes::AssumedModesModel;
use crate::params::Parameters;
use crate::ModelError;

/// Boundary determinant, each row scaled by a positive factor so that it stays
/// O(1) for large λ, large hub inertia and large tip mass (the sign changes,
/// and so the roots, are unchanged).
fn boundary_determinant(lambda: f64, j: f64, mu: f64) -> f64 {
    let (s, c) = lambda.sin_cos();
    let (sh, ch) = (lambda.sinh(), lambda.cosh());
    let jl3 = j * lambda.powi(3);
    let ml = mu * lambda;
    let r1 = 1.0 / (1.0 + jl3);
    let r2 = 1.0 / ch;
    let r3 = 1.0 / (ch * (1.0 + ml));
    let m = Matrix3::new(
        -2.0 * r1,
        jl3 * r1,
        jl3 * r1,
        -(c + ch) * r2,
        -s * r2,
        sh * r2,
        ((s - sh) + ml * (c - ch)) * r3,
        (-c + ml * s) * r3,
        (ch + ml * sh) * r3,
    );
    m.determinant()
}

/// The first `count` exact flexible natural frequencies (rad/s) of the continuous beam.
pub fn exact_frequencies(params: &Parameters, count: usize) -> Result<Vec<f64>, ModelError> {
    params.validate()?;
    let l = params.length;
    let j = params.hub_inertia / (params.rho * l.powi(3));
    let mu = params.tip_mass / (params.rho * l);
    let f = |x: f64| boundary_determinant(x, j, mu);
    let scale = (params.ei / params.rho).sqrt() / (l * l);

    // Scan for sign changes: logarithmically near 0 (heavy payloads push the
    // first root towards 0), then in steps of 0.01, far below the ~π spacing of
    // the roots.
    let mut roots = Vec::with_capacity(count);
    let mut grid = (0..=200).map(|i| 1e-4 * 10f64.powf(i as f64 * 0.02)); // 1e-4 .. 1
    let mut prev_x = grid.next().unwrap_or(1e-4);
    let mut prev_f = f(prev_x);
    let limit = (count as f64 + 2.0) * std::f64::consts::PI * 2.0;
    let linear = (1..).map(|i| 1.0 + i as f64 * 0.01);
    for x in grid.chain(linear) {
        if roots.len() == count || x > limit {
            break;
        }
        let fx = f(x);
        if fx == 0.0 || (fx > 0.0) != (prev_f > 0.0) {
            roots.push(bisect(&f, prev_x, x));
        }
        prev_x = x;
        prev_f = fx;
    }
    if roots.len() < count {
        return Err(ModelError::Numerical(format!(
            "found only {} of {count} exact frequencies",
            roots.len()
        )));
    }
    Ok(roots.into_iter().map(|x| x * x * scale).collect())
}

fn bisect(f: &impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let f_lo = f(lo);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let fm = f(mid);
        if fm == 0.0 {
            return mid;
        }
        if (fm > 0.0) == (f_lo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// One row of a fidelity report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FidelityRow {
    /// Flexible mode number, from 1.
    pub mode: usize,
    /// Assumed-modes frequency (rad/s).
    pub assumed: f64,
    /// Exact frequency of the continuous beam (rad/s).
    pub exact: f64,
    /// (assumed − exact)/exact; ≥ 0 up to round-off (Rayleigh-Ritz bounds from above).
    pub relative_error: f64,
}

/// Each assumed-modes frequency beside the exact one.
#[derive(Debug, Clone)]
pub struct FidelityReport {
    /// One row per flexible mode of the model.
    pub rows: Vec<FidelityRow>,
}

impl FidelityReport {
    /// Compares every frequency of `model` with the continuous beam's.
    pub fn new(model: &AssumedModesModel) -> Result<Self, ModelError> {
        let assumed = model.frequencies();
        let exact = exact_frequencies(model.params(), assumed.len())?;
        let rows = assumed
            .iter()
            .zip(&exact)
            .enumerate()
            .map(|(i, (&a, &e))| FidelityRow {
                mode: i + 1,
                assumed: a,
                exact: e,
                relative_error: (a - e) / e,
            })
            .collect();
        Ok(FidelityReport { rows })
    }
}

impl fmt::Display for FidelityReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "mode  assumed (rad/s)  exact (rad/s)  relative error")?;
        for r in &self.rows {
            writeln!(
                f,
                "{:>4}  {:>15.6}  {:>13.6}  {:>14.3e}",
                r.mode, r.assumed, r.exact, r.relative_error
            )?;
        }
        Ok(())
    }
}
