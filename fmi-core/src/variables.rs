//! The variable table and model identity: the one source of truth from which
//! both `modelDescription.xml` and the runtime's get/set are served.

use std::fmt::Write;

/// An FMI value reference.
pub type ValueReference = u32;

/// FMI 2.0 causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Initial {
    /// The start value is the value.
    Exact,
    /// The start value is a guess.
    Approx,
    /// Computed by the model.
    Calculated,
}

/// The type of a variable: FMI 3.0's types. FMI 2.0 serves four of them
/// (Float64 as Real, Int32 as Integer, Boolean, String); a variable of
/// another type is served in FMI 3.0 only (FMI 2.0's model description and
/// getters leave it out, as the Reference-FMUs do).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum ScalarType {
    /// 64-bit float (fmi2Real).
    Float64,
    /// 32-bit float (FMI 3.0 only).
    Float32,
    /// 8-bit signed integer (FMI 3.0 only).
    Int8,
    /// 8-bit unsigned integer (FMI 3.0 only).
    UInt8,
    /// 16-bit signed integer (FMI 3.0 only).
    Int16,
    /// 16-bit unsigned integer (FMI 3.0 only).
    UInt16,
    /// 32-bit signed integer (fmi2Integer; Enumerations).
    Int32,
    /// 32-bit unsigned integer (FMI 3.0 only).
    UInt32,
    /// 64-bit signed integer (FMI 3.0 only).
    Int64,
    /// 64-bit unsigned integer (FMI 3.0 only).
    UInt64,
    /// Boolean.
    Boolean,
    /// UTF-8 text.
    String,
    /// Bytes (FMI 3.0 only).
    Binary,
}

impl ScalarType {
    /// Every type.
    pub const ALL: [ScalarType; 13] = [
        ScalarType::Float64,
        ScalarType::Float32,
        ScalarType::Int8,
        ScalarType::UInt8,
        ScalarType::Int16,
        ScalarType::UInt16,
        ScalarType::Int32,
        ScalarType::UInt32,
        ScalarType::Int64,
        ScalarType::UInt64,
        ScalarType::Boolean,
        ScalarType::String,
        ScalarType::Binary,
    ];

    /// The FMI 3.0 name (`fmi3Get{name}`, the model description's element).
    pub fn name(self) -> &'static str {
        match self {
            ScalarType::Float64 => "Float64",
            ScalarType::Float32 => "Float32",
            ScalarType::Int8 => "Int8",
            ScalarType::UInt8 => "UInt8",
            ScalarType::Int16 => "Int16",
            ScalarType::UInt16 => "UInt16",
            ScalarType::Int32 => "Int32",
            ScalarType::UInt32 => "UInt32",
            ScalarType::Int64 => "Int64",
            ScalarType::UInt64 => "UInt64",
            ScalarType::Boolean => "Boolean",
            ScalarType::String => "String",
            ScalarType::Binary => "Binary",
        }
    }

    /// The FMI 2.0 name (`fmi2Get{name}`), for the four types FMI 2.0 has.
    pub fn fmi2_name(self) -> Option<&'static str> {
        match self {
            ScalarType::Float64 => Some("Real"),
            ScalarType::Int32 => Some("Integer"),
            ScalarType::Boolean => Some("Boolean"),
            ScalarType::String => Some("String"),
            _ => None,
        }
    }

    /// Float64 or Float32: the types that can be continuous.
    pub fn is_float(self) -> bool {
        matches!(self, ScalarType::Float64 | ScalarType::Float32)
    }

    /// One of the eight integer types.
    pub fn is_integer(self) -> bool {
        matches!(
            self,
            ScalarType::Int8
                | ScalarType::UInt8
                | ScalarType::Int16
                | ScalarType::UInt16
                | ScalarType::Int32
                | ScalarType::UInt32
                | ScalarType::Int64
                | ScalarType::UInt64
        )
    }

    /// Whether it has a numeric range (`min`, `max`): floats and integers.
    pub fn is_numeric(self) -> bool {
        self.is_float() || self.is_integer()
    }

    /// The value every variable of this type has when nothing else is
    /// known (0, false, empty).
    pub fn zero(self) -> Value {
        match self {
            ScalarType::Float64 => Value::Float64(0.0),
            ScalarType::Float32 => Value::Float32(0.0),
            ScalarType::Int8 => Value::Int8(0),
            ScalarType::UInt8 => Value::UInt8(0),
            ScalarType::Int16 => Value::Int16(0),
            ScalarType::UInt16 => Value::UInt16(0),
            ScalarType::Int32 => Value::Int32(0),
            ScalarType::UInt32 => Value::UInt32(0),
            ScalarType::Int64 => Value::Int64(0),
            ScalarType::UInt64 => Value::UInt64(0),
            ScalarType::Boolean => Value::Boolean(false),
            ScalarType::String => Value::String(String::new()),
            ScalarType::Binary => Value::Binary(Vec::new()),
        }
    }

    /// What an FMI call reads in a state where values are for debugging
    /// only and none is known: NaN for floats, else [`ScalarType::zero`].
    pub fn unknown(self) -> Value {
        match self {
            ScalarType::Float64 => Value::Float64(f64::NAN),
            ScalarType::Float32 => Value::Float32(f32::NAN),
            other => other.zero(),
        }
    }
}

/// A value of one of the types.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Value {
    /// Float64 (fmi2Real).
    Float64(f64),
    /// Float32.
    Float32(f32),
    /// Int8.
    Int8(i8),
    /// UInt8.
    UInt8(u8),
    /// Int16.
    Int16(i16),
    /// UInt16.
    UInt16(u16),
    /// Int32 (fmi2Integer).
    Int32(i32),
    /// UInt32.
    UInt32(u32),
    /// Int64.
    Int64(i64),
    /// UInt64.
    UInt64(u64),
    /// Boolean.
    Boolean(bool),
    /// String.
    String(String),
    /// Binary.
    Binary(Vec<u8>),
}

impl Value {
    /// The type of this value.
    pub fn scalar_type(&self) -> ScalarType {
        match self {
            Value::Float64(_) => ScalarType::Float64,
            Value::Float32(_) => ScalarType::Float32,
            Value::Int8(_) => ScalarType::Int8,
            Value::UInt8(_) => ScalarType::UInt8,
            Value::Int16(_) => ScalarType::Int16,
            Value::UInt16(_) => ScalarType::UInt16,
            Value::Int32(_) => ScalarType::Int32,
            Value::UInt32(_) => ScalarType::UInt32,
            Value::Int64(_) => ScalarType::Int64,
            Value::UInt64(_) => ScalarType::UInt64,
            Value::Boolean(_) => ScalarType::Boolean,
            Value::String(_) => ScalarType::String,
            Value::Binary(_) => ScalarType::Binary,
        }
    }

    /// A numeric value as f64 (exact for every integer up to 2⁵³), for
    /// comparisons with `min` and `max`; None for Boolean, String, Binary.
    pub fn as_f64(&self) -> Option<f64> {
        Some(match *self {
            Value::Float64(x) => x,
            Value::Float32(x) => f64::from(x),
            Value::Int8(x) => f64::from(x),
            Value::UInt8(x) => f64::from(x),
            Value::Int16(x) => f64::from(x),
            Value::UInt16(x) => f64::from(x),
            Value::Int32(x) => f64::from(x),
            Value::UInt32(x) => f64::from(x),
            Value::Int64(x) => x as f64,
            Value::UInt64(x) => x as f64,
            _ => return None,
        })
    }

    /// A float that is not finite (NaN or ±∞).
    pub fn is_non_finite(&self) -> bool {
        match *self {
            Value::Float64(x) => !x.is_finite(),
            Value::Float32(x) => !x.is_finite(),
            _ => false,
        }
    }

    /// The value as the model description writes it (`start`): floats in
    /// Rust's shortest round-trip form, Booleans as `true`/`false`, Binary
    /// as hexadecimal digits (FMI 3.0 section 2.4.7.6).
    pub fn to_text(&self) -> String {
        match self {
            Value::Float64(x) => x.to_string(),
            Value::Float32(x) => x.to_string(),
            Value::Int8(x) => x.to_string(),
            Value::UInt8(x) => x.to_string(),
            Value::Int16(x) => x.to_string(),
            Value::UInt16(x) => x.to_string(),
            Value::Int32(x) => x.to_string(),
            Value::UInt32(x) => x.to_string(),
            Value::Int64(x) => x.to_string(),
            Value::UInt64(x) => x.to_string(),
            Value::Boolean(b) => if *b { "true" } else { "false" }.to_string(),
            Value::String(s) => s.clone(),
            Value::Binary(bytes) => bytes.iter().map(|b| format!("{b:02x}")).collect(),
        }
    }
}

macro_rules! value_from {
    ($($t:ty => $variant:ident),* $(,)?) => {
        $(impl From<$t> for Value {
            fn from(x: $t) -> Self {
                Value::$variant(x)
            }
        })*
    };
}

value_from! {
    f64 => Float64, f32 => Float32, i8 => Int8, u8 => UInt8, i16 => Int16, u16 => UInt16,
    i32 => Int32, u32 => UInt32, i64 => Int64, u64 => UInt64, bool => Boolean,
    String => String, Vec<u8> => Binary,
}

impl From<&str> for Value {
    fn from(x: &str) -> Self {
        Value::String(x.to_owned())
    }
}

impl From<&[u8]> for Value {
    fn from(x: &[u8]) -> Self {
        Value::Binary(x.to_vec())
    }
}

/// One row of the variable table.
///
/// Rows are written with the constructors ([`Variable::parameter`],
/// [`Variable::input`], [`Variable::output`],
/// [`Variable::calculated_parameter`]) and refined with the builder methods;
/// [`variables!`](macro@crate::variables) gives each its value reference.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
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
    /// Unit name (floats only), declared in [`ModelInfo::units`].
    pub unit: Option<String>,
    /// Inclusive lower bound declared in the model description.
    pub min: Option<f64>,
    /// Inclusive upper bound declared in the model description.
    pub max: Option<f64>,
    /// The nominal value of a continuous state (floats only): one for every
    /// element, or one per element of an array.
    pub nominal: Vec<f64>,
    /// A structural parameter (declared with [`Variable::structural`]): an
    /// Integer parameter that an array's length may name; FMI 3.0 declares
    /// it `causality="structuralParameter"` of type UInt64, FMI 2.0 a
    /// parameter.
    #[serde(default)]
    pub structural: bool,
    /// An array: its largest size and the structural parameter that gives
    /// its length. FMI 2.0 serves the largest size, `name[1]` … `name[max]`,
    /// with consecutive value references from [`Variable::value_reference`].
    pub dimension: Option<Dimension>,
    /// For the derivative of a continuous state: the state's value
    /// reference (element by element for arrays of the same dimension).
    pub derivative: Option<ValueReference>,
    /// For outputs and derivatives: the inputs and continuous states this
    /// one depends on, at a communication point or in continuous-time mode.
    pub dependencies: Vec<Dependency>,
    /// For initial unknowns: the parameters and inputs it depends on at initialization.
    pub initial_dependencies: Vec<Dependency>,
    /// For an Enumeration: the name of its type in [`ModelInfo::enumerations`]
    /// (the variable is an Integer to the API, its values the type's items).
    pub declared_type: Option<String>,
    /// Other names of the variable (FMI 3.0 `<Alias>`; FMI 2.0 leaves them
    /// out, as the Reference-FMUs do).
    #[serde(default)]
    pub aliases: Vec<Alias>,
}

/// Another name of a variable (FMI 3.0 `<Alias>`), maybe shown in another
/// unit.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Alias {
    /// The name, unique in the model.
    pub name: String,
    /// What it means.
    pub description: String,
    /// A display unit of the variable's unit in which to show it.
    pub display_unit: Option<String>,
}

/// An enumeration type (`<TypeDefinitions><SimpleType><Enumeration>`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnumerationType {
    /// The type's name, which variables declare.
    pub name: String,
    /// What it chooses.
    pub description: String,
    /// Its items, in order.
    pub items: Vec<EnumerationItem>,
}

/// One item of an [`EnumerationType`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnumerationItem {
    /// The item's name.
    pub name: String,
    /// Its value, as fmi2GetInteger and fmi2SetInteger see it.
    pub value: i32,
    /// What it means.
    pub description: String,
}

impl EnumerationType {
    /// A type of these (name, value, description) items.
    pub fn new(name: &str, description: &str, items: &[(&str, i32, &str)]) -> Self {
        EnumerationType {
            name: name.into(),
            description: description.into(),
            items: items
                .iter()
                .map(|&(name, value, description)| EnumerationItem {
                    name: name.into(),
                    value,
                    description: description.into(),
                })
                .collect(),
        }
    }

    /// The item of value `value`.
    pub fn item(&self, value: i32) -> Option<&EnumerationItem> {
        self.items.iter().find(|i| i.value == value)
    }

    /// The items as "name (value), ...", for messages.
    pub fn items_text(&self) -> String {
        self.items
            .iter()
            .map(|i| format!("{} ({})", i.name, i.value))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// An array variable's size.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Dimension {
    /// The largest size (what FMI 2.0 serves).
    pub max: usize,
    /// The Integer parameter whose value is the actual length (1 ≤ length ≤ max).
    pub length: ValueReference,
}

/// A dependency of an unknown on a known.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Dependency {
    /// On every element of the known.
    Whole(ValueReference),
    /// On the element of the known with the unknown's own index (both arrays
    /// of the same dimension): `der(q)[k]` depends on `q_dot[k]` only.
    Element(ValueReference),
}

impl Dependency {
    /// The known's value reference.
    pub fn on(self) -> ValueReference {
        match self {
            Dependency::Whole(vr) | Dependency::Element(vr) => vr,
        }
    }
}

/// Dependencies on every element of each of `vrs`.
pub fn on(vrs: &[ValueReference]) -> Vec<Dependency> {
    vrs.iter().map(|&vr| Dependency::Whole(vr)).collect()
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
            nominal: vec![],
            structural: false,
            dimension: None,
            derivative: None,
            dependencies: vec![],
            initial_dependencies: vec![],
            declared_type: None,
            aliases: vec![],
        }
    }

    /// A fixed parameter with its start value (initial exact), of the
    /// value's type: `Variable::parameter("k", 1.0, ..)` is a Float64,
    /// `(.., 3, ..)` an Int32, `(.., 2.5f32, ..)` a Float32, `(.., "text", ..)`
    /// a String. [`Variable::tunable`] lets it change during the run.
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

    /// A fixed parameter of the enumeration type `type_name` (of
    /// [`ModelInfo::enumerations`]), its start the value of an item.
    pub fn enumeration(name: &str, type_name: &str, start: i32, description: &str) -> Self {
        let mut v = Self::parameter(name, start, description);
        v.declared_type = Some(type_name.into());
        v
    }

    /// An input with its start value, of the value's type: continuous for
    /// a float, discrete for any other type.
    pub fn input(name: &str, start: impl Into<Value>, description: &str) -> Self {
        let start = start.into();
        let t = start.scalar_type();
        Self::row(
            name,
            description,
            Causality::Input,
            if t.is_float() {
                Variability::Continuous
            } else {
                Variability::Discrete
            },
            None,
            t,
            Some(start),
        )
    }

    /// A continuous Float64 output, computed by the model (initial
    /// calculated); [`Variable::of_type`] for another type, [`Variable::start`]
    /// for one that starts from a given value (a state, say).
    pub fn output(name: &str, description: &str) -> Self {
        Self::row(
            name,
            description,
            Causality::Output,
            Variability::Continuous,
            Some(Initial::Calculated),
            ScalarType::Float64,
            None,
        )
    }

    /// A continuous Float64 local variable computed by the model (initial
    /// calculated): a continuous state or a derivative, say.
    pub fn local(name: &str, description: &str) -> Self {
        Self::row(
            name,
            description,
            Causality::Local,
            Variability::Continuous,
            Some(Initial::Calculated),
            ScalarType::Float64,
            None,
        )
    }

    /// A constant (causality local, variability constant) of the value's type.
    pub fn constant(name: &str, value: impl Into<Value>, description: &str) -> Self {
        let value = value.into();
        Self::row(
            name,
            description,
            Causality::Local,
            Variability::Constant,
            Some(Initial::Exact),
            value.scalar_type(),
            Some(value),
        )
    }

    /// A fixed Float64 calculated parameter (initial calculated).
    pub fn calculated_parameter(name: &str, description: &str) -> Self {
        Self::row(
            name,
            description,
            Causality::CalculatedParameter,
            Variability::Fixed,
            Some(Initial::Calculated),
            ScalarType::Float64,
            None,
        )
    }

    /// Of another type (of a computed variable): discrete unless a float.
    pub fn of_type(mut self, t: ScalarType) -> Self {
        self.scalar_type = t;
        if !t.is_float() && self.variability == Variability::Continuous {
            self.variability = Variability::Discrete;
        }
        self
    }

    /// Starts from `value` (initial exact): an output or local that is a
    /// continuous or discrete state, of the value's type.
    pub fn start(self, value: impl Into<Value>) -> Self {
        self.initially_is(value.into(), Initial::Exact)
    }

    /// Starts from the guess `value` (initial approx), of the value's type.
    pub fn approx(self, value: impl Into<Value>) -> Self {
        self.initially_is(value.into(), Initial::Approx)
    }

    fn initially_is(self, value: Value, initial: Initial) -> Self {
        let mut v = self.of_type(value.scalar_type());
        v.start = Some(value);
        v.initial = Some(initial);
        v
    }

    /// With another name, shown in `display_unit` (one of its unit's
    /// [`Unit::display`] units) when given.
    pub fn alias(mut self, name: &str, description: &str, display_unit: Option<&str>) -> Self {
        self.aliases.push(Alias {
            name: name.into(),
            description: description.into(),
            display_unit: display_unit.map(Into::into),
        });
        self
    }

    /// Of the enumeration type `type_name` (of [`ModelInfo::enumerations`]):
    /// an Int32 whose values are the type's items.
    pub fn enumerated(mut self, type_name: &str) -> Self {
        self = self.of_type(ScalarType::Int32);
        self.declared_type = Some(type_name.into());
        self
    }

    /// A parameter that may change during the run (variability tunable):
    /// settable in Event Mode and between Co-Simulation steps; the model
    /// hears of it through [`Model::tune`](crate::Model::tune).
    pub fn tunable(mut self) -> Self {
        self.variability = Variability::Tunable;
        self
    }

    /// Continuous: it changes continuously in time (floats only).
    pub fn continuous(mut self) -> Self {
        self.variability = Variability::Continuous;
        self
    }

    /// Discrete: it changes only at events or communication points (a
    /// sampled value held between samples).
    pub fn discrete(mut self) -> Self {
        self.variability = Variability::Discrete;
        self
    }

    /// With a unit (declared in [`ModelInfo::units`]; floats only).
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

    /// An output or derivative that depends on these inputs and states (at a
    /// communication point, in continuous-time mode).
    pub fn depends_on(mut self, knowns: Vec<Dependency>) -> Self {
        self.dependencies = knowns;
        self
    }

    /// An initial unknown that depends on these parameters and inputs at
    /// initialization.
    pub fn initially(mut self, knowns: Vec<Dependency>) -> Self {
        self.initial_dependencies = knowns;
        self
    }

    /// With nominal values (a continuous state): one, or one per element.
    pub fn nominal(mut self, nominal: Vec<f64>) -> Self {
        self.nominal = nominal;
        self
    }

    /// The derivative of the continuous state with value reference `state`.
    pub fn derivative_of(mut self, state: ValueReference) -> Self {
        self.derivative = Some(state);
        self
    }

    /// A structural parameter: an Integer parameter whose value an array's
    /// length may be ([`Variable::array`]).
    pub fn structural(mut self) -> Self {
        self.structural = true;
        self
    }

    /// An array whose length is the value of the structural parameter
    /// `length` ([`Variable::structural`]; its largest size is given to
    /// [`variables!`](macro@crate::variables)).
    pub fn array(mut self, length: ValueReference) -> Self {
        self.dimension = Some(Dimension { max: 0, length });
        self
    }

    /// The FMI 2.0 name of element `k` (from 0): the name of a scalar;
    /// `name[k+1]` of an array, and `der(x[k+1])` of an array `der(x)`.
    pub fn element_name(&self, k: usize) -> String {
        if self.dimension.is_none() {
            return self.name.clone();
        }
        match self
            .name
            .strip_prefix("der(")
            .and_then(|n| n.strip_suffix(')'))
        {
            Some(state) => format!("der({state}[{}])", k + 1),
            None => format!("{}[{}]", self.name, k + 1),
        }
    }

    /// The number of values the variable holds in FMI 2.0: its largest size.
    pub fn size(&self) -> usize {
        self.dimension.map_or(1, |d| d.max)
    }

    /// The row with value reference `vr` and `size` values (used by
    /// [`variables!`](macro@crate::variables)). Panics when an array row
    /// has no size or a size is given to a scalar row: a bug in the table.
    pub fn at(mut self, vr: ValueReference, size: usize) -> Self {
        self.value_reference = vr;
        match &mut self.dimension {
            Some(d) => {
                assert!(
                    size >= 1,
                    "{}: an array needs its size in the table",
                    self.name
                );
                d.max = size;
            }
            None => assert_eq!(size, 1, "{}: a size for a scalar", self.name),
        }
        self
    }
}

/// Declares a model's variables, one line each, in `ModelVariables` order:
/// an enum of the rows, whose value references are derived from the order
/// (an array row `Name[size]` takes `size` consecutive ones in FMI 2.0), with
/// `Name::ALL`, `Name::vr` (of the row, or of its first element),
/// `Name::size`, `Name::from_vr` and `Name::rows()` (the table rows).
///
/// ```
/// use fmi_core::{on, Variable};
/// fmi_core::variables! {
///     /// The variables of a toy model.
///     pub enum Var {
///         N => Variable::parameter("n", 3, "Length").structural(),
///         U => Variable::input("u", 0.0, "Input"),
///         X[4] => Variable::local("x", "States").array(Var::N.vr()),
///         Y => Variable::output("y", "Output").depends_on(on(&[Var::U.vr()])),
///     }
/// }
/// assert_eq!((Var::X.vr(), Var::Y.vr()), (2, 6));
/// assert_eq!(Var::rows()[3].name, "y");
/// assert_eq!((Var::from_vr(6), Var::from_vr(3)), (Some(Var::Y), None));
/// ```
#[macro_export]
macro_rules! variables {
    ($(#[$attr:meta])* $vis:vis enum $name:ident {
        $($(#[$vattr:meta])* $var:ident $([$size:expr])? => $row:expr,)*
    }) => {
        $(#[$attr])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        #[repr(usize)]
        $vis enum $name {
            $(
                $(#[$vattr])*
                #[doc = concat!("`", stringify!($row), "`")]
                $var,
            )*
        }

        // A table declared in a private module need not use every helper.
        #[allow(dead_code)]
        impl $name {
            /// Every row, in table order.
            pub const ALL: &'static [$name] = &[$($name::$var,)*];

            /// The number of values of each row (its largest size for arrays).
            const SIZES: &'static [usize] = &[$(1 $(- 1 + $size)?,)*];

            /// The number of values of this row.
            #[inline]
            pub const fn size(self) -> usize {
                Self::SIZES[self as usize]
            }

            /// The row's position in the table.
            #[inline]
            pub const fn row(self) -> usize {
                self as usize
            }

            /// The value reference of the row (of its first element, for an
            /// array in FMI 2.0): the sizes of the rows before it, summed.
            #[inline]
            pub const fn vr(self) -> $crate::ValueReference {
                let mut vr = 0;
                let mut i = 0;
                while i < self as usize {
                    vr += Self::SIZES[i];
                    i += 1;
                }
                vr as $crate::ValueReference
            }

            /// The number of value references the rows take (arrays at their largest size).
            pub const VR_COUNT: usize = {
                let mut n = 0;
                let mut i = 0;
                while i < Self::SIZES.len() {
                    n += Self::SIZES[i];
                    i += 1;
                }
                n
            };

            /// Per value reference, the row whose first value it is.
            const BY_VR: [Option<$name>; Self::VR_COUNT] = {
                let mut rows = [None; Self::VR_COUNT];
                let mut i = 0;
                while i < Self::ALL.len() {
                    rows[Self::ALL[i].vr() as usize] = Some(Self::ALL[i]);
                    i += 1;
                }
                rows
            };

            /// The row whose value reference (of its first element, for an
            /// array) is `vr`.
            #[inline]
            pub const fn from_vr(vr: $crate::ValueReference) -> Option<Self> {
                if (vr as usize) < Self::VR_COUNT {
                    Self::BY_VR[vr as usize]
                } else {
                    None
                }
            }

            /// The table rows, in order, with their value references.
            pub fn rows() -> Vec<$crate::Variable> {
                vec![$($crate::Variable::at($row, $name::$var.vr(), $name::$var.size()),)*]
            }
        }
    };
}

/// A unit with its SI base-unit exponents: value in SI = factor · value.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Unit {
    /// Unit name as used by variables (`N.m`, `kg.m2`, ...).
    pub name: String,
    /// Exponents of kg, m, s, A, K, mol, cd, rad.
    pub exponents: [i32; 8],
    /// Factor to SI.
    pub factor: f64,
    /// Units to show values in: (name, factor), value shown = factor · value.
    #[serde(default)]
    pub display_units: Vec<(String, f64)>,
}

impl Unit {
    /// A unit that is a product of SI base units (factor 1); exponents of kg,
    /// m, s, A, K, mol, cd, rad.
    pub fn si(name: &str, exponents: [i32; 8]) -> Self {
        Unit {
            name: name.into(),
            exponents,
            factor: 1.0,
            display_units: vec![],
        }
    }

    /// With a display unit: `name`, a value shown in it is `factor` times
    /// the value in this unit.
    pub fn display(mut self, name: &str, factor: f64) -> Self {
        self.display_units.push((name.into(), factor));
        self
    }
}

/// Names of the SI base units in the order of [`Unit::exponents`].
pub const BASE_UNITS: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

/// The model's suggested experiment.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DefaultExperiment {
    /// Start time (s).
    pub start_time: f64,
    /// Stop time (s).
    pub stop_time: f64,
    /// Communication step (s), when the model suggests one.
    pub step_size: Option<f64>,
}

/// The interfaces and optional capabilities the layer serves for this model
/// (Co-Simulation always; Model Exchange when `model_exchange`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct Capabilities {
    /// `canHandleVariableCommunicationStepSize`.
    pub variable_step_size: bool,
    /// `canGetAndSetFMUstate`.
    pub fmu_state: bool,
    /// `canSerializeFMUstate`.
    pub serialize_fmu_state: bool,
    /// `providesDirectionalDerivative`.
    pub directional_derivative: bool,
    /// A `<ModelExchange>` interface besides `<CoSimulation>` (the table
    /// declares the continuous states and their derivatives).
    pub model_exchange: bool,
    /// FMI 3.0 `hasEventMode`: Co-Simulation with `eventModeUsed`, the
    /// model's events handed to the importer's Event Mode (the layer's
    /// default step serves it; a model with its own step says whether it does).
    #[serde(default)]
    pub event_mode: bool,
    /// FMI 3.0 `mightReturnEarlyFromDoStep`, `providesIntermediateUpdate`
    /// and `canReturnEarlyAfterIntermediateUpdate`: the step returns early at
    /// an event when `earlyReturnAllowed`, and calls the intermediate-update
    /// callback after each internal step (the layer's default step serves them).
    #[serde(default)]
    pub early_return: bool,
}

/// Identity, units, capabilities and the variable table of a model.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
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
    /// Enumeration types the variables declare.
    pub enumerations: Vec<EnumerationType>,
    /// The variable table, in `ModelVariables` order.
    pub variables: Vec<Variable>,
    /// The event indicators, each named by the continuous float variable it
    /// stands for (FMI 3.0's `<EventIndicator>`; FMI 2.0 counts them): their
    /// values are [`Model::event_indicators`](crate::Model::event_indicators).
    pub event_indicators: Vec<ValueReference>,
    /// The step of the fixed-step forward Euler with which the layer's
    /// default Co-Simulation step integrates the model's states and meets
    /// its events ([`Model::do_step`](crate::Model::do_step)); FMI 3.0's
    /// `fixedInternalStepSize`.
    pub fixed_internal_step: Option<f64>,
}

impl ModelInfo {
    /// A model `identifier` (also its name) with these variables, both
    /// interfaces, FMU state and its serialization, variable communication
    /// steps; no units, experiment, enumerations or events. The builder
    /// methods below add them.
    pub fn new(identifier: &str, variables: Vec<Variable>) -> Self {
        ModelInfo {
            model_name: identifier.into(),
            model_identifier: identifier.into(),
            description: String::new(),
            version: "1.0".into(),
            generation_tool: concat!(
                "FlexibleBeam-FMU exporter (fmi-core ",
                env!("CARGO_PKG_VERSION"),
                ")"
            )
            .into(),
            units: Vec::new(),
            default_experiment: None,
            capabilities: Capabilities {
                variable_step_size: true,
                fmu_state: true,
                serialize_fmu_state: true,
                directional_derivative: false,
                model_exchange: true,
                event_mode: true,
                early_return: true,
            },
            enumerations: Vec::new(),
            variables,
            event_indicators: Vec::new(),
            fixed_internal_step: None,
        }
    }

    /// With a description.
    pub fn description(mut self, text: &str) -> Self {
        self.description = text.into();
        self
    }

    /// With a version.
    pub fn version(mut self, version: &str) -> Self {
        self.version = version.into();
        self
    }

    /// With the units its variables use.
    pub fn units(mut self, units: Vec<Unit>) -> Self {
        self.units = units;
        self
    }

    /// With enumeration types.
    pub fn enumerations(mut self, types: Vec<EnumerationType>) -> Self {
        self.enumerations = types;
        self
    }

    /// With a default experiment: start, stop and (`f64` or `None`) a
    /// suggested communication step.
    pub fn experiment(
        mut self,
        start_time: f64,
        stop_time: f64,
        step_size: impl Into<Option<f64>>,
    ) -> Self {
        let step_size = step_size.into();
        self.default_experiment = Some(DefaultExperiment {
            start_time,
            stop_time,
            step_size,
        });
        self
    }

    /// With the internal step of the default Co-Simulation step.
    pub fn fixed_internal_step(mut self, h: f64) -> Self {
        self.fixed_internal_step = Some(h);
        self
    }

    /// With event indicators (see [`ModelInfo::event_indicators`]).
    pub fn event_indicators(mut self, vrs: &[ValueReference]) -> Self {
        self.event_indicators = vrs.to_vec();
        self
    }

    /// With other capabilities.
    pub fn capabilities(mut self, capabilities: Capabilities) -> Self {
        self.capabilities = capabilities;
        self
    }

    /// The number of event indicators (every indicator variable at its size).
    pub fn event_indicator_count(&self) -> usize {
        self.event_indicators
            .iter()
            .filter_map(|&vr| self.variable(vr))
            .map(Variable::size)
            .sum()
    }

    /// The variable with value reference `vr`.
    pub fn variable(&self, vr: ValueReference) -> Option<&Variable> {
        self.variables.iter().find(|v| v.value_reference == vr)
    }

    /// The enumeration type a variable declares, if any.
    pub fn enumeration_of(&self, v: &Variable) -> Option<&EnumerationType> {
        let name = v.declared_type.as_deref()?;
        self.enumerations.iter().find(|e| e.name == name)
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
                "exp:{:e}:{:e}:{:?}|",
                e.start_time, e.stop_time, e.step_size
            );
        }
        for u in &self.units {
            let _ = write!(
                text,
                "unit:{}:{:?}:{:e}:{:?}|",
                u.name, u.exponents, u.factor, u.display_units
            );
        }
        for e in &self.enumerations {
            let _ = write!(text, "enum:{}:{}:{:?}|", e.name, e.description, e.items);
        }
        if !self.event_indicators.is_empty() || self.fixed_internal_step.is_some() {
            let _ = write!(
                text,
                "events:{:?}:{:?}|",
                self.event_indicators, self.fixed_internal_step
            );
        }
        for v in &self.variables {
            let _ = write!(
                text,
                "var:{}:{}:{}:{:?}:{:?}:{:?}:{:?}:{:?}:{:?}:{:?}:{:?}:{:?}:{:?}:{:?}:{:?}:{:?}:{:?}|",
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
                v.nominal,
                v.dimension,
                v.derivative,
                v.dependencies,
                v.initial_dependencies,
                v.declared_type
            );
            for a in &v.aliases {
                let _ = write!(
                    text,
                    "alias:{}:{}:{:?}|",
                    a.name, a.description, a.display_unit
                );
            }
        }
        let id = uuid::Uuid::new_v5(&uuid::Uuid::NAMESPACE_OID, text.as_bytes());
        format!("{{{id}}}")
    }

    /// Checks the table against the FMI 2.0 rules the layer relies on:
    /// unique names, value references that follow each other (an array
    /// takes its size), legal causality/variability/initial combinations,
    /// start values where required, declared units, arrays sized by Integer
    /// parameters, derivatives of continuous Real states of the same size,
    /// enumerations with distinct items that their variables' starts are
    /// among, and dependencies that name existing variables.
    pub fn check(&self) -> Result<(), String> {
        for (i, e) in self.enumerations.iter().enumerate() {
            if self.enumerations[..i].iter().any(|f| f.name == e.name) {
                return Err(format!("enumeration {}: declared twice", e.name));
            }
            if e.items.is_empty() {
                return Err(format!("enumeration {}: no items", e.name));
            }
            for (k, item) in e.items.iter().enumerate() {
                if e.items[..k]
                    .iter()
                    .any(|o| o.name == item.name || o.value == item.value)
                {
                    return Err(format!(
                        "enumeration {}: item {} ({}) repeats a name or value",
                        e.name, item.name, item.value
                    ));
                }
            }
        }
        let mut next_vr: ValueReference = 0;
        for (i, v) in self.variables.iter().enumerate() {
            let ctx = |msg: &str| format!("variable {} ({}): {msg}", v.name, v.value_reference);
            if self.variables[..i].iter().any(|w| w.name == v.name) {
                return Err(ctx("duplicate name"));
            }
            if v.value_reference != next_vr {
                return Err(ctx(&format!(
                    "value reference out of order: the rows before it end at {next_vr}"
                )));
            }
            next_vr += v.size() as ValueReference;
            if !v.scalar_type.is_float() && v.variability == Variability::Continuous {
                return Err(ctx("only Float64 and Float32 variables can be continuous"));
            }
            if let Some(s) = &v.start {
                if s.scalar_type() != v.scalar_type {
                    return Err(ctx("start value of the wrong type"));
                }
            }
            use Causality as C;
            use Initial as I;
            use Variability as V;
            let ok = match (v.causality, v.variability, v.initial) {
                (C::Parameter, V::Fixed | V::Tunable, Some(I::Exact)) => v.start.is_some(),
                (C::CalculatedParameter, V::Fixed | V::Tunable, Some(I::Calculated)) => {
                    v.start.is_none()
                }
                (C::CalculatedParameter, V::Fixed | V::Tunable, Some(I::Approx)) => {
                    v.start.is_some()
                }
                (C::Input, V::Discrete | V::Continuous, None) => v.start.is_some(),
                (C::Output | C::Local, V::Constant, Some(I::Exact)) => v.start.is_some(),
                (C::Output | C::Local, V::Discrete | V::Continuous, Some(I::Calculated)) => {
                    v.start.is_none()
                }
                (C::Output | C::Local, V::Discrete | V::Continuous, Some(I::Exact | I::Approx)) => {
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
            if (v.min.is_some() || v.max.is_some()) && !v.scalar_type.is_numeric() {
                return Err(ctx("only numeric variables have min and max"));
            }
            if let (Some(lo), Some(hi)) = (v.min, v.max) {
                if lo > hi {
                    return Err(ctx(&format!("min = {lo} > max = {hi}")));
                }
            }
            if let Some(x) = v.start.as_ref().and_then(Value::as_f64) {
                if v.min.is_some_and(|lo| x < lo) || v.max.is_some_and(|hi| x > hi) {
                    return Err(ctx(&format!(
                        "start = {x} is outside [{:?}, {:?}]",
                        v.min, v.max
                    )));
                }
            }
            if let Some(u) = &v.unit {
                if !v.scalar_type.is_float() {
                    return Err(ctx("only Float64 and Float32 variables have units"));
                }
                if !self.units.iter().any(|d| &d.name == u) {
                    return Err(ctx(&format!("unit {u} is not declared")));
                }
            }
            if let Some(t) = &v.declared_type {
                let Some(e) = self.enumeration_of(v) else {
                    return Err(ctx(&format!("its type {t} is not declared")));
                };
                if v.scalar_type != ScalarType::Int32 {
                    return Err(ctx("an Enumeration holds Int32 values"));
                }
                if let Some(Value::Int32(s)) = v.start {
                    if e.item(s).is_none() {
                        return Err(ctx(&format!(
                            "start {s} is not an item of {t}: allowed {}",
                            e.items_text()
                        )));
                    }
                }
            }
            for a in &v.aliases {
                let taken = self.variables.iter().any(|w| {
                    w.name == a.name
                        || (w.value_reference != v.value_reference
                            && w.aliases.iter().any(|b| b.name == a.name))
                }) || v.aliases.iter().filter(|b| b.name == a.name).count() > 1;
                if taken {
                    return Err(ctx(&format!("alias {}: the name is taken", a.name)));
                }
                if let Some(du) = &a.display_unit {
                    let unit = v
                        .unit
                        .as_ref()
                        .and_then(|u| self.units.iter().find(|d| &d.name == u));
                    if !unit.is_some_and(|u| u.display_units.iter().any(|(n, _)| n == du)) {
                        return Err(ctx(&format!(
                            "alias {}: {du} is not a display unit of its unit",
                            a.name
                        )));
                    }
                }
            }
            if let Some(d) = v.dimension {
                if matches!(v.causality, C::Parameter | C::Input) {
                    return Err(ctx("array parameters and inputs are not served"));
                }
                match self.variable(d.length) {
                    Some(p) if p.structural => {}
                    Some(p) => {
                        return Err(ctx(&format!(
                            "its length {} is not an Integer parameter declared structural (Variable::structural)",
                            p.name
                        )))
                    }
                    None => {
                        return Err(ctx(&format!(
                            "its length {} is not an Integer parameter: no variable has that value reference",
                            d.length
                        )))
                    }
                }
            }
            if v.structural
                && !(v.causality == C::Parameter
                    && v.scalar_type == ScalarType::Int32
                    && v.dimension.is_none())
            {
                return Err(ctx("a structural parameter is a scalar Integer parameter"));
            }
            if !(v.nominal.is_empty() || v.nominal.len() == 1 || v.nominal.len() == v.size()) {
                return Err(ctx("nominals: one, or one per element"));
            }
            if v.nominal.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
                return Err(ctx("a nominal value is not finite and > 0"));
            }
            if let Some(state) = v.derivative {
                match self.variable(state) {
                    Some(x)
                        if x.variability == V::Continuous
                            && x.scalar_type == v.scalar_type
                            && x.scalar_type.is_float()
                            && matches!(x.causality, C::Output | C::Local)
                            && x.size() == v.size() => {}
                    _ => {
                        return Err(ctx(&format!(
                            "the derivative of {state}, which is not a continuous output or local of its type and size"
                        )))
                    }
                }
                if v.variability != V::Continuous {
                    return Err(ctx("a derivative must be continuous"));
                }
            }
            for d in v.dependencies.iter().chain(&v.initial_dependencies) {
                let Some(known) = self.variable(d.on()) else {
                    return Err(ctx(&format!(
                        "depends on unknown value reference {}",
                        d.on()
                    )));
                };
                if matches!(d, Dependency::Element(_)) && known.size() != v.size() {
                    return Err(ctx(&format!(
                        "depends element by element on {}, of another size",
                        known.name
                    )));
                }
            }
        }
        for (i, &vr) in self.event_indicators.iter().enumerate() {
            match self.variable(vr) {
                Some(v) if v.variability == Variability::Continuous && v.scalar_type.is_float() => {
                }
                Some(v) => {
                    return Err(format!(
                        "event indicator {i}: {} is not a continuous Float64 or Float32",
                        v.name
                    ))
                }
                None => return Err(format!("event indicator {i}: no value reference {vr}")),
            }
            if self.event_indicators[..i].contains(&vr) {
                return Err(format!("event indicator {i}: value reference {vr} twice"));
            }
        }
        if let Some(h) = self.fixed_internal_step {
            if !(h.is_finite() && h > 0.0) {
                return Err(format!(
                    "fixed internal step {h}: it must be finite and > 0"
                ));
            }
        }
        Ok(())
    }

    /// The variables that are continuous states, in the order of their
    /// derivatives in the table (the state vector's order).
    pub fn states(&self) -> Vec<&Variable> {
        self.variables
            .iter()
            .filter_map(|v| v.derivative.and_then(|s| self.variable(s)))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A table with the array `x` of length `n` (at most 3), `n` declared
    /// by `length`.
    fn with_length(length: Variable) -> ModelInfo {
        ModelInfo::new(
            "Arrays",
            vec![length.at(0, 1), Variable::local("x", "").array(0).at(1, 3)],
        )
    }

    fn refusal(info: &ModelInfo) -> String {
        info.check().expect_err("the table is refused")
    }

    #[test]
    fn an_arrays_length_is_a_declared_structural_parameter() {
        let n = || Variable::parameter("n", 2, "");
        with_length(n().structural())
            .check()
            .expect("a structural length");
        let e = refusal(&with_length(n()));
        assert!(
            e.starts_with(
                "variable x (1): its length n is not an Integer parameter declared structural"
            ),
            "{e}"
        );
        let mut info = with_length(n().structural());
        info.variables[1].dimension.as_mut().unwrap().length = 7;
        let e = refusal(&info);
        assert!(
            e.contains("its length 7 is not an Integer parameter: no variable"),
            "{e}"
        );
    }

    #[test]
    fn only_a_scalar_integer_parameter_is_structural() {
        for wrong in [
            Variable::parameter("n", 2.0, "").structural(),
            Variable::input("n", 2, "").structural(),
            Variable::local("n", "").structural(),
        ] {
            let e = refusal(&with_length(wrong));
            assert!(
                e == "variable n (0): a structural parameter is a scalar Integer parameter",
                "{e}"
            );
        }
    }
}
