//! What a model provides to be served as an FMU, and the values the layer keeps for it.

use std::sync::Arc;

use crate::interface::Interface;
use crate::table::{ModelTable, TableCell};
use crate::variables::{Causality, ModelInfo, ScalarType, Value, ValueReference};

/// A value of the table: the value reference of its row and the element (0
/// for a scalar row).
pub type Element = (ValueReference, usize);

/// Why a model did not take a step. Whatever the variant, the model is left
/// exactly as it was before the call.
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
}

/// What a model reports of a step it took (a Co-Simulation step, or a
/// Model Exchange integrator step it was told of).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct StepOutcome {
    /// Something the importer should know, though the step is taken (the
    /// model left the range where it holds, say): logged under
    /// `logStatusWarning`, and the call returns fmi2Warning (fmi3Warning).
    pub warning: Option<String>,
}

impl StepOutcome {
    /// A step with nothing to report.
    pub const OK: StepOutcome = StepOutcome { warning: None };

    /// A step taken with a warning.
    pub fn warning(text: String) -> Self {
        StepOutcome {
            warning: Some(text),
        }
    }
}

/// A model: a variable table, a constructor from parameter values, outputs
/// at the current state, a step over a held input (Co-Simulation), and its
/// continuous states and their derivatives (Model Exchange, when the table
/// declares states).
///
/// The layer owns all parameter and input values (set and get by the
/// importer) and the FMI state machine; the model only computes. FMU states
/// are clones of the model: a `clone_from` that reuses the target's buffers
/// makes fmi2GetFMUstate and fmi2SetFMUstate cost a copy.
pub trait Model: Sized + Send + Clone + 'static {
    /// Where the model's table is kept (a `static TableCell` of the model crate).
    fn cell() -> &'static TableCell;

    /// Builds the model's identity and variable table.
    fn build_info() -> ModelInfo;

    /// The table, built when not held already.
    fn table() -> Arc<ModelTable> {
        Self::cell().acquire(Self::build_info)
    }

    /// Builds the model from the current parameter values, at rest at
    /// `start_time` (the experiment's), for an instance of `interface`. The
    /// error text names the offending parameter, its value and the allowed
    /// range.
    fn build(values: &Values, start_time: f64, interface: Interface) -> Result<Self, String>;

    /// The value of a variable the model computes (an output, calculated
    /// parameter, state or derivative; of the type the table gives) at the
    /// current state with the current inputs. Every declared variable has a
    /// value in every configuration; an error is a bug of the model.
    fn compute(&self, variable: Element, values: &Values) -> Result<Value, String>;

    /// Advances by `h` > 0 with the inputs in `values` held constant.
    fn do_step(&mut self, values: &Values, h: f64) -> Result<StepOutcome, StepError>;

    /// Everything that evolves in time, or that the results depend on
    /// besides the parameters (the model's own time and state, caches whose
    /// content changes results in the last bits), for serialized FMU states;
    /// the rest is rebuilt from the parameters.
    fn export_state(&self) -> Vec<f64>;

    /// Restores what [`Model::export_state`] gave, into a model freshly built
    /// from the same parameters. The error says what does not fit.
    fn import_state(&mut self, state: &[f64]) -> Result<(), String>;

    /// ∂unknown/∂known at the current state: `unknown` an output or a
    /// derivative, `known` an input or a continuous state. The error says why
    /// a pair is not provided.
    fn partial_derivative(&self, unknown: Element, known: Element) -> Result<f64, String>;

    /// Model Exchange: the continuous states, in the table's state-vector
    /// layout ([`ModelTable::states`]: every state row at its largest size).
    fn continuous_states(&self, _x: &mut [f64]) {}

    /// Model Exchange: sets the continuous states (finite, checked by the
    /// layer), in the same layout.
    fn set_continuous_states(&mut self, _x: &[f64]) {}

    /// Model Exchange: the derivatives of the continuous states with the
    /// current inputs, in the same layout.
    fn derivatives(&self, _values: &Values, _dx: &mut [f64]) {}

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

/// The current value of every parameter and input, indexed by value
/// reference (`None` for computed variables and unused references).
#[derive(Debug, PartialEq)]
pub struct Values {
    values: Vec<Option<Value>>,
}

impl Clone for Values {
    fn clone(&self) -> Self {
        Values {
            values: self.values.clone(),
        }
    }

    fn clone_from(&mut self, source: &Self) {
        self.values.clone_from(&source.values);
    }
}

impl Values {
    /// The start values of the table's parameters and inputs.
    pub fn defaults(table: &ModelTable) -> Self {
        let mut values = vec![None; table.vr_count()];
        for v in &table.info().variables {
            if matches!(v.causality, Causality::Parameter | Causality::Input) {
                values[v.value_reference as usize] = v.start;
            }
        }
        Values { values }
    }

    /// Whether every parameter of `table` has the same value (bit for bit) here and in `other`.
    pub fn same_parameters(&self, other: &Values, table: &ModelTable) -> bool {
        let bits = |v: Option<Value>| match v {
            Some(Value::Real(x)) => Some((0, x.to_bits())),
            Some(Value::Integer(x)) => Some((1, x as u64)),
            Some(Value::Boolean(x)) => Some((2, u64::from(x))),
            None => None,
        };
        table
            .info()
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Parameter)
            .all(|v| bits(self.get(v.value_reference)) == bits(other.get(v.value_reference)))
    }

    /// The stored value of `vr`, if it is a parameter or input.
    #[inline]
    pub fn get(&self, vr: ValueReference) -> Option<Value> {
        self.values.get(vr as usize).copied().flatten()
    }

    /// Stores a value for `vr` (checked by the caller against the table).
    #[inline]
    pub fn store(&mut self, vr: ValueReference, v: Value) {
        self.values[vr as usize] = Some(v);
    }

    /// A Real parameter or input. Panics if `vr` is not one (a bug in the model).
    #[inline]
    pub fn real(&self, vr: ValueReference) -> f64 {
        match self.get(vr) {
            Some(Value::Real(x)) => x,
            other => panic!("value reference {vr} is not a stored Real: {other:?}"),
        }
    }

    /// An Integer parameter or input. Panics if `vr` is not one.
    pub fn integer(&self, vr: ValueReference) -> i32 {
        match self.get(vr) {
            Some(Value::Integer(x)) => x,
            other => panic!("value reference {vr} is not a stored Integer: {other:?}"),
        }
    }

    /// A Boolean parameter or input. Panics if `vr` is not one.
    pub fn boolean(&self, vr: ValueReference) -> bool {
        match self.get(vr) {
            Some(Value::Boolean(x)) => x,
            other => panic!("value reference {vr} is not a stored Boolean: {other:?}"),
        }
    }
}

/// The type name FMI uses in function names (`fmi2GetReal`, ...).
pub fn type_name(t: ScalarType) -> &'static str {
    match t {
        ScalarType::Real => "Real",
        ScalarType::Integer => "Integer",
        ScalarType::Boolean => "Boolean",
    }
}
