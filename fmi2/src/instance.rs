//! One FMU instance: the FMI 2.0 co-simulation state machine around a [`Model`],
//! in safe Rust. The C ABI in [`crate::ffi`] only converts arguments.

use std::fmt;

use crate::model::{type_name, Model, Slot};
use crate::snapshot::Snapshot;
use crate::variables::{
    Causality, Initial, ScalarType, Value, ValueReference, Variability, LOG_CATEGORIES,
};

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

/// States of the FMI 2.0 co-simulation state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode,
    /// Ready for fmi2DoStep.
    StepComplete,
    /// A step failed (never entered: steps either succeed or error).
    StepFailed,
    /// A step was cancelled (never entered: steps are synchronous).
    StepCanceled,
    /// After fmi2Terminate.
    Terminated,
    /// After a call returned fmi2Error because of the model.
    Error,
}

impl fmt::Display for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            State::Instantiated => "instantiated",
            State::InitializationMode => "initializationMode",
            State::StepComplete => "stepComplete",
            State::StepFailed => "stepFailed",
            State::StepCanceled => "stepCanceled",
            State::Terminated => "terminated",
            State::Error => "error",
        })
    }
}

use State as S;

/// States in which the getters (and other diagnostics) may be called.
const GET_STATES: &[State] = &[
    S::InitializationMode,
    S::StepComplete,
    S::StepFailed,
    S::StepCanceled,
    S::Terminated,
    S::Error,
];
/// States in which a setter may be called (the variable decides further).
const SET_STATES: &[State] = &[S::Instantiated, S::InitializationMode, S::StepComplete];
/// States from which fmi2Reset and fmi2FreeInstance are allowed.
const RESET_STATES: &[State] = &[
    S::Instantiated,
    S::InitializationMode,
    S::StepComplete,
    S::StepFailed,
    S::StepCanceled,
    S::Terminated,
    S::Error,
];
/// States in which an FMU state may be taken, freed or serialized (all).
const SNAPSHOT_STATES: &[State] = RESET_STATES;
/// States into which an FMU state may be restored (not after an error).
const RESTORE_STATES: &[State] = &[
    S::Instantiated,
    S::InitializationMode,
    S::StepComplete,
    S::StepFailed,
    S::StepCanceled,
    S::Terminated,
];
/// States in which directional derivatives may be asked for (they need the
/// model, which an instance in the error state may not have).
const DERIVATIVE_STATES: &[State] = &[
    S::InitializationMode,
    S::StepComplete,
    S::StepFailed,
    S::StepCanceled,
    S::Terminated,
];

/// States in which the co-simulation status queries may be called.
const STATUS_STATES: &[State] = &[
    S::StepComplete,
    S::StepFailed,
    S::StepCanceled,
    S::Terminated,
    S::Error,
];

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
}

/// Receives (status, category, message) for the importer's logger.
pub type LogSink = Box<dyn Fn(Status, &str, &str) + Send>;

/// A model instance with its state machine, values and logger.
pub struct Instance<M: Model> {
    name: String,
    log: LogSink,
    debug_logging: bool,
    /// Everything an FMU state restores: held as a [`Snapshot`], so that a
    /// snapshot is complete by construction.
    core: Snapshot<M>,
}

/// The communication point a master passes may differ from the instance's
/// time by the rounding of t + h: allow 1e-12 relative (thousands of ulps,
/// far below any meaningful time difference).
const TIME_MATCH: f64 = 1e-12;

impl<M: Model> Instance<M> {
    /// A new instance in state `instantiated`, with the default values.
    pub fn new(name: &str, log: LogSink, debug_logging: bool) -> Self {
        Instance {
            name: name.to_owned(),
            log,
            debug_logging,
            core: Snapshot::initial(),
        }
    }

    /// The instance name given at instantiation.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Current state.
    pub fn state(&self) -> State {
        self.core.state
    }

    /// Current time (s).
    pub fn time(&self) -> f64 {
        self.core.time
    }

    /// Logs an error and returns fmi2Error, leaving the state as it is.
    pub fn refuse(&self, func: &str, message: &str) -> Status {
        (self.log)(
            Status::Error,
            "logStatusError",
            &format!("{func}: {message}"),
        );
        Status::Error
    }

    /// Logs an error, moves to state `error` and returns fmi2Error.
    fn fail(&mut self, func: &str, message: &str) -> Status {
        self.core.state = State::Error;
        self.refuse(func, message)
    }

    /// Reports a Rust panic caught at the C boundary: state `error`.
    pub fn panicked(&mut self, func: &str, message: &str) -> Status {
        self.fail(func, &format!("internal error (panic): {message}"))
    }

    /// With debug logging on, logs that `func` returned `status` (category logCalls).
    #[inline]
    pub fn trace_return(&self, func: &str, status: Status) {
        if self.debug_logging {
            let text = format!("{func} returned {status:?} (state {})", self.core.state);
            (self.log)(status, "logCalls", &text);
        }
    }

    fn trace(&self, func: &str, message: impl FnOnce() -> String) {
        if self.debug_logging {
            (self.log)(Status::Ok, "logCalls", &format!("{func}: {}", message()));
        }
    }

    /// fmi2Error, unless the call is allowed in the current state.
    #[inline]
    fn expect_state(&self, func: &str, allowed: &[State]) -> Result<(), Status> {
        if allowed.contains(&self.core.state) {
            Ok(())
        } else {
            let list: Vec<String> = allowed.iter().map(|s| s.to_string()).collect();
            Err(self.refuse(
                func,
                &format!(
                    "illegal call sequence: not allowed in state {} (allowed in: {})",
                    self.core.state,
                    list.join(", ")
                ),
            ))
        }
    }

    /// An optional function this FMU does not provide.
    pub fn unsupported(&self, func: &str, capability: &str) -> Status {
        self.refuse(
            func,
            &format!("not supported: the model description declares {capability}=\"false\""),
        )
    }

    /// fmi2SetDebugLogging.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        for c in categories {
            if !LOG_CATEGORIES.iter().any(|(name, _)| name == c) {
                let known: Vec<&str> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
                return self.refuse(
                    "fmi2SetDebugLogging",
                    &format!("unknown log category \"{c}\" (known: {})", known.join(", ")),
                );
            }
        }
        self.debug_logging = on;
        Status::Ok
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Status {
        const F: &str = "fmi2SetupExperiment";
        if let Err(s) = self.expect_state(F, &[S::Instantiated]) {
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
        self.core.time = start;
        self.core.last_successful_time = start;
        self.trace(F, || {
            format!("start {start}, stop {stop:?} (steps are exact; tolerance unused)")
        });
        Status::Ok
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.expect_state("fmi2EnterInitializationMode", &[S::Instantiated]) {
            return s;
        }
        self.core.state = State::InitializationMode;
        Status::Ok
    }

    /// Builds the model from the current parameters unless it is built.
    #[inline]
    fn ensure_model(&mut self, func: &str) -> Result<(), Status> {
        if self.core.model.is_none() {
            self.build_model(func)
        } else {
            Ok(())
        }
    }

    #[cold]
    fn build_model(&mut self, func: &str) -> Result<(), Status> {
        match M::build(&self.core.values, self.core.start_time) {
            Ok(m) => {
                self.core.model = Some(m);
                Ok(())
            }
            Err(e) => Err(self.fail(func, &e)),
        }
    }

    /// fmi2ExitInitializationMode: the model is built here at the latest.
    pub fn exit_initialization_mode(&mut self) -> Status {
        const F: &str = "fmi2ExitInitializationMode";
        if let Err(s) = self.expect_state(F, &[S::InitializationMode]) {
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
        if let Err(s) = self.expect_state("fmi2Terminate", &[S::StepComplete, S::StepFailed]) {
            return s;
        }
        self.core.state = State::Terminated;
        Status::Ok
    }

    /// fmi2Reset: back to the state right after instantiation, default values.
    pub fn reset(&mut self) -> Status {
        if let Err(s) = self.expect_state("fmi2Reset", RESET_STATES) {
            return s;
        }
        self.core = Snapshot::initial();
        Status::Ok
    }

    /// Where `vr` is, checked to be of type `want`.
    #[inline]
    fn slot(&self, func: &str, vr: ValueReference, want: ScalarType) -> Result<Slot, Status> {
        match self.core.values.slot(vr) {
            Some(s) if s.scalar_type == want => Ok(s),
            Some(s) => {
                let v = &M::info().variables[s.position];
                Err(self.refuse(
                    func,
                    &format!(
                        "value reference {vr} is {} of type {}, not {}",
                        v.name,
                        type_name(v.scalar_type),
                        type_name(want)
                    ),
                ))
            }
            None => Err(self.refuse(func, &format!("unknown value reference {vr}"))),
        }
    }

    /// Reads the values of `vrs` (all of type `want`) into `out` via `convert`.
    /// On an error the contents of `out` are unspecified, as FMI allows.
    fn get<T>(
        &mut self,
        func: &str,
        vrs: &[ValueReference],
        out: &mut [T],
        want: ScalarType,
        convert: impl Fn(Value) -> T,
    ) -> Status {
        if let Err(s) = self.expect_state(func, GET_STATES) {
            return s;
        }
        for (out, &vr) in out.iter_mut().zip(vrs) {
            let slot = match self.slot(func, vr, want) {
                Ok(s) => s,
                Err(s) => return s,
            };
            let value = match slot.causality {
                Causality::Output | Causality::CalculatedParameter => {
                    if let Err(s) = self.ensure_model(func) {
                        return s;
                    }
                    let Some(m) = &self.core.model else {
                        unreachable!("built above")
                    };
                    match m.compute(vr, &self.core.values) {
                        Ok(v) => v,
                        Err(e) => return self.refuse(func, &e),
                    }
                }
                _ => match self.core.values.get(vr) {
                    Some(v) => v,
                    None => {
                        let name = &M::info().variables[slot.position].name;
                        return self.refuse(func, &format!("{name} has no value"));
                    }
                },
            };
            *out = convert(value);
        }
        Status::Ok
    }

    /// fmi2GetReal.
    pub fn get_real(&mut self, vrs: &[ValueReference], out: &mut [f64]) -> Status {
        self.get("fmi2GetReal", vrs, out, ScalarType::Real, |v| match v {
            Value::Real(x) => x,
            _ => f64::NAN,
        })
    }

    /// fmi2GetInteger.
    pub fn get_integer(&mut self, vrs: &[ValueReference], out: &mut [i32]) -> Status {
        self.get(
            "fmi2GetInteger",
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
        self.get("fmi2GetBoolean", vrs, out, ScalarType::Boolean, |v| {
            matches!(v, Value::Boolean(true))
        })
    }

    /// Why the variable at table position `i` cannot be set now, if it cannot.
    fn settable(&self, i: usize) -> Result<(), String> {
        let v = &M::info().variables[i];
        let allowed = match (self.core.state, v.causality) {
            (
                _,
                Causality::Output
                | Causality::CalculatedParameter
                | Causality::Local
                | Causality::Independent,
            ) => false,
            (S::Instantiated, Causality::Input) => true,
            (S::Instantiated, _) => {
                v.variability != Variability::Constant
                    && matches!(v.initial, Some(Initial::Exact | Initial::Approx))
            }
            (S::InitializationMode, Causality::Input) => true,
            (S::InitializationMode, _) => {
                v.variability != Variability::Constant && v.initial == Some(Initial::Exact)
            }
            (S::StepComplete, Causality::Input) => true,
            _ => false,
        };
        if allowed {
            Ok(())
        } else {
            Err(format!(
                "{} ({:?}, {:?}) cannot be set in state {}",
                v.name, v.causality, v.variability, self.core.state
            ))
        }
    }

    /// Checks every value first, then stores them all (a refused call changes nothing).
    fn set<T: Copy>(
        &mut self,
        func: &str,
        vrs: &[ValueReference],
        values: &[T],
        want: ScalarType,
        to_value: impl Fn(T) -> Result<Value, String>,
    ) -> Status {
        if let Err(s) = self.expect_state(func, SET_STATES) {
            return s;
        }
        let info = M::info();
        for (&vr, &x) in vrs.iter().zip(values) {
            let i = match self.slot(func, vr, want) {
                Ok(s) => s.position,
                Err(s) => return s,
            };
            let var = &info.variables[i];
            match to_value(x) {
                Err(e) => {
                    return self.refuse(func, &format!("{} (value reference {vr}): {e}", var.name))
                }
                Ok(Value::Real(r)) if var.causality == Causality::Input && !r.is_finite() => {
                    return self.refuse(
                        func,
                        &format!("input {} = {r} is invalid: allowed finite values", var.name),
                    );
                }
                Ok(_) => {}
            }
            if let Err(e) = self.settable(i) {
                return self.refuse(func, &e);
            }
        }
        let mut parameters_changed = false;
        for (&vr, &x) in vrs.iter().zip(values) {
            let (Some(slot), Ok(v)) = (self.core.values.slot(vr), to_value(x)) else {
                unreachable!("checked above")
            };
            parameters_changed |= slot.causality == Causality::Parameter;
            self.core.values.store(slot.position, v);
        }
        if parameters_changed {
            // Rebuilt from the new values when next needed.
            self.core.model = None;
        }
        Status::Ok
    }

    /// fmi2SetReal.
    pub fn set_real(&mut self, vrs: &[ValueReference], values: &[f64]) -> Status {
        self.set("fmi2SetReal", vrs, values, ScalarType::Real, |x| {
            Ok(Value::Real(x))
        })
    }

    /// fmi2SetInteger.
    pub fn set_integer(&mut self, vrs: &[ValueReference], values: &[i32]) -> Status {
        self.set("fmi2SetInteger", vrs, values, ScalarType::Integer, |x| {
            Ok(Value::Integer(x))
        })
    }

    /// fmi2SetBoolean: values other than fmi2False (0) and fmi2True (1) are refused.
    pub fn set_boolean(&mut self, vrs: &[ValueReference], values: &[i32]) -> Status {
        self.set(
            "fmi2SetBoolean",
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
    pub fn no_strings(&self, func: &str, vrs: &[ValueReference]) -> Status {
        let allowed = if func == "fmi2GetString" {
            GET_STATES
        } else {
            SET_STATES
        };
        if let Err(s) = self.expect_state(func, allowed) {
            return s;
        }
        match vrs.first() {
            None => Status::Ok,
            Some(vr) => match M::info().variable(*vr) {
                Some(v) => self.refuse(
                    func,
                    &format!(
                        "value reference {vr} is {} of type {}, not String",
                        v.name,
                        type_name(v.scalar_type)
                    ),
                ),
                None => self.refuse(func, &format!("unknown value reference {vr}")),
            },
        }
    }

    /// fmi2DoStep: exact step over [t, t + h] with the inputs held.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        const F: &str = "fmi2DoStep";
        if let Err(s) = self.expect_state(F, &[S::StepComplete]) {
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
        let Some(model) = self.core.model.as_mut() else {
            unreachable!("stepComplete implies a built model")
        };
        match model.do_step(&self.core.values, h) {
            Ok(()) => {
                self.core.time = t + h;
                self.core.last_successful_time = self.core.time;
                Status::Ok
            }
            Err(e) => self.fail(F, &e),
        }
    }

    /// A copy of everything needed to continue bit-identically (fmi2GetFMUstate).
    pub fn snapshot(&self, func: &str) -> Result<Snapshot<M>, Status> {
        self.expect_state(func, SNAPSHOT_STATES)?;
        Ok(self.core.clone())
    }

    /// Checks that an FMU state function may be called now.
    pub fn allow_snapshot_call(&self, func: &str) -> Result<(), Status> {
        self.expect_state(func, SNAPSHOT_STATES)
    }

    /// fmi2SetFMUstate: the instance continues from `snapshot`, in its mode.
    pub fn restore(&mut self, snapshot: &Snapshot<M>) -> Status {
        const F: &str = "fmi2SetFMUstate";
        if let Err(s) = self.expect_state(F, RESTORE_STATES) {
            return s;
        }
        self.core = snapshot.clone();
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
        const F: &str = "fmi2GetDirectionalDerivative";
        if let Err(s) = self.expect_state(F, DERIVATIVE_STATES) {
            return s;
        }
        let info = M::info();
        let check = |vr: ValueReference, want: Causality, role: &str| -> Result<(), String> {
            match self.core.values.slot(vr) {
                None => Err(format!("unknown value reference {vr}")),
                Some(s) if s.causality == want && s.scalar_type == ScalarType::Real => Ok(()),
                Some(s) => Err(format!(
                    "{} (value reference {vr}) cannot be {role}: {role}s must be Real {}s",
                    info.variables[s.position].name,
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
        if let Err(s) = self.ensure_model(F) {
            return s;
        }
        let Some(model) = &self.core.model else {
            unreachable!("built above")
        };
        for (out, &u) in dv_unknown.iter_mut().zip(unknowns) {
            let mut sum = 0.0;
            for (&k, &dv) in knowns.iter().zip(dv_known) {
                match model.partial_derivative(u, k) {
                    Ok(j) => sum += j * dv,
                    Err(e) => return self.refuse(F, &e),
                }
            }
            *out = sum;
        }
        Status::Ok
    }

    /// fmi2GetStatus: steps are synchronous, so there is never a pending status.
    pub fn get_status(&self, kind: i32) -> Status {
        const F: &str = "fmi2GetStatus";
        if let Err(s) = self.expect_state(F, STATUS_STATES) {
            return s;
        }
        self.refuse(
            F,
            &format!("no status of kind {kind}: fmi2DoStep never returns fmi2Pending"),
        )
    }

    /// fmi2GetRealStatus: fmi2LastSuccessfulTime.
    pub fn get_real_status(&self, kind: i32) -> Result<f64, Status> {
        const F: &str = "fmi2GetRealStatus";
        self.expect_state(F, STATUS_STATES)?;
        match StatusKind::from_raw(kind) {
            Some(StatusKind::LastSuccessfulTime) => Ok(self.core.last_successful_time),
            _ => Err(self.refuse(
                F,
                &format!("status kind {kind} is not fmi2LastSuccessfulTime (2)"),
            )),
        }
    }

    /// fmi2GetBooleanStatus: fmi2Terminated (the model never asks to stop).
    pub fn get_boolean_status(&self, kind: i32) -> Result<bool, Status> {
        const F: &str = "fmi2GetBooleanStatus";
        self.expect_state(F, STATUS_STATES)?;
        match StatusKind::from_raw(kind) {
            Some(StatusKind::Terminated) => Ok(false),
            _ => Err(self.refuse(F, &format!("status kind {kind} is not fmi2Terminated (3)"))),
        }
    }

    /// fmi2GetIntegerStatus / fmi2GetStringStatus: no such status is defined for this FMU.
    pub fn no_status(&self, func: &str, kind: i32) -> Status {
        if let Err(s) = self.expect_state(func, STATUS_STATES) {
            return s;
        }
        self.refuse(func, &format!("no status of kind {kind} is provided"))
    }
}
