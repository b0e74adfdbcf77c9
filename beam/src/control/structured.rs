//! A fixed-structure digital controller for the direct drive, and the
//! sampled loop of any linear law on the plant's sensors.
//!
//! Why. On the thesis's direct drive (`hub_inertia` 0) every mode of the
//! pinned-free beam has the same hub-rate admittance peak, about
//! 10 rad/(N·m·s) at ζ = 0.01, up to and past the Nyquist frequency, and
//! the sample's delay (1.5 ω T of lag) reaches 60° at 233 rad/s (T = 3 ms).
//! A rate gain that damps mode 1 well (about 1 N·m·s/rad for ζ₁ ≈ 0.1) must
//! fall by more than an order of magnitude between ω₁ (4.6 rad/s) and
//! there, for a gain margin of 2 where the lag passes 90°; a low-pass that
//! does so lags by 70° to 90° on modes 2 to 8, which with 30° of phase
//! margin asked turns the feedback positive there while its gain is still
//! above 1. Hub-rate feedback alone trades ζ₁ against the margins: the
//! collocated search in the system basis reaches ζ₁ 0.066 with 13.8° of
//! phase margin and six payload plants unstable (`examples/direct_drive.rs`).
//!
//! The structure ([`DampingLaw`]) takes the damping of mode 1 from the
//! strain gauge instead, through a positive-position filter (PPF) tuned
//! near ω₁, which falls as 1/ω² above it and leaves the high modes alone;
//! the rigid pair from the hub angle through a lead (its rate action stops
//! below the flexible modes); a little low-passed hub rate. Its eight
//! numbers, tuned by Nelder–Mead over the physical robustness set
//! (`examples/direct_drive.rs`) with BeamController's integral action in
//! the loop, give ζ₁ 0.073 on all of it with a gain margin of 2, 30° of
//! phase margin and the rigid pair at 0.136 rad/s, against the collocated
//! default's 0.027 and 0.024 rad/s. BeamController's `structured` design is this law
//! carried to its design model ([`DampingLaw::scaled`]).
//!
//! The loop ([`loop_matrix`]): the samples y_k = (θ_k, θ̇_k, M_g,k, u_{k−1})
//! — read before the command changes at t_k, so the gauge carries the
//! torque of u_{k−1}, which the controller knows and whose feedthrough
//! D_g u_{k−1} it takes off the gauge — drive the law's state,
//! x^c_{k+1} = A_c x^c_k + B_c y_k, and the command computed at t_k,
//! u_{k+1} = C_c x^c_k + D_c y_k, is put out from t_{k+1}.

use nalgebra::{DMatrix, RowDVector};

use crate::control::collocated::SampledPlant;
use crate::plant::state_space::Output;
use crate::{Basis, BeamSystem, Parameters};

/// The number of samples a law reads: θ, θ̇, the gauge's moment and the
/// command being put out.
pub const SAMPLES: usize = 4;

/// A linear sampled law on (θ, θ̇, M_g, u) with one sample of delay.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearLaw {
    /// A_c.
    pub a: DMatrix<f64>,
    /// B_c, one column per sample.
    pub b: DMatrix<f64>,
    /// C_c.
    pub c: RowDVector<f64>,
    /// D_c.
    pub d: RowDVector<f64>,
}

impl LinearLaw {
    /// The continuous filter ẋ = A x + B y, u = C x + D y sampled every `t`
    /// with its inputs held (exact), the command formed from the updated
    /// state: u_{k+1} = C x_{k+1} + D y_k.
    pub fn sampled(
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        c: &RowDVector<f64>,
        d: &RowDVector<f64>,
        t: f64,
    ) -> Self {
        let n = a.nrows();
        let mut aug = DMatrix::zeros(n + SAMPLES, n + SAMPLES);
        aug.view_mut((0, 0), (n, n)).copy_from(&(a * t));
        aug.view_mut((0, n), (n, SAMPLES)).copy_from(&(b * t));
        let e = aug.exp();
        let ad = e.view((0, 0), (n, n)).clone_owned();
        let bd = e.view((0, n), (n, SAMPLES)).clone_owned();
        LinearLaw {
            c: c * &ad,
            d: c * &bd + d,
            a: ad,
            b: bd,
        }
    }

    /// The number of the law's states.
    pub fn order(&self) -> usize {
        self.a.nrows()
    }
}

/// The sampled loop of `plant` under `law` with a gain `k` between the
/// command and the plant (the torque the plant gets, and the part of it the
/// gauge sees, is k u; the law still takes off its own u): w = (x, u_{k−1},
/// u_k, x^c), the plant's scaled modal states first. The samples at t_k are
/// read before the command changes there, as a master hands them over: the
/// gauge's carries the torque of the command before, k u_{k−1}, and so
/// does the law's fourth sample, u_{k−1}.
pub fn loop_matrix(plant: &SampledPlant, law: &LinearLaw, k: f64) -> DMatrix<f64> {
    let n = plant.order();
    let m = law.order();
    let (prev, cur, own) = (n, n + 1, n + 2);
    // The samples in terms of (x, u_{k−1}, u_k): rows θ, θ̇, M_g, u_{k−1}.
    let mut y = DMatrix::zeros(SAMPLES, n + 2);
    y.view_mut((0, 0), (1, n))
        .copy_from(&plant.theta.transpose());
    y.view_mut((1, 0), (1, n))
        .copy_from(&plant.theta_dot.transpose());
    y.view_mut((2, 0), (1, n))
        .copy_from(&plant.gauge.transpose());
    y[(2, prev)] = k * plant.gauge_feedthrough;
    y[(3, prev)] = 1.0;
    let mut g = DMatrix::zeros(n + 2 + m, n + 2 + m);
    g.view_mut((0, 0), (n, n)).copy_from(&plant.phi);
    g.view_mut((0, cur), (n, 1)).copy_from(&(&plant.gamma * k));
    g[(prev, cur)] = 1.0;
    g.view_mut((cur, 0), (1, n + 2)).copy_from(&(&law.d * &y));
    g.view_mut((cur, own), (1, m)).copy_from(&law.c);
    g.view_mut((own, 0), (m, n + 2)).copy_from(&(&law.b * &y));
    g.view_mut((own, own), (m, m)).copy_from(&law.a);
    g
}

/// The index of u_k, the command put out at t_k, in the states of
/// [`loop_matrix`] on a plant of `order` states.
pub fn command_index(order: usize) -> usize {
    order + 1
}

/// The direct drive's fixed-structure law (see the module's text):
/// u = −k_p (1 + s/z)/(1 + s/p) θ − k_d ω_f/(s + ω_f) θ̇
///     + g ω_g²/(s² + 2 ζ_g ω_g s + ω_g²) (M_g − D_g u).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampingLaw {
    /// k_p (N·m/rad).
    pub kp: f64,
    /// The lead's zero z (rad/s).
    pub lead_zero: f64,
    /// The lead's pole p (rad/s).
    pub lead_pole: f64,
    /// k_d (N·m·s/rad).
    pub kd: f64,
    /// ω_f (rad/s), the rate's low-pass.
    pub rate_corner: f64,
    /// g (1), the PPF's gain from the gauge's moment to the torque.
    pub ppf_gain: f64,
    /// ω_g (rad/s).
    pub ppf_frequency: f64,
    /// ζ_g.
    pub ppf_damping: f64,
}

impl DampingLaw {
    /// The tuning of `examples/direct_drive.rs` for the default beam on the
    /// direct drive (`hub_inertia` 0, no payload known; T = 3 ms; design
    /// model N = 4 in the system basis, whose gauge feedthrough
    /// [`DIRECT_DRIVE_GAUGE_FEEDTHROUGH`] it takes off), with the default
    /// integral action in the loop.
    pub const DIRECT_DRIVE: DampingLaw = DampingLaw {
        kp: 0.29089324927114907,
        lead_zero: 0.09439047587649169,
        lead_pole: 1.0170286331585467,
        kd: 0.09445578217878063,
        rate_corner: 15.619223947108809,
        ppf_gain: 0.47034400334609483,
        ppf_frequency: 5.30394073869991,
        ppf_damping: 0.2800539277228171,
    };

    /// The law carried by similarity from the design model it was tuned on,
    /// of first flexible frequency and rigid inertia `from` = (ω₀, J₀), to
    /// one of `to` = (ω₁, J): its frequencies times ω₁/ω₀, kd times
    /// J ω₁/(J₀ ω₀), kp times J ω₁²/(J₀ ω₀²), the PPF's gain (a ratio of
    /// moments) and damping unchanged. The loop is the same for a beam
    /// similar to the tuning's (the same shares of hub and payload in the
    /// inertia, the gauge at the same fraction of L) sampled at the same
    /// ω₁ T; for others it is a starting point, and the design's margins
    /// say how it holds.
    pub fn scaled(&self, from: (f64, f64), to: (f64, f64)) -> Self {
        let w = to.0 / from.0;
        let j = to.1 / from.1;
        DampingLaw {
            kp: self.kp * j * w * w,
            lead_zero: self.lead_zero * w,
            lead_pole: self.lead_pole * w,
            kd: self.kd * j * w,
            rate_corner: self.rate_corner * w,
            ppf_gain: self.ppf_gain,
            ppf_frequency: self.ppf_frequency * w,
            ppf_damping: self.ppf_damping,
        }
    }

    /// Its sampled form for a plant whose gauge sees `d_gauge` of the
    /// torque, sampled every `t`.
    pub fn linear(&self, d_gauge: f64, t: f64) -> LinearLaw {
        let mut a = DMatrix::zeros(4, 4);
        let mut b = DMatrix::zeros(4, SAMPLES);
        let mut c = RowDVector::zeros(4);
        let mut d = RowDVector::zeros(SAMPLES);
        // The lead, (1 + s/z)/(1 + s/p) = p/z + (1 − p/z) p/(s + p).
        let (z, p) = (self.lead_zero, self.lead_pole);
        a[(0, 0)] = -p;
        b[(0, 0)] = p;
        c[0] = -self.kp * (1.0 - p / z);
        d[0] = -self.kp * p / z;
        // The rate's low-pass.
        a[(1, 1)] = -self.rate_corner;
        b[(1, 1)] = self.rate_corner;
        c[1] = -self.kd;
        // The PPF on the gauge without its feedthrough.
        let (w, zeta) = (self.ppf_frequency, self.ppf_damping);
        a[(2, 3)] = 1.0;
        a[(3, 2)] = -w * w;
        a[(3, 3)] = -2.0 * zeta * w;
        b[(3, 2)] = w * w;
        b[(3, 3)] = -d_gauge * w * w;
        c[2] = self.ppf_gain;
        LinearLaw::sampled(&a, &b, &c, &d, t)
    }

    /// The law as a vector of its numbers, in field order.
    pub fn to_vec(&self) -> Vec<f64> {
        vec![
            self.kp,
            self.lead_zero,
            self.lead_pole,
            self.kd,
            self.rate_corner,
            self.ppf_gain,
            self.ppf_frequency,
            self.ppf_damping,
        ]
    }

    /// The law of a vector of its numbers, in field order.
    pub fn from_slice(x: &[f64; 8]) -> Self {
        DampingLaw {
            kp: x[0],
            lead_zero: x[1],
            lead_pole: x[2],
            kd: x[3],
            rate_corner: x[4],
            ppf_gain: x[5],
            ppf_frequency: x[6],
            ppf_damping: x[7],
        }
    }
}

/// The design model [`DampingLaw::DIRECT_DRIVE`] was tuned on: the default
/// beam on the direct drive (`hub_inertia` 0, no payload), N = 4 in the
/// system basis.
pub fn direct_drive_design() -> Parameters {
    Parameters {
        hub_inertia: 0.0,
        tip_mass: 0.0,
        n_modes: 4,
        basis: Basis::System,
        ..Parameters::DEFAULT
    }
}

/// D_g of the design model of [`DampingLaw::DIRECT_DRIVE`].
pub const DIRECT_DRIVE_GAUGE_FEEDTHROUGH: f64 = 0.1589299563164102;

/// The gauge's feedthrough D_g of `plant`.
pub fn gauge_feedthrough(plant: &BeamSystem) -> f64 {
    plant.open_loop().d[Output::GaugeMoment.index()]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::collocated::{self, CollocatedGains};

    /// The law's command for constant samples at its steady state (the DC
    /// gain per sample).
    fn dc_gain(law: &LinearLaw) -> RowDVector<f64> {
        let m = law.order();
        let lhs = DMatrix::identity(m, m) - &law.a;
        let x = lhs.lu().solve(&law.b).expect("no pole at z = 1");
        &law.c * x + &law.d
    }

    fn law() -> DampingLaw {
        DampingLaw {
            kp: 0.3,
            lead_zero: 0.1,
            lead_pole: 1.0,
            kd: 0.1,
            rate_corner: 10.0,
            ppf_gain: 0.5,
            ppf_frequency: 5.0,
            ppf_damping: 0.25,
        }
    }

    #[test]
    fn the_sampled_law_has_the_continuous_static_gains() {
        // At DC the lead is 1, the low-pass 1 and the PPF 1: u = −kp θ −
        // kd θ̇ + g (M_g − D_g u). Exact sampling keeps the DC gain (to
        // rounding of the matrix exponential).
        let l = law();
        let d_g = 0.2;
        let dc = dc_gain(&l.linear(d_g, 0.003));
        let expected = [-l.kp, -l.kd, l.ppf_gain, -l.ppf_gain * d_g];
        for (i, e) in expected.iter().enumerate() {
            assert!((dc[i] - e).abs() < 1e-12, "{i}: {} vs {e}", dc[i]);
        }
    }

    #[test]
    fn the_lead_acts_at_once_as_its_high_frequency_gain() {
        // Just after a step of θ the lead's output is kp p/z... sampled:
        // D_c plus C_c B_c of the first sample; with T ≪ 1/p it is close to
        // the continuous kp·p/z·(first-sample rise), bounded by kp·p/z.
        let l = law();
        let lin = l.linear(0.0, 0.003);
        let first = -lin.d[0];
        let p_over_z = l.lead_pole / l.lead_zero;
        assert!(first > l.kp && first < l.kp * p_over_z, "{first}");
    }

    #[test]
    fn without_lead_and_ppf_the_loop_is_the_collocated_loop() {
        // The lead with its zero at its pole is 1 and a PPF of gain 0 feeds
        // nothing back: the law is the collocated one with its rate filter,
        // whose loop (collocated::loop_matrix, written independently) has
        // the same eigenvalues.
        let plant = BeamSystem::new(&Parameters {
            n_modes: 5,
            basis: Basis::System,
            ..Parameters::DEFAULT
        })
        .unwrap();
        let t = 0.003;
        let gains = CollocatedGains {
            kp: 0.4,
            kd: 0.7,
            rate_filter: Some(9.0),
        };
        let structured = DampingLaw {
            kp: gains.kp,
            lead_zero: 1.0,
            lead_pole: 1.0,
            kd: gains.kd,
            rate_corner: 9.0,
            ppf_gain: 0.0,
            ppf_frequency: 5.0,
            ppf_damping: 0.3,
        };
        let sampled = SampledPlant::new(&plant, t).unwrap();
        let ours = loop_matrix(
            &sampled,
            &structured.linear(gauge_feedthrough(&plant), t),
            1.0,
        )
        .complex_eigenvalues();
        let theirs = collocated::loop_matrix(&sampled, &gains, t).complex_eigenvalues();
        // Four more: the lead's and the PPF's poles, which nothing feeds
        // back, and u_{k−1}, which only the PPF reads (at 0).
        assert_eq!(ours.len(), theirs.len() + 4);
        for z in theirs.iter() {
            // Both from the same exact Φ, Γ: the eigenvalues agree to the
            // eigensolver's rounding.
            let nearest = ours
                .iter()
                .map(|w| (w - z).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-10, "{z}: {nearest:e}");
        }
    }

    #[test]
    fn the_input_gain_scales_the_torque_and_the_gauges_feedthrough_only() {
        // G(k) is affine in k (the margins' premise): G(2) − G(1) = G(1) − G(0).
        let plant = BeamSystem::new(&Parameters {
            n_modes: 3,
            basis: Basis::System,
            ..Parameters::DEFAULT
        })
        .unwrap();
        let lin = law().linear(gauge_feedthrough(&plant), 0.003);
        let sampled = SampledPlant::new(&plant, 0.003).unwrap();
        let g = |k| loop_matrix(&sampled, &lin, k);
        let second = g(2.0) - g(1.0) * 2.0 + g(0.0);
        assert!(second.amax() < 1e-12, "{}", second.amax());
        // The command's own row in the samples (u_k) is not scaled: at k = 0
        // the law still sees it.
        assert!((g(0.0) - g(1.0)).amax() > 0.0);
    }
}
