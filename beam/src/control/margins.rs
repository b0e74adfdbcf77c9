//! The margins of a sampled loop, broken at the plant's input: how much the
//! loop gain may grow or shrink, and how much phase it may lose, before the
//! loop goes unstable; with the damping of the modes it leaves.
//!
//! A gain k between the command and the plant (the torque the plant gets,
//! and the part of it the moment gauge sees, is k u) makes the loop matrix
//! affine in k, G(k) = G₀ + k D ([`ControllerDesign::sampled_loop_with_input_gain`]).
//! The gain margins are the factors above and below 1 at which its
//! spectral radius first reaches 1. A phase lag φ at every frequency is
//! the complex gain k = e^(−iφ) at the same point (Nyquist: the loop
//! transfer rotated by φ); the phase margin is the smallest lag at which
//! G₀ + e^(−iφ) D has an eigenvalue on the unit circle. "Stable with 30° of
//! extra phase lag at the crossover" is ρ(G₀ + e^(−iπ/6) D) < 1. A spectral
//! radius below 1 is stability, not a margin: with its slow rigid pair a
//! loop can sit at 0.99996 and still have wide margins, or at 0.99 and have
//! none.

use nalgebra::{Complex, DMatrix};

use crate::control::digital::ControllerDesign;
use crate::control::loop_modes::{carrying_mode, spectral_radius, LoopMode};
use crate::{BeamSystem, ModelError};

type C64 = Complex<f64>;

/// Where the gain and phase searches stop: a loop still stable at 1000
/// times (or a thousandth of) its gain, or at 180° of lag, has that margin
/// at least.
pub const GAIN_SEARCH_LIMIT: f64 = 1e3;

/// The margins of one loop and the damping it leaves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Margins {
    /// The spectral radius of the nominal loop (k = 1): below 1 it is stable.
    pub radius: f64,
    /// The loop mode carrying the rigid pair.
    pub rigid: LoopMode,
    /// The loop mode carrying the first flexible mode: ζ₁.
    pub first_mode: LoopMode,
    /// The least-damped loop mode carrying flexible modes 2 … N, with its
    /// plant mode (None for one flexible mode).
    pub other_modes: Option<(usize, LoopMode)>,
    /// The factor above 1 at which the loop goes unstable ([`GAIN_SEARCH_LIMIT`]
    /// when it does not below it); 0 when the nominal loop is unstable.
    pub gain_up: f64,
    /// The factor below 1 under which the loop goes unstable (0 when it
    /// does not above 1/[`GAIN_SEARCH_LIMIT`]); 1 when the nominal loop is
    /// unstable.
    pub gain_down: f64,
    /// The phase lag (degrees) at which the loop goes unstable (180 when it
    /// does not below); 0 when the nominal loop is unstable.
    pub phase: f64,
}

impl Margins {
    /// The margins of `controller` on `plant` (open loop).
    pub fn new(controller: &ControllerDesign, plant: &BeamSystem) -> Result<Self, ModelError> {
        let g0 = controller.sampled_loop_with_input_gain(plant, 0.0)?;
        let g1 = controller.sampled_loop_with_input_gain(plant, 1.0)?;
        let t = controller.params().sample_period;
        Ok(Self::of_loop(&g0, &g1, plant, t))
    }

    /// The margins of the loop G(k) = G₀ + k (G₁ − G₀) sampled every `t`,
    /// whose first states are the scaled modal coordinates of `plant`.
    pub fn of_loop(g0: &DMatrix<f64>, g1: &DMatrix<f64>, plant: &BeamSystem, t: f64) -> Self {
        let d = g1 - g0;
        let order = plant.open_loop().a.nrows();
        let n_modes = plant.model().n_modes();
        let other_modes = (2..=n_modes)
            .map(|m| (m, carrying_mode(g1, order, m, t)))
            .min_by(|a, b| a.1.zeta.total_cmp(&b.1.zeta));
        let (gain_up, gain_down, phase) = input_margins(g0, &d);
        Margins {
            radius: spectral_radius(g1),
            rigid: carrying_mode(g1, order, 0, t),
            first_mode: carrying_mode(g1, order, 1, t),
            other_modes,
            gain_up,
            gain_down,
            phase,
        }
    }
}

/// The worst margins of one law over a set of plants.
#[derive(Debug, Clone, PartialEq)]
pub struct WorstMargins {
    /// The plants on which the nominal loop is unstable.
    pub unstable: Vec<String>,
    /// The least ζ₁ over the stable loops, and its plant.
    pub first_mode: (f64, String),
    /// The least ζ of the other flexible modes.
    pub other_modes: f64,
    /// The least gain margin upwards.
    pub gain_up: f64,
    /// The largest gain reduction margin.
    pub gain_down: f64,
    /// The least phase margin (degrees).
    pub phase: f64,
    /// The slowest rigid pair (rad/s).
    pub rigid: f64,
}

impl Default for WorstMargins {
    fn default() -> Self {
        WorstMargins {
            unstable: Vec::new(),
            first_mode: (f64::INFINITY, String::new()),
            other_modes: f64::INFINITY,
            gain_up: f64::INFINITY,
            gain_down: 0.0,
            phase: f64::INFINITY,
            rigid: f64::INFINITY,
        }
    }
}

impl WorstMargins {
    /// Takes in the margins `m` of the loop on the plant `label`.
    pub fn add(&mut self, label: &str, m: &Margins) {
        if m.radius >= 1.0 {
            self.unstable.push(label.to_string());
            return;
        }
        if m.first_mode.zeta < self.first_mode.0 {
            self.first_mode = (m.first_mode.zeta, label.to_string());
        }
        if let Some((_, o)) = m.other_modes {
            self.other_modes = self.other_modes.min(o.zeta);
        }
        self.gain_up = self.gain_up.min(m.gain_up);
        self.gain_down = self.gain_down.max(m.gain_down);
        self.phase = self.phase.min(m.phase);
        self.rigid = self.rigid.min(m.rigid.omega);
    }
}

/// The gain margin of `shared/spec/system.md`: stable with the loop gain
/// times this and divided by it.
pub const GAIN_MARGIN: f64 = 2.0;

/// The phase margin of `shared/spec/system.md` (degrees): stable with this
/// much extra lag.
pub const PHASE_MARGIN: f64 = 30.0;

/// Whether the loop G₀ + k D is stable at k = 1, at k = [`GAIN_MARGIN`]
/// and 1/[`GAIN_MARGIN`], and at k = e^(−i [`PHASE_MARGIN`]): the spec's
/// margins, without searching for the loop's own.
pub fn meets_margins(g0: &DMatrix<f64>, d: &DMatrix<f64>) -> bool {
    let stable = |k: f64| spectral_radius(&(g0 + d * k)) < 1.0;
    stable(1.0) && stable(GAIN_MARGIN) && stable(1.0 / GAIN_MARGIN) && {
        let k = C64::from_polar(1.0, -PHASE_MARGIN.to_radians());
        let m: DMatrix<C64> = g0.map(|x| C64::new(x, 0.0)) + d.map(|x| C64::new(x, 0.0) * k);
        complex_spectral_radius(m) < 1.0
    }
}

/// The gain margins (up, down) and the phase margin (degrees) of the loop
/// G₀ + k D at k = 1 (see the module's text).
pub fn input_margins(g0: &DMatrix<f64>, d: &DMatrix<f64>) -> (f64, f64, f64) {
    let real = |k: f64| spectral_radius(&(g0 + d * k)) - 1.0;
    if real(1.0) >= 0.0 {
        return (0.0, 1.0, 0.0);
    }
    // Geometric steps of 1.25 from 1, then bisection in the log of k.
    let first_unstable = |step: f64, limit: f64| -> Option<(f64, f64)> {
        let mut k = 1.0;
        while (step > 1.0 && k < limit) || (step < 1.0 && k > limit) {
            let next = k * step;
            if real(next) >= 0.0 {
                return Some((k, next));
            }
            k = next;
        }
        None
    };
    let bisect = |(mut stable, mut unstable): (f64, f64)| {
        for _ in 0..50 {
            let mid = (stable * unstable).sqrt();
            if real(mid) >= 0.0 {
                unstable = mid;
            } else {
                stable = mid;
            }
        }
        0.5 * (stable + unstable)
    };
    let gain_up = first_unstable(1.25, GAIN_SEARCH_LIMIT).map_or(GAIN_SEARCH_LIMIT, bisect);
    let gain_down = first_unstable(0.8, 1.0 / GAIN_SEARCH_LIMIT).map_or(0.0, bisect);
    // The phase lag: steps of 2°, then bisection.
    let rotated = |phi: f64| {
        let k = C64::from_polar(1.0, -phi.to_radians());
        let m: DMatrix<C64> = g0.map(|x| C64::new(x, 0.0)) + d.map(|x| C64::new(x, 0.0) * k);
        complex_spectral_radius(m) - 1.0
    };
    let mut phase = 180.0;
    let mut previous = 0.0;
    let mut phi = 2.0;
    while phi <= 180.0 {
        if rotated(phi) >= 0.0 {
            let (mut lo, mut hi) = (previous, phi);
            for _ in 0..40 {
                let mid = 0.5 * (lo + hi);
                if rotated(mid) >= 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            phase = 0.5 * (lo + hi);
            break;
        }
        previous = phi;
        phi += 2.0;
    }
    (gain_up, gain_down, phase)
}

/// The largest |z| of the eigenvalues of a complex matrix (its Schur form).
pub fn complex_spectral_radius(m: DMatrix<C64>) -> f64 {
    let schur = m.schur();
    let (_, t) = schur.unpack();
    (0..t.nrows()).map(|i| t[(i, i)].norm()).fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scalar_loop_has_its_closed_form_margins() {
        // z = a − k c: stable while |a − k c| < 1, so k in ((a − 1)/c,
        // (a + 1)/c); with the lag, |a − c e^(−iφ)| = 1 at
        // cos φ = (a² + c² − 1)/(2 a c).
        let (a, c) = (1.2, 0.5);
        let (up, down, phase) = input_margins(
            &DMatrix::from_element(1, 1, a),
            &DMatrix::from_element(1, 1, -c),
        );
        assert!((up - (a + 1.0) / c).abs() < 1e-9, "{up}");
        assert!((down - (a - 1.0) / c).abs() < 1e-9, "{down}");
        let exact = ((a * a + c * c - 1.0) / (2.0 * a * c)).acos().to_degrees();
        assert!((phase - exact).abs() < 1e-9, "{phase} vs {exact}");
    }

    #[test]
    fn an_unstable_loop_has_no_margin_and_a_robust_one_the_limits() {
        let unstable = input_margins(
            &DMatrix::from_element(1, 1, 2.0),
            &DMatrix::from_element(1, 1, 0.0),
        );
        assert_eq!(unstable, (0.0, 1.0, 0.0));
        // z = 0.5 − 1e-4 k: stable for every gain searched and every lag.
        let robust = input_margins(
            &DMatrix::from_element(1, 1, 0.5),
            &DMatrix::from_element(1, 1, -1e-4),
        );
        assert_eq!(robust, (GAIN_SEARCH_LIMIT, 0.0, 180.0));
    }

    #[test]
    fn the_complex_spectral_radius_is_the_largest_eigenvalue() {
        // A rotation scaled by 0.9: eigenvalues ±0.9i.
        let m = DMatrix::from_row_slice(
            2,
            2,
            &[
                C64::new(0.0, 0.0),
                C64::new(-0.9, 0.0),
                C64::new(0.9, 0.0),
                C64::new(0.0, 0.0),
            ],
        );
        assert!((complex_spectral_radius(m) - 0.9).abs() < 1e-14);
        let upper = DMatrix::from_row_slice(
            2,
            2,
            &[
                C64::new(0.3, 0.4),
                C64::new(7.0, 0.0),
                C64::new(0.0, 0.0),
                C64::new(0.1, 0.0),
            ],
        );
        assert!((complex_spectral_radius(upper) - 0.5).abs() < 1e-14);
    }
}
