//! The BeamController variable table (`shared/spec/system.md`): the one
//! source of truth for `modelDescription.xml` and for get/set at run time.
//! A variable's value reference is its position in [`Var`].

use std::sync::Arc;

use beam::{ControllerParameters, DesignMethod, Parameters, Shaper};
use fmi_core::{
    on, Capabilities, DefaultExperiment, EnumerationType, ModelInfo, ModelTable, TableCell, Unit,
    ValueReference, Variable,
};

/// Model identifier and name.
pub const MODEL_IDENTIFIER: &str = "BeamController";

/// The name of the enumeration type of `basis`.
pub const BASIS_TYPE: &str = "Basis";

/// The name of the enumeration type of `design`.
pub const DESIGN_TYPE: &str = "Design";

/// The name of the enumeration type of `shaper`.
pub const SHAPER_TYPE: &str = "Shaper";

/// The enumeration types: `basis` ([`beam::Basis::ALL`]), `design`
/// ([`DesignMethod::ALL`]) and `shaper` ([`Shaper::ALL`]).
pub fn enumeration_types() -> Vec<EnumerationType> {
    vec![
        EnumerationType::new(BASIS_TYPE, beam::Basis::DESCRIPTION, &beam::Basis::items()),
        EnumerationType::new(
            DESIGN_TYPE,
            DesignMethod::DESCRIPTION,
            &DesignMethod::items(),
        ),
        EnumerationType::new(SHAPER_TYPE, Shaper::DESCRIPTION, &Shaper::items()),
    ]
}

const D: Parameters = ControllerParameters::DEFAULT.design;
const C: ControllerParameters = ControllerParameters::DEFAULT;

/// Every parameter but the references' shaping: the design, and with it
/// every calculated parameter, depends on them all.
const PARAMETERS: [ValueReference; 16] = [
    Var::L.vr(),
    Var::Ei.vr(),
    Var::Rho.vr(),
    Var::TipMass.vr(),
    Var::HubInertia.vr(),
    Var::NModes.vr(),
    Var::Basis.vr(),
    Var::Zeta.vr(),
    Var::GaugePosition.vr(),
    Var::Design.vr(),
    Var::ZetaC.vr(),
    Var::OmegaR.vr(),
    Var::ZetaFlex.vr(),
    Var::ObserverFactor.vr(),
    Var::SamplePeriod.vr(),
    Var::IntegralFactor.vr(),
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
        Basis => Variable::enumeration("basis", BASIS_TYPE, D.basis.value(), "Design model: the assumed shapes, clamped_free, clamped_payload (the clamped beam's modes with the tip mass) or system (the default: the modes of hub, beam and tip mass together)"),
        Zeta => Variable::parameter("zeta", D.zeta, "Design model: structural damping ratio of every flexible mode (0 <= zeta < 1)").unit("1").min(0.0),
        GaugePosition => Variable::parameter("gauge_position", D.gauge_position, "Design model: where the plant's strain gauge (gauge_moment) sits, m from the root (0 <= gauge_position <= L)").unit("m").min(0.0),
        Design => Variable::enumeration("design", DESIGN_TYPE, C.method.value(), "The feedback law: collocated (hub angle and rate feedback, gains derived from the design model to meet the margins, gain x2 and x0.5 and 30 degrees of lag, on every physical plant of the robustness set), pole_placement (the thesis's poles through a full-order observer on theta, theta_dot and gauge_moment) or structured (a lead on theta, a low-passed theta_dot and a positive-position filter on gauge_moment, tuned on the direct drive's physical plants and carried to the design model by similarity)"),
        ZetaC => Variable::parameter("zeta_c", D.zeta_c, "Closed-loop damping: collocated, of the rigid-body pair and (as far as the beam allows) the first flexible mode; pole_placement, of the rigid-body pair (0 < zeta_c < 1)").unit("1"),
        OmegaR => Variable::parameter("omega_r", D.omega_r, "pole_placement: closed-loop natural frequency of the rigid-body pair (> 0)").unit("rad/s"),
        ZetaFlex => Variable::parameter("zeta_flex", C.flexible_damping, "pole_placement: closed-loop damping of every flexible mode (0 < zeta_flex < 1; the thesis's choice: zeta_c)").unit("1"),
        ObserverFactor => Variable::parameter("observer_factor", C.observer_factor, "pole_placement: observer poles = the design poles' s-plane values times this factor, mapped to z = exp(s T) (> 0)").unit("1"),
        SamplePeriod => Variable::parameter("sample_period", C.sample_period, "T: the controller samples its inputs every T and puts out the command one sample later (> 0)").unit("s"),
        TorqueLimit => Variable::parameter("torque_limit", C.torque_limit, "The command is clipped to +-torque_limit (> 0)").unit("N.m"),
        SlewTime => Variable::parameter("slew_time", C.slew_time, "Duration of the rest-to-rest cycloid along which a new theta_ref is reached, with the design model's rigid-body feedforward (0: a step; at most 1000)").unit("s").min(0.0).max(beam::control::setpoint::MAX_SLEW_TIME),
        Shaper => Variable::enumeration("shaper", SHAPER_TYPE, C.shaper.value(), "Input shaper on the set-point, tuned to the design loop's first flexible mode: none, zv or zvd"),
        IntegralFactor => Variable::parameter("integral_factor", C.integral_factor, "collocated and structured: integral action on the hub angle's error, its zero at this fraction of the design loop's rigid pair (ki = kp times that frequency; 0: none; >= 0); the integral stops where the command is clipped").unit("1").min(0.0),
        Identify => Variable::parameter("identify", C.identify, "Identify the payload and the hub friction from each slew (the angular momentum balance with the beam bent quasi-statically) and use them in the feedforward of the slews after it (false: the design model's inertia, no friction)"),
        Theta => Variable::input("theta", 0.0, "Hub angle measured on the plant").unit("rad"),
        ThetaDot => Variable::input("theta_dot", 0.0, "Hub rate measured on the plant").unit("rad/s"),
        GaugeMoment => Variable::input("gauge_moment", 0.0, "Bending moment at gauge_position measured on the plant (strain gauge; read by pole_placement)").unit("N.m"),
        R => Variable::input("r", 0.0, "Reference input of the thesis, added to the command (tau = r - K x_est in pole_placement)").unit("N.m"),
        ThetaRef => Variable::input("theta_ref", 0.0, "Hub-angle set-point, reached along the slew profile").unit("rad"),
        Tau => Variable::output("tau", "Torque command, computed from the samples one period before, clipped to +-torque_limit").unit("N.m").discrete(),
        TipDeflectionEst => Variable::output("tip_deflection_est", "Estimate of the tip deflection u(L, t): collocated, the design model driven by the measured hub motion; pole_placement, the observer's").unit("m").discrete(),
        ThetaSet => Variable::output("theta_set", "The set-point the loop follows, at the last sample: theta_ref's changes along the slew profile, through the shaper").unit("rad").discrete(),
        PayloadEst => Variable::output("payload_est", "The payload beyond the design model's tip mass that the feedforward uses: 0 until a slew has been identified, then the estimate from the slews so far").unit("kg").discrete(),
        FrictionEst => Variable::output("friction_est", "The hub's Coulomb friction that the feedforward uses: 0 until a slew has been identified, then the estimate from the slews so far").unit("N.m").discrete(),
        SetPointGain => Variable::calculated_parameter("set_point_gain", "The static gain from the set-point to the command: kp (collocated) or K x_ref (pole_placement)").unit("N.m/rad").initially(on(&PARAMETERS)),
        Kp => Variable::calculated_parameter("kp", "collocated and structured: the hub-angle gain (0 for pole_placement)").unit("N.m/rad").initially(on(&PARAMETERS)),
        Kd => Variable::calculated_parameter("kd", "collocated and structured: the hub-rate gain (0 for pole_placement)").unit("N.m.s/rad").initially(on(&PARAMETERS)),
        RateFilter => Variable::calculated_parameter("rate_filter", "collocated and structured: the corner of the hub rate's first-order low-pass, 0 when the rate is fed back as sampled").unit("rad/s").initially(on(&PARAMETERS)),
        Ki => Variable::calculated_parameter("ki", "The integral action's gain on the hub angle's error (0: none)").unit("N.m/(rad.s)").initially(on(&PARAMETERS)),
        LeadZero => Variable::calculated_parameter("lead_zero", "structured: the zero of the hub angle's lead (1 + s/z)/(1 + s/p) (0 for the other laws)").unit("rad/s").initially(on(&PARAMETERS)),
        LeadPole => Variable::calculated_parameter("lead_pole", "structured: the pole of the hub angle's lead (0 for the other laws)").unit("rad/s").initially(on(&PARAMETERS)),
        PpfGain => Variable::calculated_parameter("ppf_gain", "structured: the positive-position filter's gain from gauge_moment to the torque (0 for the other laws)").unit("1").initially(on(&PARAMETERS)),
        PpfFrequency => Variable::calculated_parameter("ppf_frequency", "structured: the positive-position filter's natural frequency (0 for the other laws)").unit("rad/s").initially(on(&PARAMETERS)),
        PpfDamping => Variable::calculated_parameter("ppf_damping", "structured: the positive-position filter's damping ratio (0 for the other laws)").unit("1").initially(on(&PARAMETERS)),
        GaugeFeedthrough => Variable::calculated_parameter("gauge_feedthrough", "The design model's gauge_moment per unit torque at once, which structured takes off the gauge's samples").unit("1").initially(on(&PARAMETERS)),
        Omega1 => Variable::calculated_parameter("omega_1", "Natural frequency of the design loop's first flexible mode (the shaper's tuning)").unit("rad/s").initially(on(&PARAMETERS)),
        Zeta1 => Variable::calculated_parameter("zeta_1", "Damping ratio of the design loop's first flexible mode (the shaper's tuning)").unit("1").initially(on(&PARAMETERS)),
        GainMargin => Variable::calculated_parameter("gain_margin", "The design loop (this controller on its design model, sampled, with its delay) broken at the plant's input: the factor above 1 on the loop gain at which it goes unstable (1000: stable up to there; 0: the design loop is unstable)").unit("1").initially(on(&PARAMETERS)),
        GainReductionMargin => Variable::calculated_parameter("gain_reduction_margin", "The design loop broken at the plant's input: the factor below 1 on the loop gain under which it goes unstable (0: stable down to 0.001; 1: the design loop is unstable)").unit("1").initially(on(&PARAMETERS)),
        PhaseMargin => Variable::calculated_parameter("phase_margin", "The design loop broken at the plant's input: the phase lag, at every frequency, at which it goes unstable (180: stable up to there; 0: the design loop is unstable)").unit("deg").initially(on(&PARAMETERS)),
    }
}

/// Builds the BeamController model description (see [`table`]).
pub fn build_info() -> ModelInfo {
    ModelInfo {
        model_name: MODEL_IDENTIFIER.into(),
        model_identifier: MODEL_IDENTIFIER.into(),
        description: "Digital controller of the flexible slewing beam: collocated hub feedback with gains derived from a design model (or the thesis's pole placement through a sampled observer), a rest-to-rest set-point profile with rigid-body feedforward and an input shaper".into(),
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
            Unit::si("N.m.s/rad", [1, 2, -1, 0, 0, 0, 0, -1]),
            Unit::si("N.m/(rad.s)", [1, 2, -3, 0, 0, 0, 0, -1]),
            Unit::si("rad", [0, 0, 0, 0, 0, 0, 0, 1]),
            Unit {
                factor: std::f64::consts::PI / 180.0,
                ..Unit::si("deg", [0, 0, 0, 0, 0, 0, 0, 1])
            },
            Unit::si("rad/s", [0, 0, -1, 0, 0, 0, 0, 1]),
            Unit::si("1", [0, 0, 0, 0, 0, 0, 0, 0]),
        ],
        default_experiment: Some(DefaultExperiment {
            start_time: 0.0,
            // The default slew (10 s) and its settling.
            stop_time: 20.0,
            step_size: Some(C.sample_period),
        }),
        capabilities: Capabilities {
            variable_step_size: true,
            fmu_state: true,
            serialize_fmu_state: true,
            directional_derivative: true,
            model_exchange: false,
            // Its own step: events inside it, no early return.
            event_mode: false,
            early_return: false,
        },
        enumerations: enumeration_types(),
        variables: Var::rows(),
        event_indicators: vec![],
        fixed_internal_step: None,
    }
}

/// Where the model's table is kept while instances (or callers of [`table`]) hold it.
pub static TABLE: TableCell = TableCell::new();

/// The BeamController table: model description, GUID and index.
pub fn table() -> Arc<ModelTable> {
    TABLE.acquire(build_info)
}
