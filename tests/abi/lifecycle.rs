//! The built library driven through its C ABI as an importer drives it: the
//! full lifecycle, get/set by value reference, refused instantiations, calls
//! in the wrong state, bad arguments, and what reaches the logger.

use std::ffi::{c_int, CStr};

use beam::{BeamSystem, Output, Parameters};
use flexible_beam::variables::*;
use fmu_tests::{Library, CO_SIMULATION, DISCARD, ENTRY_POINTS, ERROR, OK};

/// Every output, in the order of `beam::Output::ALL`.
const OUTPUTS: [u32; Output::ALL.len()] = outputs();

#[test]
fn exports_all_entry_points_and_identifies_itself() {
    let lib = Library::load();
    for name in ENTRY_POINTS {
        let sym = format!("{name}\0");
        // SAFETY: only checks that the symbol exists.
        assert!(
            unsafe { lib.lib.get::<*const ()>(sym.as_bytes()) }.is_ok(),
            "{name} exported"
        );
    }
    // The signature list the exports and this importer are expanded from
    // names exactly the standard's functions.
    let mut listed: Vec<&str> = fmu_tests::Api::NAMES.to_vec();
    let mut standard: Vec<&str> = ENTRY_POINTS.to_vec();
    listed.sort_unstable();
    standard.sort_unstable();
    assert_eq!(listed, standard);
    unsafe {
        assert_eq!(
            CStr::from_ptr((lib.api.fmi2GetTypesPlatform)())
                .to_str()
                .unwrap(),
            "default"
        );
        assert_eq!(
            CStr::from_ptr((lib.api.fmi2GetVersion)()).to_str().unwrap(),
            "2.0"
        );
    }
}

#[test]
fn full_lifecycle_reproduces_the_model_core() {
    let lib = Library::load();
    for control in [false, true] {
        let (inst, log) = lib.instantiate("beam");
        assert_eq!(
            inst.set_boolean(&[Var::ControlEnabled.vr()], &[c_int::from(control)]),
            OK
        );
        assert_eq!(
            inst.set_real(&[Var::TipMass.vr(), Var::HubInertia.vr()], &[0.3, 0.1]),
            OK
        );
        assert_eq!(inst.set_integer(&[Var::NModes.vr()], &[4]), OK);
        assert_eq!(inst.set_real(&[Var::TauIn.vr()], &[0.1]), OK);
        assert_eq!(inst.initialize(), OK, "{:?}", inst.last_log());

        let params = Parameters {
            tip_mass: 0.3,
            hub_inertia: 0.1,
            n_modes: 4,
            control_enabled: control,
            ..beam::Parameters::RECOMMENDED
        };
        let sys = BeamSystem::new(&params).unwrap();
        let mut sim = sys.simulator();
        let h = 0.003;
        let mut peaks = [0.0f64; 6];
        for k in 0..500 {
            let t = f64::from(k) * h;
            // An input that changes at every communication point.
            let u = 0.1 * (1.0 + (t * 3.0).sin());
            assert_eq!(inst.set_real(&[Var::TauIn.vr()], &[u]), OK);
            assert_eq!(inst.do_step(t, h), OK, "{:?}", inst.last_log());
            sim.step(u, h).unwrap();
            let (s, y) = inst.get_real(&OUTPUTS);
            assert_eq!(s, OK);
            for ((o, got), peak) in Output::ALL.iter().zip(&y).zip(peaks.iter_mut()) {
                // Same state, same transition; the FMU forms all outputs with one
                // matrix-vector product, the core one dot product each. The sums
                // differ in order, so they agree to their round-off: 1e-13 of the
                // output's peak so far (terms cancel near zero crossings).
                let want = sim.output(*o, u);
                *peak = peak.max(want.abs());
                assert!(
                    (got - want).abs() <= 1e-13 * *peak,
                    "{o:?} at step {k}, control {control}: {got} vs {want}"
                );
            }
        }
        unsafe {
            assert_eq!((inst.api().fmi2Terminate)(inst.c), OK);
        }
        assert!(
            log.records().iter().all(|r| r.status == OK),
            "{:?}",
            log.records()
        );
    }
}

#[test]
fn values_by_reference_and_calculated_parameters_in_initialization_mode() {
    let lib = Library::load();
    let (inst, _log) = lib.instantiate("values");
    unsafe {
        assert_eq!(
            (inst.api().fmi2SetupExperiment)(inst.c, 0, 0.0, 0.0, 0, 0.0),
            OK
        );
        assert_eq!((inst.api().fmi2EnterInitializationMode)(inst.c), OK);
    }
    // Defaults read back by value reference.
    let (s, v) = inst.get_real(&[
        Var::L.vr(),
        Var::Ei.vr(),
        Var::Rho.vr(),
        Var::TipMass.vr(),
        Var::HubInertia.vr(),
        Var::Zeta.vr(),
        Var::ZetaC.vr(),
        Var::OmegaR.vr(),
        Var::TauIn.vr(),
    ]);
    assert_eq!(s, OK);
    assert_eq!(
        v,
        vec![5.0, 14.7917, 0.27126, 0.0, 0.0, 0.01, 0.5, 2.0, 0.0]
    );
    assert_eq!(inst.get_integer(&[Var::NModes.vr()]), (OK, vec![2]));
    assert_eq!(inst.get_boolean(&[Var::ControlEnabled.vr()]), (OK, vec![0]));

    // Calculated parameters are InitialUnknowns: available in initialization
    // mode. In the default system basis they are the pinned-free beam's
    // exact roots (the spec's 4.55418 and 14.7585 rad/s) already at N = 2,
    // where the thesis's clamped shapes give 4.55919 and an artefact at
    // 21.869.
    let (s, w) = inst.get_real(&[Var::Omega.vr(), (Var::Omega.vr() + 1)]);
    assert_eq!(s, OK);
    assert!(
        (w[0] - 4.55418).abs() < 1e-5 && (w[1] - 14.7585).abs() < 1e-4,
        "{w:?}"
    );

    // A parameter set in initialization mode is taken into account
    // (rebuild): the third mode appears, and the first two stay where they
    // are (the system basis keeps every retained frequency).
    let third = Var::Omega.vr() + 2;
    assert_eq!(inst.get_real(&[third]), (OK, vec![0.0]));
    assert_eq!(inst.set_integer(&[Var::NModes.vr()], &[8]), OK);
    let (_, w8) = inst.get_real(&[Var::Omega.vr(), (Var::Omega.vr() + 1), third]);
    assert!(
        (w8[0] - 4.55418).abs() < 1e-5
            && (w8[1] - 14.7585).abs() < 1e-4
            && (w8[2] - 30.79).abs() < 0.01,
        "{w8:?}"
    );
    // Outputs at rest: zero, tau = tau_in, and the moments of the beam's
    // inertial loads respond at once (their feedthrough wᵀ M⁻¹ e_θ times
    // tau_in; without hub inertia the root's is tau); the accelerometer's
    // reading starts at rest, 0.
    assert_eq!(inst.set_real(&[Var::TauIn.vr()], &[0.25]), OK);
    let (_, y) = inst.get_real(&OUTPUTS);
    let core = BeamSystem::new(&Parameters {
        n_modes: 8,
        ..beam::Parameters::RECOMMENDED
    })
    .unwrap();
    let d = |o: Output| 0.25 * core.system().d[o.index()];
    let mut want = vec![0.0; OUTPUTS.len()];
    for o in [Output::Tau, Output::RootMoment, Output::GaugeMoment] {
        want[o.index()] = d(o);
    }
    assert_eq!(y, want);
    assert!((y[Output::RootMoment.index()] - 0.25).abs() < 1e-15);
    unsafe {
        assert_eq!((inst.api().fmi2ExitInitializationMode)(inst.c), OK);
    }
}

#[test]
fn instantiation_is_refused_with_a_reason() {
    let lib = Library::load();
    let guid = flexible_beam::variables::table().guid().to_owned();
    let wrong = "{00000000-0000-0000-0000-000000000000}";
    let (i, log) = lib.instantiate_with(Some("x"), CO_SIMULATION, Some(wrong));
    assert!(i.is_none());
    let r = log.last().expect("the refusal is logged");
    assert_eq!(r.status, ERROR);
    assert!(
        r.message.contains(wrong) && r.message.contains(&guid),
        "{}",
        r.message
    );
    assert_eq!(r.instance, "x");

    let (i, log) = lib.instantiate_with(Some("type"), 2, Some(&guid));
    assert!(i.is_none());
    let m = log.last().unwrap().message;
    assert!(
        m.contains("fmuType = 2") && m.contains("fmi2ModelExchange (0)"),
        "{m}"
    );

    let (i, log) = lib.instantiate_with(None, CO_SIMULATION, Some(&guid));
    assert!(i.is_none());
    assert!(log.last().unwrap().message.contains("instanceName"));

    let (i, log) = lib.instantiate_with(Some("g"), CO_SIMULATION, None);
    assert!(i.is_none());
    assert!(log.last().unwrap().message.contains("fmuGUID is NULL"));

    // NULL callbacks: refused without a way to log.
    let c = unsafe {
        (lib.api.fmi2Instantiate)(
            c"n".as_ptr(),
            CO_SIMULATION,
            c"g".as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
        )
    };
    assert!(c.is_null());
}

#[test]
fn calls_in_the_wrong_state_are_refused_without_touching_the_instance() {
    let lib = Library::load();
    let (inst, log) = lib.instantiate("order");
    let a = inst.api();
    let expect_refused = |status: c_int, func: &str, state: &str| {
        assert_eq!(status, ERROR, "{func} in {state}");
        let r = log.last().unwrap();
        assert!(
            r.message.contains(func)
                && r.message.contains("illegal call sequence")
                && r.message.contains(state),
            "{}",
            r.message
        );
    };
    unsafe {
        // In instantiated.
        expect_refused(inst.do_step(0.0, 0.1), "fmi2DoStep", "instantiated");
        expect_refused(
            inst.get_real(&[Var::L.vr()]).0,
            "fmi2GetReal",
            "instantiated",
        );
        expect_refused(
            (a.fmi2ExitInitializationMode)(inst.c),
            "fmi2ExitInitializationMode",
            "instantiated",
        );
        expect_refused((a.fmi2Terminate)(inst.c), "fmi2Terminate", "instantiated");
        // Into initialization mode.
        assert_eq!((a.fmi2EnterInitializationMode)(inst.c), OK);
        expect_refused(
            (a.fmi2SetupExperiment)(inst.c, 0, 0.0, 0.0, 0, 0.0),
            "fmi2SetupExperiment",
            "initializationMode",
        );
        expect_refused(
            (a.fmi2EnterInitializationMode)(inst.c),
            "fmi2EnterInitializationMode",
            "initializationMode",
        );
        expect_refused(inst.do_step(0.0, 0.1), "fmi2DoStep", "initializationMode");
        assert_eq!((a.fmi2ExitInitializationMode)(inst.c), OK);
        // In stepComplete: fixed parameters can no longer be set.
        assert_eq!(inst.set_real(&[Var::L.vr()], &[4.0]), ERROR);
        assert!(log
            .last()
            .unwrap()
            .message
            .contains("L (Parameter, Fixed) cannot be set in state stepComplete"));
        expect_refused(
            (a.fmi2EnterInitializationMode)(inst.c),
            "fmi2EnterInitializationMode",
            "stepComplete",
        );
        assert_eq!(
            inst.get_real(&[Var::L.vr()]),
            (OK, vec![5.0]),
            "the refused set changed nothing"
        );
        assert_eq!(inst.do_step(0.0, 0.1), OK, "still usable");
        assert_eq!((a.fmi2Terminate)(inst.c), OK);
        expect_refused(inst.do_step(0.1, 0.1), "fmi2DoStep", "terminated");
        expect_refused(
            inst.set_real(&[Var::TauIn.vr()], &[1.0]),
            "fmi2SetReal",
            "terminated",
        );
        // Getters stay available for diagnostics, reset brings it back.
        assert_eq!(inst.get_real(&[Var::TipPosition.vr()]).0, OK);
        assert_eq!((a.fmi2Reset)(inst.c), OK);
        assert_eq!(inst.initialize(), OK);
    }
}

#[test]
fn bad_arguments_are_refused_with_a_message() {
    let lib = Library::load();
    let (inst, log) = lib.instantiate("args");
    assert_eq!(inst.initialize(), OK);
    let msg = || log.last().unwrap().message;
    assert_eq!(inst.get_real(&[999]).0, ERROR);
    assert!(msg().contains("unknown value reference 999"), "{}", msg());
    assert_eq!(inst.get_integer(&[Var::L.vr()]).0, ERROR);
    assert!(msg().contains("L of type Real, not Integer"), "{}", msg());
    assert_eq!(inst.set_boolean(&[Var::TauIn.vr()], &[1]), ERROR);
    assert!(
        msg().contains("tau_in of type Real, not Boolean"),
        "{}",
        msg()
    );
    assert_eq!(inst.set_real(&[Var::TauIn.vr()], &[f64::NAN]), ERROR);
    assert!(
        msg().contains("tau_in") && msg().contains("NaN"),
        "{}",
        msg()
    );
    assert_eq!(inst.set_real(&[Var::TauIn.vr()], &[f64::INFINITY]), ERROR);
    unsafe {
        let a = inst.api();
        assert_eq!(
            (a.fmi2GetReal)(inst.c, std::ptr::null(), 2, std::ptr::null_mut()),
            ERROR
        );
        assert!(msg().contains("NULL"), "{}", msg());
        assert_eq!(
            (a.fmi2GetReal)(inst.c, std::ptr::null(), 0, std::ptr::null_mut()),
            OK,
            "n = 0 needs no arrays"
        );
        assert_eq!(
            (a.fmi2GetReal)(
                std::ptr::null_mut(),
                [Var::L.vr()].as_ptr(),
                1,
                [0.0].as_mut_ptr()
            ),
            ERROR
        );
        let vr = [Var::NModes.vr()];
        let mut s = [std::ptr::null::<std::ffi::c_char>()];
        assert_eq!(
            (a.fmi2GetString)(inst.c, vr.as_ptr(), 1, s.as_mut_ptr()),
            ERROR
        );
        assert!(msg().contains("not String"), "{}", msg());
    }
    for h in [0.0, -0.003, f64::NAN, f64::INFINITY] {
        assert_eq!(inst.do_step(0.0, h), ERROR);
        assert!(msg().contains("communicationStepSize"), "{}", msg());
    }
    assert_eq!(inst.do_step(0.5, 0.003), ERROR);
    assert!(
        msg().contains("does not match the instance time 0"),
        "{}",
        msg()
    );
    // None of that moved the instance.
    assert_eq!(inst.do_step(0.0, 0.003), OK);
    assert_eq!(inst.set_boolean(&[Var::ControlEnabled.vr()], &[2]), ERROR);
    assert!(msg().contains("not fmi2True"), "{}", msg());
}

#[test]
fn bad_parameters_are_refused_when_they_take_effect_and_reset_recovers() {
    let lib = Library::load();
    // Every range of the interface contract, with NaN and infinities.
    let cases: [(u32, f64, &str); 19] = [
        (Var::L.vr(), -1.0, "parameter L = -1"),
        (Var::L.vr(), 0.0, "parameter L = 0"),
        (Var::L.vr(), f64::NAN, "parameter L = NaN"),
        (Var::Ei.vr(), 0.0, "parameter EI = 0"),
        (Var::Ei.vr(), f64::INFINITY, "parameter EI = inf"),
        (Var::Rho.vr(), f64::NAN, "parameter rho = NaN"),
        (Var::Rho.vr(), -0.27, "parameter rho = -0.27"),
        (Var::TipMass.vr(), -0.1, "parameter tip_mass = -0.1"),
        (Var::HubInertia.vr(), -1.0, "parameter hub_inertia = -1"),
        (
            Var::HubInertia.vr(),
            f64::NEG_INFINITY,
            "parameter hub_inertia = -inf",
        ),
        (Var::Zeta.vr(), -0.01, "parameter zeta = -0.01"),
        (Var::Zeta.vr(), 1.0, "parameter zeta = 1"),
        (Var::ZetaC.vr(), 1.0, "parameter zeta_c = 1"),
        (Var::ZetaC.vr(), 0.0, "parameter zeta_c = 0"),
        (Var::OmegaR.vr(), 0.0, "parameter omega_r = 0"),
        (Var::OmegaR.vr(), f64::INFINITY, "parameter omega_r = inf"),
        (Var::HubDamping.vr(), -0.5, "parameter hub_damping = -0.5"),
        (
            Var::HubDamping.vr(),
            f64::NAN,
            "parameter hub_damping = NaN",
        ),
        (
            Var::AccelerometerBandwidth.vr(),
            0.0,
            "parameter accelerometer_bandwidth = 0",
        ),
    ];
    for (vr, value, text) in cases {
        let (inst, log) = lib.instantiate("params");
        assert_eq!(inst.set_real(&[vr], &[value]), OK, "accepted when set");
        let status = inst.initialize();
        assert_eq!(status, ERROR);
        let r = log.last().unwrap();
        assert!(
            r.message.contains(text) && r.message.contains("allowed"),
            "{}",
            r.message
        );
        assert!(r.message.contains("fmi2ExitInitializationMode"));
        // Error state: only reset, free and getters.
        assert_eq!(inst.do_step(0.0, 0.1), ERROR);
        assert!(inst.last_log().unwrap().message.contains("state error"));
        assert_eq!(inst.get_real(&[vr]).0, OK, "getters for diagnostics");
        unsafe {
            assert_eq!((inst.api().fmi2Reset)(inst.c), OK);
        }
        assert_eq!(
            inst.get_real(&[vr]).0,
            ERROR,
            "instantiated again: no getters"
        );
        assert_eq!(inst.initialize(), OK, "defaults after reset");
    }
    for n in [0, 21, -5, i32::MAX] {
        let (inst, log) = lib.instantiate("modes");
        assert_eq!(inst.set_integer(&[Var::NModes.vr()], &[n]), OK);
        assert_eq!(inst.initialize(), ERROR);
        let m = log.last().unwrap().message;
        assert!(
            m.contains(&format!("n_modes = {n}")) && m.contains("1 <= n_modes <= 20"),
            "{m}"
        );
    }
}

#[test]
fn every_declared_variable_answers_in_every_state_where_it_may_be_read() {
    let lib = Library::load();
    let table = flexible_beam::variables::table();
    let reals: Vec<u32> = table
        .info()
        .variables
        .iter()
        .filter(|v| v.scalar_type == fmi_core::ScalarType::Float64)
        .map(|v| v.value_reference)
        .collect();
    // omega[2] of a one-mode model: the mode is not in the model and reads 0
    // (as its description says), so an importer that records every variable
    // is not stopped.
    let (inst, log) = lib.instantiate("omega2");
    assert_eq!(inst.set_integer(&[Var::NModes.vr()], &[1]), OK);
    unsafe {
        assert_eq!(
            (inst.api().fmi2SetupExperiment)(inst.c, 0, 0.0, 0.0, 0, 0.0),
            OK
        );
        assert_eq!((inst.api().fmi2EnterInitializationMode)(inst.c), OK);
    }
    let (s, w) = inst.get_real(&[Var::Omega.vr(), (Var::Omega.vr() + 1)]);
    assert_eq!(s, OK, "{:?}", log.last());
    assert!(w[0] > 4.0 && w[1] == 0.0, "{w:?}");
    for stage in ["initializationMode", "stepComplete", "terminated"] {
        match stage {
            "stepComplete" => unsafe {
                assert_eq!((inst.api().fmi2ExitInitializationMode)(inst.c), OK);
                assert_eq!(inst.do_step(0.0, 0.01), OK);
            },
            "terminated" => unsafe {
                assert_eq!((inst.api().fmi2Terminate)(inst.c), OK);
            },
            _ => {}
        }
        let (s, v) = inst.get_real(&reals);
        assert_eq!(s, OK, "{stage}: {:?}", log.last());
        assert!(v.iter().all(|x| x.is_finite()), "{stage}: {v:?}");
        assert_eq!(inst.get_integer(&[Var::NModes.vr()]), (OK, vec![1]));
        assert_eq!(inst.get_boolean(&[Var::ControlEnabled.vr()]), (OK, vec![0]));
    }
    // In the error state after parameters that do not build, values are for
    // debugging only (condition 7 of the standard's table): the parameters as
    // set, computed variables NaN.
    let (bad, _log) = lib.instantiate("bad");
    assert_eq!(bad.set_real(&[Var::L.vr()], &[-1.0]), OK);
    assert_eq!(bad.initialize(), ERROR);
    let (s, v) = bad.get_real(&reals);
    assert_eq!(s, OK);
    assert_eq!(v[0], -1.0, "L as set");
    let omega = reals.iter().position(|&vr| vr == Var::Omega.vr()).unwrap();
    assert!(v[omega].is_nan());
}

#[test]
fn the_logger_gets_the_environment_the_instance_name_and_a_percent_s_format() {
    let lib = Library::load();
    let (inst, log) = lib.instantiate("logged instance");
    assert_eq!(inst.get_real(&[Var::L.vr()]).0, ERROR);
    let r = log.last().unwrap();
    assert_eq!(r.format, "%s");
    assert_eq!(r.instance, "logged instance");
    assert_eq!(r.env, &*log as *const _ as usize);
    assert_eq!(r.category, "logStatusError");
    // A message with printf directives arrives verbatim.
    assert_eq!(inst.set_real(&[Var::TauIn.vr()], &[f64::NAN]), ERROR);
    let (inst2, log2) = lib.instantiate("%s%n%d");
    assert_eq!(inst2.get_real(&[Var::L.vr()]).0, ERROR);
    assert_eq!(log2.last().unwrap().instance, "%s%n%d");
    // Debug logging: unknown categories refused, known ones switch tracing on.
    unsafe {
        let bad = [c"noSuchCategory".as_ptr()];
        assert_eq!(
            (inst.api().fmi2SetDebugLogging)(inst.c, 1, 1, bad.as_ptr()),
            ERROR
        );
        assert!(log.last().unwrap().message.contains("noSuchCategory"));
        let good = [c"logCalls".as_ptr()];
        assert_eq!(
            (inst.api().fmi2SetDebugLogging)(inst.c, 1, 1, good.as_ptr()),
            OK
        );
        assert_eq!(
            (inst.api().fmi2SetupExperiment)(inst.c, 0, 0.0, 0.0, 0, 0.0),
            OK
        );
        assert_eq!(log.last().unwrap().category, "logCalls");
    }
}

#[test]
fn instances_are_independent() {
    let lib = Library::load();
    let (a, _la) = lib.instantiate("a");
    let (b, _lb) = lib.instantiate("b");
    assert_eq!(b.set_real(&[Var::TipMass.vr()], &[1.0]), OK);
    assert_eq!(a.initialize(), OK);
    assert_eq!(b.initialize(), OK);
    assert_eq!(a.set_real(&[Var::TauIn.vr()], &[0.1]), OK);
    assert_eq!(b.set_real(&[Var::TauIn.vr()], &[0.1]), OK);
    for k in 0..10 {
        assert_eq!(a.do_step(f64::from(k) * 0.01, 0.01), OK);
    }
    assert_eq!(b.do_step(0.0, 0.1), OK);
    let (_, wa) = a.get_real(&[Var::Omega.vr()]);
    let (_, wb) = b.get_real(&[Var::Omega.vr()]);
    assert!(wb[0] < wa[0], "the tip mass lowers only b's frequency");
    let (_, ya) = a.get_real(&[Var::TipPosition.vr()]);
    let (_, yb) = b.get_real(&[Var::TipPosition.vr()]);
    assert_ne!(ya, yb);
}

#[test]
fn optional_functions_and_status_queries() {
    let lib = Library::load();
    let (inst, log) = lib.instantiate("optional");
    assert_eq!(inst.initialize(), OK);
    let a = inst.api();
    unsafe {
        // fmi2CancelStep is allowed only in stepInProgress, which a
        // synchronous step never enters.
        assert_eq!((a.fmi2CancelStep)(inst.c), ERROR);
        assert!(log
            .last()
            .unwrap()
            .message
            .contains("fmi2CancelStep: illegal call sequence: not allowed in state stepComplete (allowed in: stepInProgress)"));
        assert_eq!(
            (a.fmi2SetRealInputDerivatives)(
                inst.c,
                std::ptr::null(),
                0,
                std::ptr::null(),
                std::ptr::null()
            ),
            ERROR
        );
        assert!(log
            .last()
            .unwrap()
            .message
            .contains("fmi2SetRealInputDerivatives: not supported: the model description declares canInterpolateInputs=\"false\""));
        assert_eq!(
            (a.fmi2GetRealOutputDerivatives)(
                inst.c,
                std::ptr::null(),
                0,
                std::ptr::null(),
                std::ptr::null_mut()
            ),
            ERROR
        );

        assert_eq!(inst.do_step(0.0, 0.25), OK);
        let mut t = 0.0;
        assert_eq!((a.fmi2GetRealStatus)(inst.c, 2, &mut t), OK);
        assert_eq!(t, 0.25, "fmi2LastSuccessfulTime");
        let mut b = -1;
        assert_eq!((a.fmi2GetBooleanStatus)(inst.c, 3, &mut b), OK);
        assert_eq!(b, 0, "fmi2Terminated: the model never asks to stop");
        // Status the slave cannot give: fmi2Discard (FMI 2.0 section 2.1.3),
        // with the reason under logStatusDiscard; nothing changes.
        let discarded = |status: c_int, function: &str, kind: &str| {
            assert_eq!(status, DISCARD, "{function}({kind})");
            let r = log.last().unwrap();
            assert_eq!(
                (r.status, r.category.as_str()),
                (DISCARD, "logStatusDiscard")
            );
            assert!(
                r.message.contains(function) && r.message.contains(kind),
                "{}",
                r.message
            );
        };
        discarded(
            (a.fmi2GetRealStatus)(inst.c, 0, &mut t),
            "fmi2GetRealStatus",
            "fmi2DoStepStatus",
        );
        discarded(
            (a.fmi2GetRealStatus)(inst.c, 3, &mut t),
            "fmi2GetRealStatus",
            "fmi2Terminated",
        );
        discarded(
            (a.fmi2GetBooleanStatus)(inst.c, 2, &mut b),
            "fmi2GetBooleanStatus",
            "fmi2LastSuccessfulTime",
        );
        let mut s = 0;
        for kind in 0..4 {
            let name = [
                "fmi2DoStepStatus",
                "fmi2PendingStatus",
                "fmi2LastSuccessfulTime",
                "fmi2Terminated",
            ][kind as usize];
            discarded(
                (a.fmi2GetStatus)(inst.c, kind, &mut s),
                "fmi2GetStatus",
                name,
            );
            discarded(
                (a.fmi2GetIntegerStatus)(inst.c, kind, &mut s),
                "fmi2GetIntegerStatus",
                name,
            );
            let mut text = std::ptr::null();
            discarded(
                (a.fmi2GetStringStatus)(inst.c, kind, &mut text),
                "fmi2GetStringStatus",
                name,
            );
        }
        // A value that is no fmi2StatusKind is a bad argument.
        assert_eq!((a.fmi2GetRealStatus)(inst.c, 7, &mut t), ERROR);
        assert!(log
            .last()
            .unwrap()
            .message
            .contains("7 is not an fmi2StatusKind"));
        assert_eq!(inst.do_step(0.25, 0.25), OK, "nothing changed");
    }
}

#[test]
fn a_step_past_the_stop_time_is_an_error_and_a_stored_state_leads_on() {
    let lib = Library::load();
    let (inst, log) = lib.instantiate("stop");
    let a = inst.api();
    assert_eq!(inst.set_real(&[Var::TauIn.vr()], &[0.1]), OK);
    unsafe {
        assert_eq!((a.fmi2SetupExperiment)(inst.c, 0, 0.0, 0.0, 1, 0.3), OK);
        assert_eq!((a.fmi2EnterInitializationMode)(inst.c), OK);
        assert_eq!((a.fmi2ExitInitializationMode)(inst.c), OK);
    }
    // Up to the stop time exactly, and by the rounding of a master's last
    // point (fmpy's math.isclose, 1e-9 relative).
    assert_eq!(inst.do_step(0.0, 0.1), OK);
    let (_, saved) = inst.get_state();
    assert_eq!(inst.do_step(0.1, 0.2 + 1e-10), OK, "{:?}", log.last());
    assert_eq!(inst.set_state(saved.ptr), OK);
    let (_, expected) = {
        assert_eq!(inst.do_step(0.1, 0.15), OK);
        inst.get_real(&OUTPUTS)
    };
    assert_eq!(inst.set_state(saved.ptr), OK);
    // Past it: fmi2Error as FMI 2.0 section 2.1.6 requires, and the state
    // machine's error state ...
    assert_eq!(inst.do_step(0.1, 0.25), ERROR);
    let m = log.last().unwrap().message;
    assert!(
        m.contains("fmi2DoStep") && m.contains("past stopTime = 0.3") && m.contains("ends at 0.35"),
        "{m}"
    );
    assert_eq!(inst.do_step(0.1, 0.15), ERROR);
    assert!(log.last().unwrap().message.contains("state error"));
    // ... from which a state stored before restarts the run (section 2.1.3).
    assert_eq!(inst.set_state(saved.ptr), OK);
    assert_eq!(inst.do_step(0.1, 0.15), OK);
    assert_eq!(inst.get_real(&OUTPUTS).1, expected);
}

#[test]
fn a_step_the_model_cannot_compute_is_discarded_and_changes_nothing() {
    let lib = Library::load();
    let (inst, log) = lib.instantiate("discard");
    let a = inst.api();
    assert_eq!(inst.initialize(), OK);
    assert_eq!(inst.set_real(&[Var::TauIn.vr()], &[0.1]), OK);
    assert_eq!(inst.do_step(0.0, 0.1), OK);
    let (_, saved) = inst.get_state();
    let (_, before) = inst.get_real(&OUTPUTS);
    // A h beyond 1e19, and a huge input that would overflow the state.
    for (h, u, why) in [
        (1e30, 0.1, "A h stays below 1e19"),
        (100.0, f64::MAX, "overflow"),
    ] {
        assert_eq!(inst.set_real(&[Var::TauIn.vr()], &[u]), OK);
        assert_eq!(inst.do_step(0.1, h), DISCARD);
        let r = log.last().unwrap();
        assert_eq!(
            (r.status, r.category.as_str()),
            (DISCARD, "logStatusDiscard")
        );
        assert!(
            r.message.contains("fmi2DoStep")
                && r.message.contains(why)
                && r.message.contains("stepFailed"),
            "{}",
            r.message
        );
        unsafe {
            // stepFailed: the last successful time is the step's start, the
            // values are those before the step, no further step is allowed.
            let mut t = 0.0;
            assert_eq!((a.fmi2GetRealStatus)(inst.c, 2, &mut t), OK);
            assert_eq!(t, 0.1);
            let mut terminated = -1;
            assert_eq!((a.fmi2GetBooleanStatus)(inst.c, 3, &mut terminated), OK);
            assert_eq!(terminated, 0);
        }
        assert_eq!(
            inst.set_real(&[Var::TauIn.vr()], &[0.1]),
            ERROR,
            "no setters in stepFailed"
        );
        let (_, now) = inst.get_real(&OUTPUTS);
        assert_eq!(now[..4], before[..4], "the state did not move");
        assert_eq!(inst.do_step(0.1, 0.1), ERROR);
        assert!(log.last().unwrap().message.contains("state stepFailed"));
        // The master restores a state and goes on.
        assert_eq!(inst.set_state(saved.ptr), OK);
        assert_eq!(inst.do_step(0.1, 0.1), OK);
        assert_eq!(inst.set_state(saved.ptr), OK);
    }
    // Or it terminates and reads the values at the last successful time.
    assert_eq!(inst.set_real(&[Var::TauIn.vr()], &[f64::MAX]), OK);
    assert_eq!(inst.do_step(0.1, 100.0), DISCARD);
    unsafe { assert_eq!((a.fmi2Terminate)(inst.c), OK) };
    let (s, y) = inst.get_real(&OUTPUTS);
    assert_eq!(y[..4], before[..4]);
    // Under that torque every output is finite: the moments see a fraction
    // of it, the accelerometer's reading only through its filter's state
    // (an output that overflows is discarded by name: model_exchange.rs).
    assert_eq!(s, OK, "{:?}", log.last());
    assert!(y.iter().all(|v| v.is_finite()), "{y:?}");
}

#[test]
fn log_categories_passed_to_set_debug_logging_take_effect() {
    let lib = Library::load();
    let set = |inst: &fmu_tests::Instance, on: c_int, cats: &[&std::ffi::CStr]| unsafe {
        let ptrs: Vec<_> = cats.iter().map(|c| c.as_ptr()).collect();
        (inst.api().fmi2SetDebugLogging)(inst.c, on, ptrs.len(), ptrs.as_ptr())
    };
    let (inst, log) = lib.instantiate("categories");
    // loggingOn = false: the status categories are on, logCalls is off.
    assert_eq!(inst.initialize(), OK);
    assert!(log.records().is_empty(), "{:?}", log.records());
    assert_eq!(inst.get_real(&[999]).0, ERROR);
    assert_eq!(log.last().unwrap().category, "logStatusError");
    // logCalls on: every call is traced.
    log.clear();
    assert_eq!(set(&inst, 1, &[c"logCalls"]), OK);
    assert_eq!(inst.do_step(0.0, 0.1), OK);
    let r = log.last().unwrap();
    assert_eq!((r.category.as_str(), r.status), ("logCalls", OK));
    assert!(
        r.message.contains("fmi2DoStep: returned Ok"),
        "{}",
        r.message
    );
    // logStatusError off: a refused call is silent, but still refused.
    log.clear();
    assert_eq!(set(&inst, 0, &[c"logStatusError", c"logCalls"]), OK);
    assert_eq!(inst.get_real(&[999]).0, ERROR);
    assert!(log.records().is_empty(), "{:?}", log.records());
    // Discards have their own category.
    assert_eq!(inst.set_real(&[Var::TauIn.vr()], &[f64::MAX]), OK);
    assert_eq!(set(&inst, 0, &[c"logStatusDiscard"]), OK);
    assert_eq!(inst.do_step(0.1, 100.0), DISCARD);
    assert!(log.records().is_empty(), "{:?}", log.records());
    // No categories named: all of them.
    assert_eq!(set(&inst, 1, &[]), OK);
    assert_eq!(inst.get_real(&[999]).0, ERROR);
    assert!(log.records().iter().any(|r| r.category == "logStatusError"));
    assert!(log.records().iter().any(|r| r.category == "logCalls"));
    log.clear();
    assert_eq!(set(&inst, 0, &[]), OK);
    assert_eq!(inst.get_real(&[999]).0, ERROR);
    assert!(log.records().is_empty(), "{:?}", log.records());
    // An unknown category is refused and changes nothing (silently here:
    // every category is off).
    assert_eq!(set(&inst, 1, &[c"logCalls", c"noSuchCategory"]), ERROR);
    assert!(log.records().is_empty());
    // With loggingOn = true at instantiation, everything is logged.
    let (on, log_on) = lib.instantiate_logging("on");
    assert_eq!(on.initialize(), OK);
    assert!(log_on.records().iter().all(|r| r.category == "logCalls"));
    assert!(!log_on.records().is_empty());
}

#[test]
fn the_basis_is_an_enumeration_whose_items_alone_are_accepted() {
    let lib = Library::load();
    let (inst, log) = lib.instantiate("basis");
    for bad in [0, 4, -1] {
        assert_eq!(inst.set_integer(&[Var::Basis.vr()], &[bad]), ERROR);
        let m = log.last().unwrap().message;
        assert!(
            m.contains(&format!("basis = {bad} is not an item of Basis"))
                && m.contains("clamped_free (1), clamped_payload (2), system (3)"),
            "{m}"
        );
    }
    // Refused with nothing changed: the default, the free system's modes (item 3).
    unsafe {
        assert_eq!(
            (inst.api().fmi2SetupExperiment)(inst.c, 0, 0.0, 0.0, 0, 0.0),
            OK
        );
        assert_eq!((inst.api().fmi2EnterInitializationMode)(inst.c), OK);
    }
    assert_eq!(inst.get_integer(&[Var::Basis.vr()]), (OK, vec![3]));
    // Each item gives its own model.
    let omega = |basis: i32| {
        let (i, _l) = lib.instantiate("omega");
        assert_eq!(
            i.set_real(&[Var::TipMass.vr(), Var::HubInertia.vr()], &[0.5, 2.0]),
            OK
        );
        assert_eq!(
            i.set_integer(&[Var::NModes.vr(), Var::Basis.vr()], &[4, basis]),
            OK
        );
        assert_eq!(i.initialize(), OK);
        i.get_real(&[Var::Omega.vr()]).1[0]
    };
    let exact = beam::exact_frequencies(
        &Parameters {
            tip_mass: 0.5,
            hub_inertia: 2.0,
            ..beam::Parameters::RECOMMENDED
        },
        1,
    )
    .unwrap()[0];
    let (free, payload) = (omega(1), omega(2));
    // 2.8e-4 and 1.3e-6 relative above the exact beam's (beam/tests/basis.rs).
    assert!((free - exact) / exact > 2e-4 && (payload - exact) / exact < 2e-6);
    assert!(payload > exact);
}
