//! The FlexibleBeam variable table (`shared/spec/fmu-interface.md`,
//! `shared/spec/system.md`): the one source of truth for
//! `modelDescription.xml` and for get/set at run time. A variable's value
//! reference is its position in [`Var`].

use std::sync::Arc;

use beam::{BeamSystem, Output, Parameters};
use fmi2::{
    Capabilities, DefaultExperiment, ModelInfo, ModelTable, TableCell, Unit, ValueReference,
    Variable,
};

/// Model identifier and name.
pub const MODEL_IDENTIFIER: &str = "FlexibleBeam";

/// The parameters the natural frequencies depend on.
const STRUCTURAL: [ValueReference; 6] = [
    Var::L.vr(),
    Var::Ei.vr(),
    Var::Rho.vr(),
    Var::TipMass.vr(),
    Var::HubInertia.vr(),
    Var::NModes.vr(),
];

/// τ = tau_in − K x: the outputs that see the input at a communication
/// point (τ itself and the tip acceleration); the FMU starts at rest, so
/// these are also their only initial dependencies.
const DIRECT: [ValueReference; 1] = [Var::TauIn.vr()];

fmi2::variables! {
    /// The FlexibleBeam variables, in `ModelVariables` order.
    pub enum Var {
        L => Variable::parameter("L", Parameters::DEFAULT.length, "Beam length (> 0)").unit("m"),
        Ei => Variable::parameter("EI", Parameters::DEFAULT.ei, "Bending stiffness (> 0)").unit("N.m2"),
        Rho => Variable::parameter("rho", Parameters::DEFAULT.rho, "Mass per unit length (> 0)").unit("kg/m"),
        TipMass => Variable::parameter("tip_mass", Parameters::DEFAULT.tip_mass, "Point mass at the free end (>= 0)").unit("kg").min(0.0),
        HubInertia => Variable::parameter("hub_inertia", Parameters::DEFAULT.hub_inertia, "Hub and rotor inertia about the axis (>= 0)").unit("kg.m2").min(0.0),
        NModes => Variable::parameter("n_modes", Parameters::DEFAULT.n_modes as i32, "Number of assumed clamped-free modes (1 to 20)").min(1.0).max(beam::MAX_MODES as f64),
        Zeta => Variable::parameter("zeta", Parameters::DEFAULT.zeta, "Structural damping ratio of every flexible mode (0 <= zeta < 1)").unit("1").min(0.0),
        ControlEnabled => Variable::parameter("control_enabled", Parameters::DEFAULT.control_enabled, "Pole-placement state feedback on (true) or off"),
        ZetaC => Variable::parameter("zeta_c", Parameters::DEFAULT.zeta_c, "Closed-loop damping ratio of every pole pair (0 < zeta_c < 1)").unit("1"),
        OmegaR => Variable::parameter("omega_r", Parameters::DEFAULT.omega_r, "Closed-loop natural frequency of the rigid-body pair (> 0)").unit("rad/s"),
        TauIn => Variable::input("tau_in", 0.0, "Open loop: the joint torque. Closed loop: the reference input r, tau = r - K x").unit("N.m"),
        TipPosition => Variable::output("tip_position", "Tip position along the arc, L theta + u(L, t)").unit("m"),
        TipDeflection => Variable::output("tip_deflection", "Elastic tip deflection u(L, t)").unit("m"),
        Theta => Variable::output("theta", "Hub angle").unit("rad"),
        ThetaDot => Variable::output("theta_dot", "Hub angular rate").unit("rad/s"),
        Tau => Variable::output("tau", "Applied joint torque").unit("N.m").direct(&DIRECT),
        RigidTipPosition => Variable::output("rigid_tip_position", "Tip position L theta_r of the equivalent rigid link under the same torque").unit("m"),
        RootMoment => Variable::output("root_moment", "Bending moment at the clamped root, EI d2u/deta2(0, t): what a strain gauge at the hub reads").unit("N.m"),
        TipAcceleration => Variable::output("tip_acceleration", "Absolute tangential acceleration of the tip, d2/dt2 (L theta + u(L, t)): what a tip accelerometer reads").unit("m/s2").direct(&DIRECT),
        Omega1 => Variable::calculated_parameter("omega[1]", "Natural frequency of flexible mode 1 of the configured assumed-modes model").unit("rad/s").initially(&STRUCTURAL),
        Omega2 => Variable::calculated_parameter("omega[2]", "Natural frequency of flexible mode 2 of the configured assumed-modes model (0 when n_modes < 2)").unit("rad/s").initially(&STRUCTURAL),
    }
}

/// The variable of each model output (exhaustive: a new `beam::Output`
/// needs its variable here).
pub const fn output_variable(o: Output) -> Var {
    match o {
        Output::TipPosition => Var::TipPosition,
        Output::TipDeflection => Var::TipDeflection,
        Output::Theta => Var::Theta,
        Output::ThetaDot => Var::ThetaDot,
        Output::Tau => Var::Tau,
        Output::RigidTipPosition => Var::RigidTipPosition,
        Output::RootMoment => Var::RootMoment,
        Output::TipAcceleration => Var::TipAcceleration,
    }
}

/// Per value reference, the model output it is (its row in `beam`'s output
/// matrices), derived from [`output_variable`].
pub const OUTPUT_ROW: [Option<usize>; Var::ALL.len()] = {
    let mut rows = [None; Var::ALL.len()];
    let mut i = 0;
    while i < Output::ALL.len() {
        let o = Output::ALL[i];
        rows[output_variable(o) as usize] = Some(o.index());
        i += 1;
    }
    rows
};

/// The value reference of every model output, in `beam::Output::ALL` order.
pub const fn outputs() -> [ValueReference; Output::ALL.len()] {
    let mut vrs = [0; Output::ALL.len()];
    let mut i = 0;
    while i < Output::ALL.len() {
        vrs[i] = output_variable(Output::ALL[i]).vr();
        i += 1;
    }
    vrs
}

/// The `omega[k]` calculated parameters, k = 1, 2 in order.
pub const OMEGAS: [Var; 2] = [Var::Omega1, Var::Omega2];

/// Builds the FlexibleBeam model description (see [`table`]).
pub fn build_info() -> ModelInfo {
    let w1 = BeamSystem::new(&Parameters::DEFAULT)
        .expect("the default parameters are valid")
        .model()
        .frequencies()[0];
    ModelInfo {
        model_name: MODEL_IDENTIFIER.into(),
        model_identifier: MODEL_IDENTIFIER.into(),
        description: "Flexible slewing beam with tip mass on a rotating hub: assumed modes, Lagrange's equations, pole-placement state feedback".into(),
        version: env!("CARGO_PKG_VERSION").into(),
        generation_tool: format!("FlexibleBeam-FMU build-fmu {}", env!("CARGO_PKG_VERSION")),
        units: vec![
            // Exponents of kg, m, s, A, K, mol, cd, rad.
            Unit::si("m", [0, 1, 0, 0, 0, 0, 0, 0]),
            Unit::si("kg", [1, 0, 0, 0, 0, 0, 0, 0]),
            Unit::si("kg/m", [1, -1, 0, 0, 0, 0, 0, 0]),
            Unit::si("kg.m2", [1, 2, 0, 0, 0, 0, 0, 0]),
            Unit::si("N.m", [1, 2, -2, 0, 0, 0, 0, 0]),
            Unit::si("N.m2", [1, 3, -2, 0, 0, 0, 0, 0]),
            Unit::si("m/s2", [0, 1, -2, 0, 0, 0, 0, 0]),
            Unit::si("rad", [0, 0, 0, 0, 0, 0, 0, 1]),
            Unit::si("rad/s", [0, 0, -1, 0, 0, 0, 0, 1]),
            Unit::si("1", [0, 0, 0, 0, 0, 0, 0, 0]),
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
        variables: Var::rows(),
    }
}

/// Where the model's table is kept while instances (or callers of [`table`]) hold it.
pub static TABLE: TableCell = TableCell::new();

/// The FlexibleBeam table: model description, GUID and index.
pub fn table() -> Arc<ModelTable> {
    TABLE.acquire(build_info)
}
