//! One FMU instance: the FMI 2.0 co-simulation state machine around a [`Model`],
//! in safe Rust. The C ABI in [`crate::ffi`] only converts arguments; which
//! call is allowed when is decided by [`crate::calling_sequence`].
//!
//! How a call that does not succeed leaves the instance:
//!
//! | what | status | state afterwards |
//! |---|---|---|
//! | a call the calling sequence does not allow now | fmi2Error | unchanged |
//! | a bad argument (unknown or mistyped value reference, NULL array, non-finite input, h ≤ 0, a communication point that is not the instance's time, a variable that cannot be set now) | fmi2Error | unchanged: the call had no effect |
//! | a step the model refuses for its arguments ([`StepError::Refused`]) | fmi2Error | unchanged |
//! | a step the model cannot compute ([`StepError::Discard`]) | fmi2Discard | stepFailed (nothing computed; fmi2LastSuccessfulTime is the step's start) |
//! | a step past the stop time given to fmi2SetupExperiment | fmi2Error | error (as FMI 2.0 section 2.1.6 requires) |
//! | parameters the model cannot be built from | fmi2Error | error |
//! | a panic in the model (a bug) | fmi2Error | error |
//!
//! From the error state, fmi2Reset or fmi2SetFMUstate with a state taken
//! before lead on (section 2.1.3).

use std::sync::Arc;

use crate::calling_sequence::{self, Function, State};
use crate::logging::{Category, LogFilter};
use crate::model::{type_name, Model, StepError};
use crate::snapshot::Snapshot;
use crate::table::{ModelTable, Slot};
use crate::variables::{Causality, ScalarType, Value, ValueReference};

/// fmi2Status.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(i32)]
pub enum Status {
    /// fmi2OK.
    Ok = 0,
    /// fmi2Warning.
    Warning = 1,
    /// fmi2Discard.
    Discard = 2,
    /// fmi2Error.
    Error = 3,
    /// fmi2Fatal.
    Fatal = 4,
    /// fmi2Pending.
    Pending = 5,
}

/// fmi2StatusKind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StatusKind {
    /// fmi2DoStepStatus.
    DoStepStatus,
    /// fmi2PendingStatus.
    PendingStatus,
    /// fmi2LastSuccessfulTime.
    LastSuccessfulTime,
    /// fmi2Terminated.
    Terminated,
}

impl StatusKind {
    /// From the C enumeration value.
    pub fn from_raw(raw: i32) -> Option<Self> {
        match raw {
            0 => Some(StatusKind::DoStepStatus),
            1 => Some(StatusKind::PendingStatus),
            2 => Some(StatusKind::LastSuccessfulTime),
            3 => Some(StatusKind::Terminated),
            _ => None,
        }
    }

    fn name(self) -> &'static str {
        match self {
            StatusKind::DoStepStatus => "fmi2DoStepStatus",
            StatusKind::PendingStatus => "fmi2PendingStatus",
            StatusKind::LastSuccessfulTime => "fmi2LastSuccessfulTime",
            StatusKind::Terminated => "fmi2Terminated",
        }
    }
}

/// Receives (status, category, message) for the importer's logger.
pub type LogSink = Box<dyn Fn(Status, &str, &str) + Send>;

/// A model instance with its state machine, values and logger.
pub struct Instance<M: Model> {
    name: String,
    table: Arc<ModelTable>,
    log: LogSink,
    logging: LogFilter,
    /// Everything an FMU state restores: held as a [`Snapshot`], so that a
    /// snapshot is complete by construction.
    core: Snapshot<M>,
}

/// The communication point a master passes may differ from the instance's
/// time by the rounding of t + h: allow 1e-12 relative (thousands of ulps,
/// far below any meaningful time difference).
const TIME_MATCH: f64 = 1e-12;

/// A step may end past the stop time by this much, relative: fmpy decides
/// that its last communication point is the stop time with `math.isclose`
/// (1e-9 relative), so it may overshoot by that much.
const STOP_MATCH: f64 = 1e-9;

impl<M: Model> Instance<M> {
    /// A new instance in state `instantiated`, with the default values.
    pub fn new(name: &str, table: Arc<ModelTable>, log: LogSink, logging_on: bool) -> Self {
        Instance {
            name: name.to_owned(),
            core: Snapshot::initial(&table),
            table,
            log,
            logging: LogFilter::at_instantiation(logging_on),
        }
    }

    /// The instance name given at instantiation.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The model's table.
    pub fn table(&self) -> &ModelTable {
        &self.table
    }

    /// Current state.
    pub fn state(&self) -> State {
        self.core.state
    }

    /// Current time (s).
    pub fn time(&self) -> f64 {
        self.core.time
    }

    fn log(&self, status: Status, category: Category, function: Function, message: &str) {
        if self.logging.enabled(category) {
            (self.log)(
                status,
                category.name(),
                &format!("{}: {message}", function.name()),
            );
        }
    }

    /// Logs why `function` is refused and returns fmi2Error, leaving the
    /// instance as it is.
    #[cold]
    pub fn refuse(&self, function: Function, message: &str) -> Status {
        self.log(Status::Error, Category::StatusError, function, message);
        Status::Error
    }

    /// Logs an error, moves to state `error` and returns fmi2Error.
    #[cold]
    fn fail(&mut self, function: Function, message: &str) -> Status {
        self.core.state = State::Error;
        self.refuse(function, message)
    }

    /// Logs why a step was not computed, moves to stepFailed, returns fmi2Discard.
    #[cold]
    fn discard(&mut self, function: Function, message: &str) -> Status {
        self.core.state = State::StepFailed;
        self.log(Status::Discard, Category::StatusDiscard, function, message);
        Status::Discard
    }

    /// Logs a status query the FMU cannot answer and returns fmi2Discard
    /// (section 2.1.3: "fmi2Discard is returned also if the slave is not able
    /// to return the required status information"); the state is unchanged.
    #[cold]
    fn no_information(&self, function: Function, message: &str) -> Status {
        self.log(Status::Discard, Category::StatusDiscard, function, message);
        Status::Discard
    }

    /// Reports a Rust panic caught at the C boundary: state `error`.
    #[cold]
    pub fn panicked(&mut self, function: Function, message: &str) -> Status {
        self.fail(function, &format!("internal error (panic): {message}"))
    }

    /// Under logCalls, logs that `function` returned `status`.
    #[inline]
    pub fn trace_return(&self, function: Function, status: Status) {
        if self.logging.enabled(Category::Calls) {
            let text = format!("returned {status:?} (state {})", self.core.state);
            self.log(status, Category::Calls, function, &text);
        }
    }

    fn trace(&self, function: Function, message: impl FnOnce() -> String) {
        if self.logging.enabled(Category::Calls) {
            self.log(Status::Ok, Category::Calls, function, &message());
        }
    }

    /// fmi2Error (logged, nothing changed) unless the calling sequence
    /// allows `function` in the current state.
    #[inline]
    pub fn enter(&self, function: Function) -> Result<(), Status> {
        calling_sequence::check(function, self.core.state).map_err(|e| self.refuse(function, &e))
    }

    /// An optional function this FMU does not provide (checked against the
    /// calling sequence first).
    pub fn unsupported(&self, function: Function, capability: &str) -> Status {
        if let Err(s) = self.enter(function) {
            return s;
        }
        self.refuse(
            function,
            &format!("not supported: the model description declares {capability}"),
        )
    }

    /// fmi2SetDebugLogging.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        const F: Function = Function::SetDebugLogging;
        if let Err(s) = self.enter(F) {
            return s;
        }
        match self.logging.set(on, categories) {
            Ok(()) => Status::Ok,
            Err(e) => self.refuse(F, &e),
        }
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Status {
        const F: Function = Function::SetupExperiment;
        if let Err(s) = self.enter(F) {
            return s;
        }
        if !start.is_finite() {
            return self.refuse(F, &format!("startTime = {start} is not finite"));
        }
        if let Some(stop) = stop {
            if !(stop.is_finite() && stop >= start) {
                return self.refuse(
                    F,
                    &format!("stopTime = {stop} must be finite and >= startTime = {start}"),
                );
            }
        }
        if let Some(t) = tolerance {
            if !(t.is_finite() && t > 0.0) {
                return self.refuse(F, &format!("tolerance = {t} must be finite and > 0"));
            }
        }
        self.core.start_time = start;
        self.core.stop_time = stop;
        self.core.time = start;
        self.core.last_successful_time = start;
        self.trace(F, || {
            format!("start {start}, stop {stop:?} (steps are exact; tolerance unused)")
        });
        Status::Ok
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.enter(Function::EnterInitializationMode) {
            return s;
        }
        self.core.state = State::InitializationMode;
        Status::Ok
    }

    /// Builds the model from the current parameters unless it is built.
    #[inline]
    fn ensure_model(&mut self, function: Function) -> Result<&M, Status> {
        if self.core.model.is_none() {
            self.build_model(function)?;
        }
        Ok(self.core.model.as_ref().expect("built above"))
    }

    #[cold]
    fn build_model(&mut self, function: Function) -> Result<(), Status> {
        match M::build(&self.core.values, self.core.start_time) {
            Ok(m) => {
                self.core.model = Some(m);
                Ok(())
            }
            Err(e) => Err(self.fail(function, &e)),
        }
    }

    /// fmi2ExitInitializationMode: the model is built here at the latest.
    pub fn exit_initialization_mode(&mut self) -> Status {
        const F: Function = Function::ExitInitializationMode;
        if let Err(s) = self.enter(F) {
            return s;
        }
        if let Err(s) = self.ensure_model(F) {
            return s;
        }
        self.core.state = State::StepComplete;
        Status::Ok
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.enter(Function::Terminate) {
            return s;
        }
        self.core.state = State::Terminated;
        Status::Ok
    }

    /// fmi2Reset: back to the state right after instantiation, default
    /// values (the logging settings are kept).
    pub fn reset(&mut self) -> Status {
        if let Err(s) = self.enter(Function::Reset) {
            return s;
        }
        self.core = Snapshot::initial(&self.table);
        Status::Ok
    }

    /// Where `vr` is, checked to be of type `want`.
    #[inline(always)]
    fn slot(
        &self,
        function: Function,
        vr: ValueReference,
        want: ScalarType,
    ) -> Result<Slot, Status> {
        match self.table.slot(vr) {
            Some(s) if s.scalar_type == want => Ok(s),
            other => Err(self.wrong_slot(function, vr, want, other)),
        }
    }

    #[cold]
    fn wrong_slot(
        &self,
        function: Function,
        vr: ValueReference,
        want: ScalarType,
        slot: Option<Slot>,
    ) -> Status {
        match slot {
            Some(s) => {
                let v = &self.table.info().variables[s.position];
                self.refuse(
                    function,
                    &format!(
                        "value reference {vr} is {} of type {}, not {}",
                        v.name,
                        type_name(v.scalar_type),
                        type_name(want)
                    ),
                )
            }
            None => self.refuse(function, &format!("unknown value reference {vr}")),
        }
    }

    /// The value of an output or calculated parameter. In the error state
    /// without a model (its parameters did not build), values are for
    /// debugging only (FMI 2.0 table condition 7) and read as NaN (Real), 0
    /// or false.
    #[inline(always)]
    fn computed(
        &mut self,
        function: Function,
        vr: ValueReference,
        scalar_type: ScalarType,
    ) -> Result<Value, Status> {
        let Some(model) = &self.core.model else {
            return self.computed_without_model(function, vr, scalar_type);
        };
        match model.compute(vr, &self.core.values) {
            Ok(v) => Ok(v),
            Err(e) => Err(self.refuse(function, &e)),
        }
    }

    #[cold]
    fn computed_without_model(
        &mut self,
        function: Function,
        vr: ValueReference,
        scalar_type: ScalarType,
    ) -> Result<Value, Status> {
        if self.core.state == State::Error {
            return Ok(match scalar_type {
                ScalarType::Real => Value::Real(f64::NAN),
                ScalarType::Integer => Value::Integer(0),
                ScalarType::Boolean => Value::Boolean(false),
            });
        }
        self.build_model(function)?;
        self.computed(function, vr, scalar_type)
    }

    /// Reads the values of `vrs` (all of type `want`) into `out` via `convert`.
    /// On an error the contents of `out` are unspecified, as FMI allows.
    fn get<T>(
        &mut self,
        function: Function,
        vrs: &[ValueReference],
        out: &mut [T],
        want: ScalarType,
        convert: impl Fn(Value) -> T,
    ) -> Status {
        if let Err(s) = self.enter(function) {
            return s;
        }
        for (out, &vr) in out.iter_mut().zip(vrs) {
            let slot = match self.slot(function, vr, want) {
                Ok(s) => s,
                Err(s) => return s,
            };
            let value = match slot.causality {
                Causality::Output | Causality::CalculatedParameter => {
                    match self.computed(function, vr, want) {
                        Ok(v) => v,
                        Err(s) => return s,
                    }
                }
                _ => match self.core.values.get(vr) {
                    Some(v) => v,
                    None => return self.no_value(function, slot),
                },
            };
            *out = convert(value);
        }
        Status::Ok
    }

    #[cold]
    fn no_value(&self, function: Function, slot: Slot) -> Status {
        let name = &self.table.info().variables[slot.position].name;
        self.refuse(function, &format!("{name} has no value"))
    }

    /// fmi2GetReal.
    pub fn get_real(&mut self, vrs: &[ValueReference], out: &mut [f64]) -> Status {
        self.get(Function::GetReal, vrs, out, ScalarType::Real, |v| match v {
            Value::Real(x) => x,
            _ => f64::NAN,
        })
    }

    /// fmi2GetInteger.
    pub fn get_integer(&mut self, vrs: &[ValueReference], out: &mut [i32]) -> Status {
        self.get(
            Function::GetInteger,
            vrs,
            out,
            ScalarType::Integer,
            |v| match v {
                Value::Integer(x) => x,
                _ => 0,
            },
        )
    }

    /// fmi2GetBoolean.
    pub fn get_boolean(&mut self, vrs: &[ValueReference], out: &mut [bool]) -> Status {
        self.get(Function::GetBoolean, vrs, out, ScalarType::Boolean, |v| {
            matches!(v, Value::Boolean(true))
        })
    }

    /// Checks every value first, then stores them all (a refused call changes nothing).
    fn set<T: Copy>(
        &mut self,
        function: Function,
        vrs: &[ValueReference],
        values: &[T],
        want: ScalarType,
        to_value: impl Fn(T) -> Result<Value, String>,
    ) -> Status {
        if let Err(s) = self.enter(function) {
            return s;
        }
        let mut parameters_changed = false;
        for (&vr, &x) in vrs.iter().zip(values) {
            let slot = match self.slot(function, vr, want) {
                Ok(s) => s,
                Err(s) => return s,
            };
            let var = &self.table.info().variables[slot.position];
            match to_value(x) {
                Err(e) => {
                    return self.refuse(
                        function,
                        &format!("{} (value reference {vr}): {e}", var.name),
                    )
                }
                Ok(Value::Real(r)) if var.causality == Causality::Input && !r.is_finite() => {
                    return self.refuse(
                        function,
                        &format!("input {} = {r} is invalid: allowed finite values", var.name),
                    );
                }
                Ok(_) => {}
            }
            if let Err(e) = calling_sequence::may_set(self.core.state, var) {
                return self.refuse(function, &e);
            }
            parameters_changed |= slot.causality == Causality::Parameter;
        }
        for (&vr, &x) in vrs.iter().zip(values) {
            let Ok(v) = to_value(x) else {
                unreachable!("checked above")
            };
            self.core.values.store(vr, v);
        }
        if parameters_changed {
            // Rebuilt from the new values when next needed.
            self.core.model = None;
        }
        Status::Ok
    }

    /// fmi2SetReal.
    pub fn set_real(&mut self, vrs: &[ValueReference], values: &[f64]) -> Status {
        self.set(Function::SetReal, vrs, values, ScalarType::Real, |x| {
            Ok(Value::Real(x))
        })
    }

    /// fmi2SetInteger.
    pub fn set_integer(&mut self, vrs: &[ValueReference], values: &[i32]) -> Status {
        self.set(
            Function::SetInteger,
            vrs,
            values,
            ScalarType::Integer,
            |x| Ok(Value::Integer(x)),
        )
    }

    /// fmi2SetBoolean: values other than fmi2False (0) and fmi2True (1) are refused.
    pub fn set_boolean(&mut self, vrs: &[ValueReference], values: &[i32]) -> Status {
        self.set(
            Function::SetBoolean,
            vrs,
            values,
            ScalarType::Boolean,
            |x| match x {
                0 => Ok(Value::Boolean(false)),
                1 => Ok(Value::Boolean(true)),
                other => Err(format!(
                    "value {other} is not fmi2True (1) or fmi2False (0)"
                )),
            },
        )
    }

    /// fmi2GetString / fmi2SetString: the layer serves no String variables.
    pub fn no_strings(&self, function: Function, vrs: &[ValueReference]) -> Status {
        if let Err(s) = self.enter(function) {
            return s;
        }
        match vrs.first() {
            None => Status::Ok,
            Some(vr) => match self.table.variable(*vr) {
                Some(v) => self.refuse(
                    function,
                    &format!(
                        "value reference {vr} is {} of type {}, not String",
                        v.name,
                        type_name(v.scalar_type)
                    ),
                ),
                None => self.refuse(function, &format!("unknown value reference {vr}")),
            },
        }
    }

    /// fmi2DoStep: exact step over [t, t + h] with the inputs held.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        const F: Function = Function::DoStep;
        if let Err(s) = self.enter(F) {
            return s;
        }
        if !(h.is_finite() && h > 0.0) {
            return self.refuse(
                F,
                &format!("communicationStepSize = {h} is invalid: allowed finite and > 0"),
            );
        }
        if !t.is_finite()
            || (t - self.core.time).abs() > TIME_MATCH * t.abs().max(self.core.time.abs())
        {
            return self.refuse(
                F,
                &format!(
                    "currentCommunicationPoint = {t} does not match the instance time {}",
                    self.core.time
                ),
            );
        }
        if let Some(stop) = self.core.stop_time {
            if t + h > stop + STOP_MATCH * stop.abs().max(h) {
                return self.past_stop(t, h, stop);
            }
        }
        let Some(model) = self.core.model.as_mut() else {
            unreachable!("stepComplete implies a built model")
        };
        match model.do_step(&self.core.values, h) {
            Ok(()) => {
                self.core.time = t + h;
                self.core.last_successful_time = self.core.time;
                Status::Ok
            }
            Err(StepError::Refused(e)) => self.refuse(F, &e),
            Err(StepError::Discard(e)) => self.discard(
                F,
                &format!("{e}; nothing was computed (state stepFailed, last successful time {t})"),
            ),
        }
    }

    #[cold]
    fn past_stop(&mut self, t: f64, h: f64, stop: f64) -> Status {
        self.fail(
            Function::DoStep,
            &format!(
                "the step from {t} by {h} ends at {}, past stopTime = {stop} given to fmi2SetupExperiment (state error: fmi2Reset or fmi2SetFMUstate lead on)",
                t + h
            ),
        )
    }

    /// A copy of everything needed to continue bit-identically (fmi2GetFMUstate).
    pub fn snapshot(&self) -> Result<Snapshot<M>, Status> {
        self.enter(Function::GetFMUstate)?;
        Ok(self.core.clone())
    }

    /// fmi2GetFMUstate into an existing state, reusing its buffers.
    pub fn snapshot_into(&self, target: &mut Snapshot<M>) -> Status {
        if let Err(s) = self.enter(Function::GetFMUstate) {
            return s;
        }
        target.clone_from(&self.core);
        Status::Ok
    }

    /// Parses serialized bytes into a state of this model (fmi2DeSerializeFMUstate).
    pub fn deserialize(&self, bytes: &[u8]) -> Result<Snapshot<M>, Status> {
        const F: Function = Function::DeSerializeFMUstate;
        self.enter(F)?;
        Snapshot::deserialize(&self.table, bytes, Some(&self.core))
            .map_err(|e| self.refuse(F, &format!("refused: {e}")))
    }

    /// fmi2SetFMUstate: the instance continues from `snapshot`, in its mode
    /// (allowed in every state, the error state included: section 2.1.3).
    pub fn restore(&mut self, snapshot: &Snapshot<M>) -> Status {
        const F: Function = Function::SetFMUstate;
        if let Err(s) = self.enter(F) {
            return s;
        }
        self.core.clone_from(snapshot);
        let (time, state) = (self.core.time, self.core.state);
        self.trace(F, || format!("restored to t = {time} in state {state}"));
        Status::Ok
    }

    /// fmi2GetDirectionalDerivative: dv_unknown = J dv_known with
    /// J_ij = ∂unknown_i/∂known_j, unknowns outputs and knowns inputs.
    pub fn directional_derivative(
        &mut self,
        unknowns: &[ValueReference],
        knowns: &[ValueReference],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Status {
        const F: Function = Function::GetDirectionalDerivative;
        if let Err(s) = self.enter(F) {
            return s;
        }
        let table = Arc::clone(&self.table);
        let check = |vr: ValueReference, want: Causality, role: &str| -> Result<(), String> {
            match table.slot(vr) {
                None => Err(format!("unknown value reference {vr}")),
                Some(s) if s.causality == want && s.scalar_type == ScalarType::Real => Ok(()),
                Some(s) => Err(format!(
                    "{} (value reference {vr}) cannot be {role}: {role}s must be Real {}s",
                    table.info().variables[s.position].name,
                    if want == Causality::Output {
                        "output"
                    } else {
                        "input"
                    }
                )),
            }
        };
        for &vr in unknowns {
            if let Err(e) = check(vr, Causality::Output, "unknown") {
                return self.refuse(F, &e);
            }
        }
        for (&vr, dv) in knowns.iter().zip(dv_known) {
            if let Err(e) = check(vr, Causality::Input, "known") {
                return self.refuse(F, &e);
            }
            if !dv.is_finite() {
                return self.refuse(
                    F,
                    &format!("seed {dv} for value reference {vr} is not finite"),
                );
            }
        }
        if self.core.model.is_none() && self.core.state == State::Error {
            // As for the getters: for debugging only, without a model, NaN.
            dv_unknown.fill(f64::NAN);
            return Status::Ok;
        }
        let model = match self.ensure_model(F) {
            Ok(m) => m,
            Err(s) => return s,
        };
        let mut result = Ok(());
        for (out, &u) in dv_unknown.iter_mut().zip(unknowns) {
            let mut sum = 0.0;
            for (&k, &dv) in knowns.iter().zip(dv_known) {
                match model.partial_derivative(u, k) {
                    Ok(j) => sum += j * dv,
                    Err(e) => {
                        result = Err(e);
                        break;
                    }
                }
            }
            *out = sum;
        }
        match result {
            Ok(()) => Status::Ok,
            Err(e) => self.refuse(F, &e),
        }
    }

    /// The status kind `kind`, or fmi2Error for a value that is none.
    fn status_kind(&self, function: Function, kind: i32) -> Result<StatusKind, Status> {
        StatusKind::from_raw(kind).ok_or_else(|| {
            self.refuse(
                function,
                &format!("{kind} is not an fmi2StatusKind (0 to 3)"),
            )
        })
    }

    /// fmi2GetStatus: fmi2DoStepStatus and fmi2PendingStatus exist only for
    /// asynchronous steps, which this FMU never runs: fmi2Discard.
    pub fn get_status(&self, kind: i32) -> Status {
        const F: Function = Function::GetStatus;
        if let Err(s) = self.enter(F) {
            return s;
        }
        match self.status_kind(F, kind) {
            Ok(k) => self.no_information(
                F,
                &format!(
                    "{} is not available: fmi2DoStep never returns fmi2Pending",
                    k.name()
                ),
            ),
            Err(s) => s,
        }
    }

    /// fmi2GetRealStatus: fmi2LastSuccessfulTime; other kinds fmi2Discard.
    pub fn get_real_status(&self, kind: i32) -> Result<f64, Status> {
        const F: Function = Function::GetRealStatus;
        self.enter(F)?;
        match self.status_kind(F, kind)? {
            StatusKind::LastSuccessfulTime => Ok(self.core.last_successful_time),
            k => Err(self.no_information(
                F,
                &format!(
                    "{} is not a Real status (only fmi2LastSuccessfulTime is)",
                    k.name()
                ),
            )),
        }
    }

    /// fmi2GetBooleanStatus: fmi2Terminated (false: the model never asks to
    /// stop); other kinds fmi2Discard.
    pub fn get_boolean_status(&self, kind: i32) -> Result<bool, Status> {
        const F: Function = Function::GetBooleanStatus;
        self.enter(F)?;
        match self.status_kind(F, kind)? {
            StatusKind::Terminated => Ok(false),
            k => Err(self.no_information(
                F,
                &format!(
                    "{} is not a Boolean status (only fmi2Terminated is)",
                    k.name()
                ),
            )),
        }
    }

    /// fmi2GetIntegerStatus (the standard defines no Integer status) and
    /// fmi2GetStringStatus (fmi2PendingStatus exists only for asynchronous
    /// steps): fmi2Discard.
    pub fn no_status(&self, function: Function, kind: i32) -> Status {
        if let Err(s) = self.enter(function) {
            return s;
        }
        match self.status_kind(function, kind) {
            Ok(k) => self.no_information(
                function,
                &format!("{} is not available from {}", k.name(), function.name()),
            ),
            Err(s) => s,
        }
    }
}
