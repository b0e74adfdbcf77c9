//! The FlexibleBeam variable table (`shared/spec/fmu-interface.md`): the one
//! source of truth for `modelDescription.xml` and for get/set at run time.

use beam::{BeamSystem, Parameters};
use std::sync::Arc;

use fmi2::{
    Capabilities, Causality, DefaultExperiment, Initial, ModelInfo, ModelTable, ScalarType,
    TableCell, Unit, Value, ValueReference, Variability, Variable,
};

/// `L` (m).
pub const L: ValueReference = 0;
/// `EI` (N.m2).
pub const EI: ValueReference = 1;
/// `rho` (kg/m).
pub const RHO: ValueReference = 2;
/// `tip_mass` (kg).
pub const TIP_MASS: ValueReference = 3;
/// `hub_inertia` (kg.m2).
pub const HUB_INERTIA: ValueReference = 4;
/// `n_modes` (Integer).
pub const N_MODES: ValueReference = 5;
/// `zeta` (1).
pub const ZETA: ValueReference = 6;
/// `control_enabled` (Boolean).
pub const CONTROL_ENABLED: ValueReference = 7;
/// `zeta_c` (1).
pub const ZETA_C: ValueReference = 8;
/// `omega_r` (rad/s).
pub const OMEGA_R: ValueReference = 9;
/// `tau_in` (N.m), the only input.
pub const TAU_IN: ValueReference = 10;
/// First output, `tip_position`; the six outputs follow in [`beam::Output::ALL`] order.
pub const FIRST_OUTPUT: ValueReference = 11;
/// `omega[1]`, then `omega[2]` (rad/s): calculated parameters.
pub const FIRST_OMEGA: ValueReference = 17;
/// Number of `omega[k]` calculated parameters.
pub const OMEGA_COUNT: usize = 2;

/// Model identifier and name.
pub const MODEL_IDENTIFIER: &str = "FlexibleBeam";

/// Parameters that the natural frequencies depend on.
const STRUCTURAL: [ValueReference; 6] = [L, EI, RHO, TIP_MASS, HUB_INERTIA, N_MODES];

fn real_parameter(
    vr: ValueReference,
    name: &str,
    unit: &str,
    start: f64,
    min: Option<f64>,
    description: &str,
) -> Variable {
    Variable {
        name: name.into(),
        value_reference: vr,
        description: description.into(),
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        scalar_type: ScalarType::Real,
        start: Some(Value::Real(start)),
        unit: Some(unit.into()),
        min,
        max: None,
        output_dependencies: vec![],
        initial_dependencies: vec![],
    }
}

fn output(
    vr: ValueReference,
    name: &str,
    unit: &str,
    description: &str,
    direct: Vec<ValueReference>,
) -> Variable {
    Variable {
        name: name.into(),
        value_reference: vr,
        description: description.into(),
        causality: Causality::Output,
        variability: Variability::Continuous,
        initial: Some(Initial::Calculated),
        scalar_type: ScalarType::Real,
        start: None,
        unit: Some(unit.into()),
        min: None,
        max: None,
        // At a communication point only the torque sees the input directly (τ = u − K x).
        output_dependencies: direct.clone(),
        // The FMU starts at rest (x = 0), so initially the outputs are 0, and τ = tau_in.
        initial_dependencies: direct,
    }
}

fn unit(name: &str, exponents: [i32; 8]) -> Unit {
    Unit {
        name: name.into(),
        exponents,
        factor: 1.0,
    }
}

/// Builds the FlexibleBeam model description (see [`table`]).
pub fn build_info() -> ModelInfo {
    let d = Parameters::default();
    let w1 = BeamSystem::new(&d)
        .expect("the default parameters are valid")
        .model()
        .frequencies()[0];
    let mut variables = vec![
        real_parameter(L, "L", "m", d.length, None, "Beam length (> 0)"),
        real_parameter(EI, "EI", "N.m2", d.ei, None, "Bending stiffness (> 0)"),
        real_parameter(
            RHO,
            "rho",
            "kg/m",
            d.rho,
            None,
            "Mass per unit length (> 0)",
        ),
        real_parameter(
            TIP_MASS,
            "tip_mass",
            "kg",
            d.tip_mass,
            Some(0.0),
            "Point mass at the free end (>= 0)",
        ),
        real_parameter(
            HUB_INERTIA,
            "hub_inertia",
            "kg.m2",
            d.hub_inertia,
            Some(0.0),
            "Hub and rotor inertia about the axis (>= 0)",
        ),
        Variable {
            name: "n_modes".into(),
            value_reference: N_MODES,
            description: "Number of assumed clamped-free modes (1 to 20)".into(),
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Exact),
            scalar_type: ScalarType::Integer,
            start: Some(Value::Integer(d.n_modes as i32)),
            unit: None,
            min: Some(1.0),
            max: Some(beam::MAX_MODES as f64),
            output_dependencies: vec![],
            initial_dependencies: vec![],
        },
        real_parameter(
            ZETA,
            "zeta",
            "1",
            d.zeta,
            Some(0.0),
            "Structural damping ratio of every flexible mode (0 <= zeta < 1)",
        ),
        Variable {
            name: "control_enabled".into(),
            value_reference: CONTROL_ENABLED,
            description: "Pole-placement state feedback on (true) or off".into(),
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Exact),
            scalar_type: ScalarType::Boolean,
            start: Some(Value::Boolean(d.control_enabled)),
            unit: None,
            min: None,
            max: None,
            output_dependencies: vec![],
            initial_dependencies: vec![],
        },
        real_parameter(
            ZETA_C,
            "zeta_c",
            "1",
            d.zeta_c,
            None,
            "Closed-loop damping ratio of every pole pair (0 < zeta_c < 1)",
        ),
        real_parameter(
            OMEGA_R,
            "omega_r",
            "rad/s",
            d.omega_r,
            None,
            "Closed-loop natural frequency of the rigid-body pair (> 0)",
        ),
        Variable {
            name: "tau_in".into(),
            value_reference: TAU_IN,
            description:
                "Open loop: the joint torque. Closed loop: the reference input r, tau = r - K x"
                    .into(),
            causality: Causality::Input,
            variability: Variability::Continuous,
            initial: None,
            scalar_type: ScalarType::Real,
            start: Some(Value::Real(0.0)),
            unit: Some("N.m".into()),
            min: None,
            max: None,
            output_dependencies: vec![],
            initial_dependencies: vec![],
        },
    ];
    let outputs = [
        (
            "tip_position",
            "m",
            "Tip position along the arc, L theta + u(L, t)",
        ),
        ("tip_deflection", "m", "Elastic tip deflection u(L, t)"),
        ("theta", "rad", "Hub angle"),
        ("theta_dot", "rad/s", "Hub angular rate"),
        ("tau", "N.m", "Applied joint torque"),
        (
            "rigid_tip_position",
            "m",
            "Tip position L theta_r of the equivalent rigid link under the same torque",
        ),
    ];
    for (i, (name, unit_name, description)) in outputs.into_iter().enumerate() {
        let vr = FIRST_OUTPUT + i as ValueReference;
        let direct = if name == "tau" { vec![TAU_IN] } else { vec![] };
        variables.push(output(vr, name, unit_name, description, direct));
    }
    for k in 0..OMEGA_COUNT {
        variables.push(Variable {
            name: format!("omega[{}]", k + 1),
            value_reference: FIRST_OMEGA + k as ValueReference,
            description: format!(
                "Natural frequency of flexible mode {} of the configured assumed-modes model (0 when n_modes < {})",
                k + 1,
                k + 1
            ),
            causality: Causality::CalculatedParameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Calculated),
            scalar_type: ScalarType::Real,
            start: None,
            unit: Some("rad/s".into()),
            min: None,
            max: None,
            output_dependencies: vec![],
            initial_dependencies: STRUCTURAL.to_vec(),
        });
    }
    ModelInfo {
        model_name: MODEL_IDENTIFIER.into(),
        model_identifier: MODEL_IDENTIFIER.into(),
        description: "Flexible slewing beam with tip mass on a rotating hub: assumed modes, Lagrange's equations, pole-placement state feedback".into(),
        version: env!("CARGO_PKG_VERSION").into(),
        generation_tool: format!("FlexibleBeam-FMU build-fmu {}", env!("CARGO_PKG_VERSION")),
        units: vec![
            // Exponents of kg, m, s, A, K, mol, cd, rad.
            unit("m", [0, 1, 0, 0, 0, 0, 0, 0]),
            unit("kg", [1, 0, 0, 0, 0, 0, 0, 0]),
            unit("kg/m", [1, -1, 0, 0, 0, 0, 0, 0]),
            unit("kg.m2", [1, 2, 0, 0, 0, 0, 0, 0]),
            unit("N.m", [1, 2, -2, 0, 0, 0, 0, 0]),
            unit("N.m2", [1, 3, -2, 0, 0, 0, 0, 0]),
            unit("rad", [0, 0, 0, 0, 0, 0, 0, 1]),
            unit("rad/s", [0, 0, -1, 0, 0, 0, 0, 1]),
            unit("1", [0, 0, 0, 0, 0, 0, 0, 0]),
        ],
        default_experiment: Some(DefaultExperiment {
            start_time: 0.0,
            // The thesis run: two periods of the first flexible mode.
            stop_time: 2.0 * 2.0 * std::f64::consts::PI / w1,
            step_size: 0.003,
        }),
        capabilities: Capabilities {
            variable_step_size: true,
            fmu_state: true,
            serialize_fmu_state: true,
            directional_derivative: true,
        },
        variables,
    }
}

/// Where the model's table is kept while instances (or callers of [`table`]) hold it.
pub static TABLE: TableCell = TableCell::new();

/// The FlexibleBeam table: model description, GUID and index.
pub fn table() -> Arc<ModelTable> {
    TABLE.acquire(build_info)
}
