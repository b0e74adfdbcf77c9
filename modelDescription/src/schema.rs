//! Serde types for the FMI 2.0 `modelDescription.xml` elements this project
//! uses (Co-Simulation and Model Exchange). Attribute fields are renamed
//! `@name` for quick-xml.

use serde::{Deserialize, Serialize};

/// `<fmiModelDescription>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "fmiModelDescription")]
pub struct FmiModelDescription {
    /// Always "2.0".
    #[serde(rename = "@fmiVersion")]
    pub fmi_version: String,
    /// modelName.
    #[serde(rename = "@modelName")]
    pub model_name: String,
    /// guid, `{…}`.
    #[serde(rename = "@guid")]
    pub guid: String,
    /// description.
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
    /// version of the model.
    #[serde(rename = "@version", default, skip_serializing_if = "Option::is_none")]
    pub version: Option<String>,
    /// generationTool.
    #[serde(
        rename = "@generationTool",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub generation_tool: Option<String>,
    /// "flat" or "structured".
    #[serde(
        rename = "@variableNamingConvention",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub variable_naming_convention: Option<String>,
    /// numberOfEventIndicators (0 for co-simulation).
    #[serde(
        rename = "@numberOfEventIndicators",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub number_of_event_indicators: Option<u32>,
    /// `<ModelExchange>`, when the model serves it.
    #[serde(
        rename = "ModelExchange",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub model_exchange: Option<ModelExchange>,
    /// `<CoSimulation>`.
    #[serde(rename = "CoSimulation")]
    pub co_simulation: CoSimulation,
    /// `<UnitDefinitions>`.
    #[serde(
        rename = "UnitDefinitions",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub unit_definitions: Option<UnitDefinitions>,
    /// `<TypeDefinitions>`.
    #[serde(
        rename = "TypeDefinitions",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub type_definitions: Option<TypeDefinitions>,
    /// `<LogCategories>`.
    #[serde(
        rename = "LogCategories",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub log_categories: Option<LogCategories>,
    /// `<DefaultExperiment>`.
    #[serde(
        rename = "DefaultExperiment",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub default_experiment: Option<DefaultExperiment>,
    /// `<ModelVariables>`.
    #[serde(rename = "ModelVariables")]
    pub model_variables: ModelVariables,
    /// `<ModelStructure>`.
    #[serde(rename = "ModelStructure")]
    pub model_structure: ModelStructure,
}

/// `<ModelExchange>` and its capability flags.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelExchange {
    /// Name of the shared library without extension (the same as Co-Simulation's).
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    /// needsExecutionTool.
    #[serde(rename = "@needsExecutionTool", default)]
    pub needs_execution_tool: bool,
    /// completedIntegratorStepNotNeeded.
    #[serde(rename = "@completedIntegratorStepNotNeeded", default)]
    pub completed_integrator_step_not_needed: bool,
    /// canBeInstantiatedOnlyOncePerProcess.
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess", default)]
    pub can_be_instantiated_only_once_per_process: bool,
    /// canNotUseMemoryManagementFunctions.
    #[serde(rename = "@canNotUseMemoryManagementFunctions", default)]
    pub can_not_use_memory_management_functions: bool,
    /// canGetAndSetFMUstate.
    #[serde(rename = "@canGetAndSetFMUstate", default)]
    pub can_get_and_set_fmu_state: bool,
    /// canSerializeFMUstate.
    #[serde(rename = "@canSerializeFMUstate", default)]
    pub can_serialize_fmu_state: bool,
    /// providesDirectionalDerivative.
    #[serde(rename = "@providesDirectionalDerivative", default)]
    pub provides_directional_derivative: bool,
}

/// `<CoSimulation>` and its capability flags.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CoSimulation {
    /// Name of the shared library without extension.
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    /// needsExecutionTool.
    #[serde(rename = "@needsExecutionTool", default)]
    pub needs_execution_tool: bool,
    /// canHandleVariableCommunicationStepSize.
    #[serde(rename = "@canHandleVariableCommunicationStepSize", default)]
    pub can_handle_variable_communication_step_size: bool,
    /// canInterpolateInputs.
    #[serde(rename = "@canInterpolateInputs", default)]
    pub can_interpolate_inputs: bool,
    /// maxOutputDerivativeOrder.
    #[serde(rename = "@maxOutputDerivativeOrder", default)]
    pub max_output_derivative_order: u32,
    /// canRunAsynchronuously (sic, as the standard spells it).
    #[serde(rename = "@canRunAsynchronuously", default)]
    pub can_run_asynchronuously: bool,
    /// canBeInstantiatedOnlyOncePerProcess.
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess", default)]
    pub can_be_instantiated_only_once_per_process: bool,
    /// canNotUseMemoryManagementFunctions.
    #[serde(rename = "@canNotUseMemoryManagementFunctions", default)]
    pub can_not_use_memory_management_functions: bool,
    /// canGetAndSetFMUstate.
    #[serde(rename = "@canGetAndSetFMUstate", default)]
    pub can_get_and_set_fmu_state: bool,
    /// canSerializeFMUstate.
    #[serde(rename = "@canSerializeFMUstate", default)]
    pub can_serialize_fmu_state: bool,
    /// providesDirectionalDerivative.
    #[serde(rename = "@providesDirectionalDerivative", default)]
    pub provides_directional_derivative: bool,
}

/// `<TypeDefinitions>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TypeDefinitions {
    /// The types.
    #[serde(rename = "SimpleType", default)]
    pub types: Vec<SimpleType>,
}

/// `<SimpleType>`: here always an enumeration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimpleType {
    /// The type's name.
    #[serde(rename = "@name")]
    pub name: String,
    /// description.
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
    /// `<Enumeration>`.
    #[serde(rename = "Enumeration")]
    pub enumeration: EnumerationTypeDefinition,
}

/// `<Enumeration>` of a type definition: its items.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnumerationTypeDefinition {
    /// The items.
    #[serde(rename = "Item", default)]
    pub items: Vec<Item>,
}

/// `<Item>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Item {
    /// name.
    #[serde(rename = "@name")]
    pub name: String,
    /// value.
    #[serde(rename = "@value")]
    pub value: i32,
    /// description.
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
}

/// `<UnitDefinitions>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UnitDefinitions {
    /// The units.
    #[serde(rename = "Unit", default)]
    pub units: Vec<Unit>,
}

/// `<Unit>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Unit {
    /// Unit name.
    #[serde(rename = "@name")]
    pub name: String,
    /// Its SI base-unit exponents.
    #[serde(rename = "BaseUnit", default, skip_serializing_if = "Option::is_none")]
    pub base_unit: Option<BaseUnit>,
    /// Units to show its values in.
    #[serde(rename = "DisplayUnit", default, skip_serializing_if = "Vec::is_empty")]
    pub display_units: Vec<DisplayUnit>,
}

/// `<DisplayUnit>`: shown value = factor · value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DisplayUnit {
    /// Its name.
    #[serde(rename = "@name")]
    pub name: String,
    /// factor.
    #[serde(rename = "@factor")]
    pub factor: f64,
}

/// `<BaseUnit>`: exponents of the SI base units (absent = 0) and a factor.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct BaseUnit {
    /// kg exponent.
    #[serde(rename = "@kg", default, skip_serializing_if = "Option::is_none")]
    pub kg: Option<i32>,
    /// m exponent.
    #[serde(rename = "@m", default, skip_serializing_if = "Option::is_none")]
    pub m: Option<i32>,
    /// s exponent.
    #[serde(rename = "@s", default, skip_serializing_if = "Option::is_none")]
    pub s: Option<i32>,
    /// A exponent.
    #[serde(rename = "@A", default, skip_serializing_if = "Option::is_none")]
    pub a: Option<i32>,
    /// K exponent.
    #[serde(rename = "@K", default, skip_serializing_if = "Option::is_none")]
    pub k: Option<i32>,
    /// mol exponent.
    #[serde(rename = "@mol", default, skip_serializing_if = "Option::is_none")]
    pub mol: Option<i32>,
    /// cd exponent.
    #[serde(rename = "@cd", default, skip_serializing_if = "Option::is_none")]
    pub cd: Option<i32>,
    /// rad exponent.
    #[serde(rename = "@rad", default, skip_serializing_if = "Option::is_none")]
    pub rad: Option<i32>,
    /// Factor to SI (absent = 1).
    #[serde(rename = "@factor", default, skip_serializing_if = "Option::is_none")]
    pub factor: Option<f64>,
}

/// `<LogCategories>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LogCategories {
    /// The categories.
    #[serde(rename = "Category", default)]
    pub categories: Vec<Category>,
}

/// `<Category>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Category {
    /// Category name.
    #[serde(rename = "@name")]
    pub name: String,
    /// What it logs.
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
}

/// `<DefaultExperiment>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DefaultExperiment {
    /// startTime.
    #[serde(
        rename = "@startTime",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub start_time: Option<f64>,
    /// stopTime.
    #[serde(rename = "@stopTime", default, skip_serializing_if = "Option::is_none")]
    pub stop_time: Option<f64>,
    /// stepSize.
    #[serde(rename = "@stepSize", default, skip_serializing_if = "Option::is_none")]
    pub step_size: Option<f64>,
}

/// `<ModelVariables>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelVariables {
    /// The variables; their 1-based position is their index in ModelStructure.
    #[serde(rename = "ScalarVariable", default)]
    pub variables: Vec<ScalarVariable>,
}

/// `<ScalarVariable>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScalarVariable {
    /// name.
    #[serde(rename = "@name")]
    pub name: String,
    /// valueReference.
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
    /// description.
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
    /// causality (absent = local).
    #[serde(
        rename = "@causality",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub causality: Option<String>,
    /// variability (absent = continuous).
    #[serde(
        rename = "@variability",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub variability: Option<String>,
    /// initial.
    #[serde(rename = "@initial", default, skip_serializing_if = "Option::is_none")]
    pub initial: Option<String>,
    /// The type element.
    #[serde(rename = "$value")]
    pub value_type: TypeElement,
}

/// `<Real>`, `<Integer>` or `<Boolean>` inside a ScalarVariable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum TypeElement {
    /// `<Real>`.
    Real(RealType),
    /// `<Integer>`.
    Integer(IntegerType),
    /// `<Boolean>`.
    Boolean(BooleanType),
    /// `<Enumeration>`.
    Enumeration(EnumerationVariable),
    /// `<String>`.
    String(StringType),
}

/// Attributes of `<Real>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RealType {
    /// start.
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<f64>,
    /// unit.
    #[serde(rename = "@unit", default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    /// min.
    #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    /// max.
    #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
    /// nominal.
    #[serde(rename = "@nominal", default, skip_serializing_if = "Option::is_none")]
    pub nominal: Option<f64>,
    /// derivative: the 1-based index of the state this is the derivative of.
    #[serde(
        rename = "@derivative",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub derivative: Option<usize>,
}

/// Attributes of `<Integer>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct IntegerType {
    /// start.
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<i32>,
    /// min.
    #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
    pub min: Option<i32>,
    /// max.
    #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
    pub max: Option<i32>,
}

/// Attributes of `<Enumeration>` in a ScalarVariable.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct EnumerationVariable {
    /// The type it declares (a `<SimpleType>` name).
    #[serde(rename = "@declaredType")]
    pub declared_type: String,
    /// start.
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<i32>,
}

/// Attributes of `<Boolean>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct BooleanType {
    /// start.
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<bool>,
}

/// Attributes of `<String>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct StringType {
    /// start.
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<String>,
}

/// `<ModelStructure>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelStructure {
    /// `<Outputs>`: one Unknown per output.
    #[serde(rename = "Outputs", default, skip_serializing_if = "Option::is_none")]
    pub outputs: Option<Unknowns>,
    /// `<Derivatives>`: one Unknown per state derivative, in state order.
    #[serde(
        rename = "Derivatives",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub derivatives: Option<Unknowns>,
    /// `<InitialUnknowns>`.
    #[serde(
        rename = "InitialUnknowns",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub initial_unknowns: Option<Unknowns>,
}

/// A list of `<Unknown>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Unknowns {
    /// The unknowns, in index order.
    #[serde(rename = "Unknown", default)]
    pub unknowns: Vec<UnknownEntry>,
}

/// `<Unknown index=… dependencies=…>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UnknownEntry {
    /// 1-based index into ModelVariables.
    #[serde(rename = "@index")]
    pub index: usize,
    /// Space-separated 1-based indices this unknown depends on ("" = none).
    #[serde(
        rename = "@dependencies",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub dependencies: Option<String>,
}
