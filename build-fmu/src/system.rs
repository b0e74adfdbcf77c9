//! BeamSystem: FlexibleBeam as the plant, BeamController as its digital
//! controller (`shared/spec/system.md`).

use fmi2::{ModelInfo, Value};

use crate::ssp::{Component, Connection, System};

/// The name of the system and of its archive.
pub const NAME: &str = "BeamSystem";

/// The parameters the plant and the design model share; the system gives
/// both the plant's values (equal by default), but for the hub inertia.
const SHARED: [&str; 7] = [
    "L",
    "EI",
    "rho",
    "tip_mass",
    "n_modes",
    "zeta",
    "gauge_position",
];

/// The motor and hub of the system, on plant and design model (kg·m²): the
/// thesis's direct drive (0) leaves the collocated feedback little to damp
/// with (`shared/spec/system.md`).
const HUB_INERTIA: f64 = 0.5;

/// The torque limit of the system's controller (N·m): the default slew
/// needs 0.37.
const TORQUE_LIMIT: f64 = 1.0;

/// The set-point of the default slew (rad).
const THETA_REF: f64 = 0.5;

fn start(info: &ModelInfo, name: &str) -> Result<Value, String> {
    info.variables
        .iter()
        .find(|v| v.name == name)
        .and_then(|v| v.start.clone())
        .ok_or_else(|| format!("{} has no start value for {name}", info.model_identifier))
}

/// The system, from the two models' tables.
pub fn beam_system<'a>(
    beam: &'a ModelInfo,
    controller: &'a ModelInfo,
) -> Result<System<'a>, String> {
    let mut plant = Vec::new();
    let mut design = Vec::new();
    for name in SHARED {
        let v = start(beam, name)?;
        plant.push((name, v.clone()));
        design.push((name, v));
    }
    plant.push(("hub_inertia", Value::Float64(HUB_INERTIA)));
    design.push(("hub_inertia", Value::Float64(HUB_INERTIA)));
    // The plant runs open loop: the controller closes the loop.
    plant.push(("control_enabled", Value::Boolean(false)));
    for name in [
        "zeta_c",
        "omega_r",
        "zeta_flex",
        "observer_factor",
        "sample_period",
        "slew_time",
    ] {
        design.push((name, start(controller, name)?));
    }
    design.push(("torque_limit", Value::Float64(TORQUE_LIMIT)));
    // Opening the system in any master shows the default slew.
    design.push(("r", Value::Float64(0.0)));
    design.push(("theta_ref", Value::Float64(THETA_REF)));
    let step_size = match start(controller, "sample_period")? {
        Value::Float64(t) => t,
        other => return Err(format!("sample_period is {other:?}")),
    };
    let sensors = ["theta", "theta_dot", "gauge_moment"];
    let mut connections: Vec<Connection> = sensors
        .iter()
        .map(|s| Connection {
            from: ("beam", s),
            to: ("controller", s),
        })
        .collect();
    connections.push(Connection {
        from: ("controller", "tau"),
        to: ("beam", "tau_in"),
    });
    Ok(System {
        name: NAME,
        components: vec![
            Component {
                name: "beam",
                info: beam,
                bindings: plant,
                observed: vec!["tip_position", "tip_deflection", "beam_rate"],
            },
            Component {
                name: "controller",
                info: controller,
                bindings: design,
                observed: vec!["tip_deflection_est", "theta_set"],
            },
        ],
        connections,
        start_time: 0.0,
        // The default slew (10 s) and its settling.
        stop_time: 25.0,
        step_size,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_system_binds_a_hub_and_the_limit_and_connects_the_sensors() {
        let (b, c) = (
            flexible_beam::variables::build_info(),
            beam_controller::variables::build_info(),
        );
        let system = beam_system(&b, &c).unwrap();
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
    }
}
