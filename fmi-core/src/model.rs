//! What a model provides to be served as an FMU, and the values the layer keeps for it.

use std::path::PathBuf;
use std::sync::Arc;

use crate::interface::Interface;
use crate::table::{ModelTable, TableCell};
use crate::variables::{Causality, ModelInfo, ScalarType, Value, ValueReference};

/// A value of the table: the value reference of its row and the element (0
/// for a scalar row).
pub type Element = (ValueReference, usize);

/// Why a model did not take a step. But for [`StepError::Failed`], the
/// model is left exactly as it was before the call.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum StepError {
    /// The step's arguments do not suit the model (for example a step that
    /// is not a whole number of sample periods): fmi2Error, the instance
    /// stays in its state and may go on with another step.
    Refused(String),
    /// The model cannot compute this step (it would overflow, say):
    /// fmi2Discard, state stepFailed, the last successful time is the
    /// step's start.
    Discard(String),
    /// The model failed inside the step and is not as it was (an event it
    /// cannot handle, a derivative that is not finite): fmi2Error and state
    /// error (FMI 3.0: Terminated); an earlier FMU state or a reset lead on.
    Failed(String),
}

/// What a model reports of a step it took (a Co-Simulation step, or a
/// Model Exchange integrator step it was told of).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StepOutcome {
    /// Something the importer should know, though the step is taken (the
    /// model left the range where it holds, say): logged under
    /// `logStatusWarning`, and the call returns fmi2Warning (fmi3Warning).
    pub warning: Option<String>,
    /// The model asked to end the simulation at this time (at or before the
    /// step's end): the step ends there (FMI 2.0: fmi2Discard with
    /// fmi2Terminated; FMI 3.0: terminateSimulation).
    pub terminated_at: Option<f64>,
    /// The step ended before its end at this time (FMI 3.0 early return,
    /// only when [`StepControl::early_return_allowed`]).
    pub returned_early_at: Option<f64>,
    /// An event happened where the step ended and is left to the importer's
    /// Event Mode (FMI 3.0 eventHandlingNeeded, only when
    /// [`StepControl::event_mode_used`]).
    pub event_handling_needed: bool,
}

impl StepOutcome {
    /// A step with nothing to report.
    pub const OK: StepOutcome = StepOutcome {
        warning: None,
        terminated_at: None,
        returned_early_at: None,
        event_handling_needed: false,
    };

    /// A step taken with a warning.
    pub fn warning(text: String) -> Self {
        StepOutcome {
            warning: Some(text),
            ..StepOutcome::OK
        }
    }
}

/// What the intermediate-update callback is told after an internal step:
/// FMI 3.0's `intermediateUpdateTime` and `canReturnEarly` (the step is
/// always finished; intermediate variables are neither set nor got).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntermediatePoint {
    /// The time the internal step reached.
    pub time: f64,
    /// The importer may ask the step to return early.
    pub can_return_early: bool,
}

/// The importer's intermediate-update callback: `Some(t)` when it asks
/// the step to return early at `t` (FMI 3.0 `earlyReturnRequested`,
/// `earlyReturnTime`).
pub type IntermediateUpdate = Arc<dyn Fn(IntermediatePoint) -> Option<f64> + Send + Sync>;

/// How the importer runs the Co-Simulation step (FMI 3.0's
/// fmi3InstantiateCoSimulation arguments; FMI 2.0: none of them). The
/// layer's default step ([`crate::integrate::advance`]) follows it.
#[derive(Clone, Default)]
pub struct StepControl {
    /// `eventModeUsed`: an event where the step ends is left to the
    /// importer (an event inside a step that may not return early is
    /// handled inside it, as the Reference-FMUs do).
    pub event_mode_used: bool,
    /// `earlyReturnAllowed`: the step returns at the first event.
    pub early_return_allowed: bool,
    /// The intermediate-update callback, when the importer gave one.
    pub intermediate_update: Option<IntermediateUpdate>,
    /// Where the default step's internal grid starts (the experiment's
    /// start time; the instance sets it before each step).
    pub grid_origin: f64,
}

impl std::fmt::Debug for StepControl {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StepControl")
            .field("event_mode_used", &self.event_mode_used)
            .field("early_return_allowed", &self.early_return_allowed)
            .field("intermediate_update", &self.intermediate_update.is_some())
            .field("grid_origin", &self.grid_origin)
            .finish()
    }
}

/// What a model's discrete update tells the importer (fmi2EventInfo,
/// fmi3UpdateDiscreteStates' flags).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EventUpdate {
    /// The discrete states changed so that another update is needed at the
    /// same instant (event iteration).
    pub discrete_states_need_update: bool,
    /// The model asks to end the simulation.
    pub terminate_simulation: bool,
    /// The nominal values of the continuous states changed.
    pub nominals_of_continuous_states_changed: bool,
    /// The values of the continuous states changed (a reinitialisation).
    pub values_of_continuous_states_changed: bool,
    /// The time of the next time event, if there is one.
    pub next_event_time: Option<f64>,
}

/// What a model is built with besides its parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Context {
    /// The experiment's start time.
    pub start_time: f64,
    /// The interface of the instance.
    pub interface: Interface,
    /// The FMU's `resources/` folder, unpacked, when the importer gave a
    /// location that names a local folder.
    pub resources: Option<PathBuf>,
}

impl Context {
    /// The path of `file` in the FMU's `resources/` folder; the error says
    /// that the importer gave no resource location.
    pub fn resource(&self, file: &str) -> Result<PathBuf, String> {
        match &self.resources {
            Some(dir) => Ok(dir.join(file)),
            None => Err(format!(
                "the importer gave no resource location (a local folder): {file} cannot be found"
            )),
        }
    }
}

/// A model: a variable table, a constructor from parameter values, and the
/// model's equations. Only the table and the constructor are required;
/// every other method has a default that fits a model whose values all
/// live in the layer's value store ([`Values`]): its states, discrete
/// states and outputs with start values are stored there, so FMU states
/// need nothing of the model. A model that keeps its own state (and caches)
/// implements what it needs of the rest.
///
/// The layer owns the value store and the FMI state machine; the model only
/// computes. FMU states are clones of the model and the store: a
/// `clone_from` that reuses the target's buffers makes fmi2GetFMUstate and
/// fmi2SetFMUstate cost a copy.
pub trait Model: Sized + Send + Clone + 'static {
    /// Where the model's table is kept (a `static TableCell` of the model
    /// crate; [`table_cell!`](crate::table_cell) writes this method).
    fn cell() -> &'static TableCell;

    /// Builds the model's identity and variable table.
    fn build_info() -> ModelInfo;

    /// The table, built when not held already.
    fn table() -> Arc<ModelTable> {
        Self::cell().acquire(Self::build_info)
    }

    /// Sections of the model's `documentation/index.html` (an HTML
    /// fragment, from `<h2>` down) that the generated page puts before the
    /// variable table: what the model is, its equations, where it holds.
    /// By default none. The error says why they cannot be written.
    fn documentation(_table: &ModelTable) -> Result<String, String> {
        Ok(String::new())
    }

    /// Builds the model from the current values (its parameters), at rest
    /// at the experiment's start. The error text names the offending
    /// parameter, its value and the allowed range.
    fn build(values: &Values, context: &Context) -> Result<Self, String>;

    /// A tunable parameter changed during the run (Event Mode, between
    /// Co-Simulation steps): the new values are in `values`. By default
    /// nothing happens: a model that reads its parameters from the store
    /// sees them. An error refuses the change (the old values are restored).
    fn tune(&mut self, _values: &Values) -> Result<(), String> {
        Ok(())
    }

    /// The value of a variable the model computes (an output, calculated
    /// parameter, local, state or derivative; of the type the table gives)
    /// at the current state with the current inputs. Every declared
    /// variable has a value in every configuration; an error is a bug of
    /// the model. By default: the value in the store, else, for a
    /// derivative, the element of [`Model::derivatives`].
    fn compute(&self, (vr, k): Element, values: &Values) -> Result<Value, String> {
        if let Some(v) = values.element(vr, k) {
            return Ok(v);
        }
        let table = values.table();
        if let Some(position) = table.slot(vr).map(|s| s.position) {
            if let Some(row) = table.derivative_of(position) {
                // A small model's derivatives on the stack: no allocation
                // per fmi2GetReal of a derivative.
                let n = table.state_count();
                let mut small = [0.0; 32];
                let mut large = Vec::new();
                let dx: &mut [f64] = if n <= small.len() {
                    &mut small[..n]
                } else {
                    large.resize(n, 0.0);
                    &mut large
                };
                self.derivatives(values, dx);
                return Ok(Value::Float64(dx[row.offset + k]));
            }
        }
        let name = table
            .variable(vr)
            .map_or_else(|| format!("value reference {vr}"), |v| v.element_name(k));
        Err(format!(
            "{name}: the model computes no value for it (no start value, no `compute`)"
        ))
    }

    /// [`Model::compute`] of a Float64 variable, on the getters' fast path:
    /// by default the store's value when it holds one, else `compute`'s.
    #[inline]
    fn compute_real(&self, (vr, k): Element, values: &Values) -> Result<f64, String> {
        match values.stored_real(vr + k as ValueReference) {
            Some(x) => Ok(x),
            None => computed_real(self, (vr, k), values),
        }
    }

    /// Co-Simulation: advances by `h` > 0 with the inputs in `values` held
    /// constant. By default the layer's fixed-step integration
    /// ([`crate::integrate::advance`]): forward Euler at
    /// [`ModelInfo::fixed_internal_step`], time events met exactly, state
    /// events at the internal step where an indicator changes sign, each
    /// event handled by [`Model::update_discrete_states`].
    fn do_step(&mut self, values: &mut Values, h: f64) -> Result<StepOutcome, StepError> {
        crate::integrate::advance(self, values, h)
    }

    /// Everything that evolves in time, or that the results depend on
    /// besides the parameters and the value store (the model's own time and
    /// state, caches whose content changes results in the last bits), for
    /// serialized FMU states; the rest is rebuilt from the parameters. By
    /// default nothing: the model keeps nothing of its own.
    fn export_state(&self) -> Vec<f64> {
        Vec::new()
    }

    /// Restores what [`Model::export_state`] gave, into a model freshly built
    /// from the same parameters. The error says what does not fit.
    fn import_state(&mut self, state: &[f64]) -> Result<(), String> {
        if state.is_empty() {
            Ok(())
        } else {
            Err(format!(
                "{} model values for a model that keeps none",
                state.len()
            ))
        }
    }

    /// ∂unknown/∂known at the current state and inputs (`values`):
    /// `unknown` an output or a derivative, `known` an input or a continuous
    /// state. The error says why a pair is not provided. By default none is
    /// (a model that declares `directional_derivative` provides them).
    fn partial_derivative(
        &self,
        _unknown: Element,
        _known: Element,
        _values: &Values,
    ) -> Result<f64, String> {
        Err("the model provides no partial derivatives".into())
    }

    /// Model Exchange: the continuous states, in the table's state-vector
    /// layout ([`ModelTable::states`]: every state row at its largest size).
    /// By default read from the store.
    #[inline]
    fn continuous_states(&self, values: &Values, x: &mut [f64]) {
        values.read_states(x);
    }

    /// Model Exchange: sets the continuous states (finite, checked by the
    /// layer), in the same layout. By default written to the store.
    #[inline]
    fn set_continuous_states(&mut self, values: &mut Values, x: &[f64]) {
        values.write_states(x);
    }

    /// The derivatives of the continuous states at the current state and
    /// time with the current inputs, in the same layout. A model with
    /// continuous states implements it; by default there are none.
    fn derivatives(&self, _values: &Values, _dx: &mut [f64]) {}

    /// The event indicators at the current state and time, one per value of
    /// [`ModelInfo::event_indicators`]: an event happens where one changes
    /// from > 0 to ≤ 0 or back. By default there are none.
    fn event_indicators(&self, _values: &Values, _z: &mut [f64]) {}

    /// At an event (a time event, a state event, the initial one after
    /// initialization, or a step event): updates the discrete states and
    /// reinitialises continuous ones, at the time in `values`. By default
    /// nothing changes and no time event follows. An error (a model that
    /// cannot go on) is fmi2Error / fmi3Error.
    fn update_discrete_states(&mut self, _values: &mut Values) -> Result<EventUpdate, String> {
        Ok(EventUpdate::default())
    }

    /// Model Exchange: the integrator completed a step at the current state
    /// (fmi2CompletedIntegratorStep, fmi3CompletedIntegratorStep). By
    /// default nothing to report.
    fn completed_integrator_step(&mut self, _values: &Values) -> StepOutcome {
        StepOutcome::OK
    }

    /// Model Exchange: the nominal value of each continuous state (> 0), in
    /// the same layout. `out` holds those of the model description; a model
    /// overwrites those its parameters change.
    fn nominals(&self, _out: &mut [f64]) {}
}

/// [`Model::compute_real`] of a value the store does not hold: through
/// [`Model::compute`] (kept out of line, so the store's path stays small).
#[inline(never)]
fn computed_real<M: Model>(model: &M, (vr, k): Element, values: &Values) -> Result<f64, String> {
    match model.compute((vr, k), values)? {
        Value::Float64(x) => Ok(x),
        other => Err(format!(
            "value reference {vr}: the model computes a {} for a Float64",
            other.scalar_type().name()
        )),
    }
}

/// Writes a model's [`Model::cell`]: a `static` table cell of its own.
///
/// ```ignore
/// impl Model for Dahlquist {
///     fmi_core::table_cell!();
///     // ...
/// }
/// ```
#[macro_export]
macro_rules! table_cell {
    () => {
        fn cell() -> &'static $crate::TableCell {
            static CELL: $crate::TableCell = $crate::TableCell::new();
            &CELL
        }
    };
}

/// Everything the layer keeps for a model besides the model itself: the
/// value of every variable that has one stored (parameters, inputs,
/// constants, and whatever has a start value or the model stores: states,
/// discrete states), indexed by value reference, the time, and the
/// bookkeeping of events (the next time event, the event indicators after
/// the last event). An FMU state holds a copy.
///
/// Float64 values, the ones a model reads and writes on every step, are
/// kept in a dense array of their own (a read or write is one access);
/// the other types as [`Value`]s.
#[derive(Debug)]
pub struct Values {
    /// The table the values are of.
    table: Arc<ModelTable>,
    /// Per value reference: what it holds.
    kinds: Vec<Held>,
    /// The Float64 values (where `kinds` says [`Held::Float64`]).
    reals: Vec<f64>,
    /// The values of the other types (where `kinds` says [`Held::Other`]).
    others: Vec<Option<Value>>,
    /// The model's time: the experiment's start, then the communication
    /// point reached (Co-Simulation) or the time fmi2SetTime set (Model
    /// Exchange).
    pub time: f64,
    /// The next time event the model announced.
    pub next_event_time: Option<f64>,
    /// The event indicators after the last event or step (the default
    /// Co-Simulation step detects sign changes against them).
    pub indicators: Vec<f64>,
    /// Working space of the default Co-Simulation step (not a value: not
    /// cloned, compared or serialized), boxed so that the step takes it out
    /// and puts it back by one pointer.
    pub(crate) scratch: Option<Box<Scratch>>,
    /// How the importer runs the Co-Simulation step (not a value: not
    /// cloned, compared or serialized; the instance sets it).
    pub control: StepControl,
}

/// What a value reference of the store holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
enum Held {
    Nothing,
    Float64,
    Other,
}

/// The default step's buffers, kept between steps.
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    pub(crate) x: Vec<f64>,
    pub(crate) dx: Vec<f64>,
    pub(crate) z: Vec<f64>,
}

impl PartialEq for Values {
    fn eq(&self, other: &Self) -> bool {
        (0..self.len().max(other.len()) as ValueReference)
            .all(|vr| same_bits(self.get(vr), other.get(vr)))
            && self.time.to_bits() == other.time.to_bits()
            && self.next_event_time.map(f64::to_bits) == other.next_event_time.map(f64::to_bits)
            && self.indicators == other.indicators
    }
}

/// Equal to the bit (NaN equal to itself).
fn same_bits(a: Option<Value>, b: Option<Value>) -> bool {
    let bits = |v: Option<Value>| match v {
        Some(Value::Float64(x)) => Some(Value::UInt64(x.to_bits())),
        Some(Value::Float32(x)) => Some(Value::UInt32(x.to_bits())),
        other => other,
    };
    bits(a) == bits(b)
}

impl Clone for Values {
    fn clone(&self) -> Self {
        Values {
            table: Arc::clone(&self.table),
            kinds: self.kinds.clone(),
            reals: self.reals.clone(),
            others: self.others.clone(),
            time: self.time,
            next_event_time: self.next_event_time,
            indicators: self.indicators.clone(),
            scratch: None,
            control: StepControl::default(),
        }
    }

    fn clone_from(&mut self, source: &Self) {
        if !Arc::ptr_eq(&self.table, &source.table) {
            self.table = Arc::clone(&source.table);
        }
        self.kinds.clone_from(&source.kinds);
        self.reals.clone_from(&source.reals);
        self.others.clone_from(&source.others);
        self.time = source.time;
        self.next_event_time = source.next_event_time;
        self.indicators.clone_from(&source.indicators);
    }
}

impl Values {
    /// The continuous states in the store, in the table's state-vector
    /// layout (the default [`Model::continuous_states`]). Panics on a
    /// state that holds no value.
    #[inline]
    pub fn read_states(&self, x: &mut [f64]) {
        if self.table.states_are_float64() {
            for (x, &i) in x.iter_mut().zip(self.table.state_values()) {
                *x = self.real(i as ValueReference);
            }
        } else {
            self.read_states_any(x);
        }
    }

    /// [`Values::read_states`] with Float32 states among them.
    #[inline(never)]
    fn read_states_any(&self, x: &mut [f64]) {
        for row in self.table.states() {
            let vr = self.table.info().variables[row.state].value_reference;
            for k in 0..row.size {
                x[row.offset + k] = self.float(vr, k);
            }
        }
    }

    /// Stores the continuous states `x`, in the table's state-vector
    /// layout (the default [`Model::set_continuous_states`]); a Float32
    /// state is rounded to its type.
    #[inline]
    pub fn write_states(&mut self, x: &[f64]) {
        if self.table.states_are_float64() {
            for (&x, &i) in x.iter().zip(self.table.state_values()) {
                self.kinds[i] = Held::Float64;
                self.reals[i] = x;
            }
        } else {
            self.write_states_any(x);
        }
    }

    /// [`Values::write_states`] with Float32 states among them.
    #[inline(never)]
    fn write_states_any(&mut self, x: &[f64]) {
        let Values {
            table,
            kinds,
            reals,
            others,
            ..
        } = self;
        for row in table.states() {
            let v = &table.info().variables[row.state];
            for k in 0..row.size {
                let i = v.value_reference as usize + k;
                if v.scalar_type == ScalarType::Float32 {
                    kinds[i] = Held::Other;
                    others[i] = Some(Value::Float32(x[row.offset + k] as f32));
                } else {
                    kinds[i] = Held::Float64;
                    reals[i] = x[row.offset + k];
                }
            }
        }
    }

    /// The table the values are of.
    #[inline]
    pub fn table(&self) -> &ModelTable {
        &self.table
    }

    /// The start values of the table (every variable with one, every
    /// element of an array), time 0, no events.
    pub fn defaults(table: &Arc<ModelTable>) -> Self {
        let n = table.vr_count();
        let mut values = Values {
            table: Arc::clone(table),
            kinds: vec![Held::Nothing; n],
            reals: vec![0.0; n],
            others: vec![None; n],
            time: 0.0,
            next_event_time: None,
            indicators: vec![0.0; table.info().event_indicator_count()],
            scratch: None,
            control: StepControl::default(),
        };
        for v in &table.info().variables {
            if let Some(start) = &v.start {
                for k in 0..v.size() {
                    values.store(v.value_reference + k as ValueReference, start.clone());
                }
            }
        }
        values
    }

    /// Whether every parameter of `table` has the same value (bit for bit) here and in `other`.
    pub fn same_parameters(&self, other: &Values, table: &ModelTable) -> bool {
        table
            .info()
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Parameter)
            .all(|v| same_bits(self.get(v.value_reference), other.get(v.value_reference)))
    }

    /// The stored value of `vr`, if any (a copy).
    #[inline]
    pub fn get(&self, vr: ValueReference) -> Option<Value> {
        let i = vr as usize;
        match self.kinds.get(i)? {
            Held::Nothing => None,
            Held::Float64 => Some(Value::Float64(self.reals[i])),
            Held::Other => self.others[i].clone(),
        }
    }

    /// The stored Float64 of `vr`, if it holds one.
    #[inline]
    pub fn stored_real(&self, vr: ValueReference) -> Option<f64> {
        let i = vr as usize;
        match self.kinds.get(i) {
            Some(Held::Float64) => Some(self.reals[i]),
            _ => None,
        }
    }

    /// Whether `vr` holds a value.
    #[inline]
    pub fn holds(&self, vr: ValueReference) -> bool {
        self.kinds
            .get(vr as usize)
            .is_some_and(|k| *k != Held::Nothing)
    }

    /// The stored value of element `k` of the row at `vr` (FMI 2.0 layout:
    /// an array's elements at consecutive value references).
    #[inline]
    pub fn element(&self, vr: ValueReference, k: usize) -> Option<Value> {
        self.get(vr + k as ValueReference)
    }

    /// Stores a value for `vr` (checked by the caller against the table).
    #[inline]
    pub fn store(&mut self, vr: ValueReference, v: impl Into<Value>) {
        let i = vr as usize;
        match v.into() {
            Value::Float64(x) => self.store_real(vr, x),
            other => {
                self.kinds[i] = Held::Other;
                self.others[i] = Some(other);
            }
        }
    }

    /// Stores a Float64 for `vr` (checked by the caller against the table).
    #[inline]
    pub fn store_real(&mut self, vr: ValueReference, x: f64) {
        let i = vr as usize;
        self.kinds[i] = Held::Float64;
        self.reals[i] = x;
    }

    /// Forgets the stored value of `vr`.
    pub fn clear(&mut self, vr: ValueReference) {
        let i = vr as usize;
        self.kinds[i] = Held::Nothing;
        self.others[i] = None;
    }

    /// The number of value references the store holds.
    pub fn len(&self) -> usize {
        self.kinds.len()
    }

    /// Whether the store holds no value reference.
    pub fn is_empty(&self) -> bool {
        self.kinds.is_empty()
    }

    #[cold]
    #[inline(never)]
    fn not_stored(&self, vr: ValueReference, want: &str) -> ! {
        panic!(
            "value reference {vr} is not a stored {want}: {:?}",
            self.get(vr)
        )
    }

    /// A stored Float64. Panics if `vr` holds none (a bug in the model).
    #[inline]
    pub fn real(&self, vr: ValueReference) -> f64 {
        let i = vr as usize;
        match self.kinds.get(i) {
            Some(Held::Float64) => self.reals[i],
            _ => self.not_stored(vr, "Float64"),
        }
    }

    /// Element `k` of a stored float row (Float64 or Float32) as f64.
    /// Panics if it holds none.
    #[inline]
    pub fn float(&self, vr: ValueReference, k: usize) -> f64 {
        let vr = vr + k as ValueReference;
        let i = vr as usize;
        match self.kinds.get(i) {
            Some(Held::Float64) => self.reals[i],
            Some(Held::Other) => match self.others[i] {
                Some(Value::Float32(x)) => f64::from(x),
                _ => self.not_stored(vr, "float"),
            },
            _ => self.not_stored(vr, "float"),
        }
    }

    /// A stored value of another type than Float64.
    #[inline]
    fn other(&self, vr: ValueReference) -> Option<&Value> {
        self.others.get(vr as usize).and_then(Option::as_ref)
    }

    /// A stored Int32 (or Enumeration). Panics if `vr` holds none.
    pub fn integer(&self, vr: ValueReference) -> i32 {
        match self.other(vr) {
            Some(Value::Int32(x)) => *x,
            _ => self.not_stored(vr, "Int32"),
        }
    }

    /// A stored Boolean. Panics if `vr` holds none.
    pub fn boolean(&self, vr: ValueReference) -> bool {
        match self.other(vr) {
            Some(Value::Boolean(x)) => *x,
            _ => self.not_stored(vr, "Boolean"),
        }
    }

    /// A stored String. Panics if `vr` holds none.
    pub fn string(&self, vr: ValueReference) -> &str {
        match self.other(vr) {
            Some(Value::String(s)) => s,
            _ => self.not_stored(vr, "String"),
        }
    }

    /// A stored Binary. Panics if `vr` holds none.
    pub fn binary(&self, vr: ValueReference) -> &[u8] {
        match self.other(vr) {
            Some(Value::Binary(b)) => b,
            _ => self.not_stored(vr, "Binary"),
        }
    }

    /// The stored value of `vr`, of any type (a copy). Panics if it holds none.
    pub fn value(&self, vr: ValueReference) -> Value {
        match self.get(vr) {
            Some(v) => v,
            None => self.not_stored(vr, "value"),
        }
    }
}

/// The type name FMI 2.0 uses in function names (`fmi2GetReal`, ...), or
/// the FMI 3.0 name of a type FMI 2.0 does not have.
pub fn type_name(t: ScalarType) -> &'static str {
    t.fmi2_name().unwrap_or_else(|| t.name())
}
