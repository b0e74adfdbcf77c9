//! `modelDescription.xml` for a model of the FMI layers, generated from its
//! variable table (the one source of truth): FMI 2.0 (this module, with
//! serde types written and read with quick-xml) and FMI 3.0 ([`v3`]).

#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod schema;
pub mod v3;

use fmi_core::{
    Causality, Dependency, Initial, ModelInfo, ScalarType, Value, Variability, LOG_CATEGORIES,
};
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

/// The attribute value of a causality.
pub(crate) fn causality(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
    }
}

/// The attribute value of a variability.
pub(crate) fn variability(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

/// The attribute value of an initial.
pub(crate) fn initial(i: Initial) -> &'static str {
    match i {
        Initial::Exact => "exact",
        Initial::Approx => "approx",
        Initial::Calculated => "calculated",
    }
}

/// Whether FMI 2.0 serves variable `v`: one of its four types (the others
/// are FMI 3.0's only, and left out, as the Reference-FMUs do).
pub fn in_fmi2(v: &fmi_core::Variable) -> bool {
    v.scalar_type.fmi2_name().is_some()
}

/// The model description of `info`, with its content-derived GUID. Array
/// rows are served at their largest size, as scalars `name[1]` … with
/// consecutive value references; variables of types FMI 2.0 does not have
/// are left out (their value references stay unused).
pub fn from_info(info: &ModelInfo) -> Result<FmiModelDescription, Error> {
    info.check().map_err(Error::Table)?;
    let row_of = |vr: u32| info.variables.iter().find(|v| v.value_reference == vr);
    // The 1-based index in ModelVariables of every scalar FMI 2.0 serves,
    // by value reference.
    let mut index_of = std::collections::HashMap::new();
    for v in info.variables.iter().filter(|v| in_fmi2(v)) {
        for k in 0..v.size() {
            let next = index_of.len() + 1;
            index_of.insert(v.value_reference + k as u32, next);
        }
    }
    // The indices of what `deps` names, for element `k` of the unknown.
    let deps = |deps: &[Dependency], k: usize| -> Option<String> {
        let mut idx: Vec<usize> = Vec::new();
        for d in deps {
            let Some(known) = row_of(d.on()) else {
                continue;
            };
            let first = known.value_reference;
            let vrs: Vec<u32> = match d {
                Dependency::Whole(_) => (0..known.size() as u32).map(|j| first + j).collect(),
                Dependency::Element(_) => vec![first + k as u32],
            };
            idx.extend(vrs.iter().filter_map(|vr| index_of.get(vr)));
        }
        idx.sort_unstable();
        idx.dedup();
        Some(
            idx.iter()
                .map(|i| i.to_string())
                .collect::<Vec<_>>()
                .join(" "),
        )
    };
    let is_state: Vec<bool> = info
        .variables
        .iter()
        .map(|v| {
            info.variables
                .iter()
                .any(|d| d.derivative == Some(v.value_reference))
        })
        .collect();

    let mut variables = Vec::new();
    // (index, row, element) of every scalar.
    let mut scalars = Vec::new();
    for (row, v) in info.variables.iter().enumerate() {
        if !in_fmi2(v) {
            continue;
        }
        for k in 0..v.size() {
            let value_type = match (v.scalar_type, &v.start) {
                (ScalarType::Float64, start) => TypeElement::Real(RealType {
                    start: match start {
                        Some(Value::Float64(x)) => Some(*x),
                        _ => None,
                    },
                    unit: v.unit.clone(),
                    min: v.min,
                    max: v.max,
                    nominal: match v.nominal.len() {
                        0 => None,
                        1 => Some(v.nominal[0]),
                        _ => Some(v.nominal[k]),
                    },
                    derivative: v
                        .derivative
                        .and_then(|state| index_of.get(&(state + k as u32)).copied()),
                }),
                (ScalarType::Int32, start) if v.declared_type.is_some() => {
                    TypeElement::Enumeration(EnumerationVariable {
                        declared_type: v.declared_type.clone().unwrap_or_default(),
                        start: match start {
                            Some(Value::Int32(x)) => Some(*x),
                            _ => None,
                        },
                    })
                }
                (ScalarType::Int32, start) => TypeElement::Integer(IntegerType {
                    start: match start {
                        Some(Value::Int32(x)) => Some(*x),
                        _ => None,
                    },
                    min: v.min.map(|x| x as i32),
                    max: v.max.map(|x| x as i32),
                }),
                (ScalarType::Boolean, start) => TypeElement::Boolean(BooleanType {
                    start: match start {
                        Some(Value::Boolean(x)) => Some(*x),
                        _ => None,
                    },
                }),
                (ScalarType::String, start) => TypeElement::String(StringType {
                    start: match start {
                        Some(Value::String(x)) => Some(x.clone()),
                        _ => None,
                    },
                }),
                (other, _) => unreachable!("{other:?} is left out of FMI 2.0 above"),
            };
            let name = v.element_name(k);
            let vr = v.value_reference + k as u32;
            variables.push(ScalarVariable {
                name,
                value_reference: vr,
                description: (!v.description.is_empty()).then(|| v.description.clone()),
                causality: Some(causality(v.causality).into()),
                variability: Some(variability(v.variability).into()),
                initial: v.initial.map(|i| initial(i).into()),
                value_type,
            });
            scalars.push((index_of[&vr], row, k));
        }
    }

    let unknowns = |keep: &dyn Fn(usize) -> bool, initial: bool| -> Vec<UnknownEntry> {
        scalars
            .iter()
            .filter(|(_, row, _)| keep(*row))
            .map(|&(index, row, k)| {
                let v = &info.variables[row];
                UnknownEntry {
                    index,
                    dependencies: deps(
                        if initial {
                            &v.initial_dependencies
                        } else {
                            &v.dependencies
                        },
                        k,
                    ),
                }
            })
            .collect()
    };
    let outputs = unknowns(
        &|row| info.variables[row].causality == Causality::Output,
        false,
    );
    let derivatives = unknowns(&|row| info.variables[row].derivative.is_some(), false);
    let initial_unknowns = unknowns(
        &|row| {
            let v = &info.variables[row];
            let approx_or_calculated =
                matches!(v.initial, Some(Initial::Approx | Initial::Calculated));
            (v.causality == Causality::Output && approx_or_calculated)
                || v.causality == Causality::CalculatedParameter
                || ((is_state[row] || v.derivative.is_some()) && approx_or_calculated)
        },
        true,
    );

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
                display_units: u
                    .display_units
                    .iter()
                    .map(|(name, factor)| DisplayUnit {
                        name: name.clone(),
                        factor: *factor,
                    })
                    .collect(),
            }
        })
        .collect::<Vec<_>>();

    Ok(FmiModelDescription {
        fmi_version: "2.0".into(),
        model_name: info.model_name.clone(),
        guid: info.guid(),
        description: Some(info.description.clone()),
        version: Some(info.version.clone()),
        generation_tool: Some(info.generation_tool.clone()),
        variable_naming_convention: Some("structured".into()),
        number_of_event_indicators: Some(info.event_indicator_count() as u32),
        model_exchange: info.capabilities.model_exchange.then(|| ModelExchange {
            model_identifier: info.model_identifier.clone(),
            needs_execution_tool: false,
            // Nothing happens at a completed integrator step.
            completed_integrator_step_not_needed: true,
            can_be_instantiated_only_once_per_process: false,
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: info.capabilities.fmu_state,
            can_serialize_fmu_state: info.capabilities.serialize_fmu_state,
            provides_directional_derivative: info.capabilities.directional_derivative,
        }),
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
        // The schema asks for at least one <Unit> in a <UnitDefinitions>.
        unit_definitions: (!units.is_empty()).then_some(UnitDefinitions { units }),
        type_definitions: (!info.enumerations.is_empty()).then(|| TypeDefinitions {
            types: info
                .enumerations
                .iter()
                .map(|e| SimpleType {
                    name: e.name.clone(),
                    description: (!e.description.is_empty()).then(|| e.description.clone()),
                    enumeration: EnumerationTypeDefinition {
                        items: e
                            .items
                            .iter()
                            .map(|i| Item {
                                name: i.name.clone(),
                                value: i.value,
                                description: (!i.description.is_empty())
                                    .then(|| i.description.clone()),
                            })
                            .collect(),
                    },
                })
                .collect(),
        }),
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
            step_size: e.step_size,
        }),
        model_variables: ModelVariables { variables },
        model_structure: ModelStructure {
            outputs: (!outputs.is_empty()).then_some(Unknowns { unknowns: outputs }),
            derivatives: (!derivatives.is_empty()).then_some(Unknowns {
                unknowns: derivatives,
            }),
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
