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
//! | a step the model takes but reports on ([`StepOutcome::warning`]; also fmi2CompletedIntegratorStep) | fmi2Warning, the report logged | the step is taken |
//! | a step the model refuses for its arguments ([`StepError::Refused`]) | fmi2Error | unchanged |
//! | a step the model cannot compute ([`StepError::Discard`]) | fmi2Discard | stepFailed (nothing computed; fmi2LastSuccessfulTime is the step's start) |
//! | a step past the stop time given to fmi2SetupExperiment | fmi2Error | error (as FMI 2.0 section 2.1.6 requires) |
//! | parameters the model cannot be built from | fmi2Error | error |
//! | a panic in the model (a bug) | fmi2Error | error |
//!
//! From the error state, fmi2Reset or fmi2SetFMUstate with a state taken
//! before lead on (section 2.1.3).

use std::path::PathBuf;
use std::sync::Arc;

use crate::calling_sequence::{self, Function, Interface, State};
use fmi_core::{
    type_name, Category, Causality, Element, EventUpdate, LogFilter, LogSink, Model, ModelTable,
    ScalarType, Slot, Status, StepError, StepOutcome, Value, ValueReference, Variable,
};

/// What an FMU state of this layer holds: the core's snapshot with FMI 2.0's modes.
pub type Snapshot<M> = fmi_core::Snapshot<M, State>;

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

/// fmi2EventInfo, as fmi2NewDiscreteStates returns it: the model's
/// [`EventUpdate`] (newDiscreteStatesNeeded is its
/// `discrete_states_need_update`).
pub type EventInfo = EventUpdate;

/// The FMI 2.0 types with their C representation in the layer's getters
/// and setters.
pub trait Fmi2Type: Sized {
    /// The table's type.
    const TYPE: ScalarType;
    /// Whether it is Real (read through [`Model::compute_real`]).
    const REAL: bool = false;
    /// The C value of a Real (only called when [`Fmi2Type::REAL`]).
    fn from_real(_x: f64) -> Self {
        unreachable!("only Reals are read as Reals")
    }
    /// The table value of a C value, or why it is none.
    fn to_value(&self) -> Result<Value, String>;
    /// The C value of a table value.
    fn from_value(v: &Value) -> Self;
}

impl Fmi2Type for f64 {
    const TYPE: ScalarType = ScalarType::Float64;
    const REAL: bool = true;
    fn from_real(x: f64) -> Self {
        x
    }
    fn to_value(&self) -> Result<Value, String> {
        Ok(Value::Float64(*self))
    }
    fn from_value(v: &Value) -> Self {
        match v {
            Value::Float64(x) => *x,
            _ => f64::NAN,
        }
    }
}

impl Fmi2Type for i32 {
    const TYPE: ScalarType = ScalarType::Int32;
    fn to_value(&self) -> Result<Value, String> {
        Ok(Value::Int32(*self))
    }
    fn from_value(v: &Value) -> Self {
        match v {
            Value::Int32(x) => *x,
            _ => 0,
        }
    }
}

/// fmi2Boolean as the importer passes it: fmi2True (1) or fmi2False (0).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Boolean(pub i32);

impl Fmi2Type for Boolean {
    const TYPE: ScalarType = ScalarType::Boolean;
    fn to_value(&self) -> Result<Value, String> {
        match self.0 {
            0 => Ok(Value::Boolean(false)),
            1 => Ok(Value::Boolean(true)),
            other => Err(format!(
                "value {other} is not fmi2True (1) or fmi2False (0)"
            )),
        }
    }
    fn from_value(v: &Value) -> Self {
        Boolean(i32::from(matches!(v, Value::Boolean(true))))
    }
}

impl Fmi2Type for String {
    const TYPE: ScalarType = ScalarType::String;
    fn to_value(&self) -> Result<Value, String> {
        Ok(Value::String(self.clone()))
    }
    fn from_value(v: &Value) -> Self {
        match v {
            Value::String(s) => s.clone(),
            _ => String::new(),
        }
    }
}

/// A model instance with its state machine, values and logger.
pub struct Instance<M: Model> {
    name: String,
    table: Arc<ModelTable>,
    /// The FMU's unpacked `resources/` folder, from fmi2Instantiate's
    /// fmuResourceLocation (a `file:` URI).
    resources: Option<PathBuf>,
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
    /// A new instance of `interface` in state `instantiated`, with the
    /// default values; `resources` the FMU's unpacked `resources/` folder.
    pub fn new(
        name: &str,
        table: Arc<ModelTable>,
        log: LogSink,
        logging_on: bool,
        interface: Interface,
        resources: Option<PathBuf>,
    ) -> Self {
        Instance {
            name: name.to_owned(),
            resources,
            core: Snapshot::initial(&table, interface),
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

    /// The interface the instance was created for.
    pub fn interface(&self) -> Interface {
        self.core.interface
    }

    /// Current time (s).
    pub fn time(&self) -> f64 {
        self.core.values.time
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
        calling_sequence::check(function, self.core.interface, self.core.state)
            .map_err(|e| self.refuse(function, &e))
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
        if let Err(e) = fmi_core::experiment::check(tolerance, start, stop) {
            return self.refuse(F, &e);
        }
        self.core.start_experiment(start, stop);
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
        let context = self.core.context(self.resources.as_ref());
        match M::build(&self.core.values, &context) {
            Ok(m) => {
                self.core.model = Some(m);
                Ok(())
            }
            Err(e) => Err(self.fail(function, &e)),
        }
    }

    /// fmi2ExitInitializationMode: the model is built here at the latest;
    /// Co-Simulation goes on to stepComplete, Model Exchange to eventMode.
    pub fn exit_initialization_mode(&mut self) -> Status {
        const F: Function = Function::ExitInitializationMode;
        if let Err(s) = self.enter(F) {
            return s;
        }
        if let Err(s) = self.ensure_model(F) {
            return s;
        }
        if self.core.interface == Interface::CoSimulation {
            // Co-Simulation runs the initial event iteration that a Model
            // Exchange importer runs with fmi2NewDiscreteStates.
            let model = self.core.model.as_mut().expect("built above");
            match fmi_core::integrate::initialize(model, &mut self.core.values) {
                Ok(terminate) => self.core.terminated = terminate,
                Err(e) => return self.fail(F, &e),
            }
        }
        self.core.state = match self.core.interface {
            Interface::CoSimulation => State::StepComplete,
            Interface::ModelExchange => State::EventMode,
        };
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
        self.core = Snapshot::initial(&self.table, self.core.interface);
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
            Some(s) if s.scalar_type.fmi2_name().is_none() => {
                let v = &self.table.info().variables[s.position];
                self.refuse(
                    function,
                    &format!(
                        "value reference {vr} is {} of type {}, which FMI 2.0 does not have (it is served by the FMI 3.0 FMU)",
                        v.element_name(s.element),
                        s.scalar_type.name()
                    ),
                )
            }
            Some(s) => {
                let v = &self.table.info().variables[s.position];
                self.refuse(
                    function,
                    &format!(
                        "value reference {vr} is {} of type {}, not {}",
                        v.element_name(s.element),
                        type_name(v.scalar_type),
                        type_name(want)
                    ),
                )
            }
            None => self.refuse(function, &format!("unknown value reference {vr}")),
        }
    }

    /// The value of a variable the model computes. In the error state
    /// without a model (its parameters did not build), values are for
    /// debugging only (FMI 2.0 table condition 7) and read as NaN (Real), 0,
    /// false or "".
    #[inline(always)]
    fn computed(
        &mut self,
        function: Function,
        variable: Element,
        scalar_type: ScalarType,
    ) -> Result<Value, Status> {
        let Some(model) = &self.core.model else {
            return self.computed_without_model(function, variable, scalar_type);
        };
        match model.compute(variable, &self.core.values) {
            Ok(Value::Float64(x)) if !x.is_finite() => Err(self.not_finite(function, variable, x)),
            Ok(v) => Ok(v),
            Err(e) => Err(self.refuse(function, &e)),
        }
    }

    /// [`Instance::computed`] of a Real, on the getters' fast path.
    #[inline(always)]
    fn computed_real(&mut self, function: Function, variable: Element) -> Result<f64, Status> {
        let Some(model) = &self.core.model else {
            return match self.computed_without_model(function, variable, ScalarType::Float64)? {
                Value::Float64(x) => Ok(x),
                _ => Ok(f64::NAN),
            };
        };
        match model.compute_real(variable, &self.core.values) {
            Ok(x) if x.is_finite() => Ok(x),
            Ok(x) => Err(self.not_finite(function, variable, x)),
            Err(e) => Err(self.refuse(function, &e)),
        }
    }

    /// A computed value that overflowed (Model Exchange: a state the
    /// importer set too large): fmi2Discard, as for a model not defined at
    /// that state (FMI 2.0 section 3.2.2: the integrator reduces its step).
    #[cold]
    fn not_finite(&self, function: Function, (vr, k): Element, x: f64) -> Status {
        let name = self
            .table
            .slot(vr)
            .map(|s| self.table.info().variables[s.position].element_name(k))
            .unwrap_or_default();
        self.log(
            Status::Discard,
            Category::StatusDiscard,
            function,
            &format!("{name} = {x} at the current state: the state is too large for the model"),
        );
        Status::Discard
    }

    /// The value reference of `slot`'s row, with the element.
    #[inline(always)]
    fn element(&self, slot: Slot) -> Element {
        (slot.row, slot.element)
    }

    #[cold]
    fn computed_without_model(
        &mut self,
        function: Function,
        variable: Element,
        scalar_type: ScalarType,
    ) -> Result<Value, Status> {
        if self.core.state == State::Error {
            return Ok(scalar_type.unknown());
        }
        self.build_model(function)?;
        self.computed(function, variable, scalar_type)
    }

    /// fmi2Get{Real, Integer, Boolean, String}: the values of `vrs` into
    /// `out`. Parameters and inputs are read from the store, every other
    /// variable from the model. On an error the contents of `out` are
    /// unspecified, as FMI allows.
    pub fn get<T: Fmi2Type>(
        &mut self,
        function: Function,
        vrs: &[ValueReference],
        out: &mut [T],
    ) -> Status {
        match self.enter(function) {
            Ok(()) => self.get_entered(function, vrs, out),
            Err(s) => s,
        }
    }

    /// [`Instance::get`] once the calling sequence has allowed `function`
    /// (the C entry point checks it before its arguments).
    #[inline]
    pub(crate) fn get_entered<T: Fmi2Type>(
        &mut self,
        function: Function,
        vrs: &[ValueReference],
        out: &mut [T],
    ) -> Status {
        for (out, &vr) in out.iter_mut().zip(vrs) {
            let slot = match self.slot(function, vr, T::TYPE) {
                Ok(s) => s,
                Err(s) => return s,
            };
            *out = match slot.causality {
                Causality::Parameter | Causality::Input => match self.core.values.get(vr) {
                    Some(v) => T::from_value(&v),
                    None => return self.no_value(function, slot),
                },
                _ if T::REAL => match self.computed_real(function, self.element(slot)) {
                    Ok(x) => T::from_real(x),
                    Err(s) => return s,
                },
                _ => match self.computed(function, self.element(slot), T::TYPE) {
                    Ok(v) => T::from_value(&v),
                    Err(s) => return s,
                },
            };
        }
        Status::Ok
    }

    #[cold]
    fn no_value(&self, function: Function, slot: Slot) -> Status {
        let name = self.table.info().variables[slot.position].element_name(slot.element);
        self.refuse(function, &format!("{name} has no value"))
    }

    /// fmi2GetReal.
    pub fn get_real(&mut self, vrs: &[ValueReference], out: &mut [f64]) -> Status {
        self.get(Function::GetReal, vrs, out)
    }

    /// fmi2GetInteger.
    pub fn get_integer(&mut self, vrs: &[ValueReference], out: &mut [i32]) -> Status {
        self.get(Function::GetInteger, vrs, out)
    }

    /// fmi2GetBoolean.
    pub fn get_boolean(&mut self, vrs: &[ValueReference], out: &mut [bool]) -> Status {
        let mut raw = vec![Boolean(0); out.len()];
        let status = self.get(Function::GetBoolean, vrs, &mut raw);
        for (o, b) in out.iter_mut().zip(raw) {
            *o = b.0 != 0;
        }
        status
    }

    /// fmi2GetString.
    pub fn get_string(&mut self, vrs: &[ValueReference], out: &mut [String]) -> Status {
        self.get(Function::GetString, vrs, out)
    }

    /// fmi2Set{Real, Integer, Boolean, String}: checks every value first,
    /// then stores them all (a refused call changes nothing). Continuous
    /// states go into the model's state vector; a tunable parameter set
    /// during the run reaches the model through [`Model::tune`] (its
    /// refusal restores the old values).
    pub fn set<T: Fmi2Type>(
        &mut self,
        function: Function,
        vrs: &[ValueReference],
        values: &[T],
    ) -> Status {
        if let Err(s) = self.enter(function) {
            return s;
        }
        let mut parameters_changed = false;
        let mut states_changed = false;
        for (&vr, x) in vrs.iter().zip(values) {
            let slot = match self.slot(function, vr, T::TYPE) {
                Ok(s) => s,
                Err(s) => return s,
            };
            let var = &self.table.info().variables[slot.position];
            let is_state = self.is_state(vr, slot);
            match x.to_value() {
                Err(e) => {
                    return self.refuse(
                        function,
                        &format!(
                            "{} (value reference {vr}): {e}",
                            var.element_name(slot.element)
                        ),
                    )
                }
                Ok(v) if (var.causality == Causality::Input || is_state) && v.is_non_finite() => {
                    return self.refuse(
                        function,
                        &format!(
                            "{} = {} is invalid: allowed finite values",
                            var.element_name(slot.element),
                            v.to_text()
                        ),
                    );
                }
                Ok(Value::Int32(i)) if var.declared_type.is_some() => {
                    if let Err(s) = self.check_item(function, var, i) {
                        return s;
                    }
                }
                Ok(_) => {}
            }
            if let Err(e) = calling_sequence::may_set(self.core.state, var, slot.element, is_state)
            {
                return self.refuse(function, &e);
            }
            parameters_changed |= slot.causality == Causality::Parameter;
            states_changed |= is_state;
        }
        let running = !matches!(
            self.core.state,
            State::Instantiated | State::InitializationMode
        );
        let before = (parameters_changed && running && self.core.model.is_some())
            .then(|| self.core.values.clone());
        if states_changed {
            self.set_states(vrs, values);
        } else {
            for (&vr, x) in vrs.iter().zip(values) {
                let v = x.to_value().expect("checked above");
                self.core.values.store(vr, v);
            }
        }
        if parameters_changed {
            match before {
                // A tunable parameter during the run: the model hears of it.
                Some(before) => {
                    let model = self.core.model.as_mut().expect("checked above");
                    if let Err(e) = model.tune(&self.core.values) {
                        self.core.values = before;
                        return self.refuse(function, &format!("refused by the model: {e}"));
                    }
                }
                // Before the run: rebuilt from the new values when next needed.
                None => self.core.model = None,
            }
        }
        Status::Ok
    }

    /// Whether `vr` is (an element of) a continuous state the model holds:
    /// set through the model's state vector.
    fn is_state(&self, vr: ValueReference, slot: Slot) -> bool {
        self.core.model.is_some()
            && matches!(slot.causality, Causality::Output | Causality::Local)
            && self.table.state_at(vr).is_some()
    }

    /// An Enumeration takes the values of its type's items only.
    #[cold]
    fn check_item(&self, function: Function, var: &Variable, value: i32) -> Result<(), Status> {
        match self.table.info().enumeration_of(var) {
            Some(e) if e.item(value).is_some() => Ok(()),
            Some(e) => Err(self.refuse(
                function,
                &format!(
                    "{} = {value} is not an item of {}: allowed {}",
                    var.name,
                    e.name,
                    e.items_text()
                ),
            )),
            None => Ok(()),
        }
    }

    /// Stores checked values of which some are continuous states (set by
    /// value reference in continuous-time mode, FMI 2.0.1 condition 5): those
    /// go into the model's state vector.
    #[cold]
    fn set_states<T: Fmi2Type>(&mut self, vrs: &[ValueReference], values: &[T]) {
        let mut x = vec![0.0; self.table.state_count()];
        let model = self
            .core
            .model
            .as_mut()
            .expect("states are set in a built model");
        model.continuous_states(&self.core.values, &mut x);
        for (&vr, value) in vrs.iter().zip(values) {
            let (Some(slot), Ok(v)) = (self.table.slot(vr), value.to_value()) else {
                unreachable!("checked above")
            };
            match (self.table.state_at(vr), v) {
                (Some(i), Value::Float64(r)) if slot.causality != Causality::Input => x[i] = r,
                (_, v) => self.core.values.store(vr, v),
            }
        }
        model.set_continuous_states(&mut self.core.values, &x);
    }

    /// fmi2SetReal.
    pub fn set_real(&mut self, vrs: &[ValueReference], values: &[f64]) -> Status {
        self.set(Function::SetReal, vrs, values)
    }

    /// fmi2SetInteger.
    pub fn set_integer(&mut self, vrs: &[ValueReference], values: &[i32]) -> Status {
        self.set(Function::SetInteger, vrs, values)
    }

    /// fmi2SetBoolean: values other than fmi2False (0) and fmi2True (1) are refused.
    pub fn set_boolean(&mut self, vrs: &[ValueReference], values: &[i32]) -> Status {
        let raw: Vec<Boolean> = values.iter().map(|&b| Boolean(b)).collect();
        self.set(Function::SetBoolean, vrs, &raw)
    }

    /// fmi2SetString.
    pub fn set_string(&mut self, vrs: &[ValueReference], values: &[String]) -> Status {
        self.set(Function::SetString, vrs, values)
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
            || (t - self.core.values.time).abs()
                > TIME_MATCH * t.abs().max(self.core.values.time.abs())
        {
            return self.refuse(
                F,
                &format!(
                    "currentCommunicationPoint = {t} does not match the instance time {}",
                    self.core.values.time
                ),
            );
        }
        if let Some(stop) = self.core.stop_time {
            if t + h > stop + STOP_MATCH * stop.abs().max(h) {
                return self.past_stop(t, h, stop);
            }
        }
        if self.core.terminated {
            return self.discard(
                F,
                &format!(
                    "the model asked to terminate the simulation at t = {} (fmi2GetBooleanStatus(fmi2Terminated) is fmi2True)",
                    self.core.last_successful_time
                ),
            );
        }
        let Some(model) = self.core.model.as_mut() else {
            unreachable!("stepComplete implies a built model")
        };
        // FMI 2.0 has no Event Mode, early return or intermediate update:
        // the default step control, on the experiment's grid.
        self.core.values.control.grid_origin = self.core.start_time;
        match model.do_step(&mut self.core.values, h) {
            Ok(outcome) => match outcome.terminated_at {
                None => {
                    self.core.values.time = t + h;
                    self.core.last_successful_time = t + h;
                    self.report(F, outcome)
                }
                Some(at) => {
                    // FMI 2.0 section 4.2.3: fmi2Discard, and fmi2Terminated
                    // says the slave wants to end the simulation.
                    self.core.values.time = at;
                    self.core.last_successful_time = at;
                    self.core.terminated = true;
                    let _ = self.report(F, outcome);
                    self.discard(
                        F,
                        &format!(
                            "the model asked to terminate the simulation at t = {at} (fmi2GetBooleanStatus(fmi2Terminated) is fmi2True; fmi2LastSuccessfulTime is {at})"
                        ),
                    )
                }
            },
            Err(StepError::Refused(e)) => self.refuse(F, &e),
            Err(StepError::Discard(e)) => self.discard(
                F,
                &format!("{e}; nothing was computed (state stepFailed, last successful time {t})"),
            ),
            Err(StepError::Failed(e)) => self.fail(
                F,
                &format!("{e} (state error: fmi2Reset or fmi2SetFMUstate lead on)"),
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
        Snapshot::deserialize(
            &self.table,
            bytes,
            self.core.interface,
            self.resources.as_ref(),
            Some(&self.core),
        )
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
        let (time, state) = (self.core.values.time, self.core.state);
        self.trace(F, || format!("restored to t = {time} in state {state}"));
        Status::Ok
    }

    /// fmi2GetDirectionalDerivative: dv_unknown = J dv_known with
    /// J_ij = ∂unknown_i/∂known_j, unknowns outputs or state derivatives and
    /// knowns inputs or continuous states (in either interface).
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
        let resolve = |vr: ValueReference, unknown: bool| -> Result<Element, String> {
            let Some(s) = table.slot(vr) else {
                return Err(format!("unknown value reference {vr}"));
            };
            let v = &table.info().variables[s.position];
            let fits = s.scalar_type == ScalarType::Float64
                && if unknown {
                    s.causality == Causality::Output || table.derivative_at(vr).is_some()
                } else {
                    s.causality == Causality::Input || table.state_at(vr).is_some()
                };
            if fits {
                Ok((v.value_reference, s.element))
            } else if unknown {
                Err(format!(
                    "{} (value reference {vr}) cannot be unknown: unknowns must be Real outputs or derivatives of states",
                    v.element_name(s.element)
                ))
            } else {
                Err(format!(
                    "{} (value reference {vr}) cannot be known: knowns must be Real inputs or continuous states",
                    v.element_name(s.element)
                ))
            }
        };
        let mut u = Vec::with_capacity(unknowns.len());
        for &vr in unknowns {
            match resolve(vr, true) {
                Ok(e) => u.push(e),
                Err(e) => return self.refuse(F, &e),
            }
        }
        let mut k = Vec::with_capacity(knowns.len());
        for (&vr, dv) in knowns.iter().zip(dv_known) {
            match resolve(vr, false) {
                Ok(e) => k.push(e),
                Err(e) => return self.refuse(F, &e),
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
        if let Err(s) = self.ensure_model(F) {
            return s;
        }
        let model = self.core.model.as_ref().expect("built above");
        let mut result = Ok(());
        for (out, &unknown) in dv_unknown.iter_mut().zip(&u) {
            let mut sum = 0.0;
            for (&known, &dv) in k.iter().zip(dv_known) {
                match model.partial_derivative(unknown, known, &self.core.values) {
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

    /// Checks a state-vector argument of `n` values against the table.
    #[inline]
    fn state_vector(&self, function: Function, n: usize) -> Result<(), Status> {
        if n == self.table.state_count() {
            Ok(())
        } else {
            Err(self.wrong_state_count(function, n))
        }
    }

    #[cold]
    #[inline(never)]
    fn wrong_state_count(&self, function: Function, n: usize) -> Status {
        let count = self.table.state_count();
        self.refuse(
            function,
            &format!("nx = {n}: the model has {count} continuous states"),
        )
    }

    /// The model, built when needed, for a Model Exchange call that reads
    /// it; `None` in the error state without a model (the caller fills NaN).
    fn model_for(&mut self, function: Function) -> Result<Option<&M>, Status> {
        if self.core.model.is_none() && self.core.state == State::Error {
            return Ok(None);
        }
        self.ensure_model(function).map(Some)
    }

    /// fmi2EnterEventMode.
    pub fn enter_event_mode(&mut self) -> Status {
        if let Err(s) = self.enter(Function::EnterEventMode) {
            return s;
        }
        self.core.state = State::EventMode;
        Status::Ok
    }

    /// fmi2NewDiscreteStates: the model's discrete update at the current
    /// time (the next time event is kept for the record). A model that
    /// cannot go on: fmi2Error, state error.
    pub fn new_discrete_states(&mut self) -> Result<EventInfo, Status> {
        const F: Function = Function::NewDiscreteStates;
        self.enter(F)?;
        let Some(model) = self.core.model.as_mut() else {
            unreachable!("eventMode implies a built model")
        };
        match model.update_discrete_states(&mut self.core.values) {
            Ok(update) => {
                self.core.values.next_event_time = update.next_event_time;
                Ok(update)
            }
            Err(e) => Err(self.fail(F, &e)),
        }
    }

    /// fmi2EnterContinuousTimeMode.
    pub fn enter_continuous_time_mode(&mut self) -> Status {
        if let Err(s) = self.enter(Function::EnterContinuousTimeMode) {
            return s;
        }
        self.core.state = State::ContinuousTimeMode;
        Status::Ok
    }

    /// fmi2CompletedIntegratorStep: (enterEventMode, terminateSimulation),
    /// both false, and the status of what the model reports of the step.
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool, Status), Status> {
        const F: Function = Function::CompletedIntegratorStep;
        self.enter(F)?;
        self.core.last_successful_time = self.core.values.time;
        let Some(model) = self.core.model.as_mut() else {
            unreachable!("continuousTimeMode implies a built model")
        };
        let outcome = model.completed_integrator_step(&self.core.values);
        let terminate = outcome.terminated_at.is_some();
        Ok((false, terminate, self.report(F, outcome)))
    }

    /// The status of a step the model took: fmi2Warning, logged, when it
    /// reports one.
    fn report(&self, function: Function, outcome: StepOutcome) -> Status {
        match outcome.warning {
            None => Status::Ok,
            Some(text) => {
                self.log(Status::Warning, Category::StatusWarning, function, &text);
                Status::Warning
            }
        }
    }

    /// fmi2SetTime: a finite time. A time past the stop time given to
    /// fmi2SetupExperiment is accepted with fmi2Warning: a variable-step
    /// integrator evaluates the derivatives beyond its output time and
    /// interpolates back (fmpy's CVode does at the last output point), so
    /// in Model Exchange a time past stopTime is the environment's
    /// look-ahead, not a result it asks for (FMI 2.0 section 2.1.6 asks
    /// for fmi2Error when it computes past stopTime; Co-Simulation's
    /// fmi2DoStep does).
    pub fn set_time(&mut self, t: f64) -> Status {
        const F: Function = Function::SetTime;
        if let Err(s) = self.enter(F) {
            return s;
        }
        if !t.is_finite() {
            return self.refuse(F, &format!("time = {t} is not finite"));
        }
        self.core.values.time = t;
        if let Some(stop) = self.core.stop_time {
            if t > stop + STOP_MATCH * stop.abs().max(1.0) {
                self.log(
                    Status::Warning,
                    Category::StatusWarning,
                    F,
                    &format!(
                        "time = {t} is past stopTime = {stop} given to fmi2SetupExperiment: accepted as an integrator's look-ahead; results past stopTime are not part of the experiment"
                    ),
                );
                return Status::Warning;
            }
        }
        Status::Ok
    }

    /// fmi2SetContinuousStates: nx values, all finite.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        match self.enter(Function::SetContinuousStates) {
            Ok(()) => self.set_continuous_states_entered(x),
            Err(s) => s,
        }
    }

    /// [`Instance::set_continuous_states`] once the calling sequence has
    /// allowed it (the C entry point checks it before its arguments).
    #[inline]
    pub(crate) fn set_continuous_states_entered(&mut self, x: &[f64]) -> Status {
        const F: Function = Function::SetContinuousStates;
        if let Err(s) = self.state_vector(F, x.len()) {
            return s;
        }
        if let Some((i, v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return self.refuse(F, &format!("x[{i}] = {v} is not finite"));
        }
        let Some(model) = self.core.model.as_mut() else {
            unreachable!("continuousTimeMode implies a built model")
        };
        model.set_continuous_states(&mut self.core.values, x);
        Status::Ok
    }

    /// fmi2GetContinuousStates.
    pub fn get_continuous_states(&mut self, out: &mut [f64]) -> Status {
        const F: Function = Function::GetContinuousStates;
        if let Err(s) = self.enter(F).and_then(|_| self.state_vector(F, out.len())) {
            return s;
        }
        match self.model_for(F) {
            Ok(Some(_)) => {
                let model = self.core.model.as_ref().expect("built above");
                model.continuous_states(&self.core.values, out)
            }
            Ok(None) => out.fill(f64::NAN),
            Err(s) => return s,
        }
        Status::Ok
    }

    /// fmi2GetDerivatives: with the current inputs.
    pub fn get_derivatives(&mut self, out: &mut [f64]) -> Status {
        match self.enter(Function::GetDerivatives) {
            Ok(()) => self.get_derivatives_entered(out),
            Err(s) => s,
        }
    }

    /// [`Instance::get_derivatives`] once the calling sequence has allowed
    /// it (the C entry point checks it before its arguments).
    #[inline]
    pub(crate) fn get_derivatives_entered(&mut self, out: &mut [f64]) -> Status {
        const F: Function = Function::GetDerivatives;
        if let Err(s) = self.state_vector(F, out.len()) {
            return s;
        }
        if self.core.model.is_none() && self.core.state == State::Error {
            out.fill(f64::NAN);
            return Status::Ok;
        }
        if let Err(s) = self.ensure_model(F) {
            return s;
        }
        let Some(model) = &self.core.model else {
            unreachable!("built above")
        };
        model.derivatives(&self.core.values, out);
        if let Some((i, x)) = out.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            self.log(
                Status::Discard,
                Category::StatusDiscard,
                F,
                &format!("the derivative of state {i} is {x} at the current state: the state is too large for the model"),
            );
            return Status::Discard;
        }
        Status::Ok
    }

    /// fmi2GetEventIndicators: ni must be numberOfEventIndicators.
    pub fn get_event_indicators(&mut self, out: &mut [f64]) -> Status {
        const F: Function = Function::GetEventIndicators;
        if let Err(s) = self.enter(F) {
            return s;
        }
        let count = self.core.values.indicators.len();
        if out.len() != count {
            return self.refuse(
                F,
                &format!(
                    "ni = {}: the model has {count} event indicators (numberOfEventIndicators)",
                    out.len()
                ),
            );
        }
        match self.model_for(F) {
            Ok(Some(_)) => {
                let model = self.core.model.as_ref().expect("built above");
                model.event_indicators(&self.core.values, out);
            }
            Ok(None) => out.fill(f64::NAN),
            Err(s) => return s,
        }
        Status::Ok
    }

    /// fmi2GetNominalsOfContinuousStates: those of the model description,
    /// refined by the model for its parameters once it is built.
    pub fn get_nominals(&mut self, out: &mut [f64]) -> Status {
        const F: Function = Function::GetNominalsOfContinuousStates;
        if let Err(s) = self.enter(F).and_then(|_| self.state_vector(F, out.len())) {
            return s;
        }
        self.table.declared_nominals(out);
        if let Some(m) = &self.core.model {
            m.nominals(out);
        }
        Status::Ok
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

    /// fmi2GetBooleanStatus: fmi2Terminated (whether the model asked to end
    /// the simulation); other kinds fmi2Discard.
    pub fn get_boolean_status(&self, kind: i32) -> Result<bool, Status> {
        const F: Function = Function::GetBooleanStatus;
        self.enter(F)?;
        match self.status_kind(F, kind)? {
            StatusKind::Terminated => Ok(self.core.terminated),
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
