//! The digital controller on a plant, sampled: what a co-simulation master
//! with a step of one sample period computes (Jacobi: each side sees the
//! other's outputs at the start of the step), for studies and tests.

use std::sync::Arc;

use crate::control::digital::{ControllerDesign, Inputs};
use crate::plant::friction::{bracket_spacing, FrictionSimulator};
use crate::plant::simulation::Simulator;
use crate::plant::state_space::Output;
use crate::{BeamSystem, ModelError};

/// The loop at a sample point t_k.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopSample {
    /// t_k (s from the start).
    pub t: f64,
    /// Hub angle (rad).
    pub theta: f64,
    /// Hub rate (rad/s).
    pub theta_dot: f64,
    /// Tip deflection u(L) (m).
    pub tip_deflection: f64,
    /// Tip position L θ + u(L) (m).
    pub tip_position: f64,
    /// The command in effect from t_k (N·m).
    pub command: f64,
    /// The controller's estimate of u(L) (m).
    pub estimate: f64,
    /// The payload the controller has identified (kg).
    pub payload: f64,
    /// The hub friction the controller has identified (N·m).
    pub friction: f64,
    /// The set-point the loop follows (rad).
    pub set_point: f64,
}

/// `plant` (open loop) under `controller` from rest for `samples` samples,
/// with the reference input `r` and the set-point `theta_ref(t)` (held over
/// each sample); `disturbance(t)` is a torque added to the command on its way to
/// the plant over [t_k, t_{k+1}). The sensors are the plant's outputs at
/// t_k under the torque of the sample before (the moment gauge sees it
/// directly), as a master that reads every output before it sets the
/// inputs hands them over. With `hub_friction` > 0 the plant sticks and
/// slips ([`FrictionSimulator`], transitions bracketed on an eighth of its
/// shortest period) and its outputs feel the bearing's torque as they feel
/// the drive's.
pub fn run(
    plant: &BeamSystem,
    controller: &ControllerDesign,
    samples: usize,
    r: f64,
    theta_ref: impl Fn(f64) -> f64,
    disturbance: impl Fn(f64) -> f64,
) -> Result<Vec<LoopSample>, ModelError> {
    let t_s = controller.params().sample_period;
    let mut sim = Stepper::new(plant)?;
    let mut state = controller.rest();
    let mut out = Vec::with_capacity(samples);
    let mut applied = 0.0;
    for k in 0..samples {
        let t = k as f64 * t_s;
        let inputs = Inputs {
            theta: sim.output(Output::Theta, applied),
            theta_dot: sim.output(Output::ThetaDot, applied),
            gauge_moment: sim.output(Output::GaugeMoment, applied),
            r,
            theta_ref: theta_ref(t),
        };
        let command = controller.command_at(&state, t);
        out.push(LoopSample {
            t,
            theta: inputs.theta,
            theta_dot: inputs.theta_dot,
            tip_deflection: sim.output(Output::TipDeflection, command),
            tip_position: sim.output(Output::TipPosition, command),
            command,
            estimate: controller.estimate_at(&state, t),
            set_point: controller.set_point_at(&state, t),
            payload: controller.payload_estimate(&state),
            friction: controller.estimate(&state).friction,
        });
        controller.advance(&mut state, &inputs, t + t_s);
        applied = command + disturbance(t);
        sim.step(applied, t_s)?;
    }
    Ok(out)
}

/// The plant's stepper: exact, or exact segment by segment with friction.
enum Stepper {
    Exact(Simulator),
    Friction(FrictionSimulator),
}

impl Stepper {
    fn new(plant: &BeamSystem) -> Result<Self, ModelError> {
        let coulomb = plant.model().params().hub_friction;
        if coulomb == 0.0 {
            return Ok(Stepper::Exact(plant.simulator()));
        }
        let fastest = plant
            .model()
            .frequencies()
            .iter()
            .copied()
            .fold(0.0, f64::max);
        let spacing = bracket_spacing(fastest);
        let system = Arc::new(plant.open_loop().clone());
        Ok(Stepper::Friction(FrictionSimulator::new(
            system, coulomb, spacing, 0.0,
        )?))
    }

    fn output(&self, which: Output, u: f64) -> f64 {
        match self {
            Stepper::Exact(s) => s.output(which, u),
            Stepper::Friction(f) => f.plant().output(which, u + f.friction(u)),
        }
    }

    fn step(&mut self, u: f64, h: f64) -> Result<(), ModelError> {
        match self {
            Stepper::Exact(s) => s.step(u, h),
            Stepper::Friction(f) => f.step(u, h),
        }
    }
}

/// When the set-point has come to rest after a change at the first sample:
/// the profile and the shaper's delays over, and the command of the last
/// change in effect (two samples: the sampling and the delay).
pub fn rest_time(controller: &ControllerDesign) -> f64 {
    controller.profile().duration() + 2.0 * controller.params().sample_period
}

/// The period the residual vibration is measured against: the damped period
/// of the design loop's first flexible mode, 2π/(ω₁ √(1 − ζ₁²)).
pub fn first_mode_period(controller: &ControllerDesign) -> f64 {
    let m = controller.first_mode();
    2.0 * std::f64::consts::PI / (m.omega * (1.0 - m.zeta * m.zeta).max(1e-12).sqrt())
}

/// The residual vibration on the window from `from` (s): the amplitude of
/// the tip deflection's oscillation about its slow motion, the largest
/// |u(L) − ū| with ū its moving average over one `period` (a sinusoid of
/// that period averages to nought; a slow motion, the quasi-static
/// deflection and the hub's return, passes), at the samples whose
/// averaging window lies in [from, end]. Runs compared share one `from`,
/// the latest set-point rest among them: each run's own rest time would
/// measure its run while the slow deflection still decays, and make an
/// earlier rest look worse. NaN when the window holds less than a period.
pub fn residual_vibration(samples: &[LoopSample], from: f64, period: f64) -> f64 {
    let start = samples.partition_point(|s| s.t < from);
    let t_s = match samples {
        [a, b, ..] => b.t - a.t,
        _ => return f64::NAN,
    };
    // An odd number of samples, so that the average is centred on one.
    let width = ((period / t_s / 2.0).round() as usize) * 2 + 1;
    let u: Vec<f64> = samples[start..].iter().map(|s| s.tip_deflection).collect();
    if u.len() < width {
        return f64::NAN;
    }
    let mut sum: f64 = u[..width].iter().sum();
    let mut worst = 0.0_f64;
    for first in 0..=u.len() - width {
        if first > 0 {
            sum += u[first + width - 1] - u[first - 1];
        }
        let centre = u[first + width / 2];
        worst = worst.max((centre - sum / width as f64).abs());
    }
    worst
}

/// How far from its target the slew leaves the hub and the tip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Positioning {
    /// |θ − θ_target| at the first sample at or after the given time (rad).
    pub hub_error: f64,
    /// |tip_position − L θ_target| there (m).
    pub tip_error: f64,
    /// The largest |θ − θ_target| from then to the end (rad).
    pub worst_hub_error: f64,
    /// The largest |tip_position − L θ_target| from then to the end (m).
    pub worst_tip_error: f64,
}

/// The hub's and the tip's errors against `theta_target` (the tip's against
/// `length` θ_target) from `at` (s) on; None when no sample is that late.
pub fn positioning(
    samples: &[LoopSample],
    theta_target: f64,
    length: f64,
    at: f64,
) -> Option<Positioning> {
    let later = &samples[samples.partition_point(|s| s.t < at)..];
    let first = later.first()?;
    let hub = |s: &LoopSample| (s.theta - theta_target).abs();
    let tip = |s: &LoopSample| (s.tip_position - length * theta_target).abs();
    Some(Positioning {
        hub_error: hub(first),
        tip_error: tip(first),
        worst_hub_error: later.iter().map(hub).fold(0.0, f64::max),
        worst_tip_error: later.iter().map(tip).fold(0.0, f64::max),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn samples(u: impl Fn(f64) -> f64, theta: impl Fn(f64) -> f64) -> Vec<LoopSample> {
        (0..10_000)
            .map(|k| {
                let t = k as f64 * 0.003;
                LoopSample {
                    t,
                    theta: theta(t),
                    theta_dot: 0.0,
                    tip_deflection: u(t),
                    tip_position: 5.0 * theta(t) + u(t),
                    command: 0.0,
                    estimate: 0.0,
                    payload: 0.0,
                    friction: 0.0,
                    set_point: 0.0,
                }
            })
            .collect()
    }

    #[test]
    fn the_residual_is_the_oscillation_about_the_slow_motion() {
        // A decaying quasi-static deflection of 0.2 m with a 3 mm ring of
        // period 1.5 s on it: the ring is what is measured, not the 0.2 m.
        let period = 1.5;
        let ring = |t: f64| 3e-3 * (2.0 * std::f64::consts::PI * t / period).sin();
        let rows = samples(|t| 0.2 * (-t / 8.0).exp() + ring(t), |_| 0.5);
        let r = residual_vibration(&rows, 10.0, period);
        // The slow part's average over a period misses its value at the
        // centre by P² u''/24 = 7.7e-5 m at the first centre, 10.75 s.
        assert!((r - 3e-3).abs() < 1e-4, "{r}");
        // Without the ring: only that curvature term.
        let calm = samples(|t| 0.2 * (-t / 8.0).exp(), |_| 0.5);
        let r = residual_vibration(&calm, 10.0, period);
        assert!((r - 7.67e-5).abs() < 1e-7, "{r}");
        // A window shorter than a period measures nothing.
        assert!(residual_vibration(&rows, 29.0, period).is_nan());
        assert!(residual_vibration(&[], 0.0, period).is_nan());
    }

    #[test]
    fn positioning_reads_the_errors_at_and_after_a_time() {
        // The hub creeps to its target: 0.01 rad off at 10 s, 0.0 at 30 s.
        let rows = samples(|_| 0.0, |t| 0.5 - 0.01 * (30.0 - t).max(0.0) / 20.0);
        let p = positioning(&rows, 0.5, 5.0, 10.0).unwrap();
        assert!((p.hub_error - 0.01).abs() < 1e-5 && (p.tip_error - 0.05).abs() < 1e-4);
        assert!((p.worst_hub_error - p.hub_error).abs() < 1e-12);
        assert!(positioning(&rows, 0.5, 5.0, 40.0).is_none());
    }
}
