//! The modes of a sampled loop: its spectral radius, and the damping of
//! the closed-loop pole that carries a given flexible mode of the plant.

use nalgebra::{Complex, DMatrix, DVector};

type C64 = Complex<f64>;

/// The largest |z| of the eigenvalues of `g`: below 1 the loop is stable.
pub fn spectral_radius(g: &DMatrix<f64>) -> f64 {
    g.complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

/// A closed-loop mode: natural frequency ω (rad/s) and damping ratio ζ of
/// the continuous pole s = ln(z)/T of a sampled pole z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopMode {
    /// |s| (rad/s).
    pub omega: f64,
    /// −Re s / |s|; 1 for a real pole (no oscillation).
    pub zeta: f64,
}

impl LoopMode {
    fn of(z: C64, t: f64) -> Self {
        let s = z.ln() / t;
        let omega = s.norm();
        let zeta = if z.im == 0.0 { 1.0 } else { -s.re / omega };
        LoopMode { omega, zeta }
    }
}

/// The loop's mode that carries the plant's flexible mode `mode` (from 1;
/// 0: the rigid pair, a complex pair):
/// of the eigenvalues of `g` (a sampled loop whose first `plant` states are
/// the plant's scaled modal coordinates, [`crate::StateSpace`]), the one
/// whose eigenvector lies most in that mode's two coordinates, relative to
/// the plant's part of the eigenvector (the controller's states have other
/// units). Eigenvectors by inverse iteration.
pub fn carrying_mode(g: &DMatrix<f64>, plant: usize, mode: usize, t: f64) -> LoopMode {
    let n = g.nrows();
    let (i, j) = (2 * mode, 2 * mode + 1);
    let eigenvalues = g.complex_eigenvalues();
    // Each pair once; the rigid pair is a pair when there is one (an
    // integral action's slow real pole carries the rigid coordinates too).
    let pairs = eigenvalues.iter().any(|z| z.im > 0.0);
    let mut best = (f64::NEG_INFINITY, C64::new(0.0, 0.0));
    for &z in eigenvalues.iter() {
        if z.im < 0.0 || (mode == 0 && pairs && z.im == 0.0) {
            continue;
        }
        let v = eigenvector(g, z);
        let total: f64 = (0..plant.min(n)).map(|k| v[k].norm_sqr()).sum();
        let share = (v[i].norm_sqr() + v[j].norm_sqr()) / total;
        if share > best.0 {
            best = (share, z);
        }
    }
    LoopMode::of(best.1, t)
}

/// An eigenvector of `g` for its eigenvalue `z`: inverse iteration on
/// g − (z + δ) I, δ a relative 1e-10 (so that the shifted matrix is
/// invertible, and the iteration converges in a step or two).
fn eigenvector(g: &DMatrix<f64>, z: C64) -> DVector<C64> {
    let n = g.nrows();
    let shift = z + C64::new(1e-10 * (1.0 + z.norm()), 0.0);
    let mut m: DMatrix<C64> = g.map(|x| C64::new(x, 0.0));
    for k in 0..n {
        m[(k, k)] -= shift;
    }
    let lu = m.lu();
    let mut v = DVector::from_fn(n, |k, _| C64::new(1.0 + k as f64 * 1e-3, 0.0));
    for _ in 0..3 {
        match lu.solve(&v) {
            Some(w) => {
                let norm = w.norm();
                if !(norm.is_finite() && norm > 0.0) {
                    break;
                }
                v = w.unscale(norm);
            }
            None => break,
        }
    }
    v
}
