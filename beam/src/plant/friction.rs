//! Coulomb friction on the hub: stick and slip, each an exact linear
//! segment, the transitions located inside the step.
//!
//! The hub's bearing resists with a torque f, |f| ≤ F (`hub_friction`). While
//! the hub turns (slip, direction s = sign θ̇) f = −s F, a constant input:
//! the plant's exact step under u − s F. While it is at rest (stick) f is
//! whatever holds it there, f = −(aᵀ x)/b − u with θ̈ = aᵀ x + b (u + f)
//! the hub's acceleration in the stepped system: the plant under that
//! holding feedback, A − B aᵀ/b, an autonomous linear system in which θ̈ ≡ 0.
//! The hub sticks when θ̇ reaches 0 with the holding torque within F, and
//! slips again when the holding torque reaches F (in the direction the net
//! torque pushes). Both transitions are zeros of a linear function of the
//! state: they are bracketed on sub-steps of the segment's exact transition
//! (a fraction of the shortest period apart) and found by the Illinois
//! method on the exact transition to the trial time, to the resolution of
//! the time itself; at a stop the hub's residual rate (rounding) is removed
//! by the impulse of the bearing, along B.

use std::sync::Arc;

use nalgebra::DVector;

use crate::plant::simulation::{Discretization, Simulator};
use crate::plant::state_space::{Output, StateSpace};
use crate::ModelError;

/// The most stick–slip transitions one step may hold: more is chattering
/// the step cannot resolve, and is refused.
pub const MAX_TRANSITIONS: usize = 1000;

/// Whether the hub is held by its bearing or turns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Phase {
    /// At rest: the friction holds it.
    Stick,
    /// Turning in direction +1 or −1: the friction is −direction · F.
    Slip(f64),
}

impl Phase {
    /// The phase as one number (an FMU state stores it): 0 stick, ±1 slip.
    pub fn code(self) -> f64 {
        match self {
            Phase::Stick => 0.0,
            Phase::Slip(s) => s,
        }
    }

    /// The phase of [`Phase::code`]; None for another number.
    pub fn from_code(code: f64) -> Option<Phase> {
        match code {
            0.0 => Some(Phase::Stick),
            1.0 | -1.0 => Some(Phase::Slip(code)),
            _ => None,
        }
    }
}

/// The bearing's rules on one plant: the hub's rate and acceleration in the
/// plant's coordinates, the torque that holds the hub, the held plant, and
/// what each phase must keep positive (for a stepper, or for an
/// integrator's event indicator).
#[derive(Debug, Clone)]
pub struct Bearing {
    /// The Coulomb friction F (N·m).
    coulomb: f64,
    /// The plant with the hub held: A − B aᵀ/b, no input.
    held: Arc<StateSpace>,
    /// θ̇ = rateᵀ x.
    rate: DVector<f64>,
    /// θ̈ = accelᵀ x + gain (u + f).
    accel: DVector<f64>,
    gain: f64,
    /// B: the direction a hub torque moves the state in.
    input: DVector<f64>,
}

impl Bearing {
    /// The bearing with Coulomb friction `coulomb` (N·m, > 0) on `system`
    /// (any loop, any coordinates; its θ̇ row gives the hub's rate).
    pub fn new(system: &StateSpace, coulomb: f64) -> Result<Self, ModelError> {
        if !(coulomb.is_finite() && coulomb > 0.0) {
            return Err(ModelError::Numerical(format!(
                "Coulomb friction {coulomb} is not finite and positive"
            )));
        }
        let rate = system
            .c
            .row(Output::ThetaDot.index())
            .transpose()
            .clone_owned();
        let accel = system.a.transpose() * &rate;
        let gain = rate.dot(&system.b);
        if !(gain.is_finite() && gain > 0.0) {
            return Err(ModelError::Numerical(format!(
                "the hub's acceleration per unit torque is {gain}, not positive"
            )));
        }
        let mut held = system.clone();
        held.a -= &system.b * accel.transpose() / gain;
        held.b.fill(0.0);
        Ok(Bearing {
            coulomb,
            held: Arc::new(held),
            rate,
            accel,
            gain,
            input: system.b.clone(),
        })
    }

    /// The plant with the hub held (θ̈ ≡ 0): the stick phase's system.
    pub fn held(&self) -> &StateSpace {
        &self.held
    }

    /// The torque the bearing would need to hold the hub at `x` under `u`.
    pub fn holding(&self, x: &DVector<f64>, u: f64) -> f64 {
        -self.accel.dot(x) / self.gain - u
    }

    /// The friction torque in `phase` at `x` under `u`: −s F in slip; in
    /// stick the holding torque, or ±F where that is more than F (the hub
    /// then starts to turn).
    pub fn friction(&self, phase: Phase, x: &DVector<f64>, u: f64) -> f64 {
        match phase {
            Phase::Slip(s) => -s * self.coulomb,
            Phase::Stick => self.holding(x, u).clamp(-self.coulomb, self.coulomb),
        }
    }

    /// Whether the bearing holds the hub in `phase` at `x` under `u`:
    /// stuck, with the holding torque within F.
    pub fn holds(&self, phase: Phase, x: &DVector<f64>, u: f64) -> bool {
        phase == Phase::Stick && self.holding(x, u).abs() <= self.coulomb
    }

    /// The phase of a hub at rest at `x` under `u`: stuck while the holding
    /// torque is within F, else slipping the way the net torque pushes.
    pub fn phase_at_rest(&self, x: &DVector<f64>, u: f64) -> Phase {
        let f = self.holding(x, u);
        if f.abs() <= self.coulomb {
            Phase::Stick
        } else {
            Phase::Slip(-f.signum())
        }
    }

    /// What must stay positive in `phase` at `x` under `u`: s θ̇ in slip,
    /// F − |holding torque| in stick.
    pub fn indicator(&self, phase: Phase, x: &DVector<f64>, u: f64) -> f64 {
        match phase {
            Phase::Slip(s) => s * self.rate.dot(x),
            Phase::Stick => self.coulomb - self.holding(x, u).abs(),
        }
    }

    /// The input of `phase`'s system: u − s F in slip, none in stick.
    pub fn input(&self, phase: Phase, u: f64) -> f64 {
        match phase {
            Phase::Slip(s) => u - s * self.coulomb,
            Phase::Stick => 0.0,
        }
    }

    /// `x` stopped by the bearing's impulse: less B (θ̇ / (rateᵀ B)).
    pub fn stop(&self, x: &mut DVector<f64>) {
        let w = self.rate.dot(x);
        x.axpy(-w / self.gain, &self.input, 1.0);
    }

    /// The phase after a transition out of `phase` at `x` under `u` (the
    /// hub, if it was turning, stopped by [`Bearing::stop`] first): a
    /// stopped hub sticks or turns back, a held one breaks away.
    pub fn after(&self, phase: Phase, x: &mut DVector<f64>, u: f64) -> Phase {
        match phase {
            Phase::Slip(_) => {
                self.stop(x);
                self.phase_at_rest(x, u)
            }
            Phase::Stick => Phase::Slip(-self.holding(x, u).signum()),
        }
    }
}

/// A plant with Coulomb friction on its hub, its state, time and phase,
/// stepped exactly segment by segment.
#[derive(Debug, Clone)]
pub struct FrictionSimulator {
    /// The plant, its state and time (its own steps are not used).
    plant: Simulator,
    bearing: Bearing,
    /// Sub-steps no longer than this (s) bracket the transitions.
    spacing: f64,
    phase: Phase,
    /// Exact transitions of the plant and of the held plant per sub-step.
    cache: Vec<(bool, Arc<Discretization>)>,
}

/// The sub-step spacing (s) that brackets every stick–slip transition of
/// a system whose fastest oscillation is `fastest` (rad/s): an eighth of
/// its period.
pub fn bracket_spacing(fastest: f64) -> f64 {
    2.0 * std::f64::consts::PI / fastest / 8.0
}

/// How many sub-step transitions are kept (two per step size in use).
const CACHE_SIZE: usize = 8;

impl FrictionSimulator {
    /// `system` (any loop; its θ̇ row gives the hub's rate) at rest at
    /// `time`, with the bearing's Coulomb friction `coulomb` (N·m, > 0);
    /// transitions bracketed on sub-steps of at most `spacing` s.
    pub fn new(
        system: Arc<StateSpace>,
        coulomb: f64,
        spacing: f64,
        time: f64,
    ) -> Result<Self, ModelError> {
        let bearing = Bearing::new(&system, coulomb)?;
        let mut plant = Simulator::dense(system);
        plant.set(time, &DVector::zeros(plant.state().len()))?;
        let phase = bearing.phase_at_rest(plant.state(), 0.0);
        Ok(FrictionSimulator {
            plant,
            bearing,
            spacing,
            phase,
            cache: Vec::with_capacity(CACHE_SIZE),
        })
    }

    /// The plant (without the friction) with its state and time.
    pub fn plant(&self) -> &Simulator {
        &self.plant
    }

    /// Stick or slip.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Sets time, state and phase (restoring a snapshot). A stuck state's
    /// hub rate must be 0 to rounding.
    pub fn set(&mut self, time: f64, state: &DVector<f64>, phase: Phase) -> Result<(), ModelError> {
        self.plant.set(time, state)?;
        self.phase = phase;
        Ok(())
    }

    /// The friction torque at the current state under `u`
    /// ([`Bearing::friction`]).
    pub fn friction(&self, u: f64) -> f64 {
        self.bearing.friction(self.phase, self.plant.state(), u)
    }

    /// Whether the bearing holds the hub at the current state under `u`.
    pub fn holds(&self, u: f64) -> bool {
        self.bearing.holds(self.phase, self.plant.state(), u)
    }

    /// x after `dt` of the current phase from `x` under `u`, with the
    /// transition of the phase's system over dt.
    fn advance(&self, d: &Discretization, x: &DVector<f64>, u: f64) -> DVector<f64> {
        &d.phi * x + &d.gamma * self.bearing.input(self.phase, u)
    }

    /// The transition of the current phase's system over `dt`, cached.
    fn transition(&mut self, dt: f64) -> Result<Arc<Discretization>, ModelError> {
        let held = self.phase == Phase::Stick;
        if let Some((_, d)) = self
            .cache
            .iter()
            .find(|(h, d)| *h == held && d.h.to_bits() == dt.to_bits())
        {
            return Ok(Arc::clone(d));
        }
        let d = Arc::new(Discretization::new(self.phase_system(), dt)?);
        if self.cache.len() == CACHE_SIZE {
            self.cache.pop();
        }
        self.cache.insert(0, (held, Arc::clone(&d)));
        Ok(d)
    }

    /// Advances by `h` with the input held at `u`, through every stick–slip
    /// transition inside. On error nothing has changed.
    pub fn step(&mut self, u: f64, h: f64) -> Result<(), ModelError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(ModelError::InvalidStep(h));
        }
        if !u.is_finite() {
            return Err(ModelError::InvalidInput(u));
        }
        let phase = self.phase;
        let result = self.segments(u, h);
        match result {
            Ok((time, state)) => self.plant.set(time, &state),
            Err(e) => {
                self.phase = phase;
                Err(e)
            }
        }
    }

    /// The time and state after `h`, with the phase there.
    fn segments(&mut self, u: f64, h: f64) -> Result<(f64, DVector<f64>), ModelError> {
        let start = self.plant.time();
        let end = start + h;
        let mut left = h;
        let mut state = self.plant.state().clone();
        for _ in 0..MAX_TRANSITIONS {
            if self.phase == Phase::Stick {
                self.phase = self.bearing.phase_at_rest(&state, u);
            }
            // The segment's sub-steps: the same for every step of this h.
            let parts = (left / self.spacing).ceil().max(1.0);
            let dt = left / parts;
            let d = self.transition(dt)?;
            let mut x = state.clone();
            let mut crossed = None;
            for k in 1..=parts as usize {
                let next = self.advance(&d, &x, u);
                if !next.iter().all(|v| v.is_finite()) {
                    return Err(ModelError::Numerical(format!(
                        "the state would overflow in this step (input tau_in = {u}, h = {h} s); the step was not taken"
                    )));
                }
                if self.bearing.indicator(self.phase, &next, u) < 0.0 {
                    crossed = Some((k, x.clone()));
                    break;
                }
                x = next;
            }
            let Some((k, before)) = crossed else {
                if self.phase == Phase::Stick {
                    // The held hub's rate stays 0 but for rounding.
                    self.bearing.stop(&mut x);
                }
                return Ok((end, x));
            };
            // The transition lies in the sub-step k: from `before`, at τ in (0, dt].
            let tau = self.locate(&before, u, dt, end - left)?;
            state = self.advance(&Discretization::new(self.phase_system(), tau)?, &before, u);
            left -= (k - 1) as f64 * dt + tau;
            self.phase = self.bearing.after(self.phase, &mut state, u);
            if left <= 4.0 * f64::EPSILON * end.abs().max(h) {
                return Ok((end, state));
            }
        }
        Err(ModelError::Numerical(format!(
            "more than {MAX_TRANSITIONS} stick-slip transitions in the step from t = {start} of h = {h} s (the hub chatters: a finer model of the bearing, or a shorter step, is needed)"
        )))
    }

    fn phase_system(&self) -> &StateSpace {
        match self.phase {
            Phase::Stick => self.bearing.held(),
            Phase::Slip(_) => self.plant.system(),
        }
    }

    /// The first zero of the indicator in (0, dt] from `x`, where it is ≥ 0
    /// at 0 and < 0 at dt: Illinois on the exact transition to each trial.
    /// `from` is the sub-step's start time, for the resolution.
    fn locate(&self, x: &DVector<f64>, u: f64, dt: f64, from: f64) -> Result<f64, ModelError> {
        let at = |t: f64| -> Result<f64, ModelError> {
            let d = Discretization::new(self.phase_system(), t)?;
            Ok(self
                .bearing
                .indicator(self.phase, &self.advance(&d, x, u), u))
        };
        let (mut a, mut fa) = (0.0, self.bearing.indicator(self.phase, x, u).max(0.0));
        let (mut b, mut fb) = (dt, at(dt)?);
        let mut side = 0;
        for _ in 0..200 {
            if b - a <= 2.0 * f64::EPSILON * (from + b).abs().max(dt) {
                break;
            }
            let mut c = if fa - fb != 0.0 {
                b - fb * (b - a) / (fb - fa)
            } else {
                0.5 * (a + b)
            };
            if !(c > a && c < b) {
                c = 0.5 * (a + b);
            }
            let fc = at(c)?;
            if fc < 0.0 {
                (b, fb) = (c, fc);
                if side == -1 {
                    fa *= 0.5;
                }
                side = -1;
            } else {
                (a, fa) = (c, fc);
                if side == 1 {
                    fb *= 0.5;
                }
                side = 1;
            }
        }
        // The first time at which the indicator is negative: the phase ends
        // there (the state is then a rounding past the transition).
        Ok(b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{BeamSystem, Parameters};

    fn hub(coulomb: f64) -> FrictionSimulator {
        let system = BeamSystem::new(&Parameters {
            n_modes: 4,
            hub_inertia: 0.5,
            ..Parameters::DEFAULT
        })
        .unwrap();
        FrictionSimulator::new(Arc::new(system.system().clone()), coulomb, 1e-3, 0.0).unwrap()
    }

    #[test]
    fn the_phase_codes_are_read_back_and_others_refused() {
        for phase in [Phase::Stick, Phase::Slip(1.0), Phase::Slip(-1.0)] {
            assert_eq!(Phase::from_code(phase.code()), Some(phase));
        }
        assert_eq!(Phase::from_code(0.5), None);
        assert_eq!(Phase::from_code(f64::NAN), None);
    }

    #[test]
    fn bad_friction_is_refused() {
        let system = Arc::new(
            BeamSystem::new(&Parameters::DEFAULT)
                .unwrap()
                .system()
                .clone(),
        );
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(FrictionSimulator::new(Arc::clone(&system), bad, 1e-3, 0.0).is_err());
        }
    }

    #[test]
    fn below_the_friction_the_hub_stays_at_rest_and_above_it_slips() {
        let mut sim = hub(0.01);
        for _ in 0..100 {
            sim.step(0.0099, 0.003).unwrap();
        }
        assert_eq!(sim.phase(), Phase::Stick);
        assert!(sim.plant().state().iter().all(|&x| x == 0.0));
        // The friction holds the torque exactly.
        assert_eq!(sim.friction(0.0099), -0.0099);
        sim.step(0.02, 0.003).unwrap();
        assert_eq!(sim.phase(), Phase::Slip(1.0));
        assert_eq!(sim.friction(0.02), -0.01);
    }

    #[test]
    fn a_refused_step_changes_nothing() {
        let mut sim = hub(0.01);
        sim.step(0.05, 0.1).unwrap();
        let state = |sim: &FrictionSimulator| {
            (sim.plant().state().clone(), sim.plant().time(), sim.phase())
        };
        let before = state(&sim);
        assert!(matches!(
            sim.step(f64::NAN, 0.1),
            Err(ModelError::InvalidInput(_))
        ));
        assert!(matches!(
            sim.step(0.05, -1.0),
            Err(ModelError::InvalidStep(_))
        ));
        assert!(sim.step(f64::MAX, 1e3).is_err());
        assert_eq!(state(&sim), before);
    }
}
