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
        let n = h / dt;
        if n > MAX_INTERNAL_STEPS {
            return Err(StepError::Refused(format!(
                "a communication step of {h} s is {n:.3e} internal steps of {dt} s, more than {MAX_INTERNAL_STEPS:e}: take shorter communication steps"
            )));
        }
    }
    // The buffers are kept in the store between steps: a step allocates nothing.
    let mut scratch = std::mem::take(&mut values.scratch);
    scratch.x.resize(nx, 0.0);
    scratch.dx.resize(nx, 0.0);
    scratch.z.resize(nz, 0.0);
    let result = steps(model, values, &mut scratch, t0, t_end, dt);
    values.scratch = scratch;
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
            model.continuous_states(values, x);
            model.derivatives(values, dx);
            if let Some((i, d)) = dx.iter().enumerate().find(|(_, d)| !d.is_finite()) {
                return Err(StepError::Failed(format!(
                    "the derivative of state {i} is {d} at t = {t}: the model cannot be integrated on"
                )));
            }
            // A full step advances by Δ itself (bit for bit the
            // Reference-FMUs' Euler step); a shortened one by what is left.
            let step = match (full, dt) {
                (true, Some(dt)) => dt,
                _ => next - t,
            };
            for (x, d) in x.iter_mut().zip(dx.iter()) {
                *x += step * d;
            }
            model.set_continuous_states(values, x);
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

fn terminated(t: f64) -> StepOutcome {
    StepOutcome {
        warning: None,
        terminated_at: Some(t),
    }
}
