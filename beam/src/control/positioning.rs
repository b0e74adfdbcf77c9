//! What makes the digital controller put the hub where it was asked when
//! the plant is not its design model: integral action on the hub angle's
//! error with anti-windup at the torque limit; the sensors' reference
//! during a slew, the beam's quasi-static bending ([`Beam`]); and the tip
//! mass and Coulomb friction identified from each slew, which the
//! feedforward of the slews after it uses in place of the design model's.
//!
//! Integral action. I_{k+1} = I_k + k_i T e_k (e = θ_ref − θ at t_k) is
//! added to the command u_{k+1}. It takes out what a proportional loop
//! leaves: a friction torque F holds a hub-angle loop of gain k_p off its
//! target by up to F/k_p (34 mrad for 0.01 N·m on the direct drive's law),
//! the integral winds the torque up until the bearing slips. Anti-windup
//! (conditional integration): a sample whose command is clipped at the
//! torque limit does not integrate an error that would clip it further.
//! k_i = k_p ω_i, the integral's zero ω_i a fraction (`integral_factor`)
//! of the design loop's rigid pair, so that it shifts that pair little;
//! [`with_integral`] puts it into a sampled loop for the margins.
//!
//! Bending. A slew is slow against the beam's first mode, so the beam is
//! bent quasi-statically by its rigid acceleration α = τ/J: the cantilever
//! under the inertial load −ρ α x and −m α L at the tip, w(x) = −(α/EI)
//! (ρ (L³x²/6 − L²x³/12 + x⁵/120) + m L (L x²/2 − x³/6)), whose first moment
//! ∫ρ x w dx + m L w(L) is D = −α c(m), c(m) = (11ρ²L⁷/420 + 11ρ m L⁶/60 +
//! m² L⁵/3)/EI; the hub, the beam's root, leads the inertia-weighted mean
//! angle by −D/J = c(m)/J² per unit torque ([`Beam::lead`]) and the moment
//! at x is the inertial load outboard of it ([`Beam::moment`]).
//!
//! Identification. The whole beam's angular momentum balance about the
//! hub's axis is exact in the linear model: Θ̈ = u − f, with Θ = J θ + D
//! the inertia-weighted angle (J = J₀ + m L² the rigid inertia). Over a
//! slew from rest, integrated twice from its start, J Δθ + ΔD + F ∬s = ∬u,
//! s the direction of motion; with the bending quasi-static under the
//! torque of the sample before, D = −c(m) u/J (the friction's share of the
//! bending neglected). Each sample of a slew is an equation in the tip
//! mass m and the friction F, with s the set-point's direction; least
//! squares over every sample of every slew so far (their Gram matrix
//! kept), with the design model's tip mass and no friction as a prior of
//! the weight of [`PRIOR_SAMPLES`] samples, by a search over m and, for
//! each m, F exactly. Early in a slew the hub's motion is mostly the
//! bending, whose share c(m)/J(m) of it varies little with m: the
//! estimate is taken when the slew ends, and held until the next one
//! ends. The feedforward is Ĵ θ̈_ref + F̂ sign(θ̇_ref).

use nalgebra::{DMatrix, Matrix4, Vector4};

/// The prior's weight: as many samples as one second at the default
/// 3 ms period.
pub const PRIOR_SAMPLES: f64 = 333.0;

/// The prior's scale of the balance's residual (N·m·s²): a slew's first
/// samples carry less, the deflection's dynamics about as much.
pub const PRIOR_RESIDUAL: f64 = 2e-3;

/// The tip masses searched, as multiples of the beam's own mass.
pub const SEARCH_SPAN: f64 = 4.0;

/// Points of the search's grid over m before its refinement.
const GRID: usize = 200;

/// The beam whose tip mass is identified: J₀ (its rigid inertia without the
/// tip mass), L, EI, ρ and the design model's tip mass (the prior).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Beam {
    /// J₀ (kg·m²): hub and beam.
    pub bare_inertia: f64,
    /// L (m).
    pub length: f64,
    /// EI (N·m²).
    pub ei: f64,
    /// ρ (kg/m).
    pub rho: f64,
    /// The prior's tip mass (kg).
    pub tip_mass: f64,
}

impl Beam {
    /// J = J₀ + m L² (kg·m²).
    pub fn inertia(&self, m: f64) -> f64 {
        self.bare_inertia + m * self.length * self.length
    }

    /// D/(−α): the quasi-static deflection's first moment per unit
    /// acceleration (kg·m²·s²... per rad/s²; see the module's text).
    pub fn compliance(&self, m: f64) -> f64 {
        let (l, rho) = (self.length, self.rho);
        (11.0 * rho * rho * l.powi(7) / 420.0
            + 11.0 * rho * m * l.powi(6) / 60.0
            + m * m * l.powi(5) / 3.0)
            / self.ei
    }
}

impl Beam {
    /// The hub's quasi-static lead over the inertia-weighted mean angle per
    /// unit accelerating torque (rad/(N·m)): −D/J with α = τ/J, c(m)/J².
    pub fn lead(&self, m: f64) -> f64 {
        self.compliance(m) / self.inertia(m).powi(2)
    }

    /// The quasi-static bending moment at `x` from the root per unit
    /// accelerating torque (1): the inertial load outboard of x,
    /// (ρ (L³/3 − x L²/2 + x³/6) + m L (L − x)) / J.
    pub fn moment(&self, m: f64, x: f64) -> f64 {
        let l = self.length;
        (self.rho * (l.powi(3) / 3.0 - x * l * l / 2.0 + x.powi(3) / 6.0) + m * l * (l - x))
            / self.inertia(m)
    }
}

/// The identification's running sums, from the first slew on.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Identification {
    /// Whether a slew is under way (its equations are being taken).
    pub active: bool,
    /// θ at the slew's start (rad).
    pub start_angle: f64,
    /// ∫u and ∬u since the slew's start (N·m·s, N·m·s²).
    pub impulse: [f64; 2],
    /// ∫s and ∬s since the slew's start (s, s²).
    pub direction: [f64; 2],
    /// Σ φ φᵀ over every sample of every slew so far, φ = (Δθ, u, ∬s, ∬u).
    pub gram: Matrix4<f64>,
    /// How many samples the sums hold.
    pub samples: f64,
}

/// The identified tip mass, rigid inertia and friction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// m̂ (kg).
    pub tip_mass: f64,
    /// Ĵ (kg·m²).
    pub inertia: f64,
    /// F̂ (N·m).
    pub friction: f64,
    /// Whether the slews so far determine the tip mass (else the estimate
    /// is the prior).
    pub identified: bool,
}

impl Identification {
    /// The least-squares estimate on `beam`, with its prior.
    pub fn estimate(&self, beam: &Beam) -> Estimate {
        let weight = PRIOR_SAMPLES * PRIOR_RESIDUAL * PRIOR_RESIDUAL;
        let g = &self.gram;
        // For a given m the residuals' sum of squares is pᵀ G p with
        // p = (J, −c, F, −1); the prior adds w ((m − m₀)/m_s)², m_s the
        // beam's mass, and w (F/F_s)², F_s = FRICTION_SCALE.
        let scale = beam.rho * beam.length;
        let best_friction = |m: f64| {
            let (j, c) = (beam.inertia(m), -beam.compliance(m) / beam.inertia(m));
            let p = Vector4::new(j, c, 0.0, -1.0);
            // With F = 0 in p: d/dF (pᵀ G p + 2 F (G p)₂ + F² G₂₂
            // + w (F/F_s)²) = 0.
            let gp = g * p;
            let f = -gp[2] / (g[(2, 2)] + weight / (FRICTION_SCALE * FRICTION_SCALE));
            let mut q = p;
            q[2] = f;
            let cost = q.dot(&(g * q))
                + weight * ((m - beam.tip_mass) / scale).powi(2)
                + weight * (f / FRICTION_SCALE).powi(2);
            (cost, f)
        };
        // The cost has two minima in m early in a slew: the first samples
        // fix the deflection's share c(m)/J(m), which takes each value
        // twice, on either side of its minimum at m_min < 0. It is searched
        // from m_min on, where that share grows with m.
        let j0_mass = -beam.bare_inertia / (beam.length * beam.length);
        let share = |m: f64| beam.compliance(m) / beam.inertia(m);
        let m_min = golden(j0_mass * (1.0 - 1e-9), 0.0, share);
        let (lo, hi) = (m_min, SEARCH_SPAN * scale);
        let step = (hi - lo) / (GRID - 1) as f64;
        let i = (0..GRID)
            .map(|i| best_friction(lo + step * i as f64).0)
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or(0, |(i, _)| i);
        let m_grid = lo + step * i as f64;
        let m = golden((m_grid - step).max(lo), (m_grid + step).min(hi), |m| {
            best_friction(m).0
        });
        let (_, friction) = best_friction(m);
        // Early in a slew the hub's motion is mostly the beam's bending,
        // which depends little on m (and lags the torque): the estimate is
        // used once the rigid motion's part of the balance outweighs the
        // bending's, Σ (J Δθ)² > Σ (c u / J)².
        let m0 = beam.tip_mass;
        let (j, c) = (beam.inertia(m0), beam.compliance(m0) / beam.inertia(m0));
        let identified = self.gram[(0, 0)] * j * j > self.gram[(1, 1)] * c * c;
        if !identified {
            return Estimate {
                tip_mass: beam.tip_mass,
                inertia: beam.inertia(beam.tip_mass),
                friction: 0.0,
                identified: false,
            };
        }
        Estimate {
            tip_mass: m,
            inertia: beam.inertia(m),
            friction,
            identified: true,
        }
    }

    /// One sample at t_k, after a sample period `t` under the command `u`
    /// (the one in effect over [t_{k−1}, t_k)) and the direction `s` (−1,
    /// 0 or 1) of the set-point's motion over it; `theta` is θ_k.
    /// `slewing` says whether the set-point moves from t_k on: a slew
    /// starts (its integrals from 0, its angle from θ_k) at the first such
    /// sample and ends at the first that does not. Returns whether a slew
    /// ended here.
    pub fn sample(&mut self, theta: f64, u: f64, s: f64, t: f64, slewing: bool) -> bool {
        if self.active {
            let [v, y] = self.impulse;
            self.impulse = [v + u * t, y + v * t + 0.5 * u * t * t];
            let [d, e] = self.direction;
            self.direction = [d + s * t, e + d * t + 0.5 * s * t * t];
            let phi = Vector4::new(
                theta - self.start_angle,
                u,
                self.direction[1],
                self.impulse[1],
            );
            self.gram += phi * phi.transpose();
            self.samples += 1.0;
        }
        if slewing && !self.active {
            self.active = true;
            self.start_angle = theta;
            self.impulse = [0.0; 2];
            self.direction = [0.0; 2];
            false
        } else if !slewing && self.active {
            self.active = false;
            true
        } else {
            false
        }
    }

    /// The number of entries of [`Identification::to_vec`].
    pub const LEN: usize = 6 + 16 + 1;

    /// The sums as numbers, in field order (the FMU state's; the matrix by
    /// columns).
    pub fn to_vec(&self) -> Vec<f64> {
        let mut v = vec![
            f64::from(u8::from(self.active)),
            self.start_angle,
            self.impulse[0],
            self.impulse[1],
            self.direction[0],
            self.direction[1],
        ];
        v.extend(self.gram.iter());
        v.push(self.samples);
        v
    }

    /// The sums of [`Identification::to_vec`]'s numbers; None when there
    /// are not [`Identification::LEN`] of them, or the flag is neither 0
    /// nor 1.
    pub fn from_slice(x: &[f64]) -> Option<Self> {
        if x.len() != Self::LEN {
            return None;
        }
        let active = if x[0] == 0.0 {
            false
        } else if x[0] == 1.0 {
            true
        } else {
            return None;
        };
        Some(Identification {
            active,
            start_angle: x[1],
            impulse: [x[2], x[3]],
            direction: [x[4], x[5]],
            gram: Matrix4::from_column_slice(&x[6..22]),
            samples: x[22],
        })
    }
}

/// The minimum of `f` on [a, b] by golden section (to 1e-12 of the
/// interval).
fn golden(mut a: f64, mut b: f64, f: impl Fn(f64) -> f64) -> f64 {
    let ratio = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..60 {
        let (c, d) = (b - ratio * (b - a), a + ratio * (b - a));
        if f(c) < f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    0.5 * (a + b)
}

/// The friction's scale in the prior (N·m): a bearing's.
pub const FRICTION_SCALE: f64 = 0.01;

/// The integral I_{k+1} = I_k + k_i T e_k after the sample whose error is
/// `error`, and whether it was taken: not when the command `raw` it would
/// give (with `integral` the new one) is past ±`limit` on the side the
/// error pushes it (conditional integration).
pub fn integrate(integral: f64, ki_t: f64, error: f64, raw_without: f64, limit: f64) -> f64 {
    let next = integral + ki_t * error;
    let raw = raw_without + next;
    if raw.abs() > limit && raw.signum() == (ki_t * error).signum() {
        integral
    } else {
        next
    }
}

/// The sampled loop `g` (states w, the plant's `order` states first, the
/// command u_{k+1} formed in row `command`) with the integral of −θ (no
/// reference) added: one more state I, I_{k+1} = I_k − k_i T θ_k, and
/// u_{k+1} plus I_{k+1}.
pub fn with_integral(
    g: &DMatrix<f64>,
    theta: &nalgebra::DVector<f64>,
    command: usize,
    ki_t: f64,
) -> DMatrix<f64> {
    let n = g.nrows();
    let order = theta.len();
    let mut out = DMatrix::zeros(n + 1, n + 1);
    out.view_mut((0, 0), (n, n)).copy_from(g);
    for j in 0..order {
        out[(n, j)] = -ki_t * theta[j];
        out[(command, j)] -= ki_t * theta[j];
    }
    out[(n, n)] = 1.0;
    out[(command, n)] = 1.0;
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn beam() -> Beam {
        Beam {
            bare_inertia: 11.3,
            length: 5.0,
            ei: 14.8,
            rho: 0.27,
            tip_mass: 0.0,
        }
    }

    /// The balance of the module's text, driven back and forth by a known
    /// torque: a rigid beam (its angle the mean angle less the quasi-static
    /// deflection's share) with a tip mass and friction, s the direction it
    /// moves in; the estimate finds the tip mass and the friction.
    #[test]
    fn the_balance_gives_the_tip_mass_and_friction() {
        let b = beam();
        let (m, f, t) = (0.35, 0.01, 0.003);
        let j = b.inertia(m);
        let mut id = Identification::default();
        let (mut mean, mut rate, mut previous, mut s) = (0.0, 0.0f64, 0.0, 0.0);
        for k in 0..6000 {
            let time = k as f64 * t;
            // The hub angle leads the mean angle by c u / J², the bending
            // under the torque of the sample before.
            let theta = mean + b.compliance(m) * previous / (j * j);
            // The sample at t_k sees the command and direction of
            // [t_{k−1}, t_k).
            id.sample(theta, previous, s, t, true);
            let u = 0.2 * (time * 0.7).sin();
            s = if k == 0 { 1.0 } else { rate.signum() };
            previous = u;
            // Exact over the sample: constant acceleration (the rate
            // reverses only at a sample, to the tolerance of this test).
            let acceleration = (u - f * s) / j;
            mean += rate * t + 0.5 * acceleration * t * t;
            rate += acceleration * t;
        }
        let e = id.estimate(&b);
        // The prior (m 0, F 0) weighs as 333 samples of a 2e-3 N·m·s²
        // residual against 6000 of a balance of up to 7 N·m·s²: it pulls
        // by under 1e-4 of the beam's mass; the reversals between samples,
        // by about the friction's impulse over a sample in 18 s of motion.
        assert!((e.tip_mass - m).abs() < 2e-3, "{e:?}");
        assert!((e.inertia - j).abs() < 2e-3 * 25.0, "{e:?}");
        assert!((e.friction - f).abs() < 1e-2 * f, "{e:?}");
    }

    #[test]
    fn without_a_slew_the_estimate_is_the_prior() {
        let mut id = Identification::default();
        for _ in 0..100 {
            id.sample(0.3, 0.5, 0.0, 0.003, false);
        }
        let e = id.estimate(&Beam {
            tip_mass: 0.2,
            ..beam()
        });
        assert!((e.tip_mass - 0.2).abs() < 1e-9, "{e:?}");
        assert_eq!(e.friction, 0.0);
    }

    #[test]
    fn the_sums_survive_their_numbers() {
        let mut id = Identification::default();
        for k in 0..10 {
            id.sample(k as f64 * 1e-3, 0.2, 1.0, 0.003, k < 8);
        }
        assert_eq!(Identification::from_slice(&id.to_vec()), Some(id));
        let mut bad = id.to_vec();
        bad[0] = 0.5;
        assert_eq!(Identification::from_slice(&bad), None);
        assert_eq!(Identification::from_slice(&bad[1..]), None);
    }

    #[test]
    fn the_integral_stops_where_it_would_clip_further() {
        // Unclipped: it integrates.
        assert_eq!(integrate(0.1, 0.5, 0.2, 0.3, 1.0), 0.2);
        // Clipped on the error's side: held.
        assert_eq!(integrate(0.1, 0.5, 0.2, 0.95, 1.0), 0.1);
        // Clipped on the other side: it integrates back.
        assert_eq!(integrate(0.1, 0.5, 0.2, -1.5, 1.0), 0.2);
    }

    #[test]
    fn the_integral_state_feeds_the_command() {
        // A one-state "plant" x_{k+1} = x_k + u_k, θ = x, under
        // u_{k+1} = −0.5 θ_k: one step of the loop with the integral, by
        // hand.
        let g = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, -0.5, 0.0]);
        let theta = nalgebra::DVector::from_vec(vec![1.0]);
        let h = with_integral(&g, &theta, 1, 0.1);
        let w = nalgebra::DVector::from_vec(vec![2.0, 0.3, 0.7]);
        let next = &h * &w;
        // x' = x + u; I' = I − 0.1 x; u' = −0.5 x + I'.
        assert!((next[0] - 2.3).abs() < 1e-15);
        assert!((next[2] - (0.7 - 0.2)).abs() < 1e-15);
        assert!((next[1] - (-1.0 + 0.5)).abs() < 1e-15);
    }
}
