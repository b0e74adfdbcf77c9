//! The BeamController variable table (`shared/spec/system.md`): the one
//! source of truth for `modelDescription.xml` and for get/set at run time.
//! A variable's value reference is its position in [`Var`].

use std::sync::Arc;

use beam::{ControllerParameters, Parameters};
use fmi_core::{
    on, Capabilities, DefaultExperiment, EnumerationType, ModelInfo, ModelTable, TableCell, Unit,
    ValueReference, Variable,
};

/// Model identifier and name.
pub const MODEL_IDENTIFIER: &str = "BeamController";

/// The name of the enumeration type of `basis`.
pub const BASIS_TYPE: &str = "Basis";

/// The enumeration type of `basis`: its items are [`beam::Basis::ALL`].
pub fn basis_type() -> EnumerationType {
    EnumerationType::new(BASIS_TYPE, beam::Basis::DESCRIPTION, &beam::Basis::items())
}

const D: Parameters = ControllerParameters::DEFAULT.design;
const C: ControllerParameters = ControllerParameters::DEFAULT;

/// Every parameter: the set-point gain is computed from all of them.
const PARAMETERS: [ValueReference; 15] = [
    Var::L.vr(),
    Var::Ei.vr(),
    Var::Rho.vr(),
    Var::TipMass.vr(),
    Var::HubInertia.vr(),
    Var::NModes.vr(),
    Var::Basis.vr(),
    Var::Zeta.vr(),
    Var::ZetaC.vr(),
    Var::OmegaR.vr(),
    Var::SamplePeriod.vr(),
    Var::ObserverFactor.vr(),
    Var::TorqueLimit.vr(),
    Var::ZetaFlex.vr(),
    Var::UseRootMoment.vr(),
];

fmi_core::variables! {
    /// The BeamController variables, in `ModelVariables` order.
    pub enum Var {
        L => Variable::parameter("L", D.length, "Design model: beam length (> 0)").unit("m"),
        Ei => Variable::parameter("EI", D.ei, "Design model: bending stiffness (> 0)").unit("N.m2"),
        Rho => Variable::parameter("rho", D.rho, "Design model: mass per unit length (> 0)").unit("kg/m"),
        TipMass => Variable::parameter("tip_mass", D.tip_mass, "Design model: point mass at the free end (>= 0)").unit("kg").min(0.0),
        HubInertia => Variable::parameter("hub_inertia", D.hub_inertia, "Design model: hub and rotor inertia (>= 0)").unit("kg.m2").min(0.0),
        NModes => Variable::parameter("n_modes", D.n_modes as i32, "Design model: number of assumed modes (1 to 20)").min(1.0).max(beam::MAX_MODES as f64),
        Basis => Variable::enumeration("basis", BASIS_TYPE, D.basis.value(), "Design model: the assumed shapes, clamped_free or clamped_payload (the clamped beam's modes with the tip mass)"),
        Zeta => Variable::parameter("zeta", D.zeta, "Design model: structural damping ratio of every flexible mode (0 <= zeta < 1)").unit("1").min(0.0),
        ZetaC => Variable::parameter("zeta_c", D.zeta_c, "Closed-loop damping of the rigid-body pair (0 < zeta_c < 1)").unit("1"),
        OmegaR => Variable::parameter("omega_r", D.omega_r, "Closed-loop natural frequency of the rigid-body pair (> 0)").unit("rad/s"),
        SamplePeriod => Variable::parameter("sample_period", C.sample_period, "T: the controller samples its inputs every T and puts out the command one sample later (> 0)").unit("s"),
        ObserverFactor => Variable::parameter("observer_factor", C.observer_factor, "Observer poles: the design poles' s-plane values times this factor, mapped to z = exp(s T) (> 0)").unit("1"),
        TorqueLimit => Variable::parameter("torque_limit", C.torque_limit, "The command is clipped to +-torque_limit (> 0)").unit("N.m"),
        ZetaFlex => Variable::parameter("zeta_flex", C.flexible_damping, "Closed-loop damping of every flexible mode (0 < zeta_flex < 1; the thesis's choice: zeta_c)").unit("1"),
        UseRootMoment => Variable::parameter("use_root_moment", true, "The observer reads root_moment besides theta and theta_dot (false: the collocated sensors only)"),
        Theta => Variable::input("theta", 0.0, "Hub angle measured on the plant").unit("rad"),
        ThetaDot => Variable::input("theta_dot", 0.0, "Hub rate measured on the plant").unit("rad/s"),
        RootMoment => Variable::input("root_moment", 0.0, "Root bending moment measured on the plant (strain gauge)").unit("N.m"),
        R => Variable::input("r", 0.0, "Reference input of the thesis: tau = r + N theta_ref - K x_est").unit("N.m"),
        ThetaRef => Variable::input("theta_ref", 0.0, "Hub-angle set-point: theta settles there when the design model matches the plant").unit("rad"),
        Tau => Variable::output("tau", "Torque command, computed from the samples one period before, clipped to +-torque_limit").unit("N.m").discrete(),
        TipDeflectionEst => Variable::output("tip_deflection_est", "The observer's estimate of the tip deflection u(L, t)").unit("m").discrete(),
        SetPointGain => Variable::calculated_parameter("set_point_gain", "N: the static gain of theta_ref in the command").unit("N.m/rad").initially(on(&PARAMETERS)),
    }
}

/// Builds the BeamController model description (see [`table`]).
pub fn build_info() -> ModelInfo {
    ModelInfo {
        model_name: MODEL_IDENTIFIER.into(),
        model_identifier: MODEL_IDENTIFIER.into(),
        description: "Digital controller of the flexible slewing beam: sampled delay-aware pole placement with a full-order observer on the hub angle, hub rate and root bending moment".into(),
        version: env!("CARGO_PKG_VERSION").into(),
        generation_tool: format!("FlexibleBeam-FMU build-fmu {}", env!("CARGO_PKG_VERSION")),
        units: vec![
            // Exponents of kg, m, s, A, K, mol, cd, rad.
            Unit::si("m", [0, 1, 0, 0, 0, 0, 0, 0]),
            Unit::si("s", [0, 0, 1, 0, 0, 0, 0, 0]),
            Unit::si("kg", [1, 0, 0, 0, 0, 0, 0, 0]),
            Unit::si("kg/m", [1, -1, 0, 0, 0, 0, 0, 0]),
            Unit::si("kg.m2", [1, 2, 0, 0, 0, 0, 0, 0]),
            Unit::si("N.m", [1, 2, -2, 0, 0, 0, 0, 0]),
            Unit::si("N.m2", [1, 3, -2, 0, 0, 0, 0, 0]),
            Unit::si("N.m/rad", [1, 2, -2, 0, 0, 0, 0, -1]),
            Unit::si("rad", [0, 0, 0, 0, 0, 0, 0, 1]),
            Unit::si("rad/s", [0, 0, -1, 0, 0, 0, 0, 1]),
            Unit::si("1", [0, 0, 0, 0, 0, 0, 0, 0]),
        ],
        default_experiment: Some(DefaultExperiment {
            start_time: 0.0,
            // A slew settles in about 4 / (zeta_c omega_r) = 4 s.
            stop_time: 6.0,
            step_size: C.sample_period,
        }),
        capabilities: Capabilities {
            variable_step_size: true,
            fmu_state: true,
            serialize_fmu_state: true,
            directional_derivative: true,
            model_exchange: false,
        },
        enumerations: vec![basis_type()],
        variables: Var::rows(),
    }
}

/// Where the model's table is kept while instances (or callers of [`table`]) hold it.
pub static TABLE: TableCell = TableCell::new();

/// The BeamController table: model description, GUID and index.
pub fn table() -> Arc<ModelTable> {
    TABLE.acquire(build_info)
}
