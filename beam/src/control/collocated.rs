//! The collocated design of the digital controller: hub-angle and hub-rate
//! feedback (the torque and the sensors at the same point), with its gains
//! derived from the design model, and the estimate of the tip deflection
//! from the measured hub motion.
//!
//! Law. At the sample t_k, with e = θ_ref − θ and ė = θ̇_ref − θ̇ (the
//! reference at t_k), u_{k+1} = r + u_ff + kp e_k + kd w_k, where w is ė
//! itself, or ė through a first-order low-pass of corner ω_f when the
//! design needs one (w_k = a w_{k−1} + (1 − a) ė_k, a = exp(−ω_f T)).
//! Continuous collocated PD is passive: stable on any beam. Sampled with
//! one sample of computation delay it is not: the hub-rate residue of mode
//! k (the θ̇/τ admittance r_k s/(s² + 2ζω_k s + ω_k²), peak r_k/(2ζω_k)) and
//! the delay's phase lag 1.5 ω T decide how much rate gain each mode takes.
//!
//! Gains (no hand tuning):
//! 1. kp = kd² / (4 ζ_c² J), J the design model's rigid inertia: the
//!    rigid-body pair of J s² + kd s + kp has damping ζ_c.
//! 2. kd: the smallest rate gain for which the design loop's first
//!    flexible mode (the closed-loop pole carrying it, [`carrying_mode`])
//!    has damping ζ_c; where no gain reaches it, the gain of its largest
//!    damping (searched on a logarithmic grid from 1e-4 to 10 J ω₁, then by
//!    bisection or golden section).
//! 3. Margins: on every plant of the physical robustness set of the design
//!    model ([`crate::control::robustness::physical_set`]: the `system`
//!    basis from the design's N to 20 and the converged clamped-payload
//!    plant, payloads 0 to 0.5 kg it does not know), with the integral
//!    action the controller adds, the loop broken at the plant's input
//!    must stay stable with its gain ×2 and ×0.5 and with 30° of extra lag
//!    ([`crate::control::margins::meets_margins`]). When the gains of 2. do
//!    not, kd (with kp by 1.) is the largest that does, the rate as sampled
//!    or through a low-pass at the design model's first flexible frequency
//!    ω₁, whichever damps the design loop's first mode more (from kd down
//!    by halves, then by bisection to 0.3 %).
//!
//! What limits it: with a hub of 0.2 kg·m² or more ζ_c is reached within
//! the margins (the default integral takes about 3° of phase there; at
//! twice its gain the phase margin held ζ₁ to 0.39 at J_h = 0.5); at 0.1
//! kg·m² the margins bind at ζ₁ 0.34. Without one (J_h = 0, the
//! thesis's direct drive) every mode of the pinned-free beam has the same
//! hub-rate admittance peak r_k/(2ζω_k) ≈ 0.2/(2ζ) ≈ 10 rad/(N·m·s)
//! (r_k ≈ 2ω_k/(L√(ρ EI))), up to and past the Nyquist frequency: the loop
//! gain there must stay below 1/2 where the delay has turned the feedback
//! positive, which leaves too little rate gain at ω₁ to damp it (ζ₁ ≈ 0.03
//! against the structural 0.01; the `structured` design does better,
//! [`crate::control::structured`]). There the vibration is taken out by
//! the set-point profile and shaper ([`crate::control::setpoint`]).
//!
//! Estimate. The deflection relative to the hub obeys the flexible rows of
//! M q̈ + C q̇ + K q = e_θ τ, M_ff q̈ + C_ff q̇ + K_ff q = −m_fθ θ̈ (the θ
//! column of C and K is zero): the beam clamped to a hub whose motion is
//! measured. With v = q̇ + g θ̇ (g = M_ff⁻¹ m_fθ) the measured θ̇ drives it
//! without a derivative; between samples θ̇ is taken linear (first-order
//! hold), and the estimate put out at t_{k+1} is predicted from the samples
//! up to t_k with θ̇ extrapolated linearly. It needs no torque, hub inertia
//! or observer, only the beam.

use nalgebra::{DMatrix, DVector};

use crate::control::loop_modes::{carrying_mode, LoopMode};
use crate::control::margins::{meets_margins, GAIN_MARGIN, PHASE_MARGIN};
use crate::control::positioning::with_integral;
use crate::control::robustness::physical_set;
use crate::params::Parameters;
use crate::plant::simulation::Discretization;
use crate::plant::state_space::Output;
use crate::{AssumedModesModel, BeamSystem, ModelError};

/// Halvings of the rate gain tried before the design gives up (a factor
/// of about 1e-6).
const HALVINGS: usize = 20;

/// Bisection steps of the rate gain that meets the margins, between a
/// gain and its double (in the log: to 0.3 %).
const BISECTIONS: usize = 8;

/// Points of the logarithmic grid on which kd is searched.
const GRID: usize = 60;

/// The collocated feedback.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollocatedGains {
    /// kp (N·m/rad).
    pub kp: f64,
    /// kd (N·m·s/rad).
    pub kd: f64,
    /// ω_f (rad/s) of the rate's low-pass, None when the rate is fed back
    /// as sampled.
    pub rate_filter: Option<f64>,
}

impl CollocatedGains {
    /// a = exp(−ω_f T), the low-pass's pole (None without one).
    pub fn filter_pole(&self, t: f64) -> Option<f64> {
        self.rate_filter.map(|w| (-w * t).exp())
    }
}

/// A plant sampled with a held input, with its hub-angle, hub-rate and
/// gauge-moment rows.
#[derive(Debug, Clone)]
pub struct SampledPlant {
    /// Φ.
    pub phi: DMatrix<f64>,
    /// Γ.
    pub gamma: DVector<f64>,
    /// The θ row.
    pub theta: DVector<f64>,
    /// The θ̇ row.
    pub theta_dot: DVector<f64>,
    /// The gauge moment's row.
    pub gauge: DVector<f64>,
    /// The gauge moment's feedthrough of the torque.
    pub gauge_feedthrough: f64,
}

impl SampledPlant {
    /// The open loop of `plant` sampled every `t`.
    pub fn new(plant: &BeamSystem, t: f64) -> Result<Self, ModelError> {
        let open = plant.open_loop();
        let d = Discretization::new(open, t)?;
        Ok(SampledPlant {
            phi: d.phi,
            gamma: d.gamma,
            theta: open.c.row(Output::Theta.index()).transpose(),
            theta_dot: open.c.row(Output::ThetaDot.index()).transpose(),
            gauge: open.c.row(Output::GaugeMoment.index()).transpose(),
            gauge_feedthrough: open.d[Output::GaugeMoment.index()],
        })
    }

    /// Number of plant states.
    pub fn order(&self) -> usize {
        self.phi.nrows()
    }
}

/// The sampled loop of `plant` under the collocated law (no reference):
/// w = (x_k, u_k[, w_k]) with x_{k+1} = Φ x_k + Γ u_k and u_{k+1} = −kp θ_k
/// − kd (filtered) θ̇_k.
pub fn loop_matrix(plant: &SampledPlant, gains: &CollocatedGains, t: f64) -> DMatrix<f64> {
    let n = plant.order();
    let extra = if gains.rate_filter.is_some() { 2 } else { 1 };
    let mut g = DMatrix::zeros(n + extra, n + extra);
    g.view_mut((0, 0), (n, n)).copy_from(&plant.phi);
    g.view_mut((0, n), (n, 1)).copy_from(&plant.gamma);
    match gains.filter_pole(t) {
        None => {
            let row = -(&plant.theta * gains.kp + &plant.theta_dot * gains.kd);
            g.view_mut((n, 0), (1, n)).copy_from(&row.transpose());
        }
        Some(a) => {
            // w_{k+1} = a w_k − (1 − a) θ̇_k; u_{k+1} = −kp θ_k + kd w_{k+1}.
            let w_row = -(&plant.theta_dot * (1.0 - a));
            g.view_mut((n + 1, 0), (1, n)).copy_from(&w_row.transpose());
            g[(n + 1, n + 1)] = a;
            let u_row = -(&plant.theta * gains.kp) + &w_row * gains.kd;
            g.view_mut((n, 0), (1, n)).copy_from(&u_row.transpose());
            g[(n, n + 1)] = gains.kd * a;
        }
    }
    g
}

/// The collocated design: the gains and the design loop's first flexible
/// mode under them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollocatedDesign {
    /// The feedback.
    pub gains: CollocatedGains,
    /// The design loop's first flexible mode.
    pub first_mode: LoopMode,
}

/// Derives the gains from the design model `design` (see the module's
/// documentation) for the sample period `t` and the damping `zeta_c`.
pub fn design(
    design: &BeamSystem,
    t: f64,
    zeta_c: f64,
    integral_factor: f64,
) -> Result<CollocatedDesign, ModelError> {
    let model = design.model();
    let j = model.params().rigid_inertia();
    let w1 = model.frequencies()[0];
    let nominal = SampledPlant::new(design, t)?;
    let tied = |kd: f64, rate_filter: Option<f64>| CollocatedGains {
        kp: kd * kd / (4.0 * zeta_c * zeta_c * j),
        kd,
        rate_filter,
    };
    let first = |gains: &CollocatedGains| {
        carrying_mode(&loop_matrix(&nominal, gains, t), nominal.order(), 1, t)
    };
    let zeta1 = |kd: f64| first(&tied(kd, None)).zeta;

    // 2. On a logarithmic grid of kd: the first to reach zeta_c, or the best.
    let (lo, hi) = ((1e-4 * j * w1).ln(), (10.0 * j * w1).ln());
    let grid: Vec<f64> = (0..GRID)
        .map(|i| (lo + (hi - lo) * i as f64 / (GRID - 1) as f64).exp())
        .collect();
    let values: Vec<f64> = grid.iter().map(|&kd| zeta1(kd)).collect();
    let kd = match values.iter().position(|&z| z >= zeta_c) {
        Some(0) => grid[0],
        Some(i) => {
            // zeta1 < zeta_c at grid[i − 1], ≥ at grid[i].
            let (mut a, mut b) = (grid[i - 1].ln(), grid[i].ln());
            for _ in 0..40 {
                let mid = 0.5 * (a + b);
                if zeta1(mid.exp()) >= zeta_c {
                    b = mid;
                } else {
                    a = mid;
                }
            }
            b.exp()
        }
        None => {
            let i = values
                .iter()
                .enumerate()
                .max_by(|x, y| x.1.total_cmp(y.1))
                .map_or(0, |(i, _)| i);
            let (a, b) = (
                grid[i.saturating_sub(1)].ln(),
                grid[(i + 1).min(GRID - 1)].ln(),
            );
            golden_max(|x| zeta1(x.exp()), a, b).exp()
        }
    };

    // 3. The spec's margins on the physical plants, with the integral action
    // the controller adds (its zero at `integral_factor` of the rigid pair).
    // The search runs on a few of them (the converged ones, N = 20, to start
    // with); its gains are then checked on all, and the plants they fail on
    // join the few for the next search. A candidate is checked on the plants
    // that joined last first: those are the likeliest to refuse it.
    let checks = margin_plants(model.params(), t)?;
    let ki_t = |gains: &CollocatedGains| {
        let rigid = carrying_mode(&loop_matrix(&nominal, gains, t), nominal.order(), 0, t);
        gains.kp * integral_factor * rigid.omega * t
    };
    let mut active: Vec<usize> = (0..checks.len())
        .filter(|&p| checks[p].n_modes == crate::MAX_MODES)
        .collect();
    // Each branch's largest gain so far: more plants only lower it.
    let mut from = [kd, kd];
    loop {
        let robust = |gains: &CollocatedGains| {
            let k = ki_t(gains);
            active.iter().rev().all(|&p| meets(&checks[p], gains, k, t))
        };
        let gains = largest_meeting(kd, &mut from, w1, &tied, &first, &robust).ok_or_else(|| {
            ModelError::Numerical(format!(
                "no collocated rate gain down to {:e} N.m.s/rad keeps the physical plants stable with the loop gain x{GAIN_MARGIN} and /{GAIN_MARGIN} and {PHASE_MARGIN} degrees of lag at T = {t} s",
                kd * 0.5f64.powi(HALVINGS as i32 - 1)
            ))
        })?;
        let k = ki_t(&gains);
        let failing: Vec<usize> = (0..checks.len())
            .filter(|p| !active.contains(p) && !meets(&checks[*p], &gains, k, t))
            .collect();
        if failing.is_empty() {
            return Ok(CollocatedDesign {
                gains,
                first_mode: first(&gains),
            });
        }
        active.extend(failing);
    }
}

/// The gains of step 3 on the plants `robust` checks: the largest rate
/// gain up to `from` that meets the margins, the rate as sampled
/// (`from[0]`) and through a low-pass at `w1` (`from[1]`; each found from
/// there down by halves, then by bisection, and kept there), the one whose
/// design loop's first mode (`first`) is the better damped, or step 2's
/// `kd` itself, as sampled, when that meets them; None when no gain down
/// to 2⁻²⁰ of them does.
fn largest_meeting(
    kd: f64,
    from: &mut [f64; 2],
    w1: f64,
    tied: &dyn Fn(f64, Option<f64>) -> CollocatedGains,
    first: &dyn Fn(&CollocatedGains) -> LoopMode,
    robust: &dyn Fn(&CollocatedGains) -> bool,
) -> Option<CollocatedGains> {
    if from[0] == kd && robust(&tied(kd, None)) {
        return Some(tied(kd, None));
    }
    let largest = |filter: Option<f64>, top: f64| {
        if robust(&tied(top, filter)) {
            return Some(tied(top, filter));
        }
        let mut a = 0.5 * top;
        for _ in 1..HALVINGS {
            if robust(&tied(a, filter)) {
                let (mut lo, mut hi) = (a.ln(), (2.0 * a).ln());
                for _ in 0..BISECTIONS {
                    let mid = 0.5 * (lo + hi);
                    if robust(&tied(mid.exp(), filter)) {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                return Some(tied(lo.exp(), filter));
            }
            a *= 0.5;
        }
        None
    };
    let found = [largest(None, from[0]), largest(Some(w1), from[1])];
    for (f, top) in found.iter().zip(from.iter_mut()) {
        if let Some(g) = f {
            *top = g.kd;
        }
    }
    found
        .into_iter()
        .flatten()
        .max_by(|a, b| first(a).zeta.total_cmp(&first(b).zeta))
}

/// A plant of the margins' check, sampled, with its hub-angle row.
struct CheckPlant {
    sampled: SampledPlant,
    theta: DVector<f64>,
    n_modes: usize,
}

/// The physical robustness set of the design model
/// ([`crate::control::robustness::physical_set`]), sampled.
fn margin_plants(params: &Parameters, t: f64) -> Result<Vec<CheckPlant>, ModelError> {
    physical_set(params)
        .iter()
        .map(|case| {
            let plant = BeamSystem::new(&case.plant)?;
            Ok(CheckPlant {
                n_modes: case.plant.n_modes,
                theta: plant.open_loop().c.row(Output::Theta.index()).transpose(),
                sampled: SampledPlant::new(&plant, t)?,
            })
        })
        .collect()
}

/// Whether the loop of `gains` (and the integral of k_i T = `ki_t`) on `p`
/// meets the spec's margins ([`meets_margins`]), broken at the plant's input
/// (the loop without the plant's input column, and that column).
fn meets(p: &CheckPlant, gains: &CollocatedGains, ki_t: f64, t: f64) -> bool {
    let n = p.sampled.order();
    let mut g1 = loop_matrix(&p.sampled, gains, t);
    if ki_t != 0.0 {
        g1 = with_integral(&g1, &p.theta, n, ki_t);
    }
    let mut g0 = g1.clone();
    g0.view_mut((0, n), (n, 1)).fill(0.0);
    let d = &g1 - &g0;
    meets_margins(&g0, &d)
}

/// The maximiser of `f` on [a, b] by golden section (f unimodal there).
fn golden_max(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (a, b);
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..60 {
        if fc >= fd {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = f(d);
        }
    }
    0.5 * (a + b)
}

/// The estimate of the deflection from the measured hub rate: the design
/// model's flexible coordinates driven by θ̇ (see the module's
/// documentation), sampled with a first-order hold.
#[derive(Debug, Clone)]
pub struct HubDrivenBeam {
    /// Φ of (q, v).
    phi: DMatrix<f64>,
    /// Γ₁: the response to θ̇ held at its value at the step's start.
    hold: DVector<f64>,
    /// Γ₂: the response to θ̇ rising linearly by one over the step.
    ramp: DVector<f64>,
    /// u(L) = Σ φ_i(L) q_i.
    tip: DVector<f64>,
    /// g = M_ff⁻¹ m_fθ: v = q̇ + g θ̇.
    g: DVector<f64>,
}

impl HubDrivenBeam {
    /// The flexible coordinates of `model` driven by θ̇, sampled every `t`.
    pub fn new(model: &AssumedModesModel, t: f64) -> Result<Self, ModelError> {
        let n = model.n_modes();
        let m = model.mass();
        let m_ff = m.view((0, 0), (n, n)).clone_owned();
        let lu = m_ff.clone().lu();
        let solve = |x: DMatrix<f64>| {
            lu.solve(&x)
                .ok_or_else(|| ModelError::Numerical("the flexible mass block is singular".into()))
        };
        let g = solve(m.view((0, n), (n, 1)).clone_owned())?;
        let minv_k = solve(model.stiffness().view((0, 0), (n, n)).clone_owned())?;
        let minv_c = solve(model.damping().view((0, 0), (n, n)).clone_owned())?;
        // (q, v), input θ̇: q̇ = v − g θ̇, v̇ = −M⁻¹K q − M⁻¹C v + M⁻¹C g θ̇;
        // with the first-order hold, exp of [[A T, B T, 0], [0, 0, 1], [0, 0, 0]].
        let size = 2 * n + 2;
        let mut aug = DMatrix::zeros(size, size);
        for i in 0..n {
            aug[(i, n + i)] = t;
            aug[(i, 2 * n)] = -g[(i, 0)] * t;
            for k in 0..n {
                aug[(n + i, k)] = -minv_k[(i, k)] * t;
                aug[(n + i, n + k)] = -minv_c[(i, k)] * t;
            }
        }
        let cg = &minv_c * &g;
        for i in 0..n {
            aug[(n + i, 2 * n)] = cg[(i, 0)] * t;
        }
        aug[(2 * n, 2 * n + 1)] = 1.0;
        let e = aug.exp();
        let mut tip = DVector::zeros(2 * n);
        for (i, v) in model.tip_shape_values().into_iter().enumerate() {
            tip[i] = v;
        }
        Ok(HubDrivenBeam {
            phi: e.view((0, 0), (2 * n, 2 * n)).clone_owned(),
            hold: e.view((0, 2 * n), (2 * n, 1)).column(0).clone_owned(),
            ramp: e.view((0, 2 * n + 1), (2 * n, 1)).column(0).clone_owned(),
            tip,
            g: g.column(0).clone_owned(),
        })
    }

    /// The state at rest.
    pub fn rest(&self) -> DVector<f64> {
        DVector::zeros(self.phi.nrows())
    }

    /// The beam undeflected and still relative to a hub turning at
    /// `theta_dot` (q = 0, q̇ = 0: v = g θ̇).
    pub fn undeflected(&self, theta_dot: f64) -> DVector<f64> {
        let n = self.g.len();
        let mut x = self.rest();
        x.rows_mut(n, n).copy_from(&(&self.g * theta_dot));
        x
    }

    /// The state one sample on from `x`, θ̇ going linearly from `from` to `to`.
    pub fn advance(&self, x: &DVector<f64>, from: f64, to: f64) -> DVector<f64> {
        &self.phi * x + &self.hold * from + &self.ramp * (to - from)
    }

    /// u(L) in state `x`.
    pub fn tip_deflection(&self, x: &DVector<f64>) -> f64 {
        self.tip.dot(x)
    }
}
