//! `BeamSystem.ssp` (SSP 1.0): the system description `SystemStructure.ssd`,
//! generated from the models' variable tables, and the FMUs it connects under
//! `resources/`. Every connection and parameter binding is checked against
//! the tables when the system is built: a name that does not exist, a
//! connection that does not run from an output to an input, or a type that
//! does not match fails the build with a message.
//!
//! What the masters read of an SSD, found by trying them
//! (`shared/spec/system.md`): the system has no connectors of its own
//! (libcosim and Ecos cannot connect to them); only connected inputs are
//! listed on a component (fmpy's `simulate_ssp` misreads an unconnected
//! one); parameter values are inline bindings (libcosim and Ecos apply them;
//! fmpy takes a `parameter_set` argument instead). Every component's
//! parameter set is named [`PARAMETER_SET`]: libcosim applies the first set
//! of each component by itself, Ecos applies the sets of the name given to
//! its `init`, across components.

use serde::Serialize;

use fmi_core::{Causality, ModelInfo, ScalarType, Value};

/// The name of every component's parameter set.
pub const PARAMETER_SET: &str = "default";

/// A component of the system: an FMU under a name.
pub struct Component<'a> {
    /// Its name in the system (`beam`, `controller`).
    pub name: &'a str,
    /// The model it instantiates.
    pub info: &'a ModelInfo,
    /// Start values given in the system, by variable name.
    pub bindings: Vec<(&'a str, Value)>,
    /// Outputs listed as connectors though not connected (for the masters
    /// that record connectors, such as fmpy's `simulate_ssp`).
    pub observed: Vec<&'a str>,
}

/// A connection `from.variable` → `to.variable` by component and variable name.
pub struct Connection<'a> {
    /// (component, output).
    pub from: (&'a str, &'a str),
    /// (component, input).
    pub to: (&'a str, &'a str),
}

/// A system to write.
pub struct System<'a> {
    /// Its name.
    pub name: &'a str,
    /// The components.
    pub components: Vec<Component<'a>>,
    /// The connections.
    pub connections: Vec<Connection<'a>>,
    /// Default experiment: start and stop time (s), and the communication step
    /// (s) as the OSP fixed-step annotation that libcosim reads.
    pub start_time: f64,
    /// Stop time (s).
    pub stop_time: f64,
    /// Communication step (s).
    pub step_size: f64,
}

fn variable<'a>(c: &'a Component<'_>, name: &str) -> Result<&'a fmi_core::Variable, String> {
    c.info
        .variables
        .iter()
        .find(|v| v.name == name)
        .ok_or_else(|| {
            format!(
                "{}.{name}: {} has no variable {name}",
                c.name, c.info.model_identifier
            )
        })
}

fn component<'a, 'b>(system: &'a System<'b>, name: &str) -> Result<&'a Component<'b>, String> {
    system
        .components
        .iter()
        .find(|c| c.name == name)
        .ok_or_else(|| format!("the system has no component {name}"))
}

/// Checks every connection and binding against the variable tables.
pub fn check(system: &System) -> Result<(), String> {
    for (i, c) in system.components.iter().enumerate() {
        if system.components[..i].iter().any(|d| d.name == c.name) {
            return Err(format!("two components are named {}", c.name));
        }
    }
    for conn in &system.connections {
        let (fc, fv) = conn.from;
        let (tc, tv) = conn.to;
        let what = format!("connection {fc}.{fv} -> {tc}.{tv}");
        let from = variable(component(system, fc)?, fv).map_err(|e| format!("{what}: {e}"))?;
        let to = variable(component(system, tc)?, tv).map_err(|e| format!("{what}: {e}"))?;
        if from.causality != Causality::Output {
            return Err(format!(
                "{what}: {fc}.{fv} is a {:?}, not an output",
                from.causality
            ));
        }
        if to.causality != Causality::Input {
            return Err(format!(
                "{what}: {tc}.{tv} is a {:?}, not an input",
                to.causality
            ));
        }
        if from.scalar_type != to.scalar_type {
            return Err(format!(
                "{what}: {fc}.{fv} is {} but {tc}.{tv} is {}",
                fmi_core::type_name(from.scalar_type),
                fmi_core::type_name(to.scalar_type)
            ));
        }
        if system
            .connections
            .iter()
            .filter(|c| c.to == conn.to)
            .count()
            > 1
        {
            return Err(format!("{tc}.{tv} is the end of more than one connection"));
        }
    }
    for c in &system.components {
        for (name, value) in &c.bindings {
            let v = variable(c, name)?;
            if !matches!(v.causality, Causality::Parameter | Causality::Input) {
                return Err(format!(
                    "{}.{name} is a {:?}: only parameters and inputs take a value",
                    c.name, v.causality
                ));
            }
            if value.scalar_type() != v.scalar_type {
                return Err(format!(
                    "{}.{name} is {}, the value {} ({}) is not",
                    c.name,
                    fmi_core::type_name(v.scalar_type),
                    value.to_text(),
                    fmi_core::type_name(value.scalar_type())
                ));
            }
        }
        for name in &c.observed {
            let v = variable(c, name)?;
            if v.causality != Causality::Output {
                return Err(format!(
                    "{}.{name} is observed but is not an output",
                    c.name
                ));
            }
        }
    }
    Ok(())
}

#[derive(Serialize)]
#[serde(rename = "ssd:SystemStructureDescription")]
struct Ssd {
    #[serde(rename = "@xmlns:ssc")]
    ssc: &'static str,
    #[serde(rename = "@xmlns:ssd")]
    ssd: &'static str,
    #[serde(rename = "@xmlns:ssv")]
    ssv: &'static str,
    #[serde(rename = "@xmlns:osp")]
    osp: &'static str,
    #[serde(rename = "@version")]
    version: &'static str,
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "ssd:System")]
    system: SystemElement,
    #[serde(rename = "ssd:DefaultExperiment")]
    default_experiment: DefaultExperiment,
}

#[derive(Serialize)]
struct SystemElement {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "ssd:Elements")]
    elements: Elements,
    #[serde(rename = "ssd:Connections")]
    connections: Connections,
}

#[derive(Serialize)]
struct Elements {
    #[serde(rename = "ssd:Component")]
    components: Vec<ComponentElement>,
}

#[derive(Serialize)]
struct ComponentElement {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@type")]
    kind: &'static str,
    #[serde(rename = "@source")]
    source: String,
    #[serde(rename = "ssd:Connectors")]
    connectors: Connectors,
    #[serde(
        rename = "ssd:ParameterBindings",
        skip_serializing_if = "Option::is_none"
    )]
    bindings: Option<ParameterBindings>,
}

#[derive(Serialize)]
struct Connectors {
    #[serde(rename = "ssd:Connector")]
    connectors: Vec<Connector>,
}

#[derive(Serialize)]
struct Connector {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@kind")]
    kind: &'static str,
    #[serde(rename = "$value")]
    kind_type: ConnectorType,
}

#[derive(Serialize)]
enum ConnectorType {
    #[serde(rename = "ssc:Real")]
    Real,
    #[serde(rename = "ssc:Integer")]
    Integer,
    #[serde(rename = "ssc:Boolean")]
    Boolean,
    #[serde(rename = "ssc:String")]
    String,
}

#[derive(Serialize)]
struct ParameterBindings {
    #[serde(rename = "ssd:ParameterBinding")]
    binding: ParameterBinding,
}

#[derive(Serialize)]
struct ParameterBinding {
    #[serde(rename = "ssd:ParameterValues")]
    values: ParameterValues,
}

#[derive(Serialize)]
struct ParameterValues {
    #[serde(rename = "ssv:ParameterSet")]
    set: ParameterSet,
}

#[derive(Serialize)]
struct ParameterSet {
    #[serde(rename = "@version")]
    version: &'static str,
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "ssv:Parameters")]
    parameters: Parameters,
}

#[derive(Serialize)]
struct Parameters {
    #[serde(rename = "ssv:Parameter")]
    parameters: Vec<Parameter>,
}

#[derive(Serialize)]
struct Parameter {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "$value")]
    value: ParameterValue,
}

#[derive(Serialize)]
enum ParameterValue {
    #[serde(rename = "ssv:Real")]
    Real {
        #[serde(rename = "@value")]
        value: f64,
    },
    #[serde(rename = "ssv:Integer")]
    Integer {
        #[serde(rename = "@value")]
        value: i32,
    },
    #[serde(rename = "ssv:Boolean")]
    Boolean {
        #[serde(rename = "@value")]
        value: bool,
    },
    #[serde(rename = "ssv:String")]
    String {
        #[serde(rename = "@value")]
        value: String,
    },
}

#[derive(Serialize)]
struct Connections {
    #[serde(rename = "ssd:Connection")]
    connections: Vec<ConnectionElement>,
}

#[derive(Serialize)]
struct ConnectionElement {
    #[serde(rename = "@startElement")]
    start_element: String,
    #[serde(rename = "@startConnector")]
    start_connector: String,
    #[serde(rename = "@endElement")]
    end_element: String,
    #[serde(rename = "@endConnector")]
    end_connector: String,
}

#[derive(Serialize)]
struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    start_time: f64,
    #[serde(rename = "@stopTime")]
    stop_time: f64,
    #[serde(rename = "ssd:Annotations")]
    annotations: Annotations,
}

#[derive(Serialize)]
struct Annotations {
    #[serde(rename = "ssc:Annotation")]
    annotation: Annotation,
}

#[derive(Serialize)]
struct Annotation {
    #[serde(rename = "@type")]
    kind: &'static str,
    #[serde(rename = "osp:Algorithm")]
    algorithm: Algorithm,
}

#[derive(Serialize)]
struct Algorithm {
    #[serde(rename = "osp:FixedStepAlgorithm")]
    fixed_step: FixedStep,
}

#[derive(Serialize)]
struct FixedStep {
    #[serde(rename = "@baseStepSize")]
    base_step_size: f64,
}

/// The SSP 1.0 connector type of an FMI 2.0 variable (the system connects
/// FMI 2.0 FMUs: a type FMI 2.0 does not have has none).
fn connector_type(t: ScalarType) -> Result<ConnectorType, String> {
    match t {
        ScalarType::Float64 => Ok(ConnectorType::Real),
        ScalarType::Int32 => Ok(ConnectorType::Integer),
        ScalarType::Boolean => Ok(ConnectorType::Boolean),
        ScalarType::String => Ok(ConnectorType::String),
        other => Err(format!(
            "a {} variable cannot be a connector of a system of FMI 2.0 FMUs",
            other.name()
        )),
    }
}

/// The FMU of a component inside the archive.
pub fn resource(info: &ModelInfo) -> String {
    format!("resources/{}.fmu", info.model_identifier)
}

/// The checked system description, as XML text.
pub fn system_description(system: &System) -> Result<String, String> {
    check(system)?;
    let components = system
        .components
        .iter()
        .map(|c| {
            // The connected variables (inputs and outputs) and the observed
            // outputs, in table order.
            let listed = |name: &str| {
                system
                    .connections
                    .iter()
                    .any(|k| k.from == (c.name, name) || k.to == (c.name, name))
                    || c.observed.contains(&name)
            };
            let connectors = c
                .info
                .variables
                .iter()
                .filter(|v| listed(&v.name))
                .map(|v| {
                    Ok(Connector {
                        name: v.name.clone(),
                        kind: if v.causality == Causality::Input {
                            "input"
                        } else {
                            "output"
                        },
                        kind_type: connector_type(v.scalar_type)
                            .map_err(|e| format!("{}.{}: {e}", c.name, v.name))?,
                    })
                })
                .collect::<Result<Vec<_>, String>>()?;
            let parameters = c
                .bindings
                .iter()
                .map(|(name, value)| {
                    Ok(Parameter {
                        name: (*name).to_owned(),
                        value: match value {
                            Value::Float64(value) => ParameterValue::Real { value: *value },
                            Value::Int32(value) => ParameterValue::Integer { value: *value },
                            Value::Boolean(value) => ParameterValue::Boolean { value: *value },
                            Value::String(value) => ParameterValue::String {
                                value: value.clone(),
                            },
                            other => {
                                return Err(format!(
                                "{}.{name}: a {} value cannot be bound in a system of FMI 2.0 FMUs",
                                c.name,
                                other.scalar_type().name()
                            ))
                            }
                        },
                    })
                })
                .collect::<Result<Vec<_>, String>>()?;
            Ok(ComponentElement {
                name: c.name.to_owned(),
                kind: "application/x-fmu-sharedlibrary",
                source: resource(c.info),
                connectors: Connectors { connectors },
                bindings: (!parameters.is_empty()).then(|| ParameterBindings {
                    binding: ParameterBinding {
                        values: ParameterValues {
                            set: ParameterSet {
                                version: "1.0",
                                name: PARAMETER_SET.to_owned(),
                                parameters: Parameters { parameters },
                            },
                        },
                    },
                }),
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    let connections = system
        .connections
        .iter()
        .map(|k| ConnectionElement {
            start_element: k.from.0.to_owned(),
            start_connector: k.from.1.to_owned(),
            end_element: k.to.0.to_owned(),
            end_connector: k.to.1.to_owned(),
        })
        .collect();
    let ssd = Ssd {
        ssc: "http://ssp-standard.org/SSP1/SystemStructureCommon",
        ssd: "http://ssp-standard.org/SSP1/SystemStructureDescription",
        ssv: "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
        osp: "http://opensimulationplatform.com/SSP/OSPAnnotations",
        version: "1.0",
        name: system.name.to_owned(),
        system: SystemElement {
            name: system.name.to_owned(),
            elements: Elements { components },
            connections: Connections { connections },
        },
        default_experiment: DefaultExperiment {
            start_time: system.start_time,
            stop_time: system.stop_time,
            annotations: Annotations {
                annotation: Annotation {
                    kind: "com.opensimulationplatform",
                    algorithm: Algorithm {
                        fixed_step: FixedStep {
                            base_step_size: system.step_size,
                        },
                    },
                },
            },
        },
    };
    let mut body = String::new();
    let mut ser = quick_xml::se::Serializer::new(&mut body);
    ser.indent(' ', 2);
    ssd.serialize(ser)
        .map_err(|e| format!("writing the SSD: {e}"))?;
    Ok(format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n"
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn beam() -> ModelInfo {
        flexible_beam::variables::build_info()
    }

    fn controller() -> ModelInfo {
        beam_controller::variables::build_info()
    }

    fn system<'a>(b: &'a ModelInfo, c: &'a ModelInfo, from: &'a str, to: &'a str) -> System<'a> {
        System {
            name: "S",
            components: vec![
                Component {
                    name: "beam",
                    info: b,
                    bindings: vec![],
                    observed: vec![],
                },
                Component {
                    name: "controller",
                    info: c,
                    bindings: vec![],
                    observed: vec![],
                },
            ],
            connections: vec![Connection {
                from: ("beam", from),
                to: ("controller", to),
            }],
            start_time: 0.0,
            stop_time: 1.0,
            step_size: 0.003,
        }
    }

    #[test]
    fn a_good_connection_passes() {
        let (b, c) = (beam(), controller());
        assert!(check(&system(&b, &c, "theta", "theta")).is_ok());
    }

    #[test]
    fn bad_connections_are_refused_with_what_is_wrong() {
        let (b, c) = (beam(), controller());
        for (from, to, why) in [
            ("thetta", "theta", "FlexibleBeam has no variable thetta"),
            (
                "theta",
                "no_such_input",
                "BeamController has no variable no_such_input",
            ),
            ("L", "theta", "beam.L is a Parameter, not an output"),
            ("theta", "tau", "controller.tau is a Output, not an input"),
        ] {
            let e = check(&system(&b, &c, from, to)).unwrap_err();
            assert!(e.contains(why), "{e}");
        }
        let mut s = system(&b, &c, "theta", "theta");
        s.components[1]
            .bindings
            .push(("n_modes", Value::Float64(2.0)));
        let e = check(&s).unwrap_err();
        assert!(e.contains("controller.n_modes is Integer"), "{e}");
        let mut s = system(&b, &c, "theta", "theta");
        s.components[0]
            .bindings
            .push(("tip_position", Value::Float64(2.0)));
        assert!(check(&s)
            .unwrap_err()
            .contains("only parameters and inputs"));
    }

    #[test]
    fn a_type_mismatch_is_refused() {
        // An Integer variable would be needed to see it: a toy table.
        let mut c = controller();
        let theta = c.variables.iter_mut().find(|v| v.name == "theta").unwrap();
        theta.scalar_type = ScalarType::Int32;
        let b = beam();
        let e = check(&system(&b, &c, "theta", "theta")).unwrap_err();
        assert!(
            e.contains("beam.theta is Real but controller.theta is Integer"),
            "{e}"
        );
    }
}
