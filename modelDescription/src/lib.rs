//! FMI 2.0 `modelDescription.xml` for a model of the `fmi2` layer: generated
//! from its variable table (the one source of truth), written and read with
//! quick-xml.

#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod schema;

use fmi2::{Causality, Initial, ModelInfo, ScalarType, Value, Variability, LOG_CATEGORIES};
use schema::*;

/// Failure to write or read a model description.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The variable table breaks a rule of the standard.
    #[error("invalid variable table: {0}")]
    Table(String),
    /// XML serialization failed.
    #[error("cannot write modelDescription.xml: {0}")]
    Write(#[from] quick_xml::SeError),
    /// XML parsing failed.
    #[error("cannot read modelDescription.xml: {0}")]
    Read(#[from] quick_xml::DeError),
}

fn causality(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
    }
}

fn variability(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

fn initial(i: Initial) -> &'static str {
    match i {
        Initial::Exact => "exact",
        Initial::Approx => "approx",
        Initial::Calculated => "calculated",
    }
}

/// The model description of `info`, with its content-derived GUID.
pub fn from_info(info: &ModelInfo) -> Result<FmiModelDescription, Error> {
    info.check().map_err(Error::Table)?;
    let index_of_vr = |vr: u32| {
        info.variables
            .iter()
            .position(|v| v.value_reference == vr)
            .map(|i| i + 1)
    };
    let deps = |vrs: &[u32]| -> Option<String> {
        let idx: Vec<String> = vrs
            .iter()
            .filter_map(|&vr| index_of_vr(vr))
            .map(|i| i.to_string())
            .collect();
        Some(idx.join(" "))
    };

    let variables = info
        .variables
        .iter()
        .map(|v| {
            let value_type = match (v.scalar_type, v.start) {
                (ScalarType::Real, start) => TypeElement::Real(RealType {
                    start: match start {
                        Some(Value::Real(x)) => Some(x),
                        _ => None,
                    },
                    unit: v.unit.clone(),
                    min: v.min,
                    max: v.max,
                }),
                (ScalarType::Integer, start) => TypeElement::Integer(IntegerType {
                    start: match start {
                        Some(Value::Integer(x)) => Some(x),
                        _ => None,
                    },
                    min: v.min.map(|x| x as i32),
                    max: v.max.map(|x| x as i32),
                }),
                (ScalarType::Boolean, start) => TypeElement::Boolean(BooleanType {
                    start: match start {
                        Some(Value::Boolean(x)) => Some(x),
                        _ => None,
                    },
                }),
            };
            ScalarVariable {
                name: v.name.clone(),
                value_reference: v.value_reference,
                description: (!v.description.is_empty()).then(|| v.description.clone()),
                causality: Some(causality(v.causality).into()),
                variability: Some(variability(v.variability).into()),
                initial: v.initial.map(|i| initial(i).into()),
                value_type,
            }
        })
        .collect();

    let outputs: Vec<UnknownEntry> = info
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, v)| UnknownEntry {
            index: i + 1,
            dependencies: deps(&v.output_dependencies),
        })
        .collect();
    let initial_unknowns: Vec<UnknownEntry> = info
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            (v.causality == Causality::Output
                && matches!(v.initial, Some(Initial::Approx | Initial::Calculated)))
                || (v.causality == Causality::CalculatedParameter)
        })
        .map(|(i, v)| UnknownEntry {
            index: i + 1,
            dependencies: deps(&v.initial_dependencies),
        })
        .collect();

    let units = info
        .units
        .iter()
        .map(|u| {
            let e = |k: usize| (u.exponents[k] != 0).then_some(u.exponents[k]);
            Unit {
                name: u.name.clone(),
                base_unit: Some(BaseUnit {
                    kg: e(0),
                    m: e(1),
                    s: e(2),
                    a: e(3),
                    k: e(4),
                    mol: e(5),
                    cd: e(6),
                    rad: e(7),
                    factor: (u.factor != 1.0).then_some(u.factor),
                }),
            }
        })
        .collect();

    Ok(FmiModelDescription {
        fmi_version: "2.0".into(),
        model_name: info.model_name.clone(),
        guid: info.guid(),
        description: Some(info.description.clone()),
        version: Some(info.version.clone()),
        generation_tool: Some(info.generation_tool.clone()),
        variable_naming_convention: Some("structured".into()),
        number_of_event_indicators: Some(0),
        co_simulation: CoSimulation {
            model_identifier: info.model_identifier.clone(),
            needs_execution_tool: false,
            can_handle_variable_communication_step_size: info.capabilities.variable_step_size,
            can_interpolate_inputs: false,
            max_output_derivative_order: 0,
            can_run_asynchronuously: false,
            can_be_instantiated_only_once_per_process: false,
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: info.capabilities.fmu_state,
            can_serialize_fmu_state: info.capabilities.serialize_fmu_state,
            provides_directional_derivative: info.capabilities.directional_derivative,
        },
        unit_definitions: Some(UnitDefinitions { units }),
        log_categories: Some(LogCategories {
            categories: LOG_CATEGORIES
                .iter()
                .map(|(n, d)| Category {
                    name: (*n).into(),
                    description: Some((*d).into()),
                })
                .collect(),
        }),
        default_experiment: info.default_experiment.map(|e| DefaultExperiment {
            start_time: Some(e.start_time),
            stop_time: Some(e.stop_time),
            step_size: Some(e.step_size),
        }),
        model_variables: ModelVariables { variables },
        model_structure: ModelStructure {
            outputs: (!outputs.is_empty()).then_some(Unknowns { unknowns: outputs }),
            initial_unknowns: (!initial_unknowns.is_empty()).then_some(Unknowns {
                unknowns: initial_unknowns,
            }),
        },
    })
}

/// The XML text, UTF-8, indented, with an XML declaration.
pub fn to_xml(md: &FmiModelDescription) -> Result<String, Error> {
    let mut body = String::new();
    let mut ser = quick_xml::se::Serializer::new(&mut body);
    ser.indent(' ', 2);
    serde::Serialize::serialize(md, ser)?;
    Ok(format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n"
    ))
}

/// Parses a model description.
pub fn from_xml(xml: &str) -> Result<FmiModelDescription, Error> {
    Ok(quick_xml::de::from_str(xml)?)
}

/// `from_info` then `to_xml`.
pub fn generate(info: &ModelInfo) -> Result<String, Error> {
    to_xml(&from_info(info)?)
}
