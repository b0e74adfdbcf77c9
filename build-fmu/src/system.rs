//! Systems declared as data: `systems/NAME.toml` in the workspace names the
//! components (a model identifier each), the connections and the parameter
//! bindings, and build-fmu writes `NAME.ssp` from it and the FMUs of its
//! models, checked against their tables ([`crate::ssp`]).
//!
//! ```toml
//! name = "BeamSystem"
//! start_time = 0.0
//! stop_time = 25.0
//! step_size = "controller.sample_period"  # a number, or a start value
//!
//! [[components]]
//! name = "beam"
//! model = "FlexibleBeam"
//! defaults = ["L", "EI"]             # bound to the model's start values
//! observed = ["tip_position"]        # outputs listed though not connected
//! bindings = { hub_inertia = 0.5, control_enabled = false }
//!
//! [[connections]]
//! from = "beam.theta"
//! to = "controller.theta"
//! ```
//!
//! A binding's value takes the variable's type: a TOML float or integer for
//! a Float64, an integer (or an item's name) for an Int32 or Enumeration, a
//! Boolean, a string for a String.

use std::collections::BTreeMap;
use std::path::Path;

use fmi_core::{ModelInfo, ScalarType, Value};
use serde::Deserialize;

use crate::ssp::{Component, Connection, System};

/// A system file as written.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SystemFile {
    /// The system's name, and its archive's (`NAME.ssp`).
    pub name: String,
    /// The default experiment's start (s).
    #[serde(default)]
    pub start_time: f64,
    /// Its stop (s).
    pub stop_time: f64,
    /// The communication step (s): a number, or `"component.variable"`
    /// for that variable's start value.
    pub step_size: StepSize,
    /// The components.
    pub components: Vec<ComponentFile>,
    /// The connections.
    #[serde(default)]
    pub connections: Vec<ConnectionFile>,
}

/// A communication step: a number of seconds, or the start value of a variable.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum StepSize {
    /// Seconds.
    Seconds(f64),
    /// `"component.variable"`.
    StartOf(String),
}

/// A component as written.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComponentFile {
    /// Its name in the system.
    pub name: String,
    /// The model identifier of its FMU.
    pub model: String,
    /// Parameters bound to their start values (listed in the system so
    /// that they are seen and changed there).
    #[serde(default)]
    pub defaults: Vec<String>,
    /// Start values the system gives, by variable name.
    #[serde(default)]
    pub bindings: BTreeMap<String, toml::Value>,
    /// Outputs listed as connectors though not connected.
    #[serde(default)]
    pub observed: Vec<String>,
}

/// A connection as written: `"component.output"` to `"component.input"`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConnectionFile {
    /// The output.
    pub from: String,
    /// The input.
    pub to: String,
}

/// Reads every `*.toml` of `dir` (none when it does not exist), sorted by name.
pub fn read_all(dir: &Path) -> Result<Vec<SystemFile>, String> {
    let Ok(listing) = std::fs::read_dir(dir) else {
        return Ok(Vec::new());
    };
    let mut paths: Vec<_> = listing
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    paths
        .iter()
        .map(|p| {
            let text =
                std::fs::read_to_string(p).map_err(|e| format!("reading {}: {e}", p.display()))?;
            parse(&text).map_err(|e| format!("{}: {e}", p.display()))
        })
        .collect()
}

/// Parses a system file.
pub fn parse(text: &str) -> Result<SystemFile, String> {
    toml::from_str(text).map_err(|e| e.to_string())
}

fn split<'a>(what: &str, path: &'a str) -> Result<(&'a str, &'a str), String> {
    path.split_once('.')
        .ok_or_else(|| format!("{what} {path:?} is not \"component.variable\""))
}

/// The value `raw` for variable `name` of `info`, in its type.
fn typed(info: &ModelInfo, name: &str, raw: &toml::Value) -> Result<Value, String> {
    let v = info
        .variables
        .iter()
        .find(|v| v.name == name)
        .ok_or_else(|| format!("{} has no variable {name}", info.model_identifier))?;
    let wrong = || {
        format!(
            "{name} is {}, the value {raw} is not",
            fmi_core::type_name(v.scalar_type)
        )
    };
    Ok(match (v.scalar_type, raw) {
        (ScalarType::Float64, toml::Value::Float(x)) => Value::Float64(*x),
        (ScalarType::Float64, toml::Value::Integer(i)) => Value::Float64(*i as f64),
        (ScalarType::Int32, toml::Value::Integer(i)) => {
            Value::Int32(i32::try_from(*i).map_err(|_| wrong())?)
        }
        (ScalarType::Int32, toml::Value::String(item)) => match info.enumeration_of(v) {
            Some(e) => Value::Int32(
                e.items
                    .iter()
                    .find(|i| &i.name == item)
                    .map(|i| i.value)
                    .ok_or_else(|| {
                        format!("{item} is not an item of {}: {}", e.name, e.items_text())
                    })?,
            ),
            None => return Err(wrong()),
        },
        (ScalarType::Boolean, toml::Value::Boolean(b)) => Value::Boolean(*b),
        (ScalarType::String, toml::Value::String(s)) => Value::String(s.clone()),
        _ => return Err(wrong()),
    })
}

/// The system of `file` over the described models `infos` (by identifier).
pub fn resolve<'a>(file: &'a SystemFile, infos: &'a [&'a ModelInfo]) -> Result<System<'a>, String> {
    let info_of = |model: &str| {
        infos
            .iter()
            .copied()
            .find(|i| i.model_identifier == model)
            .ok_or_else(|| format!("no model {model} in the workspace"))
    };
    let mut components = Vec::new();
    for c in &file.components {
        let info = info_of(&c.model).map_err(|e| format!("component {}: {e}", c.name))?;
        let mut bindings = Vec::new();
        for name in &c.defaults {
            let start = info
                .variables
                .iter()
                .find(|v| &v.name == name)
                .and_then(|v| v.start.clone())
                .ok_or_else(|| {
                    format!(
                        "component {}: {} has no start value for {name}",
                        c.name, c.model
                    )
                })?;
            bindings.push((name.as_str(), start));
        }
        for (name, raw) in &c.bindings {
            let value = typed(info, name, raw).map_err(|e| format!("{}.{name}: {e}", c.name))?;
            if let Some(slot) = bindings.iter_mut().find(|(n, _)| n == name) {
                slot.1 = value;
            } else {
                bindings.push((name.as_str(), value));
            }
        }
        components.push(Component {
            name: &c.name,
            info,
            bindings,
            observed: c.observed.iter().map(String::as_str).collect(),
        });
    }
    let connections = file
        .connections
        .iter()
        .map(|k| {
            Ok(Connection {
                from: split("from", &k.from)?,
                to: split("to", &k.to)?,
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    let step_size = match &file.step_size {
        StepSize::Seconds(h) => *h,
        StepSize::StartOf(path) => {
            let (component, variable) = split("step_size", path)?;
            let c = components
                .iter()
                .find(|c| c.name == component)
                .ok_or_else(|| format!("step_size {path}: no component {component}"))?;
            match c
                .info
                .variables
                .iter()
                .find(|v| v.name == variable)
                .and_then(|v| v.start.as_ref())
            {
                Some(Value::Float64(h)) => *h,
                _ => {
                    return Err(format!(
                        "step_size {path}: not a Float64 with a start value"
                    ))
                }
            }
        }
    };
    if !(step_size.is_finite() && step_size > 0.0 && file.stop_time > file.start_time) {
        return Err(format!(
            "the experiment (start {}, stop {}, step {step_size}) is not a positive step over a positive interval",
            file.start_time, file.stop_time
        ));
    }
    Ok(System {
        name: &file.name,
        components,
        connections,
        start_time: file.start_time,
        stop_time: file.stop_time,
        step_size,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The workspace's own system file.
    fn beam_system() -> SystemFile {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../systems/BeamSystem.toml");
        parse(&std::fs::read_to_string(path).unwrap()).unwrap()
    }

    #[test]
    fn the_beam_system_binds_a_hub_and_the_limit_and_connects_the_sensors() {
        let (b, c) = (
            flexible_beam::variables::build_info(),
            beam_controller::variables::build_info(),
        );
        let file = beam_system();
        let infos = [&b, &c];
        let system = resolve(&file, &infos).unwrap();
        crate::ssp::check(&system).unwrap();
        let binding = |component: usize, name: &str| {
            system.components[component]
                .bindings
                .iter()
                .find(|(n, _)| *n == name)
                .map(|(_, v)| v.clone())
        };
        for component in [0, 1] {
            assert_eq!(binding(component, "hub_inertia"), Some(Value::Float64(0.5)));
            assert_eq!(
                binding(component, "gauge_position"),
                Some(Value::Float64(0.5))
            );
        }
        assert_eq!(binding(1, "torque_limit"), Some(Value::Float64(1.0)));
        assert_eq!(binding(1, "theta_ref"), Some(Value::Float64(0.5)));
        assert_eq!(binding(0, "control_enabled"), Some(Value::Boolean(false)));
        let inputs: Vec<&str> = system
            .connections
            .iter()
            .filter(|c| c.to.0 == "controller")
            .map(|c| c.to.1)
            .collect();
        assert_eq!(inputs, ["theta", "theta_dot", "gauge_moment"]);
        // The step is the controller's sample period.
        let t = c
            .variables
            .iter()
            .find(|v| v.name == "sample_period")
            .unwrap();
        assert_eq!(Some(Value::Float64(system.step_size)), t.start);
    }

    #[test]
    fn bad_files_are_refused_naming_what_is_wrong() {
        let (b, c) = (
            flexible_beam::variables::build_info(),
            beam_controller::variables::build_info(),
        );
        let infos = [&b, &c];
        let base = std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../systems/BeamSystem.toml"),
        )
        .unwrap();
        for (from, to, why) in [
            (
                "model = \"BeamController\"",
                "model = \"Controller\"",
                "no model Controller",
            ),
            (
                "hub_inertia = 0.5",
                "hub_inertia = true",
                "hub_inertia is Real, the value true is not",
            ),
            (
                "torque_limit = 1.0",
                "torque_limt = 1.0",
                "has no variable torque_limt",
            ),
            (
                "step_size = \"controller.sample_period\"",
                "step_size = \"controller\"",
                "not \"component.variable\"",
            ),
            (
                "step_size = \"controller.sample_period\"",
                "step_size = -1.0",
                "not a positive step",
            ),
        ] {
            assert!(base.contains(from), "{from}");
            let file = parse(&base.replacen(from, to, 1)).unwrap();
            let e = resolve(&file, &infos).map(|_| ()).unwrap_err();
            assert!(e.contains(why), "{e} should say {why}");
        }
        let e = parse(&base.replacen("stop_time", "stop_tim", 1)).unwrap_err();
        assert!(e.contains("stop_tim"), "{e}");
    }

    #[test]
    fn an_enumeration_is_bound_by_its_value_or_item_name() {
        let c = beam_controller::variables::build_info();
        let by_name = typed(&c, "shaper", &toml::Value::String("zvd".into())).unwrap();
        let e = c.enumerations.iter().find(|e| e.name == "Shaper").unwrap();
        assert_eq!(
            by_name,
            Value::Int32(e.items.iter().find(|i| i.name == "zvd").unwrap().value)
        );
        let bad = typed(&c, "shaper", &toml::Value::String("zzz".into())).unwrap_err();
        assert!(bad.contains("zzz is not an item of Shaper"), "{bad}");
    }
}
