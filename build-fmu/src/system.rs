//! BeamSystem: FlexibleBeam as the plant, BeamController as its digital
//! controller (`shared/spec/system.md`).

use fmi2::{ModelInfo, Value};

use crate::ssp::{Component, Connection, System};

/// The name of the system and of its archive.
pub const NAME: &str = "BeamSystem";

/// The parameters the plant and the design model share; the system gives
/// both the plant's values (equal by default).
const SHARED: [&str; 7] = [
    "L",
    "EI",
    "rho",
    "tip_mass",
    "hub_inertia",
    "n_modes",
    "zeta",
];

fn start(info: &ModelInfo, name: &str) -> Result<Value, String> {
    info.variables
        .iter()
        .find(|v| v.name == name)
        .and_then(|v| v.start)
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
        plant.push((name, v));
        design.push((name, v));
    }
    // The plant runs open loop: the controller closes the loop.
    plant.push(("control_enabled", Value::Boolean(false)));
    for name in [
        "zeta_c",
        "omega_r",
        "sample_period",
        "observer_factor",
        "torque_limit",
        "zeta_flex",
        "use_root_moment",
    ] {
        design.push((name, start(controller, name)?));
    }
    // Opening the system in any master shows a slew of 0.5 rad.
    design.push(("r", Value::Real(0.0)));
    design.push(("theta_ref", Value::Real(0.5)));
    let step_size = match start(controller, "sample_period")? {
        Value::Real(t) => t,
        other => return Err(format!("sample_period is {other:?}")),
    };
    let sensors = ["theta", "theta_dot", "root_moment"];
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
                observed: vec!["tip_position", "tip_deflection"],
            },
            Component {
                name: "controller",
                info: controller,
                bindings: design,
                observed: vec!["tip_deflection_est"],
            },
        ],
        connections,
        start_time: 0.0,
        // A 0.5 rad slew settles in about 4 / (zeta_c omega_r) = 4 s.
        stop_time: 6.0,
        step_size,
    })
}
