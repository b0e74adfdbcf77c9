//! One FMI 3.0 instance: the FMI 3.0 state machine around a [`Model`], in
//! safe Rust. The C ABI in [`crate::ffi`] only converts arguments; which
//! call is allowed when is decided by [`crate::calling_sequence`]; how the
//! table looks through FMI 3.0 (one value reference per variable, arrays
//! sized by the structural parameter) by [`fmi_core::fmi3_view`].
//!
//! How a call that does not succeed leaves the instance (FMI 3.0.2 section
//! 2.2.3 and the super state FMU State Settable of section 2.3):
//!
//! | what | status | state afterwards |
//! |---|---|---|
//! | a call the state machine does not allow now, a bad argument, a variable that cannot be set now, a step past stopTime, parameters the model cannot be built from, a panic in the model | fmi3Error | Terminated: values are for debugging only; fmi3SetFMUState with an earlier state or fmi3Reset lead on |
//! | a step the model cannot compute ([`StepError::Discard`]), a state too large for the model | fmi3Discard | unchanged (lastSuccessfulTime is the step's start) |
//! | a step the model takes but reports on ([`StepOutcome::warning`]; also fmi3CompletedIntegratorStep) | fmi3Warning, the report logged | the step is taken |
//!
//! Every refusal is logged with its reason when the category is on.

use std::path::PathBuf;
use std::sync::Arc;

use crate::calling_sequence::{self, Function, Interface, State};
use fmi_core::fmi3_view::{self as view, View};
use fmi_core::{
    Category, Causality, Element, EventUpdate, LogFilter, LogSink, Model, ModelTable, ScalarType,
    StateRow, Status, StepControl, StepError, StepOutcome, Value, ValueReference, Variable,
};

/// What an FMU state of this layer holds: the core's snapshot with FMI 3.0's modes.
pub type Snapshot<M> = fmi_core::Snapshot<M, State>;

/// A call: the group of the calling-sequence table and the C name for messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Call {
    /// Its row in the calling-sequence table.
    pub function: Function,
    /// The C function's name.
    pub name: &'static str,
}

impl Call {
    /// A call of `function` named `name`.
    pub const fn new(function: Function, name: &'static str) -> Self {
        Call { function, name }
    }
}

/// The value types of FMI 3.0 with their C representation in the layer's
/// getters and setters (String and Binary as owned values: the C layer
/// converts the pointers).
pub trait FmiType: Clone + Default {
    /// The type in the function's name (`fmi3Get{TYPE}`).
    const TYPE: ScalarType;
    /// Whether it is Float64 (read through [`Model::compute_real`]).
    const REAL: bool = false;
    /// The C value of a Float64 (only called when [`FmiType::REAL`]).
    fn from_real(_x: f64) -> Self {
        unreachable!("only Float64 values are read as Float64")
    }
    /// The table value of a C value for a variable stored as `storage`, or
    /// why it is none.
    fn to_value(&self, storage: ScalarType) -> Result<Value, String>;
    /// The C value of a table value.
    fn from_value(v: &Value) -> Self;
}

macro_rules! fmi_type {
    ($($t:ty => $variant:ident),* $(,)?) => {
        $(impl FmiType for $t {
            const TYPE: ScalarType = ScalarType::$variant;
            fn to_value(&self, _storage: ScalarType) -> Result<Value, String> {
                Ok(Value::$variant(self.clone()))
            }
            fn from_value(v: &Value) -> Self {
                match v {
                    Value::$variant(x) => x.clone(),
                    _ => Self::default(),
                }
            }
        })*
    };
}

fmi_type! {
    f32 => Float32, i8 => Int8, u8 => UInt8, i16 => Int16, u16 => UInt16, i32 => Int32,
    u32 => UInt32, String => String, Vec<u8> => Binary,
}

impl FmiType for f64 {
    const TYPE: ScalarType = ScalarType::Float64;
    const REAL: bool = true;
    fn from_real(x: f64) -> Self {
        x
    }
    fn to_value(&self, _storage: ScalarType) -> Result<Value, String> {
        Ok(Value::Float64(*self))
    }
    fn from_value(v: &Value) -> Self {
        match v {
            Value::Float64(x) => *x,
            _ => f64::NAN,
        }
    }
}

/// Int64: also an Enumeration's values (stored as Int32).
impl FmiType for i64 {
    const TYPE: ScalarType = ScalarType::Int64;
    fn to_value(&self, storage: ScalarType) -> Result<Value, String> {
        match storage {
            ScalarType::Int32 => i32::try_from(*self)
                .map(Value::Int32)
                .map_err(|_| format!("value {self} is outside the items' range")),
            _ => Ok(Value::Int64(*self)),
        }
    }
    fn from_value(v: &Value) -> Self {
        match *v {
            Value::Int64(x) => x,
            Value::Int32(x) => i64::from(x),
            _ => 0,
        }
    }
}

/// UInt64: also a structural parameter's values (stored as Int32).
impl FmiType for u64 {
    const TYPE: ScalarType = ScalarType::UInt64;
    fn to_value(&self, storage: ScalarType) -> Result<Value, String> {
        match storage {
            ScalarType::Int32 => i32::try_from(*self)
                .map(Value::Int32)
                .map_err(|_| format!("value {self} is too large")),
            _ => Ok(Value::UInt64(*self)),
        }
    }
    fn from_value(v: &Value) -> Self {
        match *v {
            Value::UInt64(x) => x,
            Value::Int32(x) => u64::try_from(x).unwrap_or(0),
            _ => 0,
        }
    }
}

/// fmi3Boolean as its byte: 0 false, 1 true, anything else refused.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[repr(transparent)]
pub struct Boolean(pub u8);

impl FmiType for Boolean {
    const TYPE: ScalarType = ScalarType::Boolean;
    fn to_value(&self, _storage: ScalarType) -> Result<Value, String> {
        match self.0 {
            0 => Ok(Value::Boolean(false)),
            1 => Ok(Value::Boolean(true)),
            other => Err(format!("byte {other} is not fmi3True (1) or fmi3False (0)")),
        }
    }
    fn from_value(v: &Value) -> Self {
        Boolean(u8::from(matches!(v, Value::Boolean(true))))
    }
}

/// What fmi3DoStep returns besides its status.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepResult {
    /// eventHandlingNeeded: an event at lastSuccessfulTime for the
    /// importer's Event Mode (only with eventModeUsed).
    pub event_handling_needed: bool,
    /// terminateSimulation: the model asked to end the simulation.
    pub terminate_simulation: bool,
    /// earlyReturn: the step ended before its end (only with
    /// earlyReturnAllowed).
    pub early_return: bool,
    /// lastSuccessfulTime.
    pub last_successful_time: f64,
    /// The step's status: fmi3OK, or fmi3Warning when the model reports one.
    pub status: Status,
}

/// What fmi3UpdateDiscreteStates returns: the model's [`EventUpdate`].
pub type DiscreteUpdate = EventUpdate;

/// The communication point a master passes may differ from the instance's
/// time by the rounding of t + h: 1e-12 relative (thousands of ulps).
const TIME_MATCH: f64 = 1e-12;

/// A step may end past the stop time by this much, relative: fmpy decides
/// that its last communication point is the stop time with `math.isclose`
/// (1e-9 relative), so it may overshoot by that much.
const STOP_MATCH: f64 = 1e-9;

/// A model instance with its state machine, values and logger.
pub struct Instance<M: Model> {
    table: Arc<ModelTable>,
    /// The FMU's `resources/` folder (fmi3Instantiate's resourcePath).
    resources: Option<PathBuf>,
    view: View,
    log: Option<LogSink>,
    logging: LogFilter,
    /// Everything an FMU state restores.
    core: Snapshot<M>,
    /// The continuous states at their actual sizes (follows the structural
    /// parameters in `core`).
    layout: Vec<(StateRow, usize, usize)>,
    /// The state vector in the model's (largest-size) layout, reused.
    padded: Vec<f64>,
    /// How the importer runs Co-Simulation (fmi3InstantiateCoSimulation's
    /// eventModeUsed, earlyReturnAllowed, intermediate-update callback);
    /// kept across fmi3Reset and FMU states, lent to the values for a step.
    control: StepControl,
    /// Co-Simulation: the model asked to terminate in the importer's Event
    /// Mode (fmi3UpdateDiscreteStates); the next fmi3DoStep says so too.
    terminate_asked: bool,
}

impl<M: Model> Instance<M> {
    /// A new instance of `interface` in state Instantiated, with the default
    /// values; `log` is None when the importer gave no logger; `resources`
    /// the FMU's unpacked `resources/` folder.
    pub fn new(
        table: Arc<ModelTable>,
        log: Option<LogSink>,
        logging_on: bool,
        interface: Interface,
        resources: Option<PathBuf>,
    ) -> Self {
        let core = Snapshot::initial(&table, interface);
        let mut instance = Instance {
            resources,
            view: View::new(&table),
            layout: Vec::with_capacity(table.states().len()),
            padded: vec![0.0; table.state_count()],
            core,
            table,
            log,
            logging: if logging_on {
                LogFilter::at_instantiation(true)
            } else {
                LogFilter::none()
            },
            control: StepControl::default(),
            terminate_asked: false,
        };
        instance.refresh_layout();
        instance
    }

    /// With how the importer runs Co-Simulation (fmi3InstantiateCoSimulation).
    pub fn with_step_control(mut self, control: StepControl) -> Self {
        self.control = control;
        self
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

    fn log(&self, status: Status, category: Category, call: Call, message: &str) {
        if let (Some(log), true) = (&self.log, self.logging.enabled(category)) {
            log(
                status,
                category.name(),
                &format!("{}: {message}", call.name),
            );
        }
    }

    /// Logs why `call` failed, moves to Terminated (every fmi3Error does,
    /// section 2.3) and returns fmi3Error.
    #[cold]
    pub fn refuse(&mut self, call: Call, message: &str) -> Status {
        self.log(Status::Error, Category::StatusError, call, message);
        self.core.state = State::Terminated;
        Status::Error
    }

    /// Logs why `call` was not computed and returns fmi3Discard; the state
    /// is as before the call.
    #[cold]
    fn discard(&self, call: Call, message: &str) -> Status {
        self.log(Status::Discard, Category::StatusDiscard, call, message);
        Status::Discard
    }

    /// Reports a Rust panic caught at the C boundary.
    #[cold]
    pub fn panicked(&mut self, call: Call, message: &str) -> Status {
        self.refuse(call, &format!("internal error (panic): {message}"))
    }

    /// Under logCalls, logs that `call` returned `status`.
    #[inline]
    pub fn trace_return(&self, call: Call, status: Status) {
        if self.log.is_some() && self.logging.enabled(Category::Calls) {
            let text = format!("returned {status:?} (state {})", self.core.state);
            self.log(status, Category::Calls, call, &text);
        }
    }

    /// fmi3Error (logged, Terminated) unless the calling sequence allows
    /// `call` in the current state.
    #[inline]
    pub fn enter(&mut self, call: Call) -> Result<(), Status> {
        match calling_sequence::check(
            call.function,
            call.name,
            self.core.interface,
            self.core.state,
        ) {
            Ok(()) => Ok(()),
            Err(e) => Err(self.refuse(call, &e)),
        }
    }

    /// A call whose only effect is to move to state `to`, when the calling
    /// sequence allows it.
    fn transition(&mut self, call: Call, to: State) -> Status {
        if let Err(s) = self.enter(call) {
            return s;
        }
        self.core.state = to;
        Status::Ok
    }

    /// A function this FMU does not provide, refused after the calling
    /// sequence with the model description's reason.
    pub fn unsupported(&mut self, call: Call, reason: &str) -> Status {
        if let Err(s) = self.enter(call) {
            return s;
        }
        self.refuse(call, &format!("not provided: {reason}"))
    }

    /// fmi3SetDebugLogging.
    pub fn set_debug_logging(&mut self, call: Call, on: bool, categories: &[&str]) -> Status {
        if let Err(s) = self.enter(call) {
            return s;
        }
        match self.logging.set(on, categories) {
            Ok(()) => Status::Ok,
            Err(e) => self.refuse(call, &e),
        }
    }

    /// fmi3EnterConfigurationMode: only for a model with structural parameters.
    pub fn enter_configuration_mode(&mut self, call: Call) -> Status {
        if let Err(s) = self.enter(call) {
            return s;
        }
        if !self.view.has_structural() {
            return self.refuse(
                call,
                "the model has no structural parameter (section 2.3: it must not be called then)",
            );
        }
        self.core.state = State::ConfigurationMode;
        Status::Ok
    }

    /// fmi3ExitConfigurationMode: back to Instantiated.
    pub fn exit_configuration_mode(&mut self, call: Call) -> Status {
        self.transition(call, State::Instantiated)
    }

    /// fmi3EnterInitializationMode: the experiment's times.
    pub fn enter_initialization_mode(
        &mut self,
        call: Call,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Status {
        if let Err(s) = self.enter(call) {
            return s;
        }
        if let Err(e) = fmi_core::experiment::check(tolerance, start, stop) {
            return self.refuse(call, &e);
        }
        self.core.start_experiment(start, stop);
        self.core.model = None;
        self.core.state = State::InitializationMode;
        Status::Ok
    }

    /// Builds the model from the current parameters unless it is built.
    #[inline]
    fn ensure_model(&mut self, call: Call) -> Result<&M, Status> {
        if self.core.model.is_none() {
            self.build_model(call)?;
        }
        Ok(self.core.model.as_ref().expect("built above"))
    }

    #[cold]
    fn build_model(&mut self, call: Call) -> Result<(), Status> {
        let context = self.core.context(self.resources.as_ref());
        match M::build(&self.core.values, &context) {
            Ok(m) => {
                self.core.model = Some(m);
                Ok(())
            }
            Err(e) => Err(self.refuse(call, &e)),
        }
    }

    /// fmi3ExitInitializationMode: the model is built here at the latest;
    /// Co-Simulation goes on to Step Mode (Event Mode with eventModeUsed,
    /// section 2.3.4), Model Exchange to Event Mode.
    pub fn exit_initialization_mode(&mut self, call: Call) -> Status {
        if let Err(s) = self.enter(call) {
            return s;
        }
        if let Err(s) = self.ensure_model(call) {
            return s;
        }
        let event_mode = self.control.event_mode_used;
        if self.core.interface == Interface::CoSimulation && !event_mode {
            // The initial event iteration a Model Exchange importer runs
            // with fmi3UpdateDiscreteStates (with eventModeUsed, the
            // Co-Simulation importer runs it so).
            let model = self.core.model.as_mut().expect("built above");
            match fmi_core::integrate::initialize(model, &mut self.core.values) {
                Ok(terminate) => self.core.terminated = terminate,
                Err(e) => return self.refuse(call, &e),
            }
        }
        self.core.state = match self.core.interface {
            Interface::CoSimulation if !event_mode => State::StepMode,
            _ => State::EventMode,
        };
        Status::Ok
    }

    /// fmi3Terminate.
    pub fn terminate(&mut self, call: Call) -> Status {
        self.transition(call, State::Terminated)
    }

    /// fmi3Reset: back to the state right after instantiation, default
    /// values (the logging settings are kept).
    pub fn reset(&mut self, call: Call) -> Status {
        if let Err(s) = self.enter(call) {
            return s;
        }
        self.core = Snapshot::initial(&self.table, self.core.interface);
        self.terminate_asked = false;
        self.refresh_layout();
        Status::Ok
    }

    /// Recomputes the state layout from the structural parameters.
    fn refresh_layout(&mut self) {
        view::states(&self.table, &self.core.values, &mut self.layout);
    }

    /// The row of FMI 3.0 value reference `vr`, checked to be of type `T`
    /// (`vr` 0, time, is a Float64: `None`).
    #[inline(always)]
    fn row<T: FmiType>(&mut self, call: Call, vr: ValueReference) -> Result<Option<usize>, Status> {
        match view::position(&self.table, vr) {
            Some(p) if self.view.type_of(p) == T::TYPE => Ok(Some(p)),
            None if vr == view::TIME && T::TYPE == ScalarType::Float64 => Ok(None),
            _ => Err(self.wrong_row::<T>(call, vr)),
        }
    }

    #[cold]
    fn wrong_row<T: FmiType>(&mut self, call: Call, vr: ValueReference) -> Status {
        let want = T::TYPE.name();
        let text = match view::position(&self.table, vr) {
            Some(p) => format!(
                "value reference {vr} is {} of type {}, not {want}",
                self.table.info().variables[p].name,
                self.view.type_of(p).name()
            ),
            None if vr == view::TIME => {
                format!("value reference 0 is time of type Float64, not {want}")
            }
            None => format!("unknown value reference {vr}"),
        };
        self.refuse(call, &text)
    }

    #[cold]
    fn time_not_settable(&mut self, call: Call) -> Status {
        self.refuse(
            call,
            "time (value reference 0) cannot be set: fmi3SetTime sets it in Continuous-Time Mode",
        )
    }

    #[cold]
    fn wrong_count(&mut self, call: Call, variables: usize, n: usize, total: usize) -> Status {
        self.refuse(
            call,
            &format!("nValues = {n}, but the {variables} variables have {total} values"),
        )
    }

    /// Whether row `p` is a continuous-time state that fmi3Set{VariableType}
    /// sets (Model Exchange, once the model is built: the states are the
    /// model's from then on).
    #[inline]
    fn is_state(&self, p: usize) -> bool {
        self.core.interface == Interface::ModelExchange
            && self.core.model.is_some()
            && matches!(
                self.table.info().variables[p].causality,
                Causality::Output | Causality::Local
            )
            && self.table.state_of(p).is_some()
    }

    /// The actual number of values of row `p`.
    #[inline]
    fn len(&self, p: usize) -> usize {
        view::len(&self.table.info().variables[p], &self.core.values)
    }

    /// fmi3Get{Type}: the values of `vrs`, each variable's values in a row
    /// (arrays at their actual size). In Terminated after an fmi3Error
    /// without a model, values are for debugging only: NaN, 0 or false.
    pub fn get<T: FmiType>(&mut self, call: Call, vrs: &[ValueReference], out: &mut [T]) -> Status {
        if let Err(s) = self.enter(call) {
            return s;
        }
        // One pass: check each value reference and write its values while
        // they fit; a count that does not match is refused at the end (the
        // outputs of a refused call are undefined, section 2.2.3).
        let n = out.len();
        let mut at = 0;
        for &vr in vrs {
            let p = match self.row::<T>(call, vr) {
                Ok(Some(p)) => p,
                Ok(None) => {
                    if at < n {
                        out[at] = T::from_value(&Value::Float64(self.core.values.time));
                    }
                    at += 1;
                    continue;
                }
                Err(s) => return s,
            };
            let (row_vr, causality) = {
                let v = &self.table.info().variables[p];
                (v.value_reference, v.causality)
            };
            let len = self.len(p);
            if at + len > n {
                at += len;
                continue;
            }
            for k in 0..len {
                out[at] = if matches!(causality, Causality::Parameter | Causality::Input) {
                    self.core
                        .values
                        .get(row_vr)
                        .map_or_else(T::default, |v| T::from_value(&v))
                } else if T::REAL && self.core.model.is_some() {
                    let model = self.core.model.as_ref().expect("checked");
                    match model.compute_real((row_vr, k), &self.core.values) {
                        Ok(x) if x.is_finite() => T::from_real(x),
                        _ => match self.computed(call, (row_vr, k), p) {
                            Ok(v) => T::from_value(&v),
                            Err(s) => return s,
                        },
                    }
                } else {
                    match self.computed(call, (row_vr, k), p) {
                        Ok(v) => T::from_value(&v),
                        Err(s) => return s,
                    }
                };
                at += 1;
            }
        }
        if at == n {
            Status::Ok
        } else {
            self.wrong_count(call, vrs.len(), n, at)
        }
    }

    /// A value the model computes, the model built when needed (in
    /// Terminated without a model: NaN, 0, false or empty, for debugging).
    #[inline(always)]
    fn computed(&mut self, call: Call, element: Element, p: usize) -> Result<Value, Status> {
        if self.core.model.is_none() && self.core.state == State::Terminated {
            return Ok(self.table.info().variables[p].scalar_type.unknown());
        }
        self.ensure_model(call)?;
        let model = self.core.model.as_ref().expect("built above");
        match model.compute(element, &self.core.values) {
            Ok(v) if v.is_non_finite() => {
                let name = self.element_name(element);
                Err(self.discard(
                    call,
                    &format!(
                        "{name} = {} at the current state: the state is too large for the model",
                        v.to_text()
                    ),
                ))
            }
            Ok(v) => Ok(v),
            Err(e) => Err(self.refuse(call, &e)),
        }
    }

    fn element_name(&self, (vr, k): Element) -> String {
        self.table
            .variable(vr)
            .map(|v| v.element_name(k))
            .unwrap_or_default()
    }

    /// fmi3Set{Type}: checks every value first, then stores them all.
    pub fn set<T: FmiType>(&mut self, call: Call, vrs: &[ValueReference], values: &[T]) -> Status {
        if let Err(s) = self.enter(call) {
            return s;
        }
        // Each variable takes its values in a row (a continuous state that
        // is an array: its actual size; every other settable variable is a
        // scalar). Everything is checked before anything is stored; a
        // count that does not match is refused.
        let mut structural_changed = false;
        let mut parameters_changed = false;
        let mut states_changed = false;
        let mut count = 0;
        for &vr in vrs {
            let p = match self.row::<T>(call, vr) {
                Ok(Some(p)) => p,
                Ok(None) => return self.time_not_settable(call),
                Err(s) => return s,
            };
            let len = self.len(p);
            let structural = self.view.is_structural(p);
            let v = &self.table.info().variables[p];
            let is_state = self.is_state(p);
            if let Err(e) = calling_sequence::may_set(self.core.state, v, structural, is_state) {
                return self.refuse(call, &e);
            }
            if v.dimension.is_some() && !is_state {
                let text = format!(
                    "{} is an array the model computes: it cannot be set",
                    v.name
                );
                return self.refuse(call, &text);
            }
            for x in values.iter().skip(count).take(len) {
                if let Err(e) = check_value(&self.table, v, structural, is_state, x) {
                    let text = format!("{} (value reference {vr}): {e}", v.name);
                    return self.refuse(call, &text);
                }
            }
            count += len;
            structural_changed |= structural;
            parameters_changed |= v.causality == Causality::Parameter;
            states_changed |= is_state;
        }
        if count != values.len() {
            return self.wrong_count(call, vrs.len(), values.len(), count);
        }
        let running = !matches!(
            self.core.state,
            State::Instantiated | State::ConfigurationMode | State::InitializationMode
        );
        let before = (parameters_changed && running && self.core.model.is_some())
            .then(|| self.core.values.clone());
        if states_changed {
            if let Some(model) = self.core.model.as_ref() {
                model.continuous_states(&self.core.values, &mut self.padded);
            }
        }
        let mut at = 0;
        for &vr in vrs {
            let p = view::position(&self.table, vr).expect("checked above");
            let len = self.len(p);
            let storage = self.table.info().variables[p].scalar_type;
            match self.table.state_of(p) {
                Some(row) if self.is_state(p) => {
                    for (k, x) in values[at..at + len].iter().enumerate() {
                        if let Some(r) = x.to_value(storage).ok().as_ref().and_then(Value::as_f64) {
                            self.padded[row.offset + k] = r;
                        }
                    }
                }
                _ => {
                    let row_vr = self.table.info().variables[p].value_reference;
                    let value = values[at].to_value(storage).expect("checked above");
                    self.core.values.store(row_vr, value);
                }
            }
            at += len;
        }
        if states_changed {
            if let Some(model) = self.core.model.as_mut() {
                model.set_continuous_states(&mut self.core.values, &self.padded);
            }
        }
        if let Some(before) = before {
            // A tunable parameter during the run: the model hears of it.
            let model = self.core.model.as_mut().expect("checked above");
            if let Err(e) = model.tune(&self.core.values) {
                self.core.values = before;
                return self.refuse(call, &format!("refused by the model: {e}"));
            }
        } else if parameters_changed || structural_changed {
            // Rebuilt from the new values when next needed.
            self.core.model = None;
        }
        if structural_changed {
            self.refresh_layout();
        }
        Status::Ok
    }

    /// fmi3DoStep: exact step over [t, t + h] with the inputs held. A step
    /// the model cannot compute returns fmi3Discard with the instance as
    /// before and lastSuccessfulTime = t.
    pub fn do_step(&mut self, call: Call, t: f64, h: f64) -> Result<StepResult, Status> {
        self.enter(call)?;
        if !(h.is_finite() && h > 0.0) {
            return Err(self.refuse(
                call,
                &format!("communicationStepSize = {h} is invalid: allowed finite and > 0"),
            ));
        }
        let now = self.core.values.time;
        if !t.is_finite() || (t - now).abs() > TIME_MATCH * t.abs().max(now.abs()) {
            return Err(self.refuse(
                call,
                &format!("currentCommunicationPoint = {t} does not match the instance time {now}"),
            ));
        }
        if let Some(stop) = self.core.stop_time {
            if t + h > stop + STOP_MATCH * stop.abs().max(h) {
                let text = format!(
                    "the step from {t} by {h} ends at {}, past stopTime = {stop} given to fmi3EnterInitializationMode",
                    t + h
                );
                return Err(self.refuse(call, &text));
            }
        }
        if self.core.terminated {
            let text = format!(
                "the model asked to terminate the simulation at t = {} (terminateSimulation): fmi3Terminate ends the run",
                self.core.last_successful_time
            );
            return Err(self.refuse(call, &text));
        }
        if std::mem::take(&mut self.terminate_asked) {
            // Asked in Event Mode, where the importer may have missed it
            // (fmpy's master does): this step computes nothing and ends
            // where the model asked, with terminateSimulation.
            self.core.terminated = true;
            self.core.last_successful_time = now;
            return Ok(StepResult {
                terminate_simulation: true,
                early_return: self.control.early_return_allowed,
                last_successful_time: now,
                ..StepResult::default()
            });
        }
        let Some(model) = self.core.model.as_mut() else {
            unreachable!("Step Mode implies a built model")
        };
        // The importer's step control is lent to the values for the step.
        self.control.grid_origin = self.core.start_time;
        std::mem::swap(&mut self.core.values.control, &mut self.control);
        let result = model.do_step(&mut self.core.values, h);
        std::mem::swap(&mut self.core.values.control, &mut self.control);
        match result {
            Ok(outcome) => {
                let end = outcome
                    .terminated_at
                    .or(outcome.returned_early_at)
                    .unwrap_or(t + h);
                self.core.values.time = end;
                self.core.last_successful_time = end;
                self.core.terminated = outcome.terminated_at.is_some();
                // An early end (termination included) is an early return
                // only where the importer allows one (section 4.2.1).
                let early = end < t + h && self.control.early_return_allowed;
                Ok(StepResult {
                    event_handling_needed: outcome.event_handling_needed
                        && self.control.event_mode_used,
                    terminate_simulation: self.core.terminated,
                    early_return: early,
                    last_successful_time: end,
                    status: self.report(call, outcome),
                })
            }
            Err(StepError::Refused(e)) => Err(self.refuse(call, &e)),
            Err(StepError::Discard(e)) => {
                let text = format!("{e}; nothing was computed (lastSuccessfulTime {t})");
                Err(self.discard(call, &text))
            }
            Err(StepError::Failed(e)) => Err(self.refuse(call, &e)),
        }
    }

    /// The lastSuccessfulTime of a discarded step.
    pub fn last_successful_time(&self) -> f64 {
        self.core.last_successful_time
    }

    /// fmi3GetFMUState: a copy of everything needed to continue bit-identically.
    pub fn snapshot(&mut self, call: Call) -> Result<Snapshot<M>, Status> {
        self.enter(call)?;
        Ok(self.core.clone())
    }

    /// fmi3GetFMUState into an existing state, reusing its buffers.
    pub fn snapshot_into(&mut self, call: Call, target: &mut Snapshot<M>) -> Status {
        if let Err(s) = self.enter(call) {
            return s;
        }
        target.clone_from(&self.core);
        Status::Ok
    }

    /// fmi3DeserializeFMUState: parses bytes into a state of this model.
    pub fn deserialize(&mut self, call: Call, bytes: &[u8]) -> Result<Snapshot<M>, Status> {
        self.enter(call)?;
        Snapshot::deserialize(
            &self.table,
            bytes,
            self.core.interface,
            self.resources.as_ref(),
            Some(&self.core),
        )
        .map_err(|e| self.refuse(call, &format!("refused: {e}")))
    }

    /// fmi3SetFMUState: the instance continues from `snapshot`, in its
    /// state (allowed in every state, Terminated after an error included).
    pub fn restore(&mut self, call: Call, snapshot: &Snapshot<M>) -> Status {
        if let Err(s) = self.enter(call) {
            return s;
        }
        self.core.clone_from(snapshot);
        self.terminate_asked = false;
        self.refresh_layout();
        Status::Ok
    }

    /// The elements of `vrs` as unknowns (outputs, derivatives) or knowns
    /// (inputs, continuous states), each variable at its actual size.
    fn jacobian_elements(
        &mut self,
        call: Call,
        vrs: &[ValueReference],
        unknown: bool,
    ) -> Result<Vec<Element>, Status> {
        let table = Arc::clone(&self.table);
        let mut out = Vec::new();
        for &vr in vrs {
            let Some(p) = view::position(&table, vr) else {
                let what = if vr == view::TIME {
                    "time"
                } else {
                    "an unknown value reference"
                };
                return Err(self.refuse(call, &format!("value reference {vr} is {what}: not a Real output, derivative, input or state")));
            };
            let v = &table.info().variables[p];
            let fits = v.scalar_type == ScalarType::Float64
                && if unknown {
                    v.causality == Causality::Output || table.derivative_of(p).is_some()
                } else {
                    v.causality == Causality::Input || table.state_of(p).is_some()
                };
            if !fits {
                let text = if unknown {
                    format!("{} (value reference {vr}) cannot be unknown: unknowns must be Float64 outputs or derivatives of states", v.name)
                } else {
                    format!("{} (value reference {vr}) cannot be known: knowns must be Float64 inputs or continuous states", v.name)
                };
                return Err(self.refuse(call, &text));
            }
            for k in 0..self.len(p) {
                out.push((v.value_reference, k));
            }
        }
        Ok(out)
    }

    /// fmi3GetDirectionalDerivative (`adjoint` false: sensitivity = J seed)
    /// and fmi3GetAdjointDerivative (true: sensitivity = seedᵀ J), with
    /// J_ij = ∂unknown_i/∂known_j at the current state.
    pub fn derivative(
        &mut self,
        call: Call,
        adjoint: bool,
        unknowns: &[ValueReference],
        knowns: &[ValueReference],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Status {
        if let Err(s) = self.enter(call) {
            return s;
        }
        let u = match self.jacobian_elements(call, unknowns, true) {
            Ok(e) => e,
            Err(s) => return s,
        };
        let k = match self.jacobian_elements(call, knowns, false) {
            Ok(e) => e,
            Err(s) => return s,
        };
        let (seeded, sensed) = if adjoint { (&u, &k) } else { (&k, &u) };
        if seed.len() != seeded.len() || sensitivity.len() != sensed.len() {
            let text = format!(
                "nSeed = {} and nSensitivity = {}: the {} have {} values and the {} {}",
                seed.len(),
                sensitivity.len(),
                if adjoint { "unknowns" } else { "knowns" },
                seeded.len(),
                if adjoint { "knowns" } else { "unknowns" },
                sensed.len()
            );
            return self.refuse(call, &text);
        }
        if let Some((i, x)) = seed.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return self.refuse(call, &format!("seed[{i}] = {x} is not finite"));
        }
        if self.core.model.is_none() && self.core.state == State::Terminated {
            sensitivity.fill(f64::NAN);
            return Status::Ok;
        }
        if let Err(s) = self.ensure_model(call) {
            return s;
        }
        sensitivity.fill(0.0);
        for (i, &unknown) in u.iter().enumerate() {
            for (j, &known) in k.iter().enumerate() {
                let model = self.core.model.as_ref().expect("built above");
                let d = match model.partial_derivative(unknown, known, &self.core.values) {
                    Ok(d) => d,
                    Err(e) => return self.refuse(call, &e),
                };
                if adjoint {
                    sensitivity[j] += seed[i] * d;
                } else {
                    sensitivity[i] += d * seed[j];
                }
            }
        }
        Status::Ok
    }

    /// Checks a state-vector argument of `n` values.
    fn state_vector(&mut self, call: Call, n: usize) -> Result<(), Status> {
        let count: usize = self.layout.iter().map(|(_, _, n)| n).sum();
        if n == count {
            Ok(())
        } else {
            let text = format!("nContinuousStates = {n}: the model has {count} continuous states with the current structural parameters");
            Err(self.refuse(call, &text))
        }
    }

    /// fmi3GetNumberOfContinuousStates: with the current structural parameters.
    pub fn number_of_continuous_states(&mut self, call: Call) -> Result<usize, Status> {
        self.enter(call)?;
        Ok(self.layout.iter().map(|(_, _, n)| n).sum())
    }

    /// fmi3GetNumberOfEventIndicators.
    pub fn number_of_event_indicators(&mut self, call: Call) -> Result<usize, Status> {
        self.enter(call)?;
        Ok(self.core.values.indicators.len())
    }

    /// fmi3EnterEventMode: from Continuous-Time Mode (Model Exchange) or
    /// Step Mode (Co-Simulation, only when instantiated with eventModeUsed:
    /// section 4.2.1, "must not be called" otherwise).
    pub fn enter_event_mode(&mut self, call: Call) -> Status {
        if let Err(s) = self.enter(call) {
            return s;
        }
        if self.core.interface == Interface::CoSimulation && !self.control.event_mode_used {
            return self.refuse(
                call,
                "illegal call sequence: fmi3EnterEventMode must not be called in a Co-Simulation instance created with eventModeUsed = fmi3False (section 4.2.1)",
            );
        }
        self.core.state = State::EventMode;
        Status::Ok
    }

    /// fmi3EnterStepMode: from Event Mode back to Step Mode (Co-Simulation
    /// with eventModeUsed); the event indicators are taken afresh, so that
    /// the next step detects crossings from the state the importer's event
    /// handling left.
    pub fn enter_step_mode(&mut self, call: Call) -> Status {
        if let Err(s) = self.enter(call) {
            return s;
        }
        let model = self
            .core
            .model
            .as_ref()
            .expect("Event Mode implies a built model");
        fmi_core::integrate::refresh_indicators(model, &mut self.core.values);
        self.core.state = State::StepMode;
        Status::Ok
    }

    /// fmi3UpdateDiscreteStates: the model's discrete update at the current
    /// time. A model that cannot go on: fmi3Error.
    pub fn update_discrete_states(&mut self, call: Call) -> Result<DiscreteUpdate, Status> {
        self.enter(call)?;
        let Some(model) = self.core.model.as_mut() else {
            unreachable!("Event Mode implies a built model")
        };
        match model.update_discrete_states(&mut self.core.values) {
            Ok(update) => {
                self.core.values.next_event_time = update.next_event_time;
                self.terminate_asked =
                    update.terminate_simulation && self.core.interface == Interface::CoSimulation;
                Ok(update)
            }
            Err(e) => Err(self.refuse(call, &e)),
        }
    }

    /// fmi3EvaluateDiscreteStates: optional for the importer, and the FMU
    /// must not rely on it (section 2.3.5): fmi3UpdateDiscreteStates
    /// evaluates them; nothing to do here.
    pub fn evaluate_discrete_states(&mut self, call: Call) -> Status {
        match self.enter(call) {
            Ok(()) => Status::Ok,
            Err(s) => s,
        }
    }

    /// fmi3EnterContinuousTimeMode.
    pub fn enter_continuous_time_mode(&mut self, call: Call) -> Status {
        self.transition(call, State::ContinuousTimeMode)
    }

    /// fmi3CompletedIntegratorStep: (enterEventMode, terminateSimulation),
    /// both false, and the status of what the model reports of the step.
    pub fn completed_integrator_step(
        &mut self,
        call: Call,
    ) -> Result<(bool, bool, Status), Status> {
        self.enter(call)?;
        self.core.last_successful_time = self.core.values.time;
        let Some(model) = self.core.model.as_mut() else {
            unreachable!("Continuous-Time Mode implies a built model")
        };
        let outcome = model.completed_integrator_step(&self.core.values);
        let terminate = outcome.terminated_at.is_some();
        Ok((false, terminate, self.report(call, outcome)))
    }

    /// The status of a step the model took: fmi3Warning, logged, when it
    /// reports one.
    fn report(&self, call: Call, outcome: StepOutcome) -> Status {
        match outcome.warning {
            None => Status::Ok,
            Some(text) => {
                self.log(Status::Warning, Category::StatusWarning, call, &text);
                Status::Warning
            }
        }
    }

    /// fmi3SetTime: a finite time. Past stopTime it is accepted with
    /// fmi3Warning, as the integrator's look-ahead (see the FMI 2.0 layer's
    /// fmi2SetTime for why).
    pub fn set_time(&mut self, call: Call, t: f64) -> Status {
        if let Err(s) = self.enter(call) {
            return s;
        }
        if !t.is_finite() {
            return self.refuse(call, &format!("time = {t} is not finite"));
        }
        self.core.values.time = t;
        if let Some(stop) = self.core.stop_time {
            if t > stop + STOP_MATCH * stop.abs().max(1.0) {
                self.log(
                    Status::Warning,
                    Category::StatusWarning,
                    call,
                    &format!("time = {t} is past stopTime = {stop}: accepted as an integrator's look-ahead; results past stopTime are not part of the experiment"),
                );
                return Status::Warning;
            }
        }
        Status::Ok
    }

    /// fmi3SetContinuousStates: the compact state vector, all finite.
    pub fn set_continuous_states(&mut self, call: Call, x: &[f64]) -> Status {
        if let Err(s) = self
            .enter(call)
            .and_then(|_| self.state_vector(call, x.len()))
        {
            return s;
        }
        if let Some((i, v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return self.refuse(call, &format!("x[{i}] = {v} is not finite"));
        }
        let Some(model) = self.core.model.as_mut() else {
            unreachable!("Continuous-Time Mode implies a built model")
        };
        model.continuous_states(&self.core.values, &mut self.padded);
        view::expand(&self.layout, x, &mut self.padded);
        model.set_continuous_states(&mut self.core.values, &self.padded);
        Status::Ok
    }

    /// The model for a call that reads it; None in Terminated without one.
    fn model_for(&mut self, call: Call) -> Result<Option<&M>, Status> {
        if self.core.model.is_none() && self.core.state == State::Terminated {
            return Ok(None);
        }
        self.ensure_model(call).map(Some)
    }

    /// fmi3GetContinuousStates: compact.
    pub fn get_continuous_states(&mut self, call: Call, out: &mut [f64]) -> Status {
        if let Err(s) = self
            .enter(call)
            .and_then(|_| self.state_vector(call, out.len()))
        {
            return s;
        }
        match self.model_for(call) {
            Ok(Some(_)) => {
                let model = self.core.model.as_ref().expect("built above");
                model.continuous_states(&self.core.values, &mut self.padded);
            }
            Ok(None) => self.padded.fill(f64::NAN),
            Err(s) => return s,
        }
        view::compact(&self.layout, &self.padded, out);
        Status::Ok
    }

    /// fmi3GetContinuousStateDerivatives: with the current inputs, compact.
    pub fn get_derivatives(&mut self, call: Call, out: &mut [f64]) -> Status {
        if let Err(s) = self
            .enter(call)
            .and_then(|_| self.state_vector(call, out.len()))
        {
            return s;
        }
        match self.model_for(call) {
            Ok(Some(_)) => {
                let model = self.core.model.as_ref().expect("built above");
                model.derivatives(&self.core.values, &mut self.padded);
            }
            Ok(None) => self.padded.fill(f64::NAN),
            Err(s) => return s,
        }
        view::compact(&self.layout, &self.padded, out);
        if self.core.model.is_some() {
            if let Some((i, x)) = out.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                let text = format!("the derivative of state {i} is {x} at the current state: the state is too large for the model");
                return self.discard(call, &text);
            }
        }
        Status::Ok
    }

    /// fmi3GetEventIndicators: nEventIndicators must be their number.
    pub fn get_event_indicators(&mut self, call: Call, out: &mut [f64]) -> Status {
        if let Err(s) = self.enter(call) {
            return s;
        }
        let count = self.core.values.indicators.len();
        if out.len() != count {
            let text = format!(
                "nEventIndicators = {}: the model has {count} event indicators",
                out.len()
            );
            return self.refuse(call, &text);
        }
        match self.model_for(call) {
            Ok(Some(_)) => {
                let model = self.core.model.as_ref().expect("built above");
                model.event_indicators(&self.core.values, out);
            }
            Ok(None) => out.fill(f64::NAN),
            Err(s) => return s,
        }
        Status::Ok
    }

    /// fmi3GetNominalsOfContinuousStates: those of the model description,
    /// refined by the model for its parameters once it is built; compact.
    pub fn get_nominals(&mut self, call: Call, out: &mut [f64]) -> Status {
        if let Err(s) = self
            .enter(call)
            .and_then(|_| self.state_vector(call, out.len()))
        {
            return s;
        }
        self.table.declared_nominals(&mut self.padded);
        if let Some(m) = &self.core.model {
            m.nominals(&mut self.padded);
        }
        view::compact(&self.layout, &self.padded, out);
        Status::Ok
    }
}

/// Why `x` is not a value of `v`, if it is not.
#[inline]
fn check_value<T: FmiType>(
    table: &ModelTable,
    v: &Variable,
    structural: bool,
    is_state: bool,
    x: &T,
) -> Result<(), String> {
    match x.to_value(v.scalar_type)? {
        r if (v.causality == Causality::Input || is_state) && r.is_non_finite() => {
            Err(format!("{} is invalid: allowed finite values", r.to_text()))
        }
        Value::Int32(i) if v.declared_type.is_some() => match table.info().enumeration_of(v) {
            Some(e) if e.item(i).is_none() => Err(format!(
                "{i} is not an item of {}: allowed {}",
                e.name,
                e.items_text()
            )),
            _ => Ok(()),
        },
        Value::Int32(i) if structural => {
            let (min, max) = (v.min.unwrap_or(1.0), v.max.unwrap_or(f64::MAX));
            if f64::from(i) < min || f64::from(i) > max {
                Err(format!(
                    "{i} is out of range: allowed {min} to {max} (it sizes the arrays)"
                ))
            } else {
                Ok(())
            }
        }
        _ => Ok(()),
    }
}
