//! FMI 3.0 `modelDescription.xml`, written from the same variable table as
//! the FMI 2.0 one, as the `fmi3` layer serves it ([`fmi_core::fmi3_view`]): the
//! independent variable `time` at value reference 0, each row a variable
//! at value reference position + 1, arrays with a `<Dimension>` that
//! refers to their structural parameter (a `UInt64`), enumerations
//! accessed as `Int64`, dependencies between whole variables.

use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::Writer;

use fmi_core::fmi3_view as view;
use fmi_core::{
    Causality, Dependency, Initial, ModelInfo, ModelTable, ScalarType, Value, LOG_CATEGORIES,
};

use crate::Error;

fn causality(table: &ModelTable, position: usize) -> &'static str {
    if view::is_structural(table, position) {
        "structuralParameter"
    } else {
        crate::causality(table.info().variables[position].causality)
    }
}

fn flag(b: bool) -> &'static str {
    if b {
        "true"
    } else {
        "false"
    }
}

/// An element with attributes (those with `None` left out).
fn element<'a>(name: &'a str, attributes: &[(&'a str, Option<String>)]) -> BytesStart<'a> {
    let mut e = BytesStart::new(name);
    for (k, v) in attributes {
        if let Some(v) = v {
            e.push_attribute((*k, v.as_str()));
        }
    }
    e
}

type Xml = Writer<Vec<u8>>;

fn empty(w: &mut Xml, name: &str, attributes: &[(&str, Option<String>)]) -> Result<(), Error> {
    w.write_event(Event::Empty(element(name, attributes)))
        .map_err(|e| Error::Table(e.to_string()))
}

fn open(w: &mut Xml, name: &str, attributes: &[(&str, Option<String>)]) -> Result<(), Error> {
    w.write_event(Event::Start(element(name, attributes)))
        .map_err(|e| Error::Table(e.to_string()))
}

fn close(w: &mut Xml, name: &str) -> Result<(), Error> {
    w.write_event(Event::End(BytesEnd::new(name)))
        .map_err(|e| Error::Table(e.to_string()))
}

fn some(s: impl ToString) -> Option<String> {
    Some(s.to_string())
}

/// The FMI 3.0 model description of `table`, its instantiationToken the
/// table's GUID.
pub fn generate(table: &ModelTable) -> Result<String, Error> {
    let info: &ModelInfo = table.info();
    info.check().map_err(Error::Table)?;
    let vr3 = |table_vr: u32| -> Option<u32> {
        info.variables
            .iter()
            .position(|v| v.value_reference == table_vr)
            .map(view::value_reference)
    };
    let deps = |deps: &[Dependency]| -> String {
        let mut vrs: Vec<u32> = deps.iter().filter_map(|d| vr3(d.on())).collect();
        vrs.sort_unstable();
        vrs.dedup();
        vrs.iter().map(u32::to_string).collect::<Vec<_>>().join(" ")
    };
    let caps = &info.capabilities;
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))
        .map_err(|e| Error::Table(e.to_string()))?;
    open(
        &mut w,
        "fmiModelDescription",
        &[
            ("fmiVersion", some("3.0")),
            ("modelName", some(&info.model_name)),
            ("instantiationToken", some(table.guid())),
            ("description", some(&info.description)),
            ("version", some(&info.version)),
            ("generationTool", some(&info.generation_tool)),
            ("variableNamingConvention", some("structured")),
        ],
    )?;
    let common = |w: &mut Xml, name: &str, extra: &[(&str, Option<String>)]| {
        let mut attributes = vec![
            ("modelIdentifier", some(&info.model_identifier)),
            ("canGetAndSetFMUState", some(flag(caps.fmu_state))),
            ("canSerializeFMUState", some(flag(caps.serialize_fmu_state))),
            (
                "providesDirectionalDerivatives",
                some(flag(caps.directional_derivative)),
            ),
            (
                "providesAdjointDerivatives",
                some(flag(caps.directional_derivative)),
            ),
        ];
        attributes.extend_from_slice(extra);
        empty(w, name, &attributes)
    };
    if caps.model_exchange {
        // Nothing happens at a completed integrator step.
        common(
            &mut w,
            "ModelExchange",
            &[("needsCompletedIntegratorStep", some("false"))],
        )?;
    }
    common(
        &mut w,
        "CoSimulation",
        &[
            (
                "canHandleVariableCommunicationStepSize",
                some(flag(caps.variable_step_size)),
            ),
            ("hasEventMode", some(flag(caps.event_mode))),
            ("mightReturnEarlyFromDoStep", some(flag(caps.early_return))),
            ("providesIntermediateUpdate", some(flag(caps.early_return))),
            (
                "canReturnEarlyAfterIntermediateUpdate",
                some(flag(caps.early_return)),
            ),
            (
                "fixedInternalStepSize",
                info.fixed_internal_step.map(|h| h.to_string()),
            ),
        ],
    )?;

    // The schema asks for at least one <Unit> in a <UnitDefinitions>.
    if !info.units.is_empty() {
        open(&mut w, "UnitDefinitions", &[])?;
    }
    for u in &info.units {
        open(&mut w, "Unit", &[("name", some(&u.name))])?;
        let mut base: Vec<(&str, Option<String>)> = fmi_core::BASE_UNITS
            .iter()
            .zip(u.exponents)
            .map(|(n, e)| (*n, (e != 0).then(|| e.to_string())))
            .collect();
        base.push(("factor", (u.factor != 1.0).then(|| u.factor.to_string())));
        empty(&mut w, "BaseUnit", &base)?;
        for (name, factor) in &u.display_units {
            empty(
                &mut w,
                "DisplayUnit",
                &[("name", some(name)), ("factor", some(factor))],
            )?;
        }
        close(&mut w, "Unit")?;
    }
    if !info.units.is_empty() {
        close(&mut w, "UnitDefinitions")?;
    }

    // The units of Float64 variables are those of their declared types, one
    // per unit, named after it (`declaredType="m"`): readers that accept
    // units only through a type (rust-fmi's fmi-schema) read them as well
    // as those that resolve the type (fmpy).
    let time_unit = info
        .units
        .iter()
        .any(|u| u.name == "s")
        .then(|| "s".to_owned());
    let mut float_units: Vec<String> = Vec::new();
    for unit in time_unit.iter().chain(
        info.variables
            .iter()
            .filter(|v| v.scalar_type == ScalarType::Float64)
            .filter_map(|v| v.unit.as_ref()),
    ) {
        if !float_units.contains(unit) {
            float_units.push(unit.clone());
        }
    }
    if !info.enumerations.is_empty() || !float_units.is_empty() {
        open(&mut w, "TypeDefinitions", &[])?;
        for unit in &float_units {
            empty(
                &mut w,
                "Float64Type",
                &[("name", some(unit)), ("unit", some(unit))],
            )?;
        }
        for e in &info.enumerations {
            open(
                &mut w,
                "EnumerationType",
                &[
                    ("name", some(&e.name)),
                    (
                        "description",
                        (!e.description.is_empty()).then(|| e.description.clone()),
                    ),
                ],
            )?;
            for i in &e.items {
                empty(
                    &mut w,
                    "Item",
                    &[
                        ("name", some(&i.name)),
                        ("value", some(i.value)),
                        (
                            "description",
                            (!i.description.is_empty()).then(|| i.description.clone()),
                        ),
                    ],
                )?;
            }
            close(&mut w, "EnumerationType")?;
        }
        close(&mut w, "TypeDefinitions")?;
    }

    open(&mut w, "LogCategories", &[])?;
    for (name, description) in LOG_CATEGORIES {
        let description = description.replace("fmi2", "fmi3");
        empty(
            &mut w,
            "Category",
            &[("name", some(name)), ("description", some(description))],
        )?;
    }
    close(&mut w, "LogCategories")?;

    if let Some(e) = &info.default_experiment {
        empty(
            &mut w,
            "DefaultExperiment",
            &[
                ("startTime", some(e.start_time)),
                ("stopTime", some(e.stop_time)),
                ("stepSize", e.step_size.map(|h| h.to_string())),
            ],
        )?;
    }

    open(&mut w, "ModelVariables", &[])?;
    empty(
        &mut w,
        "Float64",
        &[
            ("name", some("time")),
            ("valueReference", some(view::TIME)),
            ("causality", some("independent")),
            ("variability", some("continuous")),
            ("description", some("Simulation time")),
            ("declaredType", time_unit.clone()),
        ],
    )?;
    for (p, v) in info.variables.iter().enumerate() {
        let tag = match (v.scalar_type, v.declared_type.is_some()) {
            (ScalarType::Int32, true) => "Enumeration",
            _ => view::type_name(table, p),
        };
        // A String's and a Binary's start is a <Start> element.
        let child_start = matches!(v.scalar_type, ScalarType::String | ScalarType::Binary);
        let start = v
            .start
            .as_ref()
            .filter(|_| !child_start)
            .map(Value::to_text);
        let numeric = v.scalar_type.is_numeric() && v.declared_type.is_none();
        let bound = |b: Option<f64>| match v.scalar_type.is_integer() {
            true => b.map(|x| (x as i128).to_string()),
            false => b.map(|x| x.to_string()),
        };
        let attributes = [
            ("name", some(&v.name)),
            ("valueReference", some(view::value_reference(p))),
            (
                "description",
                (!v.description.is_empty()).then(|| v.description.clone()),
            ),
            ("causality", some(causality(table, p))),
            ("variability", some(crate::variability(v.variability))),
            ("initial", v.initial.map(|i| crate::initial(i).to_string())),
            (
                "declaredType",
                match v.scalar_type {
                    ScalarType::Float64 => v.unit.clone(),
                    _ => v.declared_type.clone(),
                },
            ),
            (
                "unit",
                v.unit
                    .clone()
                    .filter(|_| v.scalar_type == ScalarType::Float32),
            ),
            ("min", bound(v.min).filter(|_| numeric)),
            ("max", bound(v.max).filter(|_| numeric)),
            // Per element nominals are served by fmi3GetNominalsOfContinuousStates.
            (
                "nominal",
                (v.nominal.len() == 1).then(|| v.nominal[0].to_string()),
            ),
            (
                "derivative",
                v.derivative.and_then(vr3).map(|x| x.to_string()),
            ),
            ("start", start),
        ];
        let aliases = |w: &mut Xml| -> Result<(), Error> {
            for a in &v.aliases {
                empty(
                    w,
                    "Alias",
                    &[
                        ("name", some(&a.name)),
                        (
                            "description",
                            (!a.description.is_empty()).then(|| a.description.clone()),
                        ),
                        ("displayUnit", a.display_unit.clone()),
                    ],
                )?;
            }
            Ok(())
        };
        if child_start || !v.aliases.is_empty() {
            // Children in the schema's order: Dimension, Start, Alias.
            open(&mut w, tag, &attributes)?;
            if let Some(d) = v.dimension {
                let length = vr3(d.length).ok_or_else(|| {
                    Error::Table(format!("{}: its dimension refers to no variable", v.name))
                })?;
                empty(&mut w, "Dimension", &[("valueReference", some(length))])?;
            }
            if let (true, Some(s)) = (child_start, &v.start) {
                empty(&mut w, "Start", &[("value", some(s.to_text()))])?;
            }
            aliases(&mut w)?;
            close(&mut w, tag)?;
            continue;
        }
        match v.dimension {
            None => empty(&mut w, tag, &attributes)?,
            Some(d) => {
                let length = vr3(d.length).ok_or_else(|| {
                    Error::Table(format!("{}: its dimension refers to no variable", v.name))
                })?;
                open(&mut w, tag, &attributes)?;
                empty(&mut w, "Dimension", &[("valueReference", some(length))])?;
                close(&mut w, tag)?;
            }
        }
    }
    close(&mut w, "ModelVariables")?;

    let is_state = |p: usize| table.state_of(p).is_some();
    open(&mut w, "ModelStructure", &[])?;
    for (p, v) in info.variables.iter().enumerate() {
        if v.causality == Causality::Output {
            empty(
                &mut w,
                "Output",
                &[
                    ("valueReference", some(view::value_reference(p))),
                    ("dependencies", some(deps(&v.dependencies))),
                ],
            )?;
        }
    }
    for (p, v) in info.variables.iter().enumerate() {
        if v.derivative.is_some() {
            empty(
                &mut w,
                "ContinuousStateDerivative",
                &[
                    ("valueReference", some(view::value_reference(p))),
                    ("dependencies", some(deps(&v.dependencies))),
                ],
            )?;
        }
    }
    for (p, v) in info.variables.iter().enumerate() {
        let approx_or_calculated = matches!(v.initial, Some(Initial::Approx | Initial::Calculated));
        let initial_unknown = (v.causality == Causality::Output && approx_or_calculated)
            || v.causality == Causality::CalculatedParameter
            || ((is_state(p) || v.derivative.is_some()) && approx_or_calculated);
        if initial_unknown {
            empty(
                &mut w,
                "InitialUnknown",
                &[
                    ("valueReference", some(view::value_reference(p))),
                    ("dependencies", some(deps(&v.initial_dependencies))),
                ],
            )?;
        }
    }
    for &vr in &info.event_indicators {
        if let Some(x) = vr3(vr) {
            empty(&mut w, "EventIndicator", &[("valueReference", some(x))])?;
        }
    }
    close(&mut w, "ModelStructure")?;
    close(&mut w, "fmiModelDescription")?;
    let mut xml = String::from_utf8(w.into_inner()).map_err(|e| Error::Table(e.to_string()))?;
    xml.push('\n');
    Ok(xml)
}
