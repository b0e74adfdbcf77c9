//! The digital controller on a plant, sampled: what a co-simulation master
//! with a step of one sample period computes (Jacobi: each side sees the
//! other's outputs at the start of the step), for studies and tests.

use crate::sampled::{ControllerDesign, Inputs};
use crate::state_space::Output;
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
    /// The set-point the loop follows (rad).
    pub set_point: f64,
}

/// `plant` (open loop) under `controller` from rest for `samples` samples,
/// with the reference input `r` and the set-point `theta_ref` held from the
/// start; `disturbance(t)` is a torque added to the command on its way to
/// the plant over [t_k, t_{k+1}). The sensors are the plant's outputs at
/// t_k under the torque of the sample before (the moment gauge sees it
/// directly), as a master that reads every output before it sets the
/// inputs hands them over.
pub fn run(
    plant: &BeamSystem,
    controller: &ControllerDesign,
    samples: usize,
    r: f64,
    theta_ref: f64,
    disturbance: impl Fn(f64) -> f64,
) -> Result<Vec<LoopSample>, ModelError> {
    let t_s = controller.params().sample_period;
    let mut sim = plant.simulator();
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
            theta_ref,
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
        });
        controller.advance(&mut state, &inputs, t + t_s);
        applied = command + disturbance(t);
        sim.step(applied, t_s)?;
    }
    Ok(out)
}

/// The residual vibration: the largest |u(L)| once the set-point has come
/// to rest (the profile and the shaper's delays over, from a change at the
/// first sample).
pub fn residual_vibration(samples: &[LoopSample], controller: &ControllerDesign) -> f64 {
    let end = controller.profile().duration() + 2.0 * controller.params().sample_period;
    samples
        .iter()
        .filter(|s| s.t >= end)
        .map(|s| s.tip_deflection.abs())
        .fold(0.0, f64::max)
}
