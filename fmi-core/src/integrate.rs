//! The default Co-Simulation step of a model that has states or events but
//! no step of its own: fixed-step forward Euler (as the Modelica
//! Reference-FMUs' Co-Simulation does), with the model's events handled
//! inside the step.
//!
//! Within a communication step from t₀ to t₀ + h the internal steps end at
//! t₀ + i·Δ (Δ = [`ModelInfo::fixed_internal_step`](crate::ModelInfo)), at
//! the communication point (a last, shorter step when h is not a multiple
//! of Δ) and at the next time event, which is met exactly (the
//! Reference-FMUs meet it at the first internal step past it). After each
//! internal step:
//! - a time event is due when its time is reached;
//! - a state event happens where an event indicator changed from > 0 to
//!   ≤ 0 or back since the last step (located at the internal step, not
//!   between: Δ bounds the error, as in the Reference-FMUs);
//! - at an event the model updates its discrete states
//!   ([`Model::update_discrete_states`]) until it needs no further update
//!   (event iteration), and the indicators are taken afresh.
//!
//! A model that asks to terminate ends the step where it asked.

use crate::model::{Model, Scratch, StepError, StepOutcome, Values};

/// Two times closer than this (relative to the larger, or absolutely for
/// times near 0) are the same instant: far above the rounding of t + h by
/// a master, far below any internal step.
const SAME_INSTANT: f64 = 1e-12;

/// A communication step longer than this many internal steps is refused
/// before anything is computed (about a second of a small model's steps):
/// a step of 10³⁰⁰ s would never end.
const MAX_INTERNAL_STEPS: f64 = 1e8;

/// An event iteration that needs more updates than this at one instant is
/// a model that cannot settle.
const MAX_EVENT_ITERATIONS: usize = 1000;

fn same_instant(a: f64, b: f64) -> bool {
    (a - b).abs() <= SAME_INSTANT * a.abs().max(b.abs()).max(1.0)
}

/// The event iteration at the current time: updates until the model needs
/// none, then the event indicators afresh. `Ok(true)` when the model asks
/// to terminate.
pub fn handle_event<M: Model>(model: &mut M, values: &mut Values) -> Result<bool, String> {
    for _ in 0..MAX_EVENT_ITERATIONS {
        let update = model.update_discrete_states(values)?;
        values.next_event_time = update.next_event_time;
        if update.terminate_simulation {
            return Ok(true);
        }
        if !update.discrete_states_need_update {
            let mut z = std::mem::take(&mut values.indicators);
            model.event_indicators(values, &mut z);
            values.indicators = z;
            return Ok(false);
        }
    }
    Err(format!(
        "the event iteration at t = {} did not settle after {MAX_EVENT_ITERATIONS} updates",
        values.time
    ))
}

/// Co-Simulation's start (at fmi2ExitInitializationMode and
/// fmi3ExitInitializationMode): the initial event iteration, as a Model
/// Exchange importer runs it. `Ok(true)` when the model asks to terminate.
pub fn initialize<M: Model>(model: &mut M, values: &mut Values) -> Result<bool, String> {
    handle_event(model, values)
}

/// The default [`Model::do_step`]: advances `model` and `values` by `h`.
/// A failure inside the step (a derivative that is not finite, an event
/// the model cannot handle) leaves them where it happened:
/// [`StepError::Failed`].
pub fn advance<M: Model>(
    model: &mut M,
    values: &mut Values,
    h: f64,
) -> Result<StepOutcome, StepError> {
    let nx = values.table().state_count();
    let nz = values.indicators.len();
    let t0 = values.time;
    let t_end = t0 + h;
    if nx == 0 && nz == 0 && values.next_event_time.is_none() {
        // Nothing evolves between events, and no event is due.
        values.time = t_end;
        return Ok(StepOutcome::OK);
    }
    let dt = match values.table().info().fixed_internal_step {
        Some(dt) => Some(dt),
        None if nx == 0 && nz == 0 => None,
        None => {
            return Err(StepError::Refused(format!(
                "{} has {nx} continuous states and {nz} event indicators but declares no fixed internal step (ModelInfo::fixed_internal_step) for the default Co-Simulation step",
                values.table().info().model_identifier
            )))
        }
    };
    if let Some(dt) = dt {
        // h > MAX·Δ rather than h / Δ > MAX: no division on every step.
        if h > MAX_INTERNAL_STEPS * dt {
            let n = h / dt;
            return Err(StepError::Refused(format!(
                "a communication step of {h} s is {n:.3e} internal steps of {dt} s, more than {MAX_INTERNAL_STEPS:e}: take shorter communication steps"
            )));
        }
    }
    // The buffers are kept in the store between steps: a step allocates nothing.
    let mut scratch = values.scratch.take().unwrap_or_default();
    if scratch.x.len() != nx || scratch.z.len() != nz {
        scratch.x.resize(nx, 0.0);
        scratch.dx.resize(nx, 0.0);
        scratch.z.resize(nz, 0.0);
    }
    let result = steps(model, values, &mut scratch, t0, t_end, dt);
    values.scratch = Some(scratch);
    result
}

/// The internal steps of [`advance`], with its buffers.
fn steps<M: Model>(
    model: &mut M,
    values: &mut Values,
    scratch: &mut Scratch,
    t0: f64,
    t_end: f64,
    dt: Option<f64>,
) -> Result<StepOutcome, StepError> {
    let Scratch { x, dx, z } = scratch;
    let (nx, nz) = (x.len(), z.len());
    if let (Some(dt), 0, None) = (dt, nz, values.next_event_time) {
        // No event can happen in this step.
        return euler(model, values, x, dx, t0, t_end, dt);
    }
    let mut grid = 0u64;
    loop {
        let t = values.time;
        // A time event due now.
        if values
            .next_event_time
            .is_some_and(|te| te <= t || same_instant(te, t))
        {
            if handle_event(model, values).map_err(StepError::Failed)? {
                return Ok(terminated(t));
            }
            if values.next_event_time.is_some_and(|te| te <= t) {
                return Err(StepError::Failed(format!(
                    "after the time event at t = {t} the model announces the next one at {:?}, not later",
                    values.next_event_time
                )));
            }
        }
        if same_instant(t, t_end) || t > t_end {
            break;
        }
        // The end of this internal step: the grid, the communication
        // point, the next time event, whichever comes first.
        let (mut next, mut full) = match dt {
            Some(dt) => (t0 + (grid + 1) as f64 * dt, true),
            None => (t_end, false),
        };
        if next > t_end || same_instant(next, t_end) {
            (next, full) = (t_end, full && same_instant(next, t_end));
        }
        if let Some(te) = values.next_event_time {
            if te < next && !same_instant(te, next) {
                (next, full) = (te, false);
            }
        }
        if nx > 0 {
            // A full step advances by Δ itself (bit for bit the
            // Reference-FMUs' Euler step); a shortened one by what is left.
            let step = match (full, dt) {
                (true, Some(dt)) => dt,
                _ => next - t,
            };
            euler_step(model, values, x, dx, step)?;
        }
        if full || dt.is_some_and(|dt| same_instant(next, t0 + (grid + 1) as f64 * dt)) {
            grid += 1;
        }
        values.time = next;
        // A state event: an indicator changed sign in this step.
        if nz > 0 {
            model.event_indicators(values, z);
            let crossed = z
                .iter()
                .zip(&values.indicators)
                .any(|(&z, &pre)| (pre <= 0.0 && z > 0.0) || (pre > 0.0 && z <= 0.0));
            values.indicators.copy_from_slice(z);
            if crossed && handle_event(model, values).map_err(StepError::Failed)? {
                return Ok(terminated(next));
            }
        }
    }
    values.time = t_end;
    Ok(StepOutcome::OK)
}

/// [`steps`] where no event can happen (no event indicators, no time event
/// due): the same internal steps on the same grid, with nothing else to
/// check between them.
fn euler<M: Model>(
    model: &mut M,
    values: &mut Values,
    x: &mut [f64],
    dx: &mut [f64],
    t0: f64,
    t_end: f64,
    dt: f64,
) -> Result<StepOutcome, StepError> {
    let mut t = t0;
    let mut grid = 1u64;
    while !(same_instant(t, t_end) || t > t_end) {
        let on_grid = t0 + grid as f64 * dt;
        let (next, step) = if same_instant(on_grid, t_end) {
            (t_end, dt)
        } else if on_grid > t_end {
            (t_end, t_end - t)
        } else {
            (on_grid, dt)
        };
        euler_step(model, values, x, dx, step)?;
        grid += 1;
        values.time = next;
        t = next;
    }
    values.time = t_end;
    Ok(StepOutcome::OK)
}

/// One forward Euler step of `step` from the state in `values` (at its
/// time), `x` and `dx` its buffers.
#[inline]
fn euler_step<M: Model>(
    model: &mut M,
    values: &mut Values,
    x: &mut [f64],
    dx: &mut [f64],
    step: f64,
) -> Result<(), StepError> {
    model.continuous_states(values, x);
    model.derivatives(values, dx);
    if let Some(i) = dx.iter().position(|d| !d.is_finite()) {
        return Err(StepError::Failed(format!(
            "the derivative of state {i} is {} at t = {}: the model cannot be integrated on",
            dx[i], values.time
        )));
    }
    for (x, d) in x.iter_mut().zip(dx.iter()) {
        *x += step * d;
    }
    model.set_continuous_states(values, x);
    Ok(())
}

fn terminated(t: f64) -> StepOutcome {
    StepOutcome {
        warning: None,
        terminated_at: Some(t),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Context;
    use crate::variables::{ModelInfo, ScalarType, Variable};

    crate::variables! {
        /// der(x) = −k·x and der(y) = x, y a Float32.
        enum Var {
            K => Variable::parameter("k", 0.7, ""),
            X => Variable::output("x", "").start(1.0),
            DerX => Variable::local("der(x)", "").derivative_of(Var::X.vr()),
            Y => Variable::output("y", "").of_type(ScalarType::Float32).start(0.25f32),
            DerY => Variable::local("der(y)", "").derivative_of(Var::Y.vr()),
        }
    }

    #[derive(Clone)]
    struct Decay;

    impl Model for Decay {
        crate::table_cell!();

        fn build_info() -> ModelInfo {
            ModelInfo::new("IntegrateDecay", Var::rows()).fixed_internal_step(0.03)
        }

        fn build(_: &Values, _: &Context) -> Result<Self, String> {
            Ok(Decay)
        }

        fn derivatives(&self, v: &Values, dx: &mut [f64]) {
            dx[0] = -v.real(Var::K.vr()) * v.real(Var::X.vr());
            dx[1] = v.real(Var::X.vr());
        }
    }

    fn x_y(values: &Values) -> (u64, u32) {
        let mut s = [0.0; 2];
        values.read_states(&mut s);
        (s[0].to_bits(), (s[1] as f32).to_bits())
    }

    #[test]
    fn a_step_without_events_is_forward_euler_on_the_documented_grid() {
        // The module's rule: internal steps end at t0 + i·Δ and at the
        // communication point, a last shorter step by what is left; a
        // Float32 state is rounded to its type after each step.
        let table = Decay::table();
        let mut values = Values::defaults(&table);
        values.time = 0.5;
        let (dt, h, k) = (0.03, 0.1, 0.7);
        advance(&mut Decay, &mut values, h).expect("a plain step");
        let (mut x, mut y, mut t) = (1.0f64, 0.25f32, 0.5f64);
        for i in 1..=4 {
            let step = if i < 4 { dt } else { 0.5 + h - t };
            let (dx, dy) = (-k * x, x);
            x += step * dx;
            y = (f64::from(y) + step * dy) as f32;
            t = 0.5 + f64::from(i) * dt;
        }
        assert_eq!(x_y(&values), (x.to_bits(), y.to_bits()));
        assert_eq!(values.time, 0.5 + h);
    }

    #[test]
    fn the_path_without_events_equals_the_general_one_bit_for_bit() {
        // A time event far ahead sends the same model through the general
        // loop (which then checks for events after every internal step):
        // the states and times must not differ in any bit, on steps that
        // are and are not multiples of Δ.
        let table = Decay::table();
        let mut plain = Values::defaults(&table);
        let mut general = Values::defaults(&table);
        general.next_event_time = Some(1e6);
        for h in [0.1, 0.03, 0.06, 0.0149, 0.25, 1e-3] {
            advance(&mut Decay, &mut plain, h).expect("a plain step");
            advance(&mut Decay, &mut general, h).expect("a step with an event ahead");
            assert_eq!(x_y(&plain), x_y(&general), "after a step of {h}");
            assert_eq!(plain.time.to_bits(), general.time.to_bits());
        }
    }

    #[test]
    fn a_derivative_that_is_not_finite_fails_the_step_where_it_happened() {
        let table = Decay::table();
        let mut values = Values::defaults(&table);
        values.store_real(Var::K.vr(), f64::INFINITY);
        match advance(&mut Decay, &mut values, 0.1) {
            Err(StepError::Failed(e)) => assert_eq!(
                e,
                "the derivative of state 0 is -inf at t = 0: the model cannot be integrated on"
            ),
            other => panic!("{:?}", other.map(|_| ())),
        }
    }
}
