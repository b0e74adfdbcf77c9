//! The variable table and model identity: the one source of truth from which
//! both `modelDescription.xml` and the runtime's get/set are served.

use std::fmt::Write;

/// An FMI value reference.
pub type ValueReference = u32;

/// FMI 2.0 causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Set by the user before initialization (or between steps when tunable).
    Parameter,
    /// Computed from parameters.
    CalculatedParameter,
    /// Set by the master at communication points.
    Input,
    /// Computed by the model.
    Output,
    /// Internal.
    Local,
    /// Time.
    Independent,
}

/// FMI 2.0 variability.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// Never changes.
    Constant,
    /// Fixed after initialization.
    Fixed,
    /// May change at communication points (parameters).
    Tunable,
    /// Changes only at events or communication points.
    Discrete,
    /// Changes continuously in time (Real only).
    Continuous,
}

/// FMI 2.0 initial.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    /// The start value is the value.
    Exact,
    /// The start value is a guess.
    Approx,
    /// Computed by the model.
    Calculated,
}

/// The type of a scalar variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScalarType {
    /// fmi2Real.
    Real,
    /// fmi2Integer.
    Integer,
    /// fmi2Boolean.
    Boolean,
}

/// A value of one of the scalar types.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    /// fmi2Real.
    Real(f64),
    /// fmi2Integer.
    Integer(i32),
    /// fmi2Boolean.
    Boolean(bool),
}

impl Value {
    /// The type of this value.
    pub fn scalar_type(&self) -> ScalarType {
        match self {
            Value::Real(_) => ScalarType::Real,
            Value::Integer(_) => ScalarType::Integer,
            Value::Boolean(_) => ScalarType::Boolean,
        }
    }
}

impl From<f64> for Value {
    fn from(x: f64) -> Self {
        Value::Real(x)
    }
}

impl From<i32> for Value {
    fn from(x: i32) -> Self {
        Value::Integer(x)
    }
}

impl From<bool> for Value {
    fn from(x: bool) -> Self {
        Value::Boolean(x)
    }
}

/// One row of the variable table.
///
/// Rows are written with the constructors ([`Variable::parameter`],
/// [`Variable::input`], [`Variable::output`],
/// [`Variable::calculated_parameter`]) and refined with the builder methods;
/// [`variables!`](macro@crate::variables) gives each its value reference.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Name, unique in the model.
    pub name: String,
    /// Value reference, unique in the model.
    pub value_reference: ValueReference,
    /// What the variable means.
    pub description: String,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// Initial, where the FMI table allows one to be stated.
    pub initial: Option<Initial>,
    /// Type.
    pub scalar_type: ScalarType,
    /// Start value (of `scalar_type`), where one is required or allowed.
    pub start: Option<Value>,
    /// Unit name (Real only), declared in [`ModelInfo::units`].
    pub unit: Option<String>,
    /// Inclusive lower bound declared in the model description.
    pub min: Option<f64>,
    /// Inclusive upper bound declared in the model description.
    pub max: Option<f64>,
    /// For outputs: the inputs this one depends on directly (at a communication point).
    pub output_dependencies: Vec<ValueReference>,
    /// For initial unknowns: the parameters and inputs it depends on at initialization.
    pub initial_dependencies: Vec<ValueReference>,
}

impl Variable {
    fn row(
        name: &str,
        description: &str,
        causality: Causality,
        variability: Variability,
        initial: Option<Initial>,
        scalar_type: ScalarType,
        start: Option<Value>,
    ) -> Self {
        Variable {
            name: name.into(),
            value_reference: 0,
            description: description.into(),
            causality,
            variability,
            initial,
            scalar_type,
            start,
            unit: None,
            min: None,
            max: None,
            output_dependencies: vec![],
            initial_dependencies: vec![],
        }
    }

    /// A fixed parameter with its start value (initial exact).
    pub fn parameter(name: &str, start: impl Into<Value>, description: &str) -> Self {
        let start = start.into();
        Self::row(
            name,
            description,
            Causality::Parameter,
            Variability::Fixed,
            Some(Initial::Exact),
            start.scalar_type(),
            Some(start),
        )
    }

    /// A continuous Real input with its start value.
    pub fn input(name: &str, start: f64, description: &str) -> Self {
        Self::row(
            name,
            description,
            Causality::Input,
            Variability::Continuous,
            None,
            ScalarType::Real,
            Some(Value::Real(start)),
        )
    }

    /// A continuous Real output, computed by the model (initial calculated).
    pub fn output(name: &str, description: &str) -> Self {
        Self::row(
            name,
            description,
            Causality::Output,
            Variability::Continuous,
            Some(Initial::Calculated),
            ScalarType::Real,
            None,
        )
    }

    /// A fixed Real calculated parameter (initial calculated).
    pub fn calculated_parameter(name: &str, description: &str) -> Self {
        Self::row(
            name,
            description,
            Causality::CalculatedParameter,
            Variability::Fixed,
            Some(Initial::Calculated),
            ScalarType::Real,
            None,
        )
    }

    /// Discrete: it changes only at events or communication points (a
    /// sampled value held between samples).
    pub fn discrete(mut self) -> Self {
        self.variability = Variability::Discrete;
        self
    }

    /// With a unit (declared in [`ModelInfo::units`]).
    pub fn unit(mut self, unit: &str) -> Self {
        self.unit = Some(unit.into());
        self
    }

    /// With an inclusive lower bound.
    pub fn min(mut self, min: f64) -> Self {
        self.min = Some(min);
        self
    }

    /// With an inclusive upper bound.
    pub fn max(mut self, max: f64) -> Self {
        self.max = Some(max);
        self
    }

    /// An output that depends directly on these inputs (at a communication
    /// point, and so also at initialization).
    pub fn direct(mut self, inputs: &[ValueReference]) -> Self {
        self.output_dependencies = inputs.to_vec();
        self.initial_dependencies = inputs.to_vec();
        self
    }

    /// An initial unknown that depends on these variables at initialization.
    pub fn initially(mut self, knowns: &[ValueReference]) -> Self {
        self.initial_dependencies = knowns.to_vec();
        self
    }

    /// The row with value reference `vr` (used by [`variables!`](macro@crate::variables)).
    pub fn at(mut self, vr: ValueReference) -> Self {
        self.value_reference = vr;
        self
    }
}

/// Declares a model's variables, one line each, in `ModelVariables` order:
/// an enum whose discriminant is the value reference (so value references
/// and order are derived, never written), with `Name::ALL`, `Name::vr`,
/// `Name::from_vr` and `Name::rows()` (the table rows).
///
/// ```
/// fmi2::variables! {
///     /// The variables of a toy model.
///     pub enum Var {
///         Gain => fmi2::Variable::parameter("gain", 2.0, "Gain"),
///         U => fmi2::Variable::input("u", 0.0, "Input"),
///         Y => fmi2::Variable::output("y", "Output"),
///     }
/// }
/// assert_eq!(Var::Y.vr(), 2);
/// assert_eq!(Var::rows()[1].name, "u");
/// ```
#[macro_export]
macro_rules! variables {
    ($(#[$attr:meta])* $vis:vis enum $name:ident {
        $($(#[$vattr:meta])* $var:ident => $row:expr,)*
    }) => {
        $(#[$attr])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        #[repr(u32)]
        $vis enum $name {
            $(
                $(#[$vattr])*
                #[doc = concat!("`", stringify!($row), "`")]
                $var,
            )*
        }

        impl $name {
            /// Every variable, in table order (a value reference is a position).
            pub const ALL: &'static [$name] = &[$($name::$var,)*];

            /// The value reference.
            #[inline]
            pub const fn vr(self) -> $crate::ValueReference {
                self as $crate::ValueReference
            }

            /// The variable with value reference `vr`.
            #[inline]
            pub fn from_vr(vr: $crate::ValueReference) -> Option<Self> {
                Self::ALL.get(vr as usize).copied()
            }

            /// The table rows, in order, with their value references.
            pub fn rows() -> Vec<$crate::Variable> {
                vec![$($crate::Variable::at($row, $name::$var as $crate::ValueReference),)*]
            }
        }
    };
}

/// A unit with its SI base-unit exponents: value in SI = factor · value.
#[derive(Debug, Clone, PartialEq)]
pub struct Unit {
    /// Unit name as used by variables (`N.m`, `kg.m2`, ...).
    pub name: String,
    /// Exponents of kg, m, s, A, K, mol, cd, rad.
    pub exponents: [i32; 8],
    /// Factor to SI.
    pub factor: f64,
}

impl Unit {
    /// A unit that is a product of SI base units (factor 1); exponents of kg,
    /// m, s, A, K, mol, cd, rad.
    pub fn si(name: &str, exponents: [i32; 8]) -> Self {
        Unit {
            name: name.into(),
            exponents,
            factor: 1.0,
        }
    }
}

/// Names of the SI base units in the order of [`Unit::exponents`].
pub const BASE_UNITS: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

/// The model's suggested experiment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultExperiment {
    /// Start time (s).
    pub start_time: f64,
    /// Stop time (s).
    pub stop_time: f64,
    /// Communication step (s).
    pub step_size: f64,
}

/// Optional co-simulation capabilities the layer implements for this model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Capabilities {
    /// `canHandleVariableCommunicationStepSize`.
    pub variable_step_size: bool,
    /// `canGetAndSetFMUstate`.
    pub fmu_state: bool,
    /// `canSerializeFMUstate`.
    pub serialize_fmu_state: bool,
    /// `providesDirectionalDerivative`.
    pub directional_derivative: bool,
}

/// Identity, units, capabilities and the variable table of a model.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelInfo {
    /// `modelName`.
    pub model_name: String,
    /// `modelIdentifier`: the shared library's file name without extension.
    pub model_identifier: String,
    /// Human description.
    pub description: String,
    /// Model version.
    pub version: String,
    /// `generationTool`.
    pub generation_tool: String,
    /// Units used by the variables.
    pub units: Vec<Unit>,
    /// Suggested experiment.
    pub default_experiment: Option<DefaultExperiment>,
    /// Optional capabilities.
    pub capabilities: Capabilities,
    /// The variable table, in `ModelVariables` order.
    pub variables: Vec<Variable>,
}

impl ModelInfo {
    /// The variable with value reference `vr`.
    pub fn variable(&self, vr: ValueReference) -> Option<&Variable> {
        self.variables.iter().find(|v| v.value_reference == vr)
    }

    /// Position of the variable named `name` in the table.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.variables.iter().position(|v| v.name == name)
    }

    /// A GUID derived from the content of the model description: a name-based
    /// (SHA-1, version 5) UUID of a canonical text of identity, units,
    /// capabilities, default experiment and every variable. The same table
    /// gives the same GUID; any change to the interface gives another.
    pub fn guid(&self) -> String {
        let mut text = String::new();
        let _ = write!(
            text,
            "fmi2|{}|{}|{}|{}|{:?}|",
            self.model_name,
            self.model_identifier,
            self.description,
            self.version,
            self.capabilities
        );
        if let Some(e) = &self.default_experiment {
            let _ = write!(
                text,
                "exp:{:e}:{:e}:{:e}|",
                e.start_time, e.stop_time, e.step_size
            );
        }
        for u in &self.units {
            let _ = write!(text, "unit:{}:{:?}:{:e}|", u.name, u.exponents, u.factor);
        }
        for v in &self.variables {
            let _ = write!(
                text,
                "var:{}:{}:{}:{:?}:{:?}:{:?}:{:?}:{:?}:{:?}:{:?}:{:?}:{:?}:{:?}|",
                v.name,
                v.value_reference,
                v.description,
                v.causality,
                v.variability,
                v.initial,
                v.scalar_type,
                v.start,
                v.unit,
                v.min,
                v.max,
                v.output_dependencies,
                v.initial_dependencies
            );
        }
        let id = uuid::Uuid::new_v5(&uuid::Uuid::NAMESPACE_OID, text.as_bytes());
        format!("{{{id}}}")
    }

    /// Checks the table against the FMI 2.0 rules the layer relies on: unique
    /// names and value references, legal causality/variability/initial
    /// combinations, start values where required, declared units, and
    /// dependencies that name existing variables.
    pub fn check(&self) -> Result<(), String> {
        for (i, v) in self.variables.iter().enumerate() {
            let ctx = |msg: &str| format!("variable {} ({}): {msg}", v.name, v.value_reference);
            if self.variables[..i].iter().any(|w| w.name == v.name) {
                return Err(ctx("duplicate name"));
            }
            if self.variables[..i]
                .iter()
                .any(|w| w.value_reference == v.value_reference)
            {
                return Err(ctx("duplicate value reference"));
            }
            if v.scalar_type != ScalarType::Real && v.variability == Variability::Continuous {
                return Err(ctx("only Real variables can be continuous"));
            }
            if let Some(s) = v.start {
                if s.scalar_type() != v.scalar_type {
                    return Err(ctx("start value of the wrong type"));
                }
            }
            use Causality as C;
            use Initial as I;
            use Variability as V;
            let ok = match (v.causality, v.variability, v.initial) {
                // Tunable parameters would need the model to take new values
                // between steps without losing its state: not implemented.
                (C::Parameter, V::Fixed, Some(I::Exact)) => v.start.is_some(),
                (C::CalculatedParameter, V::Fixed | V::Tunable, Some(I::Calculated)) => {
                    v.start.is_none()
                }
                (C::CalculatedParameter, V::Fixed | V::Tunable, Some(I::Approx)) => {
                    v.start.is_some()
                }
                (C::Input, V::Discrete | V::Continuous, None) => v.start.is_some(),
                (C::Output, V::Discrete | V::Continuous, Some(I::Calculated)) => v.start.is_none(),
                (C::Output, V::Discrete | V::Continuous, Some(I::Exact | I::Approx)) => {
                    v.start.is_some()
                }
                _ => false,
            };
            if !ok {
                return Err(ctx(&format!(
                    "causality {:?}, variability {:?}, initial {:?}, start {:?} is not a combination this layer serves",
                    v.causality, v.variability, v.initial, v.start
                )));
            }
            if let Some(u) = &v.unit {
                if v.scalar_type != ScalarType::Real {
                    return Err(ctx("only Real variables have units"));
                }
                if !self.units.iter().any(|d| &d.name == u) {
                    return Err(ctx(&format!("unit {u} is not declared")));
                }
            }
            for d in v.output_dependencies.iter().chain(&v.initial_dependencies) {
                if self.variable(*d).is_none() {
                    return Err(ctx(&format!("depends on unknown value reference {d}")));
                }
            }
        }
        Ok(())
    }
}
