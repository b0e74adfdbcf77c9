//! The default Co-Simulation step of a model that has states or events but
//! no step of its own: fixed-step forward Euler (as the Modelica
//! Reference-FMUs' Co-Simulation does), with the model's events handled
//! inside the step.
//!
//! Within a communication step from t₀ to t₀ + h the internal steps end on
//! a grid of Δ = [`ModelInfo::fixed_internal_step`](crate::ModelInfo), at
//! the communication point (a last, shorter step when h is not a multiple
//! of Δ) and at the next time event, which is met exactly (the
//! Reference-FMUs meet it at the first internal step past it). Where an
//! event can happen, the grid is the experiment's: t_start + n·Δ
//! ([`StepControl::grid_origin`](crate::StepControl), the Reference-FMUs'
//! startTime + nSteps·Δ) when t₀ is on it, else t₀ + i·Δ (so that a step
//! after an early return goes on where the original's would); a step where
//! none can counts from t₀ without a division (the same points, but for
//! the last bit of the internal times). After each internal step:
//! - a time event is due when its time is reached;
//! - a state event happens where an event indicator changed from > 0 to
//!   ≤ 0 or back since the last step (located at the internal step, not
//!   between: Δ bounds the error, as in the Reference-FMUs);
//! - at an event the model updates its discrete states
//!   ([`Model::update_discrete_states`]) until it needs no further update
//!   (event iteration), and the indicators are taken afresh.
//!
//! A model that asks to terminate ends the step where it asked.

use crate::model::{IntermediatePoint, Model, Scratch, StepError, StepOutcome, Values};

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
            refresh_indicators(model, values);
            return Ok(false);
        }
    }
    Err(format!(
        "the event iteration at t = {} did not settle after {MAX_EVENT_ITERATIONS} updates",
        values.time
    ))
}

/// The event indicators taken afresh from the model (after an importer's
/// Event Mode in Co-Simulation): the next step detects crossings from here.
pub fn refresh_indicators<M: Model>(model: &M, values: &mut Values) {
    let mut z = std::mem::take(&mut values.indicators);
    model.event_indicators(values, &mut z);
    values.indicators = z;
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

/// Where the general loop of a step from `t0` counts its internal steps
/// from: `(origin, n)` when t0 is the grid point origin + n·Δ, else
/// `(t0, 0)`.
fn grid_base(t0: f64, dt: f64, origin: f64) -> (f64, u64) {
    let n = ((t0 - origin) / dt).round();
    if n >= 0.0 && same_instant(origin + n * dt, t0) {
        (origin, n as u64)
    } else {
        (t0, 0)
    }
}

/// The internal steps of [`advance`], with its buffers.
///
/// How the importer runs the step ([`Values::control`]) decides what an
/// event does (FMI 3.0 sections 4.2.1 and 4.2.2, with the Reference-FMUs'
/// reading of them):
/// - without `eventModeUsed` it is handled here ([`handle_event`]);
/// - with `eventModeUsed`, an event where the step ends (at the
///   communication point, or anywhere when the step may return early) is
///   left to the importer's Event Mode (`event_handling_needed`); one
///   inside a step that may not return early is handled here;
/// - with `earlyReturnAllowed` the step ends at the first event (time
///   event, state event) after its start;
/// - the intermediate-update callback is called after each internal step,
///   and an early return it asks for (with `earlyReturnAllowed`) ends the
///   step at the time asked, the internal step shortened to it, or at once
///   when that time has passed.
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
    if let (Some(dt), 0, None, None) = (
        dt,
        nz,
        values.next_event_time,
        &values.control.intermediate_update,
    ) {
        // No event can happen in this step, and nobody asks to return early.
        return euler(model, values, x, dx, t0, t_end, dt);
    }
    let (base, mut grid) = match dt {
        Some(dt) => grid_base(t0, dt, values.control.grid_origin),
        None => (t0, 0),
    };
    let event_mode = values.control.event_mode_used;
    let early = values.control.early_return_allowed;
    let update = values.control.intermediate_update.clone();
    // Where the step ends: the communication point, or an earlier time the
    // importer asked for through the intermediate update.
    let mut end = t_end;
    loop {
        let t = values.time;
        let at_end = same_instant(t, end) || t > end;
        // A time event due now (one due at the step's start the importer
        // should have handled in Event Mode; it is handled here).
        if values
            .next_event_time
            .is_some_and(|te| te <= t || same_instant(te, t))
        {
            if event_mode && t > t0 && (early || at_end) {
                return Ok(left_to_importer(values, t, t_end));
            }
            if handle_event(model, values).map_err(StepError::Failed)? {
                return Ok(terminated(t));
            }
            if values.next_event_time.is_some_and(|te| te <= t) {
                return Err(StepError::Failed(format!(
                    "after the time event at t = {t} the model announces the next one at {:?}, not later",
                    values.next_event_time
                )));
            }
            if early && t > t0 && !at_end {
                return Ok(returned_early(t));
            }
        }
        if at_end {
            break;
        }
        // The end of this internal step: the grid, the end of the step,
        // the next time event, whichever comes first.
        let (mut next, mut full) = match dt {
            Some(dt) => (base + (grid + 1) as f64 * dt, true),
            None => (end, false),
        };
        if next > end || same_instant(next, end) {
            (next, full) = (end, full && same_instant(next, end));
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
        if full || dt.is_some_and(|dt| same_instant(next, base + (grid + 1) as f64 * dt)) {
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
            if crossed {
                if event_mode && (early || same_instant(next, end) || next > end) {
                    return Ok(left_to_importer(values, next, t_end));
                }
                if handle_event(model, values).map_err(StepError::Failed)? {
                    return Ok(terminated(next));
                }
                if early && !same_instant(next, t_end) {
                    return Ok(returned_early(next));
                }
            }
        }
        if let Some(update) = &update {
            let asked = update(IntermediatePoint {
                time: next,
                can_return_early: early,
            });
            if let (Some(at), true) = (asked, early) {
                if (at <= next || same_instant(at, next)) && !same_instant(next, t_end) {
                    return Ok(returned_early(next));
                }
                if at > next && at < end {
                    end = at;
                }
            }
        }
    }
    if same_instant(end, t_end) {
        values.time = t_end;
        Ok(StepOutcome::OK)
    } else {
        values.time = end;
        Ok(returned_early(end))
    }
}

/// A step that ends at `t` with an event the importer handles in Event
/// Mode (early, when `t` is before the step's end `t_end`).
fn left_to_importer(values: &mut Values, t: f64, t_end: f64) -> StepOutcome {
    let early = !same_instant(t, t_end);
    values.time = if early { t } else { t_end };
    StepOutcome {
        event_handling_needed: true,
        returned_early_at: early.then_some(t),
        ..StepOutcome::OK
    }
}

/// A step that ended early at `t`.
fn returned_early(t: f64) -> StepOutcome {
    StepOutcome {
        returned_early_at: Some(t),
        ..StepOutcome::OK
    }
}

/// [`steps`] where no event can happen (no event indicators, no time event
/// due, no intermediate update): the same internal steps, counted from t0
/// (the same points as the general loop's up to the last bit of the
/// internal times, which only a model whose derivatives depend on time
/// could see), with nothing else to check between them.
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
        terminated_at: Some(t),
        ..StepOutcome::OK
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

    /// A falling level, x' = −1 from 1 with Δ = 0.125 (exact in binary),
    /// reset to 1 where it reaches 0 (its event indicator), at t = 1 and 2:
    /// Event Mode, early return and the intermediate update (FMI 3.0
    /// sections 4.2.1 and 4.2.2) on exact numbers.
    mod co_simulation_modes {
        use super::super::*;
        use crate::model::{Context, EventUpdate, StepControl};
        use crate::variables::{ModelInfo, Variable};
        use std::sync::{Arc, Mutex};

        crate::variables! {
            /// x' = −1, reset to 1 at x ≤ 0.
            enum Level {
                X => Variable::output("x", "").start(1.0),
                DerX => Variable::local("der(x)", "").derivative_of(Level::X.vr()),
            }
        }

        #[derive(Clone)]
        struct Fall;

        impl Model for Fall {
            crate::table_cell!();

            fn build_info() -> ModelInfo {
                let mut info =
                    ModelInfo::new("IntegrateFall", Level::rows()).fixed_internal_step(0.125);
                info.event_indicators = vec![Level::X.vr()];
                info
            }

            fn build(_: &Values, _: &Context) -> Result<Self, String> {
                Ok(Fall)
            }

            fn derivatives(&self, _: &Values, dx: &mut [f64]) {
                dx[0] = -1.0;
            }

            fn event_indicators(&self, v: &Values, z: &mut [f64]) {
                z[0] = v.real(Level::X.vr());
            }

            fn update_discrete_states(&mut self, v: &mut Values) -> Result<EventUpdate, String> {
                if v.real(Level::X.vr()) <= 0.0 {
                    v.store_real(Level::X.vr(), 1.0);
                }
                Ok(EventUpdate::default())
            }
        }

        fn start(control: StepControl) -> Values {
            let mut values = Values::defaults(&Fall::table());
            values.control = control;
            refresh_indicators(&Fall, &mut values);
            values
        }

        fn x(values: &Values) -> f64 {
            values.real(Level::X.vr())
        }

        const EVENT_MODE: StepControl = StepControl {
            event_mode_used: true,
            early_return_allowed: false,
            intermediate_update: None,
            grid_origin: 0.0,
        };
        const EARLY_RETURN: StepControl = StepControl {
            event_mode_used: false,
            early_return_allowed: true,
            intermediate_update: None,
            grid_origin: 0.0,
        };

        #[test]
        fn without_event_mode_or_early_return_the_event_is_handled_inside() {
            let mut values = start(StepControl::default());
            assert_eq!(advance(&mut Fall, &mut values, 1.5), Ok(StepOutcome::OK));
            // Reset at t = 1, then four steps of 0.125.
            assert_eq!((values.time, x(&values)), (1.5, 0.5));
        }

        #[test]
        fn with_event_mode_an_event_where_the_step_ends_is_left_to_the_importer() {
            let mut values = start(EVENT_MODE);
            let outcome = advance(&mut Fall, &mut values, 1.0).expect("a step");
            assert!(outcome.event_handling_needed && outcome.returned_early_at.is_none());
            // Not reset: the importer's Event Mode does it.
            assert_eq!((values.time, x(&values)), (1.0, 0.0));
            // Inside a step that may not return early: handled there.
            let mut values = start(EVENT_MODE);
            assert_eq!(advance(&mut Fall, &mut values, 1.5), Ok(StepOutcome::OK));
            assert_eq!((values.time, x(&values)), (1.5, 0.5));
        }

        #[test]
        fn with_early_return_the_step_ends_at_the_first_event() {
            let mut values = start(EARLY_RETURN);
            let outcome = advance(&mut Fall, &mut values, 1.5).expect("a step");
            assert_eq!(outcome.returned_early_at, Some(1.0));
            assert!(!outcome.event_handling_needed);
            // Handled inside: reset.
            assert_eq!((values.time, x(&values)), (1.0, 1.0));
            // Both: returned early, and the event left to the importer.
            let mut values = start(StepControl {
                event_mode_used: true,
                ..EARLY_RETURN
            });
            let outcome = advance(&mut Fall, &mut values, 1.5).expect("a step");
            assert_eq!(outcome.returned_early_at, Some(1.0));
            assert!(outcome.event_handling_needed);
            assert_eq!((values.time, x(&values)), (1.0, 0.0));
        }

        #[test]
        fn a_time_event_inside_the_step_is_an_early_return_too() {
            let mut values = start(EARLY_RETURN);
            values.next_event_time = Some(0.3);
            let outcome = advance(&mut Fall, &mut values, 0.5).expect("a step");
            // Met exactly: two steps of Δ and one of 0.05.
            assert_eq!(outcome.returned_early_at, Some(0.3));
            assert_eq!((values.time, values.next_event_time), (0.3, None));
            assert_eq!(x(&values), 1.0 - 0.125 - 0.125 - (0.3 - 0.25));
            // Left to the importer with Event Mode: still due.
            let mut values = start(StepControl {
                event_mode_used: true,
                ..EARLY_RETURN
            });
            values.next_event_time = Some(0.3);
            let outcome = advance(&mut Fall, &mut values, 0.5).expect("a step");
            assert!(outcome.event_handling_needed);
            assert_eq!((values.time, values.next_event_time), (0.3, Some(0.3)));
        }

        #[test]
        fn the_intermediate_update_follows_each_internal_step_and_may_end_the_step() {
            let seen = Arc::new(Mutex::new(Vec::new()));
            let log = Arc::clone(&seen);
            let mut values = start(StepControl {
                intermediate_update: Some(Arc::new(move |p: IntermediatePoint| {
                    log.lock().unwrap().push((p.time, p.can_return_early));
                    Some(0.3)
                })),
                ..EARLY_RETURN
            });
            let outcome = advance(&mut Fall, &mut values, 0.5).expect("a step");
            // Asked for 0.3 after the first step: the step computes up to it.
            assert_eq!(outcome.returned_early_at, Some(0.3));
            assert_eq!(
                *seen.lock().unwrap(),
                [(0.125, true), (0.25, true), (0.3, true)]
            );
            assert_eq!(values.time, 0.3);
            // Without earlyReturnAllowed the request is not one.
            seen.lock().unwrap().clear();
            let log = Arc::clone(&seen);
            let mut values = start(StepControl {
                intermediate_update: Some(Arc::new(move |p: IntermediatePoint| {
                    log.lock().unwrap().push((p.time, p.can_return_early));
                    Some(0.3)
                })),
                ..StepControl::default()
            });
            assert_eq!(advance(&mut Fall, &mut values, 0.5), Ok(StepOutcome::OK));
            assert_eq!(
                *seen.lock().unwrap(),
                [(0.125, false), (0.25, false), (0.375, false), (0.5, false)]
            );
        }

        #[test]
        fn a_step_that_starts_on_the_experiments_grid_keeps_to_it() {
            // From 0.3 (off the grid of 0.125) the internal steps end at
            // 0.425, 0.55; from 0.375 (on it) at 0.5, 0.625.
            let seen = Arc::new(Mutex::new(Vec::new()));
            let log = Arc::clone(&seen);
            let control = StepControl {
                intermediate_update: Some(Arc::new(move |p: IntermediatePoint| {
                    log.lock().unwrap().push(p.time);
                    None
                })),
                ..StepControl::default()
            };
            let mut values = start(control.clone());
            values.time = 0.3;
            advance(&mut Fall, &mut values, 0.25).expect("a step");
            let mut values = start(control);
            values.time = 0.375;
            advance(&mut Fall, &mut values, 0.25).expect("a step");
            assert_eq!(*seen.lock().unwrap(), [0.425, 0.55, 0.5, 0.625]);
        }
    }
}
