//! What a model provides to be served as an FMU, and the values the layer keeps for it.

use crate::ffi::InfoCell;
use crate::variables::{Causality, ModelInfo, ScalarType, Value, ValueReference};

/// A co-simulation model: a variable table, a constructor from parameter
/// values, outputs at the current state, and a step over a held input.
///
/// The layer owns all parameter and input values (set and get by the
/// importer) and the FMI state machine; the model only computes.
pub trait Model: Sized + Send + Clone + 'static {
    /// Where the model's info is kept (a `static InfoCell` of the model crate).
    fn info_cell() -> &'static InfoCell;

    /// Builds the model's identity and variable table (called once per load).
    fn build_info() -> ModelInfo;

    /// Identity and variable table, built on first use.
    fn info() -> &'static ModelInfo {
        Self::info_cell().get_or_init(Self::build_info)
    }

    /// Builds the model from the current parameter values, at rest at
    /// `start_time` (the experiment's). The error text names the offending
    /// parameter, its value and the allowed range.
    fn build(values: &Values, start_time: f64) -> Result<Self, String>;

    /// The value of an output or calculated parameter (`vr` is one of those,
    /// of the type the table gives) at the current state with the current
    /// inputs; an error text when it is not defined for this configuration.
    fn compute(&self, vr: ValueReference, values: &Values) -> Result<Value, String>;

    /// Advances by `h` > 0 with the inputs in `values` held constant.
    fn do_step(&mut self, values: &Values, h: f64) -> Result<(), String>;

    /// Everything that evolves in time (the model's own time and state), for
    /// serialized FMU states; the rest is rebuilt from the parameters.
    fn export_state(&self) -> Vec<f64>;

    /// Restores what [`Model::export_state`] gave, into a model freshly built
    /// from the same parameters. The error says what does not fit.
    fn import_state(&mut self, state: &[f64]) -> Result<(), String>;

    /// ∂unknown/∂known at the current state: `unknown` an output, `known` an
    /// input. The error says why a pair is not provided.
    fn partial_derivative(
        &self,
        unknown: ValueReference,
        known: ValueReference,
    ) -> Result<f64, String>;
}

/// The current value of every parameter and input, indexed by value reference.
#[derive(Debug, Clone, PartialEq)]
pub struct Values {
    /// Position in the variable table with its type and causality, per value
    /// reference (dense: value references are small integers). Kept compact so
    /// that get and set do not touch the full table on the hot path.
    index: Vec<Option<Slot>>,
    /// Stored values, per table position (`None` for computed variables).
    values: Vec<Option<Value>>,
}

impl Values {
    /// The start values of `info`'s parameters and inputs.
    pub fn defaults(info: &ModelInfo) -> Self {
        let size = info
            .variables
            .iter()
            .map(|v| v.value_reference as usize + 1)
            .max()
            .unwrap_or(0);
        let mut index = vec![None; size];
        for (i, v) in info.variables.iter().enumerate() {
            index[v.value_reference as usize] = Some(Slot {
                position: i,
                scalar_type: v.scalar_type,
                causality: v.causality,
            });
        }
        let values = info
            .variables
            .iter()
            .map(|v| match v.causality {
                Causality::Parameter | Causality::Input => v.start,
                _ => None,
            })
            .collect();
        Values { index, values }
    }

    /// Where `vr` is in the variable table, with its type and causality.
    #[inline]
    pub fn slot(&self, vr: ValueReference) -> Option<Slot> {
        self.index.get(vr as usize).copied().flatten()
    }

    /// Position of `vr` in the variable table.
    pub fn position(&self, vr: ValueReference) -> Option<usize> {
        self.slot(vr).map(|s| s.position)
    }

    /// The stored value of `vr`, if it is a parameter or input.
    #[inline]
    pub fn get(&self, vr: ValueReference) -> Option<Value> {
        self.position(vr).and_then(|i| self.values[i])
    }

    /// The stored value per table position (`None` for computed variables).
    pub fn stored(&self) -> &[Option<Value>] {
        &self.values
    }

    /// Stores a value for the variable at table position `i`.
    pub(crate) fn store(&mut self, i: usize, v: Value) {
        self.values[i] = Some(v);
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

/// Where a value reference lives in the table, and what it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Slot {
    /// Position in the variable table.
    pub position: usize,
    /// Its type.
    pub scalar_type: ScalarType,
    /// Its causality.
    pub causality: Causality,
}

/// The type name FMI uses in function names (`fmi2GetReal`, ...).
pub(crate) fn type_name(t: ScalarType) -> &'static str {
    match t {
        ScalarType::Real => "Real",
        ScalarType::Integer => "Integer",
        ScalarType::Boolean => "Boolean",
    }
}
