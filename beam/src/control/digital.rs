//! The digital controller of `shared/spec/system.md`: the beam sampled every
//! T with one sample of computation delay, one of two feedback laws
//! designed from a design model, a set-point profile with the design
//! model's rigid-body feedforward, and an estimate of the tip deflection.
//!
//! Timing. The samples are t_k = t₀ + k T. At t_k the controller samples
//! its inputs y_k and computes the command u_{k+1}, put out from t_{k+1}
//! on: over [t_k, t_{k+1}) the plant sees u_k, computed one sample before.
//! [`ControllerDesign::advance`] takes every sample inside a span of time
//! with the inputs held, so any communication step works and the commands
//! at the sample points do not depend on it.
//!
//! Laws ([`DesignMethod`]):
//! - collocated ([`crate::control::collocated`]): hub-angle and hub-rate feedback,
//!   its gains derived from the design model to meet the margins on every
//!   physical plant of the robustness set ([`crate::control::robustness`]);
//! - pole placement: the thesis's poles through a full-order observer.
//!   With the sampled plant x_{k+1} = Φ x_k + Γ u_k (exact for a held
//!   input) the law u_{k+1} = r + u_ff + K (x_ref(t_{k+1}) − (Φ x̄_k + Γ u_k))
//!   feeds back the prediction of the state at t_{k+1}, when the command
//!   takes effect: with K the gain that places eig(Φ − Γ K) at exp(s_i T),
//!   the loop matrix [[Φ, Γ], [−KΦ, −KΓ]] = [I; −K] [Φ Γ] has the
//!   eigenvalues of [Φ Γ][I; −K] = Φ − Γ K and one more at 0. x_ref is the
//!   beam at rest, undeflected, at the reference angle and rate.
//!   Observer (full order, current estimate): x̂_k is the prediction of x_k
//!   from the samples up to t_{k−1}; the sample y_k = C x_k + D u_{k−1}
//!   corrects it, x̄_k = x̂_k + L (y_k − C x̂_k − D u_{k−1}), and x̂_{k+1} =
//!   Φ x̄_k + Γ u_k. The error obeys e_{k+1} = (Φ − L C Φ) e_k, whose
//!   eigenvalues are placed at exp(f s_i T) (f = `observer_factor`). The
//!   sensors are θ, θ̇ and the gauge's bending moment (the root moment is
//!   τ − J_h θ̈: with the thesis's J_h = 0 it is the torque, which the
//!   controller knows). The gauge moment sees the torque directly (D ≠ 0);
//!   it is sampled just before the command changes at t_k, as masters that
//!   read every output before setting the inputs (libcosim, Ecos, fmpy's
//!   `simulate_ssp`) hand it over. Full order rather than the thesis's
//!   reduced observer: the sensors are combinations of every modal
//!   coordinate, so a reduced observer needs an ill-conditioned change of
//!   coordinates and passes the sensors' noise straight into the command.
//!   K by partial fractions in the modal blocks of Φ (as the continuous
//!   design in [`crate::control::pole_placement`]: well conditioned for any number of
//!   modes); L by robust placement ([`crate::control::robust_placement`]) on the dual.
//!
//! Reference ([`crate::control::setpoint`]): every change of `theta_ref` sampled
//! at t_k is reached from t_{k+1} along the cycloid of `slew_time`, through
//! the shaper; the feedforward is the design model's rigid inertia times
//! the reference's mean acceleration over the hold of each command.

use nalgebra::{Complex, DMatrix, DVector, RowDVector};

use crate::control::collocated::{self, CollocatedDesign, HubDrivenBeam, SampledPlant};
use crate::control::loop_modes::{carrying_mode, spectral_radius, LoopMode};
use crate::control::pole_placement::{design_poles, open_loop_poles};
use crate::control::positioning::{integrate, with_integral, Beam, Estimate, Identification};
use crate::control::robust_placement::robust_place;
use crate::control::setpoint::{Profile, ReferenceState, Shaper, MAX_SLEW_TIME};
use crate::control::structured::{
    self, direct_drive_design, gauge_feedthrough, DampingLaw, LinearLaw,
};
use crate::params::{interface_enum, ParameterError, Parameters};
use crate::plant::simulation::Discretization;
use crate::plant::state_space::{modal_from_physical, Output, StateSpace};
use crate::{BeamSystem, ModelError};

type C64 = Complex<f64>;

/// A sample time t_k belongs to a span [a, b) when a − ε ≤ t_k < b − ε with
/// ε this fraction of T: a master's time points, sums of its steps, drift
/// from the exact grid by rounding (about 1e-9 of T after 10⁴ steps).
const GRID_TOLERANCE: f64 = 1e-6;

interface_enum! {
    /// The feedback law.
    pub enum DesignMethod {
        parameter: "design",
        about: "The feedback law of the digital controller",
        allowed: "collocated (1), pole_placement (2), structured (3)",
        /// Hub-angle and hub-rate feedback, gains from the design model.
        Collocated = 1, "collocated", "Hub angle and rate feedback, gains derived from the design model to meet the margins (gain x2 and x0.5, 30 degrees of lag) on every physical plant of the robustness set";
        /// The thesis's pole choice through a sampled observer.
        PolePlacement = 2, "pole_placement", "The thesis's pole choice through a full-order observer on theta, theta_dot and gauge_moment";
        /// The direct drive's fixed-structure law on hub and gauge.
        Structured = 3, "structured", "A lead on the hub angle, a low-passed hub rate and a positive-position filter on gauge_moment, tuned on the direct drive's physical plants and carried to the design model by similarity";
    }
}

/// The observer's sensors, in order.
pub const OBSERVER_SENSORS: [Output; 3] = [Output::Theta, Output::ThetaDot, Output::GaugeMoment];

/// Everything that defines one digital controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerParameters {
    /// The design model, with `zeta_c` (both laws) and `omega_r` (pole
    /// placement); `control_enabled` is not used.
    pub design: Parameters,
    /// The feedback law.
    pub method: DesignMethod,
    /// T (s), > 0.
    pub sample_period: f64,
    /// Pole placement: the observer's poles are exp(f s_i T) for the
    /// design poles s_i; f > 0.
    pub observer_factor: f64,
    /// The command is clipped to ±torque_limit (N·m), > 0.
    pub torque_limit: f64,
    /// Pole placement: the damping the feedback gives every flexible mode
    /// (the thesis's choice, and the default: `zeta_c`).
    pub flexible_damping: f64,
    /// The duration of the set-point profile (s), 0 (a step) to
    /// [`MAX_SLEW_TIME`].
    pub slew_time: f64,
    /// The input shaper on the set-point.
    pub shaper: Shaper,
    /// Collocated and structured: the integral's zero ω_i as a fraction
    /// of the design loop's rigid pair (k_i = k_p ω_i); 0 for none, ≥ 0.
    pub integral_factor: f64,
    /// Whether the feedforward uses the rigid inertia and friction
    /// identified from the slews ([`crate::control::positioning`]) in place
    /// of the design model's.
    pub identify: bool,
}

impl ControllerParameters {
    /// The defaults of `shared/spec/system.md`.
    pub const DEFAULT: ControllerParameters = ControllerParameters {
        design: Parameters::RECOMMENDED,
        method: DesignMethod::Collocated,
        sample_period: 0.003,
        observer_factor: 4.0,
        torque_limit: 1.0,
        flexible_damping: Parameters::DEFAULT.zeta_c,
        slew_time: 10.0,
        shaper: Shaper::None,
        integral_factor: DEFAULT_INTEGRAL_FACTOR,
        identify: true,
    };

    /// Checks every parameter; the first violation is returned.
    pub fn validate(&self) -> Result<(), ParameterError> {
        self.design.validate()?;
        let positive = |name: &'static str, x: f64| {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err(ParameterError {
                    name,
                    value: format!("{x}"),
                    allowed: "finite and > 0",
                })
            }
        };
        positive("sample_period", self.sample_period)?;
        positive("observer_factor", self.observer_factor)?;
        positive("torque_limit", self.torque_limit)?;
        let z = self.flexible_damping;
        if !(z.is_finite() && z > 0.0 && z < 1.0) {
            return Err(ParameterError {
                name: "zeta_flex",
                value: format!("{z}"),
                allowed: "0 < value < 1",
            });
        }
        let i = self.integral_factor;
        if !(i.is_finite() && i >= 0.0) {
            return Err(ParameterError {
                name: "integral_factor",
                value: format!("{i}"),
                allowed: "finite and >= 0",
            });
        }
        let s = self.slew_time;
        if !(s.is_finite() && (0.0..=MAX_SLEW_TIME).contains(&s)) {
            return Err(ParameterError {
                name: "slew_time",
                value: format!("{s}"),
                allowed: "0 <= slew_time <= 1000",
            });
        }
        Ok(())
    }
}

impl Default for ControllerParameters {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// What the controller reads at a sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Inputs {
    /// Hub angle (rad).
    pub theta: f64,
    /// Hub rate (rad/s).
    pub theta_dot: f64,
    /// Bending moment at the gauge (N·m).
    pub gauge_moment: f64,
    /// The thesis's reference input (N·m), added to the command.
    pub r: f64,
    /// The hub-angle set-point (rad).
    pub theta_ref: f64,
}

/// The pole-placement law: gains and observer.
#[derive(Debug, Clone)]
pub struct ObserverLaw {
    /// Φ and Γ of the sampled design model.
    phi: DMatrix<f64>,
    gamma: DVector<f64>,
    /// The sensor rows and feedthrough of the design model.
    c: DMatrix<f64>,
    d: DVector<f64>,
    /// K with eig(Φ − Γ K) = exp(s_i T).
    k: RowDVector<f64>,
    /// K Φ and K Γ: the feedback on (x̄_k, u_k).
    k_x: RowDVector<f64>,
    k_u: f64,
    /// The current-estimate gain.
    l: DMatrix<f64>,
    /// K x_ref per unit reference angle and per unit reference rate.
    angle_gain: f64,
    rate_gain: f64,
    /// The design model's tip deflection row.
    deflection: RowDVector<f64>,
    feedback_poles: Vec<C64>,
    observer_poles: Vec<C64>,
}

/// The collocated law with its estimate.
#[derive(Debug, Clone)]
pub struct CollocatedLaw {
    /// The gains and the loop's first mode.
    design: CollocatedDesign,
    /// The deflection driven by the measured hub motion.
    estimate: HubDrivenBeam,
}

/// The structured law with its estimate.
#[derive(Debug, Clone)]
pub struct StructuredLaw {
    /// Its numbers, carried to the design model.
    tuning: DampingLaw,
    /// The design model's gauge feedthrough, which the law takes off.
    gauge_feedthrough: f64,
    /// The law sampled.
    sampled: LinearLaw,
    /// The deflection driven by the measured hub motion.
    estimate: HubDrivenBeam,
}

impl StructuredLaw {
    /// Its numbers on the design model.
    pub fn tuning(&self) -> &DampingLaw {
        &self.tuning
    }

    /// The design model's gauge feedthrough D_g, which it takes off the
    /// gauge's samples.
    pub fn gauge_feedthrough(&self) -> f64 {
        self.gauge_feedthrough
    }
}

/// The law of a design.
#[derive(Debug, Clone)]
enum Law {
    Collocated(CollocatedLaw),
    PolePlacement(ObserverLaw),
    Structured(StructuredLaw),
}

/// −1, 0 or 1 as `x` is negative, 0 or positive.
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The integral's zero as a fraction of the design loop's rigid pair: at
/// 0.05 it takes about 3° of phase margin on the hub (0.1 took 6°, which
/// held the collocated design's first mode to ζ 0.35 there) and leaves the
/// structured law's rigid pair at 0.136 rad/s (0.078 at 0.1).
pub const DEFAULT_INTEGRAL_FACTOR: f64 = 0.05;

/// The controller designed from its parameters.
#[derive(Debug, Clone)]
pub struct ControllerDesign {
    params: ControllerParameters,
    system: BeamSystem,
    law: Law,
    profile: Profile,
    /// The design model's rigid inertia: the feedforward's prior.
    inertia: f64,
    first_mode: LoopMode,
    /// k_i (N·m/(rad·s)): 0 without integral action.
    integral_gain: f64,
    /// The beam whose tip mass the identification finds.
    beam: Beam,
    /// The design model's gauge feedthrough D_g (the structured law takes
    /// D_g u off the gauge's samples).
    gauge_feedthrough: f64,
}

/// What evolves in a digital controller.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerState {
    /// k: the next sample to take.
    pub sample: u64,
    /// u_{k−1} and u_k: the command in effect until t_k and from t_k on.
    pub commands: [f64; 2],
    /// The estimated tip deflection until t_k and from t_k on.
    pub estimates: [f64; 2],
    /// The law's own state: collocated, the estimate's state (q, v), then
    /// the last sampled θ̇ and the filtered rate error; pole placement,
    /// x̂_k.
    pub law: DVector<f64>,
    /// The set-point's history.
    pub reference: ReferenceState,
    /// The integral action's I_k (N·m).
    pub integral: f64,
    /// The identification's sums.
    pub identification: Identification,
    /// The inertia and friction the feedforward uses: the design model's
    /// until a slew has been identified, then that of the slews so far.
    pub estimate: Estimate,
}

impl ControllerDesign {
    /// Validates the parameters and designs the controller.
    pub fn new(params: &ControllerParameters) -> Result<Self, ModelError> {
        params.validate()?;
        let design = Parameters {
            control_enabled: false,
            ..params.design
        };
        let system = BeamSystem::new(&design)?;
        let t = params.sample_period;
        let (law, first_mode) = match params.method {
            DesignMethod::Collocated => {
                let d = collocated::design(&system, t, design.zeta_c, params.integral_factor)?;
                let law = CollocatedLaw {
                    estimate: HubDrivenBeam::new(system.model(), t)?,
                    design: d,
                };
                (Law::Collocated(law), d.first_mode)
            }
            DesignMethod::PolePlacement => {
                let law = ObserverLaw::new(&system, params)?;
                let w = system.model().frequencies()[0];
                let z = params.flexible_damping;
                (Law::PolePlacement(law), LoopMode { omega: w, zeta: z })
            }
            DesignMethod::Structured => {
                let tuned = BeamSystem::new(&direct_drive_design())?;
                let of = |s: &BeamSystem| {
                    (
                        s.model().frequencies()[0],
                        s.model().params().rigid_inertia(),
                    )
                };
                let tuning = DampingLaw::DIRECT_DRIVE.scaled(of(&tuned), of(&system));
                let d_g = gauge_feedthrough(&system);
                let law = StructuredLaw {
                    sampled: tuning.linear(d_g, t),
                    tuning,
                    gauge_feedthrough: d_g,
                    estimate: HubDrivenBeam::new(system.model(), t)?,
                };
                // Set below, with the integral in the loop.
                let unset = LoopMode {
                    omega: 0.0,
                    zeta: 0.0,
                };
                (Law::Structured(law), unset)
            }
        };
        let mut controller = ControllerDesign {
            params: *params,
            inertia: design.rigid_inertia(),
            system,
            law,
            profile: Profile {
                slew_time: params.slew_time,
                impulses: Vec::new(),
            },
            first_mode,
            integral_gain: 0.0,
            gauge_feedthrough: 0.0,
            beam: Beam {
                bare_inertia: design.rigid_inertia() - design.tip_mass * design.length.powi(2),
                length: design.length,
                ei: design.ei,
                rho: design.rho,
                tip_mass: design.tip_mass,
            },
        };
        controller.gauge_feedthrough = gauge_feedthrough(&controller.system);
        // The integral's zero at a fraction of the rigid pair of the loop
        // without it.
        let kp = match &controller.law {
            Law::Collocated(c) => Some(c.design.gains.kp),
            Law::Structured(l) => Some(l.tuning.kp),
            Law::PolePlacement(_) => None,
        };
        if let (Some(kp), true) = (kp, params.integral_factor > 0.0) {
            let g = controller.sampled_loop(controller.system())?;
            let order = controller.system.open_loop().a.nrows();
            let rigid = carrying_mode(&g, order, 0, t);
            controller.integral_gain = kp * params.integral_factor * rigid.omega;
        }
        if let Law::Structured(_) = controller.law {
            let g = controller.sampled_loop(controller.system())?;
            let order = controller.system.open_loop().a.nrows();
            controller.first_mode = carrying_mode(&g, order, 1, t);
        }
        let first_mode = controller.first_mode;
        controller.profile.impulses = params.shaper.impulses(first_mode.omega, first_mode.zeta);
        Ok(controller)
    }
    /// The parameters it was designed from.
    pub fn params(&self) -> &ControllerParameters {
        &self.params
    }

    /// The design model.
    pub fn system(&self) -> &BeamSystem {
        &self.system
    }

    /// The design loop's first flexible mode: the shaper's tuning (for pole
    /// placement, the design pole of the first flexible mode).
    pub fn first_mode(&self) -> LoopMode {
        self.first_mode
    }

    /// The set-point's profile and shaper.
    pub fn profile(&self) -> &Profile {
        &self.profile
    }

    /// The collocated design, when that is the law.
    pub fn collocated(&self) -> Option<&CollocatedDesign> {
        match &self.law {
            Law::Collocated(c) => Some(&c.design),
            Law::PolePlacement(_) | Law::Structured(_) => None,
        }
    }

    /// The structured law, when that is the law.
    pub fn structured(&self) -> Option<&StructuredLaw> {
        match &self.law {
            Law::Structured(l) => Some(l),
            Law::PolePlacement(_) | Law::Collocated(_) => None,
        }
    }

    /// k_i (N·m/(rad·s)), 0 without integral action.
    pub fn integral_gain(&self) -> f64 {
        self.integral_gain
    }

    /// The rigid inertia and friction the feedforward uses in `state`: the
    /// identified ones, or the design model's and none.
    pub fn estimate(&self, state: &ControllerState) -> Estimate {
        state.estimate
    }

    /// The design model's gauge feedthrough D_g.
    pub fn gauge_feedthrough(&self) -> f64 {
        self.gauge_feedthrough
    }

    /// The rigid inertia with the tip mass `m` in place of the design
    /// model's (kg·m²).
    pub fn inertia_with(&self, m: f64) -> f64 {
        self.beam.inertia(m)
    }

    /// The payload the feedforward's estimate holds beyond the design
    /// model's tip mass (kg).
    pub fn payload_estimate(&self, state: &ControllerState) -> f64 {
        state.estimate.tip_mass - self.beam.tip_mass
    }

    /// The pole-placement law, when that is the law.
    pub fn observer(&self) -> Option<&ObserverLaw> {
        match &self.law {
            Law::PolePlacement(o) => Some(o),
            Law::Collocated(_) | Law::Structured(_) => None,
        }
    }

    /// The static gain from the reference angle to the command: kp
    /// (collocated, structured) or K x_ref (pole placement), before the
    /// integral.
    pub fn set_point_gain(&self) -> f64 {
        match &self.law {
            Law::Collocated(c) => c.design.gains.kp,
            Law::PolePlacement(o) => o.angle_gain,
            Law::Structured(l) => l.tuning.kp,
        }
    }

    /// The state at rest at the first sample (t₀).
    pub fn rest(&self) -> ControllerState {
        let law = match &self.law {
            Law::Collocated(c) => {
                let mut x = c.estimate.rest().as_slice().to_vec();
                x.extend([0.0, 0.0]);
                DVector::from_vec(x)
            }
            Law::PolePlacement(o) => DVector::zeros(o.phi.nrows()),
            Law::Structured(l) => {
                let mut x = l.estimate.rest().as_slice().to_vec();
                x.push(0.0);
                x.extend(std::iter::repeat_n(0.0, l.sampled.order()));
                DVector::from_vec(x)
            }
        };
        ControllerState {
            sample: 0,
            commands: [0.0; 2],
            estimates: [0.0; 2],
            law,
            reference: ReferenceState::default(),
            integral: 0.0,
            identification: Identification::default(),
            estimate: Estimate {
                tip_mass: self.beam.tip_mass,
                inertia: self.inertia,
                friction: 0.0,
                identified: false,
            },
        }
    }

    /// The number of entries [`ControllerState::law`] has.
    pub fn law_state_len(&self) -> usize {
        self.rest().law.len()
    }

    /// Takes every sample t_k = t₀ + k T not yet taken with t_k < t₀ +
    /// `until` (times from t₀; a sample within 1e-6 T of `until` belongs to
    /// the next span), with `inputs` held. Returns how many were taken.
    pub fn advance(&self, state: &mut ControllerState, inputs: &Inputs, until: f64) -> u64 {
        let t = self.params.sample_period;
        let mut taken = 0;
        while (state.sample as f64) * t < until - GRID_TOLERANCE * t {
            self.sample(state, inputs);
            taken += 1;
        }
        taken
    }

    /// The command in effect at `time` (from t₀), once every sample before
    /// it is taken.
    pub fn command_at(&self, state: &ControllerState, time: f64) -> f64 {
        state.commands[self.current(state, time)]
    }

    /// The estimated tip deflection at `time` (from t₀).
    pub fn estimate_at(&self, state: &ControllerState, time: f64) -> f64 {
        state.estimates[self.current(state, time)]
    }

    /// The set-point at the last sample point at or before `time` (from
    /// t₀): held between samples, as the commands are, and evaluated on the
    /// exact grid k T, whatever the master's clock.
    pub fn set_point_at(&self, state: &ControllerState, time: f64) -> f64 {
        let k = (state.sample + self.current(state, time) as u64).saturating_sub(1);
        state
            .reference
            .at(k as f64 * self.params.sample_period, &self.profile)
            .0
    }

    /// 1 when `time` has reached the next sample t_k (within the grid's
    /// tolerance), 0 before.
    fn current(&self, state: &ControllerState, time: f64) -> usize {
        let t = self.params.sample_period;
        usize::from((state.sample as f64) * t <= time + GRID_TOLERANCE * t)
    }

    /// One sample at t_k (k = `state.sample`): computes u_{k+1} (clipped to
    /// ±torque_limit) and the estimate for t_{k+1}.
    pub fn sample(&self, state: &mut ControllerState, inputs: &Inputs) {
        let t = self.params.sample_period;
        let k = state.sample;
        let (now, next) = (k as f64 * t, (k + 1) as f64 * t);
        // The set-point's direction over the sample before, for the
        // identification (read before the new sample changes the history).
        let direction = if k == 0 {
            0.0
        } else {
            sign(state.reference.at(now - 0.5 * t, &self.profile).1)
        };
        // From now on the reference is asked for at t_k (the collocated
        // error) and later.
        state
            .reference
            .sample(inputs.theta_ref, inputs.theta, now, next, &self.profile);
        let (previous, current) = (state.commands[0], state.commands[1]);
        // The sensors' reference at t_k: the set-point's rigid motion and the
        // beam's quasi-static bending under the torque that accelerates it
        // (the hub leads the beam, the gauge bends), with the tip mass the
        // feedforward uses.
        let torque = if self.profile.slew_time > 0.0 {
            let (a, jerk) = state.reference.acceleration_at(now, &self.profile);
            let j = self.estimate(state).inertia;
            (j * a, j * jerk)
        } else {
            (0.0, 0.0)
        };
        let m = self.estimate(state).tip_mass;
        let lead = self.beam.lead(m);
        let bend = self.beam.moment(m, self.params.design.gauge_position) - self.gauge_feedthrough;
        let (set_angle, set_rate) = state.reference.at(now, &self.profile);
        let (angle, rate) = (set_angle + lead * torque.0, set_rate + lead * torque.1);
        let gauge_reference = bend * torque.0;
        let (raw, estimate) = match &self.law {
            Law::Collocated(c) => {
                let g = &c.design.gains;
                let n = state.law.len() - 2;
                let error_rate = rate - inputs.theta_dot;
                let last_rate = if k == 0 {
                    inputs.theta_dot
                } else {
                    state.law[n]
                };
                let filtered = match g.filter_pole(t) {
                    None => error_rate,
                    Some(a) => a * state.law[n + 1] + (1.0 - a) * error_rate,
                };
                let predicted = Self::hub_driven(&c.estimate, state, n, k, inputs, last_rate);
                state.law[n + 1] = filtered;
                let u = g.kp * (angle - inputs.theta) + g.kd * filtered;
                (u, c.estimate.tip_deflection(&predicted))
            }
            Law::Structured(l) => {
                let n = state.law.len() - 1 - l.sampled.order();
                let last_rate = if k == 0 {
                    inputs.theta_dot
                } else {
                    state.law[n]
                };
                let predicted = Self::hub_driven(&l.estimate, state, n, k, inputs, last_rate);
                // The law's samples: the errors' negatives (the law is
                // written on θ and θ̇), the gauge and the command it carries.
                let y = nalgebra::Vector4::new(
                    inputs.theta - angle,
                    inputs.theta_dot - rate,
                    inputs.gauge_moment - gauge_reference,
                    previous,
                );
                let xc = state.law.rows(n + 1, l.sampled.order()).clone_owned();
                let u_fb = (&l.sampled.c * &xc)[0] + (&l.sampled.d * y)[0];
                let updated = &l.sampled.a * &xc + &l.sampled.b * y;
                state
                    .law
                    .rows_mut(n + 1, l.sampled.order())
                    .copy_from(&updated);
                (u_fb, l.estimate.tip_deflection(&predicted))
            }
            Law::PolePlacement(o) => {
                let y = DVector::from_column_slice(&[
                    inputs.theta,
                    inputs.theta_dot,
                    inputs.gauge_moment,
                ]);
                let innovation = y - &o.c * &state.law - &o.d * previous;
                let corrected = &state.law + &o.l * innovation;
                let (angle, rate) = state.reference.at(next, &self.profile);
                let u = o.angle_gain * angle + o.rate_gain * rate
                    - o.k_x.dot(&corrected.transpose())
                    - o.k_u * current;
                let predicted = &o.phi * corrected + &o.gamma * current;
                let estimate = o.deflection.dot(&predicted.transpose());
                state.law = predicted;
                (u, estimate)
            }
        };
        if self.params.identify {
            let slewing = !state.reference.changes.is_empty();
            let ended = state
                .identification
                .sample(inputs.theta, previous, direction, t, slewing);
            if ended {
                let e = state.identification.estimate(&self.beam);
                if e.identified {
                    state.estimate = e;
                }
            }
        }
        // The feedforward: the rigid inertia times the mean acceleration
        // over [t_{k+1}, t_{k+2}), when u_{k+1} is held, and the friction in
        // the direction of the set-point's motion (none for a step).
        let feedforward = if self.profile.slew_time > 0.0 {
            let (_, v1) = state.reference.at(next, &self.profile);
            let (_, v2) = state.reference.at(next + t, &self.profile);
            let e = self.estimate(state);
            e.inertia * (v2 - v1) / t + e.friction * sign(v1 + v2)
        } else {
            0.0
        };
        let raw = inputs.r + feedforward + raw;
        let limit = self.params.torque_limit;
        state.integral = integrate(
            state.integral,
            self.integral_gain * t,
            angle - inputs.theta,
            raw,
            limit,
        );
        let raw = raw + state.integral;
        state.commands = [current, raw.clamp(-limit, limit)];
        state.estimates = [state.estimates[1], estimate];
        state.sample = k + 1;
    }

    /// The hub-driven estimate's step at the sample k: advances the
    /// deflection's state (the law's first `n` entries) to t_k with θ̇
    /// linear over the last sample, stores it and the sampled θ̇ (entry
    /// `n`), and returns the prediction for t_{k+1} with θ̇ extrapolated.
    /// From the first sample the beam is taken undeflected and still
    /// relative to the hub (as the plant starts).
    fn hub_driven(
        beam: &HubDrivenBeam,
        state: &mut ControllerState,
        n: usize,
        k: u64,
        inputs: &Inputs,
        last_rate: f64,
    ) -> DVector<f64> {
        let x = if k == 0 {
            beam.undeflected(inputs.theta_dot)
        } else {
            let x = state.law.rows(0, n).clone_owned();
            beam.advance(&x, last_rate, inputs.theta_dot)
        };
        let predicted = beam.advance(&x, inputs.theta_dot, 2.0 * inputs.theta_dot - last_rate);
        state.law.rows_mut(0, n).copy_from(&x);
        state.law[n] = inputs.theta_dot;
        predicted
    }

    /// The sampled loop of `plant` (open loop), this controller's feedback
    /// and the delay, without reference and clipping. With the design model
    /// as plant, pole placement's eigenvalues are the feedback poles, 0
    /// (twice: the delay and the previous command) and the observer poles.
    pub fn sampled_loop(&self, plant: &BeamSystem) -> Result<DMatrix<f64>, ModelError> {
        self.sampled_loop_with_input_gain(plant, 1.0)
    }

    /// [`ControllerDesign::sampled_loop`] with a gain `k` between the
    /// command and the plant: the torque the plant gets, and whose part the
    /// moment gauge sees, is k u. The matrix is affine in k, G₀ + k D: the
    /// loop broken at the plant's input ([`crate::control::margins`]).
    pub fn sampled_loop_with_input_gain(
        &self,
        plant: &BeamSystem,
        k: f64,
    ) -> Result<DMatrix<f64>, ModelError> {
        let t = self.params.sample_period;
        let (g, command) = match &self.law {
            Law::Collocated(c) => {
                let mut sampled = SampledPlant::new(plant, t)?;
                sampled.gamma *= k;
                let g = collocated::loop_matrix(&sampled, &c.design.gains, t);
                (g, sampled.order())
            }
            Law::Structured(l) => {
                let sampled = SampledPlant::new(plant, t)?;
                let g = structured::loop_matrix(&sampled, &l.sampled, k);
                (g, structured::command_index(sampled.order()))
            }
            Law::PolePlacement(o) => return o.sampled_loop(plant, t, k),
        };
        if self.integral_gain == 0.0 {
            return Ok(g);
        }
        let theta = plant.open_loop().c.row(Output::Theta.index()).transpose();
        Ok(with_integral(&g, &theta, command, self.integral_gain * t))
    }

    /// The largest |z| of [`ControllerDesign::sampled_loop`]: below 1 the
    /// loop is stable.
    pub fn spectral_radius(&self, plant: &BeamSystem) -> Result<f64, ModelError> {
        Ok(spectral_radius(&self.sampled_loop(plant)?))
    }
}

impl ObserverLaw {
    fn new(system: &BeamSystem, params: &ControllerParameters) -> Result<Self, ModelError> {
        let open = system.open_loop();
        let t = params.sample_period;
        let d = Discretization::new(open, t)?;
        let (phi, gamma) = (d.phi, d.gamma);

        let continuous = design_poles(system.model(), params.flexible_damping);
        let feedback_poles: Vec<C64> = continuous.iter().map(|s| (s * t).exp()).collect();
        let observer_poles: Vec<C64> = continuous
            .iter()
            .map(|s| (s * (params.observer_factor * t)).exp())
            .collect();

        let k = place_sampled(system, &phi, &gamma, t, &feedback_poles)?;
        let k_x = &k * &phi;
        let k_u = (&k * &gamma)[0];

        let (c, dd) = sensor_rows(open);
        // Dual problem: eig(Φᵀ − (CΦ)ᵀ F) = eig(Φ − L C Φ) with L = Fᵀ.
        let f = robust_place(&phi.transpose(), &(&c * &phi).transpose(), &observer_poles).map_err(
            |e| {
                ModelError::Numerical(format!(
                    "observer design: {e} (observer_factor = {}, zeta_flex = {}: choose others)",
                    params.observer_factor, params.flexible_damping
                ))
            },
        )?;
        // The reference state: at rest, undeflected, at unit angle or rate.
        let n = system.model().n_modes();
        let to_modal = modal_from_physical(system.model());
        let angle_gain = k.dot(&to_modal.column(n).transpose());
        let rate_gain = k.dot(&to_modal.column(2 * n + 1).transpose());
        Ok(ObserverLaw {
            deflection: open.c.row(Output::TipDeflection.index()).clone_owned(),
            phi,
            gamma,
            c,
            d: dd,
            k,
            k_x,
            k_u,
            l: f.transpose(),
            angle_gain,
            rate_gain,
            feedback_poles,
            observer_poles,
        })
    }

    /// Φ and Γ of the sampled design model.
    pub fn sampled_plant(&self) -> (&DMatrix<f64>, &DVector<f64>) {
        (&self.phi, &self.gamma)
    }

    /// K (eig(Φ − Γ K) = exp(s_i T)).
    pub fn feedback_gain(&self) -> &RowDVector<f64> {
        &self.k
    }

    /// L (the observer's error dynamics are Φ − L C Φ).
    pub fn observer_gain(&self) -> &DMatrix<f64> {
        &self.l
    }

    /// The sensor rows C of the design model ([`OBSERVER_SENSORS`]).
    pub fn sensor_rows(&self) -> &DMatrix<f64> {
        &self.c
    }

    /// exp(s_i T) of the design poles: where the feedback puts the loop.
    pub fn feedback_poles(&self) -> &[C64] {
        &self.feedback_poles
    }

    /// exp(f s_i T): where the observer error goes.
    pub fn observer_poles(&self) -> &[C64] {
        &self.observer_poles
    }

    /// The loop w = (x_p, u_{k−1}, u_k, x̂) of `plant` and this law.
    /// The loop on `plant` with the gain `k` at the plant's input (the
    /// plant and the gauge's feedthrough see k u).
    fn sampled_loop(&self, plant: &BeamSystem, t: f64, k: f64) -> Result<DMatrix<f64>, ModelError> {
        let open = plant.open_loop();
        let d = Discretization::new(open, t)?;
        let (np, nd) = (d.phi.nrows(), self.phi.nrows());
        let (cp, dp) = sensor_rows(open);
        let lcp = &self.l * cp; // nd × np
        let ld = &self.l * (dp * k - &self.d); // nd: the feedthrough the design gets wrong
        let correct = DMatrix::identity(nd, nd) - &self.l * &self.c; // x̄ = correct x̂ + lcp x_p + ld u_{k−1}
        let (prev, cur, est) = (np, np + 1, np + 2);
        let size = np + 2 + nd;
        let mut g = DMatrix::zeros(size, size);
        g.view_mut((0, 0), (np, np)).copy_from(&d.phi);
        g.view_mut((0, cur), (np, 1)).copy_from(&(&d.gamma * k));
        g[(prev, cur)] = 1.0;
        // u_{k+1} = −K_x x̄_k − K_u u_k.
        g.view_mut((cur, 0), (1, np))
            .copy_from(&(-(&self.k_x * &lcp)));
        g[(cur, prev)] = -(&self.k_x * &ld)[0];
        g[(cur, cur)] = -self.k_u;
        g.view_mut((cur, est), (1, nd))
            .copy_from(&(-(&self.k_x * &correct)));
        // x̂_{k+1} = Φ x̄_k + Γ u_k.
        g.view_mut((est, 0), (nd, np))
            .copy_from(&(&self.phi * &lcp));
        g.view_mut((est, prev), (nd, 1))
            .copy_from(&(&self.phi * &ld));
        g.view_mut((est, cur), (nd, 1)).copy_from(&self.gamma);
        g.view_mut((est, est), (nd, nd))
            .copy_from(&(&self.phi * &correct));
        Ok(g)
    }
}

/// K with eig(Φ − Γ K) = `desired` for the sampled modal system of `system`
/// (desired: the rigid pair, then each flexible pair, upper first).
///
/// Partial fractions of K (zI − Φ)⁻¹ Γ = d(z)/a(z) − 1, block by block of
/// Φ: the rigid block [[1, T], [0, 1]] (a double pole at z = 1) and each
/// flexible block, whose eigenvectors are those of its continuous block. The
/// residues are products of O(1) ratios of pole distances, as in the
/// continuous design.
fn place_sampled(
    system: &BeamSystem,
    phi: &DMatrix<f64>,
    gamma: &DVector<f64>,
    t: f64,
    desired: &[C64],
) -> Result<RowDVector<f64>, ModelError> {
    let model = system.model();
    let n_modes = model.n_modes();
    let one = C64::new(1.0, 0.0);
    // Open-loop poles z = exp(λ T) of the flexible blocks (upper ones).
    let lambda: Vec<C64> = open_loop_poles(model)
        .iter()
        .skip(2)
        .step_by(2)
        .copied()
        .collect();
    let mu: Vec<C64> = lambda.iter().map(|l| (l * t).exp()).collect();
    let nu_r = desired[0];
    let nu: Vec<C64> = (0..n_modes).map(|k| desired[2 * k + 2]).collect();
    let pair = |z: C64, p: C64| (z - p) * (z - p.conj());

    let mut k = RowDVector::zeros(phi.nrows());

    // Rigid block: f(z) = d(z) / Π_k (z − μ_k)(z − μ̄_k);
    // R₂ = f(1), R₁ = f'(1) = f(1) (Σ 1/(1 − ν) − Σ 1/(1 − μ)).
    let r2 = pair(one, nu_r)
        * (0..n_modes)
            .map(|j| pair(one, nu[j]) / pair(one, mu[j]))
            .product::<C64>();
    let inv_pair = |p: C64| one / (one - p) + one / (one - p.conj());
    let log_derivative = inv_pair(nu_r)
        + (0..n_modes)
            .map(|j| inv_pair(nu[j]) - inv_pair(mu[j]))
            .sum::<C64>();
    let r1 = r2 * log_derivative;
    let (g0, g1) = (gamma[0], gamma[1]);
    if g1.abs() <= 1e-300 {
        return Err(ModelError::Numerical(
            "the rigid mode does not see the torque".into(),
        ));
    }
    // [k0, k1] [[1/(z−1), T/(z−1)²], [0, 1/(z−1)]] [g0; g1]
    //   = k0 T g1 /(z−1)² + (k0 g0 + k1 g1)/(z−1).
    let k0 = r2.re / (t * g1);
    let k1 = (r1.re - k0 * g0) / g1;
    k[0] = k0;
    k[1] = k1;

    // Flexible block j: residue ρ of d/a at μ_j.
    let b_max = gamma.amax();
    for j in 0..n_modes {
        let m = mu[j];
        let mut rho = pair(m, nu[j]) / (m - m.conj());
        rho *= pair(m, nu_r) / ((m - one) * (m - one));
        for i in (0..n_modes).filter(|&i| i != j) {
            rho *= pair(m, nu[i]) / pair(m, mu[i]);
        }
        // Block [[0, ω], [−ω, −2ζω]]: eigenvector (ω, λ) for λ; the first
        // row of W⁻¹ is (λ̄, −ω)/(ω(λ̄ − λ)), so the modal input weight is β.
        let w = model.frequencies()[j];
        let l = lambda[j];
        let (ga, gb) = (gamma[2 * j + 2], gamma[2 * j + 3]);
        let beta = (l.conj() * ga - C64::new(w * gb, 0.0)) / (C64::new(w, 0.0) * (l.conj() - l));
        if beta.norm() <= 1e-10 * b_max {
            return Err(ModelError::Uncontrollable { mode: j + 1 });
        }
        // K_j (ω, λ) = ρ / β with K_j = (g_pos, g_vel) real.
        let kappa = rho / beta;
        let g_vel = kappa.im / l.im;
        let g_pos = (kappa.re - g_vel * l.re) / w;
        k[2 * j + 2] = g_pos;
        k[2 * j + 3] = g_vel;
    }
    Ok(k)
}

/// The open loop's rows and feedthrough of the observer's sensors
/// ([`OBSERVER_SENSORS`]).
pub fn sensor_rows(open: &StateSpace) -> (DMatrix<f64>, DVector<f64>) {
    let rows: Vec<_> = OBSERVER_SENSORS
        .iter()
        .map(|o| open.c.row(o.index()).clone_owned())
        .collect();
    let d = DVector::from_iterator(
        OBSERVER_SENSORS.len(),
        OBSERVER_SENSORS.iter().map(|o| open.d[o.index()]),
    );
    (DMatrix::from_rows(&rows), d)
}
