//! The FlexibleBeam variable table (`shared/spec/fmu-interface.md`,
//! `shared/spec/system.md`): the one source of truth for
//! `modelDescription.xml` and for get/set at run time. A variable's value
//! reference is its position in [`Var`].

use std::sync::Arc;

use beam::plant::accelerometer::DEFAULT_BANDWIDTH;
use beam::plant::rotating::Drive;
use beam::{BeamSystem, Output, Parameters};
use fmi_core::{
    on, Capabilities, DefaultExperiment, Dependency, EnumerationType, ModelInfo, ModelTable,
    TableCell, Unit, ValueReference, Variable,
};

/// Model identifier and name.
pub const MODEL_IDENTIFIER: &str = "FlexibleBeam";

/// The parameters the natural frequencies depend on.
const STRUCTURAL: [ValueReference; 7] = [
    Var::L.vr(),
    Var::Ei.vr(),
    Var::Rho.vr(),
    Var::TipMass.vr(),
    Var::HubInertia.vr(),
    Var::NModes.vr(),
    Var::Basis.vr(),
];

/// The parameters the hub-locked first frequency depends on.
const ENVELOPE: [ValueReference; 4] = [Var::L.vr(), Var::Ei.vr(), Var::Rho.vr(), Var::TipMass.vr()];

/// The parameters the mass matrix depends on: at rest, the accelerations
/// M⁻¹ b τ see these and the torque only.
const INERTIAL: [ValueReference; 6] = [
    Var::L.vr(),
    Var::Rho.vr(),
    Var::TipMass.vr(),
    Var::HubInertia.vr(),
    Var::NModes.vr(),
    Var::Basis.vr(),
];

/// The name of the enumeration type of `basis`.
pub const BASIS_TYPE: &str = "Basis";

/// The enumeration type of `basis`: its items are [`beam::Basis::ALL`].
pub fn basis_type() -> EnumerationType {
    EnumerationType::new(BASIS_TYPE, beam::Basis::DESCRIPTION, &beam::Basis::items())
}

/// The inputs and every state: what an acceleration, and τ = tau_in − K x in
/// closed loop, depends on (all of it for the largest closed-loop model;
/// `theta_ddot_in` with `drive = motion`, `theta_dot` with `stiffening`).
const EVERYTHING: [ValueReference; 6] = [
    Var::TauIn.vr(),
    Var::ThetaDdotIn.vr(),
    Var::Theta.vr(),
    Var::Q.vr(),
    Var::QDot.vr(),
    Var::ThetaDot.vr(),
];

/// [`EVERYTHING`] and the accelerometer's states: what the reading's
/// second derivative depends on.
const MEASURED: [ValueReference; 8] = {
    let mut vrs = [Var::DerTipAcceleration.vr(); 8];
    let mut i = 0;
    while i < EVERYTHING.len() {
        vrs[i] = EVERYTHING[i];
        i += 1;
    }
    vrs[6] = Var::TipAcceleration.vr();
    vrs
};

/// The inputs, the drive and the inertial parameters: the initial
/// dependencies of an acceleration and of the torque (the FMU starts at
/// rest: M z̈ = e_θ τ, or z̈_θ = theta_ddot_in).
const fn inertial_and_input() -> [ValueReference; 9] {
    let mut vrs = [Var::TauIn.vr(); 9];
    vrs[1] = Var::ThetaDdotIn.vr();
    vrs[2] = Var::Drive.vr();
    let mut i = 0;
    while i < INERTIAL.len() {
        vrs[i + 3] = INERTIAL[i];
        i += 1;
    }
    vrs
}

/// [`inertial_and_input`] with one more parameter: the initial dependencies
/// of the gauge's bending moment (its position) and of the accelerometer's
/// reading's second derivative (its cut-off: at rest, ω_a² a).
const fn inertial_input_and(parameter: Var) -> [ValueReference; 10] {
    let mut vrs = [parameter.vr(); 10];
    let base = inertial_and_input();
    let mut i = 0;
    while i < base.len() {
        vrs[i] = base[i];
        i += 1;
    }
    vrs
}

/// The name of the enumeration type of `drive`.
pub const DRIVE_TYPE: &str = "Drive";

/// The enumeration type of `drive`: its items are [`Drive::ALL`].
pub fn drive_type() -> EnumerationType {
    EnumerationType::new(DRIVE_TYPE, Drive::DESCRIPTION, &Drive::items())
}

/// The default of `rel_tol`: the accuracy the tests reach (global errors
/// of 10 to 80 times it, `beam::plant::implicit`).
pub const DEFAULT_REL_TOL: f64 = 1e-8;

/// The range of `rel_tol`: below 1e-12 the error estimate is rounding; above
/// 1e-3 the integrator's steps are not an accurate solution.
pub const REL_TOL_RANGE: (f64, f64) = (1e-12, 1e-3);

/// The largest number of modes, the size of the state arrays.
const N: usize = beam::MAX_MODES;

fmi_core::variables! {
    /// The FlexibleBeam variables, in `ModelVariables` order.
    pub enum Var {
        L => Variable::parameter("L", Parameters::RECOMMENDED.length, "Beam length (> 0)").unit("m"),
        Ei => Variable::parameter("EI", Parameters::RECOMMENDED.ei, "Bending stiffness (> 0)").unit("N.m2"),
        Rho => Variable::parameter("rho", Parameters::RECOMMENDED.rho, "Mass per unit length (> 0)").unit("kg/m"),
        TipMass => Variable::parameter("tip_mass", Parameters::RECOMMENDED.tip_mass, "Point mass at the free end (>= 0)").unit("kg").min(0.0),
        HubInertia => Variable::parameter("hub_inertia", Parameters::RECOMMENDED.hub_inertia, "Hub and rotor inertia about the axis (>= 0)").unit("kg.m2").min(0.0),
        NModes => Variable::parameter("n_modes", Parameters::RECOMMENDED.n_modes as i32, "Number of assumed modes (1 to 20)").structural().min(1.0).max(N as f64),
        Basis => Variable::enumeration("basis", BASIS_TYPE, Parameters::RECOMMENDED.basis.value(), "The assumed shapes: clamped_free (the thesis's), clamped_payload (the clamped beam's modes with the tip mass at its end; the same shapes without one) or system (the default: the natural modes of hub, beam and tip mass together, every retained frequency exact)"),
        Zeta => Variable::parameter("zeta", Parameters::RECOMMENDED.zeta, "Structural damping ratio of every flexible mode (0 <= zeta < 1)").unit("1").min(0.0),
        ControlEnabled => Variable::parameter("control_enabled", Parameters::RECOMMENDED.control_enabled, "Pole-placement state feedback on (true) or off"),
        ZetaC => Variable::parameter("zeta_c", Parameters::RECOMMENDED.zeta_c, "Closed-loop damping ratio of every pole pair (0 < zeta_c < 1)").unit("1"),
        OmegaR => Variable::parameter("omega_r", Parameters::RECOMMENDED.omega_r, "Closed-loop natural frequency of the rigid-body pair (> 0)").unit("rad/s"),
        GaugePosition => Variable::parameter("gauge_position", Parameters::RECOMMENDED.gauge_position, "Where the strain gauge of gauge_moment sits, m from the root (0 <= gauge_position <= L)").unit("m").min(0.0),
        TauIn => Variable::input("tau_in", 0.0, "Open loop: the joint torque. Closed loop: the reference input r, tau = r - K x").unit("N.m"),
        TipPosition => Variable::output("tip_position", "Tip position along the arc, L theta + u(L, t)").unit("m")
            .depends_on(on(&[Var::Theta.vr(), Var::Q.vr()])),
        TipDeflection => Variable::output("tip_deflection", "Elastic tip deflection u(L, t)").unit("m")
            .depends_on(on(&[Var::Q.vr()])),
        Theta => Variable::output("theta", "Hub angle: a continuous state").unit("rad")
            .depends_on(on(&[Var::Theta.vr()])),
        ThetaDot => Variable::output("theta_dot", "Hub angular rate: a continuous state, the derivative of theta").unit("rad/s")
            .derivative_of(Var::Theta.vr()).depends_on(on(&[Var::ThetaDot.vr()])),
        Tau => Variable::output("tau", "Applied joint torque").unit("N.m")
            .depends_on(on(&EVERYTHING)).initially(on(&inertial_and_input())),
        RigidTipPosition => Variable::output("rigid_tip_position", "Tip position L theta_r of the equivalent rigid link under the same torque (theta_r = theta + sum_k m_k,theta q_k / m_theta,theta: its momentum is the beam's)").unit("m")
            .depends_on(on(&[Var::Theta.vr(), Var::Q.vr()])),
        RootMoment => Variable::output("root_moment", "Bending moment at the clamped root by force summation (the moment of the inertial loads of beam and payload), tau - hub_inertia theta_ddot: what a strain gauge at the hub reads").unit("N.m")
            .depends_on(on(&EVERYTHING)).initially(on(&inertial_and_input())),
        TipAcceleration => Variable::output("tip_acceleration", "The tip accelerometer's reading: the absolute tangential acceleration of the tip, d2/dt2 (L theta + u(L, t)), through a second-order Butterworth low-pass of cut-off accelerometer_bandwidth (a continuous state, 0 at the start)").unit("m/s2")
            .depends_on(on(&[Var::TipAcceleration.vr()])),
        GaugeMoment => Variable::output("gauge_moment", "Bending moment at gauge_position by force summation (the moment about it of the inertial loads of the beam beyond it and of the payload): what a strain gauge on the beam reads").unit("N.m")
            .depends_on(on(&EVERYTHING)).initially(on(&inertial_input_and(Var::GaugePosition))),
        BeamRate => Variable::output("beam_rate", "The beam's rate: its angular momentum over its rigid inertia, the rate of rigid_tip_position / L (what the validity envelope watches; the hub rate in a steady spin)").unit("rad/s")
            .depends_on(on(&[Var::QDot.vr(), Var::ThetaDot.vr()])),
        RateLimit => Variable::calculated_parameter("rate_limit", "Validity envelope: the largest |beam_rate| of the linear model's range, a quarter of the hub-locked first frequency (the frequencies then err by about 1 %)").unit("rad/s")
            .initially(on(&ENVELOPE)),
        DeflectionLimit => Variable::calculated_parameter("deflection_limit", "Validity envelope: the largest |tip_deflection| of the linear model's range, where the quasi-static shape's tip slope reaches 0.082 rad and the small-slope kinematics err by 1 % (0.060 L without a payload)").unit("m")
            .initially(on(&[Var::L.vr(), Var::Rho.vr(), Var::TipMass.vr()])),
        Omega[N] => Variable::calculated_parameter("omega", "Natural frequency of each flexible mode of the configured assumed-modes model (0 beyond n_modes)").unit("rad/s")
            .array(Var::NModes.vr()).initially(on(&STRUCTURAL)),
        Q[N] => Variable::local("q", "Amplitude of assumed mode k, u(eta, t) = sum_k phi_k(eta) q_k(t) with the clamped-free shapes, phi_k(L) = +-2: a continuous state (0 beyond n_modes)").unit("m")
            .array(Var::NModes.vr()).nominal(nominals(Nominal::Amplitude)),
        QDot[N] => Variable::local("q_dot", "Rate of the amplitude of assumed mode k: a continuous state, the derivative of q (0 beyond n_modes)").unit("m/s")
            .array(Var::NModes.vr()).derivative_of(Var::Q.vr()).nominal(nominals(Nominal::Rate))
            .depends_on(vec![Dependency::Element(Var::QDot.vr())]),
        DerQDot[N] => Variable::local("der(q_dot)", "Acceleration of the amplitude of assumed mode k (0 beyond n_modes)").unit("m/s2")
            .array(Var::NModes.vr()).derivative_of(Var::QDot.vr())
            .depends_on(on(&EVERYTHING)).initially(on(&inertial_and_input())),
        DerThetaDot => Variable::local("der(theta_dot)", "Hub angular acceleration").unit("rad/s2")
            .derivative_of(Var::ThetaDot.vr())
            .depends_on(on(&EVERYTHING)).initially(on(&inertial_and_input())),
        Stiffening => Variable::parameter("stiffening", false, "Rotation effects: the consistent first-order rotating-beam model (centrifugal stiffening and softening, the deflection's share of the hub inertia, Coriolis coupling; integrated to rel_tol in Co-Simulation) instead of the thesis's linear model (false)"),
        Drive => Variable::enumeration("drive", DRIVE_TYPE, Drive::Torque.value(), "How the hub is driven: torque (tau_in is the joint torque) or motion (the hub follows theta_ddot_in, tau puts out the torque that needs; open loop only)"),
        RelTol => Variable::parameter("rel_tol", DEFAULT_REL_TOL, "Co-Simulation with stiffening or drive = motion: the relative accuracy of each internal step of the Radau IIA integrator (1e-12 <= rel_tol <= 1e-3; the global error is 10 to 100 times it)").unit("1").min(REL_TOL_RANGE.0).max(REL_TOL_RANGE.1),
        ThetaDdotIn => Variable::input("theta_ddot_in", 0.0, "drive = motion: the hub's angular acceleration, held over each step (theta_dot and theta integrate it); unused with drive = torque").unit("rad/s2"),
        Envelope => Variable::output("envelope", "Validity envelope: the larger of |beam_rate| / rate_limit and |tip_deflection| / deflection_limit (with stiffening the deflection's alone); above 1 the run is outside the model's range").unit("1")
            .depends_on(on(&[Var::Q.vr(), Var::QDot.vr(), Var::ThetaDot.vr()])),
        AccelerometerBandwidth => Variable::parameter("accelerometer_bandwidth", DEFAULT_BANDWIDTH, "Cut-off frequency of the tip accelerometer (> 0): tip_acceleration is the tip's acceleration through a second-order Butterworth low-pass, -3 dB there").unit("Hz"),
        DerTipAcceleration => Variable::local("der(tip_acceleration)", "Rate of the accelerometer's reading: a continuous state, the derivative of tip_acceleration").unit("m/s3")
            .derivative_of(Var::TipAcceleration.vr())
            .depends_on(on(&[Var::DerTipAcceleration.vr()])),
        DerDerTipAcceleration => Variable::local("der(tip_acceleration,2)", "Second derivative of the accelerometer's reading, omega_a^2 (a - tip_acceleration) - 2 zeta_a omega_a der(tip_acceleration), with a the tip's acceleration").unit("m/s4")
            .derivative_of(Var::DerTipAcceleration.vr())
            .depends_on(on(&MEASURED)).initially(on(&inertial_input_and(Var::AccelerometerBandwidth))),
        HubFriction => Variable::parameter("hub_friction", Parameters::RECOMMENDED.hub_friction, "Coulomb friction of the hub's bearing (>= 0): the hub sticks while the torque that holds it at rest is within hub_friction, and turns against it otherwise (the transitions located inside the Co-Simulation step, or at the events of stick_slip in Model Exchange)").unit("N.m").min(0.0),
        HubDamping => Variable::parameter("hub_damping", Parameters::RECOMMENDED.hub_damping, "Viscous friction of the hub's bearing (>= 0): a torque -hub_damping theta_dot on the hub, which the pole placement's design does not know").unit("N.m.s/rad").min(0.0),
        StickSlip => Variable::local("stick_slip", "Model Exchange's event indicator of the hub's bearing: while the hub turns (direction s) s theta_dot / rate_limit, while it is held 1 - |the torque that holds it| / hub_friction; it reaches 0 where the hub stops or breaks away (1 without hub_friction)").unit("1")
            .depends_on(on(&EVERYTHING)),
    }
}

/// Which nominal values.
enum Nominal {
    /// Of the amplitudes q.
    Amplitude,
    /// Of their rates q̇.
    Rate,
}

/// The nominal values of the amplitudes or rates of the largest model with
/// the default parameters ([`beam::plant::state_space::physical_scales`]; the
/// values of mode k do not depend on the number of modes). An instance
/// returns those of its own parameters.
fn nominals(which: Nominal) -> Vec<f64> {
    let params = Parameters {
        n_modes: N,
        ..Parameters::RECOMMENDED
    };
    let model = beam::AssumedModesModel::new(&params).expect("the default parameters are valid");
    let scales = beam::plant::state_space::physical_scales(&model);
    match which {
        Nominal::Amplitude => scales[..N].to_vec(),
        Nominal::Rate => scales[N + 1..2 * N + 1].to_vec(),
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
        Output::GaugeMoment => Var::GaugeMoment,
        Output::BeamRate => Var::BeamRate,
    }
}

/// Per value reference, the model output it is (its row in `beam`'s output
/// matrices), derived from [`output_variable`].
pub const OUTPUT_ROW: [Option<usize>; Var::VR_COUNT] = {
    let mut rows = [None; Var::VR_COUNT];
    let mut i = 0;
    while i < Output::ALL.len() {
        let o = Output::ALL[i];
        rows[output_variable(o).vr() as usize] = Some(o.index());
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

/// Where a continuous state's values start in the state vector: the states
/// in the order of their derivatives in the table (θ, q, q̇, θ̇, then the
/// accelerometer's reading and its rate; a test checks this against the
/// table).
pub const fn state_offset(v: Var) -> Option<usize> {
    match v {
        Var::Theta => Some(0),
        Var::Q => Some(1),
        Var::QDot => Some(1 + N),
        Var::ThetaDot => Some(1 + 2 * N),
        Var::TipAcceleration => Some(2 + 2 * N),
        Var::DerTipAcceleration => Some(3 + 2 * N),
        _ => None,
    }
}

/// Where the state a derivative belongs to starts in the state vector.
pub const fn derivative_offset(v: Var) -> Option<usize> {
    match v {
        Var::ThetaDot => state_offset(Var::Theta),
        Var::QDot => state_offset(Var::Q),
        Var::DerQDot => state_offset(Var::QDot),
        Var::DerThetaDot => state_offset(Var::ThetaDot),
        Var::DerTipAcceleration => state_offset(Var::TipAcceleration),
        Var::DerDerTipAcceleration => state_offset(Var::DerTipAcceleration),
        _ => None,
    }
}

/// Builds the FlexibleBeam model description (see [`table`]).
pub fn build_info() -> ModelInfo {
    // The default experiment is the thesis run: two periods of the thesis
    // model's first flexible mode (its clamped-free shapes).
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
            Unit::si("N.m.s/rad", [1, 2, -1, 0, 0, 0, 0, -1]),
            Unit::si("m/s", [0, 1, -1, 0, 0, 0, 0, 0]),
            Unit::si("m/s2", [0, 1, -2, 0, 0, 0, 0, 0]),
            Unit::si("m/s3", [0, 1, -3, 0, 0, 0, 0, 0]),
            Unit::si("m/s4", [0, 1, -4, 0, 0, 0, 0, 0]),
            Unit::si("Hz", [0, 0, -1, 0, 0, 0, 0, 0]),
            Unit::si("rad", [0, 0, 0, 0, 0, 0, 0, 1]),
            Unit::si("rad/s", [0, 0, -1, 0, 0, 0, 0, 1]),
            Unit::si("rad/s2", [0, 0, -2, 0, 0, 0, 0, 1]),
            Unit::si("1", [0, 0, 0, 0, 0, 0, 0, 0]),
        ],
        default_experiment: Some(DefaultExperiment {
            start_time: 0.0,
            stop_time: 2.0 * 2.0 * std::f64::consts::PI / w1,
            step_size: Some(0.003),
        }),
        capabilities: Capabilities {
            variable_step_size: true,
            fmu_state: true,
            serialize_fmu_state: true,
            directional_derivative: true,
            model_exchange: true,
            // Its own step: events inside it, no early return.
            event_mode: false,
            early_return: false,
        },
        enumerations: vec![basis_type(), drive_type()],
        variables: Var::rows(),
        event_indicators: vec![Var::StickSlip.vr()],
        fixed_internal_step: None,
    }
}

/// Where the model's table is kept while instances (or callers of [`table`]) hold it.
pub static TABLE: TableCell = TableCell::new();

/// The FlexibleBeam table: model description, GUID and index.
pub fn table() -> Arc<ModelTable> {
    TABLE.acquire(build_info)
}
