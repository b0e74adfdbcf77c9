//! The FMI 3.0 entry points through the C ABI, as an importer calls them:
//! every function of the standard's header is exported; every probed
//! function in every reachable state against the "Allowed Function Calls"
//! of FMI 3.0.2 sections 2.3, 3.2 and 4.2 (transcribed below per state, as
//! the standard lists them, not from the layer's table); what an fmi3Error
//! does to the state; FMU states continuing bit for bit; threads; a seeded
//! fuzzer.

use std::ffi::c_void;

use fmu_tests::harness3::{Instance3, Kind, Library3, DISCARD, ERROR, OK};
use fmu_tests::{BEAM_CONTROLLER, FLEXIBLE_BEAM};

/// Every function of fmi3Functions.h (FMI 3.0.2), as the header declares them.
const HEADER: [&str; 75] = [
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3ActivateModelPartition",
];

#[test]
fn every_function_of_the_header_is_exported_by_both_libraries() {
    for model in [&FLEXIBLE_BEAM, &BEAM_CONTROLLER] {
        let lib = Library3::load(model);
        for name in HEADER {
            let symbol = format!("{name}\0");
            // SAFETY: only looking the symbol up.
            let found = unsafe { lib.lib.get::<*const c_void>(symbol.as_bytes()) };
            assert!(found.is_ok(), "{name} missing from {}", model.stem);
        }
        // SAFETY: fmi3GetVersion takes nothing and returns a static string.
        let version = unsafe { std::ffi::CStr::from_ptr((lib.api.fmi3GetVersion)()) };
        assert_eq!(version.to_str().unwrap(), "3.0");
    }
}

/// The states this layer reaches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum S {
    Instantiated,
    Configuration,
    Initialization,
    Event,
    Step,
    ContinuousTime,
    Terminated,
}

/// The probed functions, each called with valid arguments for FlexibleBeam
/// with 2 modes (6 continuous states).
const PROBES: [&str; 27] = [
    "fmi3SetDebugLogging",
    "fmi3Reset",
    "fmi3GetFMUState",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3GetFloat64",
    "fmi3SetFloat64",
    "fmi3GetNumberOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetEventIndicators",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3CompletedIntegratorStep",
    "fmi3DoStep",
    "fmi3GetOutputDerivatives",
];

/// FMU State Settable (section 2.3.1): in every state.
const SETTABLE: [&str; 3] = ["fmi3SetDebugLogging", "fmi3Reset", "fmi3GetFMUState"];

/// The standard's "Allowed Function Calls" of `state` for `kind`, among the
/// probes (besides [`SETTABLE`]). Where a function "is not allowed in
/// Co-Simulation", or needs what the FMU does not declare, it is left out
/// with the reason.
fn allowed(kind: Kind, state: S) -> Vec<&'static str> {
    let me = kind == Kind::ModelExchange;
    let mut calls: Vec<&'static str> = match state {
        // Section 2.3.2.
        S::Instantiated => {
            let mut c = vec![
                "fmi3SetFloat64",
                "fmi3GetFloat64",
                "fmi3EnterConfigurationMode",
                "fmi3EnterInitializationMode",
            ];
            if me {
                c.extend([
                    "fmi3GetNumberOfContinuousStates",
                    "fmi3GetNumberOfEventIndicators",
                ]);
            }
            c
        }
        // Section 2.3.8.
        S::Configuration => vec!["fmi3SetFloat64", "fmi3ExitConfigurationMode"],
        // Section 2.3.3 (the clock functions are not probed).
        S::Initialization => {
            let mut c = vec![
                "fmi3SetFloat64",
                "fmi3GetFloat64",
                "fmi3GetDirectionalDerivative",
                "fmi3GetAdjointDerivative",
                "fmi3ExitInitializationMode",
            ];
            if me {
                c.extend([
                    "fmi3GetContinuousStateDerivatives",
                    "fmi3GetContinuousStates",
                    "fmi3GetNominalsOfContinuousStates",
                    "fmi3GetEventIndicators",
                ]);
            }
            c
        }
        // Section 2.3.5 with the super state Initialized (2.3.4:
        // fmi3GetNominalsOfContinuousStates, fmi3Terminate).
        // fmi3EnterConfigurationMode (to Reconfiguration Mode) needs a
        // tunable structural parameter, which the FMU has not: left out.
        S::Event => vec![
            "fmi3SetFloat64",
            "fmi3GetFloat64",
            "fmi3GetDirectionalDerivative",
            "fmi3GetAdjointDerivative",
            "fmi3GetContinuousStates",
            "fmi3GetContinuousStateDerivatives",
            "fmi3GetEventIndicators",
            "fmi3GetNumberOfContinuousStates",
            "fmi3GetNumberOfEventIndicators",
            "fmi3EvaluateDiscreteStates",
            "fmi3UpdateDiscreteStates",
            "fmi3EnterContinuousTimeMode",
            "fmi3GetNominalsOfContinuousStates",
            "fmi3Terminate",
        ],
        // Section 3.2.1 with Initialized; the derivatives: section 2.2.11
        // defines their unknowns in Continuous-Time Mode.
        S::ContinuousTime => vec![
            "fmi3SetTime",
            "fmi3SetFloat64",
            "fmi3GetFloat64",
            "fmi3SetContinuousStates",
            "fmi3GetContinuousStates",
            "fmi3GetContinuousStateDerivatives",
            "fmi3GetEventIndicators",
            "fmi3CompletedIntegratorStep",
            "fmi3EnterEventMode",
            "fmi3GetNominalsOfContinuousStates",
            "fmi3Terminate",
            "fmi3GetDirectionalDerivative",
            "fmi3GetAdjointDerivative",
        ],
        // Section 4.2.1 with Initialized. fmi3EnterEventMode needs
        // eventModeUsed (FlexibleBeam has no Event Mode in Co-Simulation),
        // fmi3EnterConfigurationMode a tunable structural parameter: left out.
        S::Step => vec![
            "fmi3SetFloat64",
            "fmi3GetFloat64",
            "fmi3GetOutputDerivatives",
            "fmi3GetDirectionalDerivative",
            "fmi3GetAdjointDerivative",
            "fmi3DoStep",
            "fmi3Terminate",
        ],
        // Section 2.3.10.
        S::Terminated => {
            let mut c = vec![
                "fmi3GetFloat64",
                "fmi3GetDirectionalDerivative",
                "fmi3GetAdjointDerivative",
            ];
            if me {
                c.extend([
                    "fmi3GetContinuousStateDerivatives",
                    "fmi3GetContinuousStates",
                    "fmi3GetNominalsOfContinuousStates",
                    "fmi3GetEventIndicators",
                ]);
            } else {
                c.push("fmi3GetOutputDerivatives");
            }
            c
        }
    };
    // One leniency, documented in the layer's calling sequence: the two
    // counts are answered in every Model Exchange state (the lists name
    // Instantiated and Event Mode only; the Reference-FMUs answer them
    // anywhere, and fmusim calls them in Continuous-Time Mode).
    if me {
        for count in [
            "fmi3GetNumberOfContinuousStates",
            "fmi3GetNumberOfEventIndicators",
        ] {
            if !calls.contains(&count) {
                calls.push(count);
            }
        }
    }
    calls.extend(SETTABLE);
    calls
}

/// A fresh instance driven into `state`.
fn reach(lib: &Library3, kind: Kind, state: S) -> (Instance3<'_>, Box<fmu_tests::harness3::Log3>) {
    let (inst, log) = lib.instantiate(kind);
    let api = inst.api();
    // SAFETY: a live instance.
    unsafe {
        match state {
            S::Instantiated => {}
            S::Configuration => assert_eq!((api.fmi3EnterConfigurationMode)(inst.c), OK),
            S::Initialization => {
                assert_eq!(
                    (api.fmi3EnterInitializationMode)(inst.c, 0, 0.0, 0.0, 0, 0.0),
                    OK
                )
            }
            S::Event | S::Step => assert_eq!(inst.initialize(), OK),
            S::ContinuousTime => {
                assert_eq!(inst.initialize(), OK);
                assert_eq!((api.fmi3EnterContinuousTimeMode)(inst.c), OK);
            }
            S::Terminated => {
                assert_eq!(inst.initialize(), OK);
                assert_eq!((api.fmi3Terminate)(inst.c), OK);
            }
        }
    }
    log.clear();
    (inst, log)
}

/// Calls `name` with valid arguments; returns its status.
fn probe(inst: &Instance3<'_>, name: &str) -> i32 {
    let api = inst.api();
    let c = inst.c;
    let lib = inst.lib;
    let (mut x, mut n) = ([0.0f64; 6], 0usize);
    let (mut b1, mut b2, mut b3, mut b4, mut b5, mut t) = (0u8, 0u8, 0u8, 0u8, 0u8, 0.0f64);
    let states = [
        lib.vr("theta"),
        lib.vr("q"),
        lib.vr("q_dot"),
        lib.vr("theta_dot"),
        lib.vr("tip_acceleration"),
        lib.vr("der(tip_acceleration)"),
    ];
    let tip = [lib.vr("tip_position")];
    let tau = [lib.vr("tau_in")];
    // SAFETY: valid arguments of their documented sizes.
    unsafe {
        match name {
            "fmi3SetDebugLogging" => (api.fmi3SetDebugLogging)(c, 1, 0, std::ptr::null()),
            "fmi3Reset" => (api.fmi3Reset)(c),
            "fmi3GetFMUState" => {
                let mut s = std::ptr::null_mut();
                let status = (api.fmi3GetFMUState)(c, &mut s);
                if !s.is_null() {
                    assert_eq!((api.fmi3FreeFMUState)(c, &mut s), OK);
                }
                status
            }
            "fmi3EnterConfigurationMode" => (api.fmi3EnterConfigurationMode)(c),
            "fmi3ExitConfigurationMode" => (api.fmi3ExitConfigurationMode)(c),
            "fmi3EnterInitializationMode" => {
                (api.fmi3EnterInitializationMode)(c, 0, 0.0, 0.0, 0, 0.0)
            }
            "fmi3ExitInitializationMode" => (api.fmi3ExitInitializationMode)(c),
            "fmi3GetFloat64" => (api.fmi3GetFloat64)(c, tip.as_ptr(), 1, x.as_mut_ptr(), 1),
            "fmi3SetFloat64" => (api.fmi3SetFloat64)(c, tau.as_ptr(), 1, [0.1].as_ptr(), 1),
            "fmi3GetNumberOfContinuousStates" => (api.fmi3GetNumberOfContinuousStates)(c, &mut n),
            "fmi3GetNumberOfEventIndicators" => (api.fmi3GetNumberOfEventIndicators)(c, &mut n),
            "fmi3GetContinuousStates" => (api.fmi3GetContinuousStates)(c, x.as_mut_ptr(), 6),
            "fmi3GetContinuousStateDerivatives" => {
                (api.fmi3GetContinuousStateDerivatives)(c, x.as_mut_ptr(), 6)
            }
            "fmi3GetNominalsOfContinuousStates" => {
                (api.fmi3GetNominalsOfContinuousStates)(c, x.as_mut_ptr(), 6)
            }
            "fmi3GetEventIndicators" => (api.fmi3GetEventIndicators)(c, x.as_mut_ptr(), 0),
            "fmi3GetDirectionalDerivative" => (api.fmi3GetDirectionalDerivative)(
                c,
                tip.as_ptr(),
                1,
                tau.as_ptr(),
                1,
                [1.0].as_ptr(),
                1,
                x.as_mut_ptr(),
                1,
            ),
            "fmi3GetAdjointDerivative" => (api.fmi3GetAdjointDerivative)(
                c,
                tip.as_ptr(),
                1,
                tau.as_ptr(),
                1,
                [1.0].as_ptr(),
                1,
                x.as_mut_ptr(),
                1,
            ),
            "fmi3EvaluateDiscreteStates" => (api.fmi3EvaluateDiscreteStates)(c),
            "fmi3UpdateDiscreteStates" => (api.fmi3UpdateDiscreteStates)(
                c, &mut b1, &mut b2, &mut b3, &mut b4, &mut b5, &mut t,
            ),
            "fmi3EnterContinuousTimeMode" => (api.fmi3EnterContinuousTimeMode)(c),
            "fmi3EnterEventMode" => (api.fmi3EnterEventMode)(c),
            "fmi3Terminate" => (api.fmi3Terminate)(c),
            "fmi3SetTime" => (api.fmi3SetTime)(c, 0.0),
            "fmi3SetContinuousStates" => (api.fmi3SetContinuousStates)(c, [0.0; 6].as_ptr(), 6),
            "fmi3CompletedIntegratorStep" => {
                (api.fmi3CompletedIntegratorStep)(c, 1, &mut b1, &mut b2)
            }
            "fmi3DoStep" => (api.fmi3DoStep)(c, 0.0, 0.003, 1, &mut b1, &mut b2, &mut b3, &mut t),
            "fmi3GetOutputDerivatives" => {
                (api.fmi3GetOutputDerivatives)(c, tip.as_ptr(), 1, [1].as_ptr(), x.as_mut_ptr(), 1)
            }
            other => {
                let _ = states;
                panic!("no probe for {other}")
            }
        }
    }
}

#[test]
fn every_function_in_every_state_follows_the_standards_lists() {
    let lib = Library3::load(&FLEXIBLE_BEAM);
    for kind in [Kind::CoSimulation, Kind::ModelExchange] {
        let states: &[S] = match kind {
            Kind::CoSimulation => &[
                S::Instantiated,
                S::Configuration,
                S::Initialization,
                S::Step,
                S::Terminated,
            ],
            Kind::ModelExchange => &[
                S::Instantiated,
                S::Configuration,
                S::Initialization,
                S::Event,
                S::ContinuousTime,
                S::Terminated,
            ],
        };
        for &state in states {
            let allowed = allowed(kind, state);
            for name in PROBES {
                let (inst, log) = reach(&lib, kind, state);
                let status = probe(&inst, name);
                let out_of_sequence = log.contains("illegal call sequence");
                if allowed.contains(&name) {
                    assert!(
                        !out_of_sequence,
                        "{kind:?} {state:?}: {name} was refused as out of sequence: {:?}",
                        log.records()
                    );
                } else {
                    assert_eq!(status, ERROR, "{kind:?} {state:?}: {name} must be refused");
                    assert!(
                        out_of_sequence,
                        "{kind:?} {state:?}: {name}: {:?}",
                        log.records()
                    );
                    // Section 2.3.1: an fmi3Error moves the FMU to Terminated.
                    log.clear();
                    // SAFETY: a live instance.
                    unsafe { (inst.api().fmi3ExitConfigurationMode)(inst.c) };
                    assert!(
                        log.contains("in state Terminated"),
                        "{kind:?} {state:?} after {name}: {:?}",
                        log.records()
                    );
                }
            }
        }
    }
}

#[test]
fn an_error_terminates_and_reset_or_an_earlier_state_lead_on() {
    let lib = Library3::load(&FLEXIBLE_BEAM);
    let (inst, log) = lib.instantiate(Kind::CoSimulation);
    assert_eq!(inst.initialize(), OK);
    assert_eq!(inst.set_f64(&[lib.vr("tau_in")], &[0.1]), OK);
    let mut t = 0.0;
    for _ in 0..10 {
        assert_eq!(inst.do_step(t, 0.003).0, OK);
        t += 0.003;
    }
    let api = inst.api();
    let mut saved = std::ptr::null_mut();
    // SAFETY: a live instance.
    unsafe { assert_eq!((api.fmi3GetFMUState)(inst.c, &mut saved), OK) };
    let before = inst.serialized();
    // A communication point that is not the instance's time: fmi3Error, Terminated.
    assert_eq!(inst.do_step(t + 1.0, 0.003).0, ERROR);
    assert!(log.contains("does not match the instance time"));
    assert_eq!(inst.do_step(t, 0.003).0, ERROR);
    assert!(log.contains("not allowed in state Terminated"));
    // Values may still be read (for debugging).
    assert_eq!(inst.get_f64(&[lib.vr("theta")], 1).0, OK);
    // SAFETY: its own state.
    unsafe { assert_eq!((api.fmi3SetFMUState)(inst.c, saved), OK) };
    assert_eq!(inst.serialized(), before);
    assert_eq!(inst.do_step(t, 0.003).0, OK);
    // SAFETY: a live instance.
    unsafe {
        assert_eq!((api.fmi3FreeFMUState)(inst.c, &mut saved), OK);
        assert!(saved.is_null());
        assert_eq!((api.fmi3Reset)(inst.c), OK);
    }
    assert_eq!(inst.initialize(), OK);
    assert_eq!(inst.get_f64(&[lib.vr("theta")], 1), (OK, vec![0.0]));
}

#[test]
fn a_step_past_stop_time_is_an_error_and_a_discarded_step_changes_nothing() {
    let lib = Library3::load(&FLEXIBLE_BEAM);
    let (inst, log) = lib.instantiate(Kind::CoSimulation);
    let api = inst.api();
    // SAFETY: a live instance.
    unsafe {
        assert_eq!(
            (api.fmi3EnterInitializationMode)(inst.c, 0, 0.0, 0.0, 1, 0.01),
            OK
        );
        assert_eq!((api.fmi3ExitInitializationMode)(inst.c), OK);
    }
    // Up to the stop time exactly: 0.003 + 0.006 + 0.001.
    assert_eq!(inst.do_step(0.0, 0.003).0, OK);
    assert_eq!(inst.do_step(0.003, 0.006).0, OK);
    assert_eq!(inst.do_step(0.009, 0.001).0, OK);
    // Section 2.3.3: computing past stopTime is an fmi3Error.
    let (status, _) = inst.do_step(0.01, 0.003);
    assert_eq!(status, ERROR);
    assert!(log.contains("past stopTime = 0.01"), "{:?}", log.records());

    let (inst, log) = lib.instantiate(Kind::CoSimulation);
    assert_eq!(inst.initialize(), OK);
    assert_eq!(inst.do_step(0.0, 0.003).0, OK);
    assert_eq!(inst.set_f64(&[lib.vr("tau_in")], &[1e300]), OK);
    let before = inst.serialized();
    let (status, last) = inst.do_step(0.003, 1e6);
    assert_eq!(status, DISCARD);
    assert_eq!(last, 0.003, "lastSuccessfulTime is the step's start");
    assert!(log.contains("would overflow"));
    // Section 2.2.3: "the FMU is in the same state as before the call".
    assert_eq!(inst.serialized(), before);
    assert_eq!(inst.set_f64(&[lib.vr("tau_in")], &[0.1]), OK);
    assert_eq!(inst.do_step(0.003, 0.003).0, OK);
}

/// Outputs after `steps` steps of `h` with a jittered master clock.
fn run(inst: &Instance3<'_>, t0: f64, steps: usize, jitter: bool) -> (Vec<f64>, f64) {
    let lib = inst.lib;
    let outputs: Vec<u32> = ["tip_position", "tip_deflection", "theta", "root_moment"]
        .iter()
        .map(|n| lib.vr(n))
        .collect();
    let mut t = t0;
    let mut out = Vec::new();
    for i in 0..steps {
        // A master computing t_{k+1} from a running sum jitters h in the last bits.
        let next = if jitter {
            t + 0.003
        } else {
            t0 + (i + 1) as f64 * 0.003
        };
        assert_eq!(inst.do_step(t, next - t).0, OK);
        t = next;
        out.extend(inst.get_f64(&outputs, outputs.len()).1);
    }
    (out, t)
}

#[test]
fn a_deserialized_state_continues_bit_for_bit_with_jittered_steps() {
    let lib = Library3::load(&FLEXIBLE_BEAM);
    for kind_n in [2u64, 9] {
        let (inst, _log) = lib.instantiate(Kind::CoSimulation);
        assert_eq!(inst.configure_modes(kind_n), OK);
        assert_eq!(inst.set_bool(&[lib.vr("control_enabled")], &[true]), OK);
        assert_eq!(inst.initialize(), OK);
        assert_eq!(inst.set_f64(&[lib.vr("tau_in")], &[0.1]), OK);
        let (_, t) = run(&inst, 0.0, 37, true);
        let bytes = inst.serialized();
        let (first, _) = run(&inst, t, 200, true);
        let api = inst.api();
        let mut state = std::ptr::null_mut();
        // SAFETY: the bytes of the state, into a new state of this instance.
        unsafe {
            assert_eq!(
                (api.fmi3DeserializeFMUState)(inst.c, bytes.as_ptr(), bytes.len(), &mut state),
                OK
            );
            assert_eq!((api.fmi3SetFMUState)(inst.c, state), OK);
        }
        let (again, _) = run(&inst, t, 200, true);
        assert_eq!(first, again, "n_modes {kind_n}");
        // Corrupt bytes are refused with the reason, and the instance terminates.
        let mut bad = bytes.clone();
        bad[bytes.len() / 2] ^= 0x10;
        let mut other = std::ptr::null_mut();
        // SAFETY: as above.
        unsafe {
            assert_eq!(
                (api.fmi3DeserializeFMUState)(inst.c, bad.as_ptr(), bad.len(), &mut other),
                ERROR
            );
            assert!(other.is_null());
            // The instance frees the state it handed out when it is freed.
        }
    }
}

#[test]
fn an_fmi2_state_or_another_models_pointer_is_refused() {
    let lib = Library3::load(&FLEXIBLE_BEAM);
    let ctl = Library3::load(&BEAM_CONTROLLER);
    let (beam, log) = lib.instantiate(Kind::CoSimulation);
    let (controller, _) = ctl.instantiate(Kind::CoSimulation);
    // SAFETY: deliberately passing another FMU's instance: refused by its tag.
    unsafe {
        assert_eq!(
            (lib.api.fmi3EnterInitializationMode)(controller.c, 0, 0.0, 0.0, 0, 0.0),
            ERROR
        );
        assert_eq!((lib.api.fmi3Terminate)(std::ptr::null_mut()), ERROR);
    }
    // An FMI 2.0 serialized state of the same model: other magic bytes.
    let fmi2_bytes = {
        let lib2 = fmu_tests::Library::load();
        let (inst2, _) = lib2.instantiate("fmi2");
        assert_eq!(inst2.initialize(), 0);
        let (s, state) = inst2.get_state();
        assert_eq!(s, 0);
        inst2.serialize(state.ptr).expect("an FMI 2.0 state")
    };
    let mut state = std::ptr::null_mut();
    // SAFETY: bytes of their length.
    unsafe {
        let s = (beam.api().fmi3DeserializeFMUState)(
            beam.c,
            fmi2_bytes.as_ptr(),
            fmi2_bytes.len(),
            &mut state,
        );
        assert_eq!(s, ERROR);
    }
    assert!(log.contains("refused"), "{:?}", log.records());
}

#[test]
fn threads_run_instances_independently_and_bit_identically() {
    let lib = Library3::load(&FLEXIBLE_BEAM);
    let solo = {
        let (inst, _) = lib.instantiate_with(Kind::CoSimulation, false);
        assert_eq!(inst.configure_modes(5), OK);
        assert_eq!(inst.initialize(), OK);
        assert_eq!(inst.set_f64(&[lib.vr("tau_in")], &[0.1]), OK);
        run(&inst, 0.0, 300, false).0
    };
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..8)
            .map(|_| {
                scope.spawn(|| {
                    let (inst, _) = lib.instantiate_with(Kind::CoSimulation, false);
                    assert_eq!(inst.configure_modes(5), OK);
                    assert_eq!(inst.initialize(), OK);
                    assert_eq!(inst.set_f64(&[lib.vr("tau_in")], &[0.1]), OK);
                    run(&inst, 0.0, 300, false).0
                })
            })
            .collect();
        for h in handles {
            assert_eq!(h.join().unwrap(), solo);
        }
    });
}

#[test]
fn with_logging_off_the_logger_is_never_called() {
    let lib = Library3::load(&FLEXIBLE_BEAM);
    let (inst, log) = lib.instantiate_with(Kind::ModelExchange, false);
    assert_eq!(probe(&inst, "fmi3DoStep"), ERROR);
    assert!(
        log.records().is_empty(),
        "section 2.3.1: {:?}",
        log.records()
    );
    // fmi3SetDebugLogging turns it on.
    // SAFETY: a live instance.
    unsafe { assert_eq!((inst.api().fmi3Reset)(inst.c), OK) };
    assert_eq!(probe(&inst, "fmi3SetDebugLogging"), OK);
    assert_eq!(probe(&inst, "fmi3DoStep"), ERROR);
    assert!(
        log.contains("not available to a Model Exchange instance"),
        "{:?}",
        log.records()
    );
}

#[test]
fn the_structural_parameter_sizes_states_and_arrays() {
    let lib = Library3::load(&FLEXIBLE_BEAM);
    let (inst, log) = lib.instantiate(Kind::ModelExchange);
    let api = inst.api();
    let mut n = 0usize;
    // SAFETY: a live instance.
    unsafe {
        assert_eq!((api.fmi3GetNumberOfContinuousStates)(inst.c, &mut n), OK);
        assert_eq!(n, 8);
        assert_eq!(inst.configure_modes(20), OK);
        assert_eq!((api.fmi3GetNumberOfContinuousStates)(inst.c, &mut n), OK);
        assert_eq!(n, 44);
        // 0 and 21 are outside [1, 20].
        assert_eq!((api.fmi3EnterConfigurationMode)(inst.c), OK);
        assert_eq!(inst.set_u64(&[lib.vr("n_modes")], &[0]), ERROR);
        assert!(
            log.contains("0 is out of range: allowed 1 to 20"),
            "{:?}",
            log.records()
        );
    }
    // The refused value changed nothing: in Terminated, n_modes is 20 and
    // omega has 20 values, for debugging only (the model was not built: NaN).
    let (status, omega) = inst.get_f64(&[lib.vr("omega")], 20);
    assert_eq!(status, OK);
    assert!(omega.iter().all(|w| w.is_nan()));
}

#[test]
fn fuzzing_the_abi_never_crashes_and_statuses_are_valid() {
    let lib = Library3::load(&FLEXIBLE_BEAM);
    let seeds: u64 = std::env::var("FMI3_FUZZ_SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(40);
    let calls: usize = std::env::var("FMI3_FUZZ_CALLS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1500);
    for seed in 0..seeds {
        let mut rng = fastrand::Rng::with_seed(seed);
        let kind = if rng.bool() {
            Kind::CoSimulation
        } else {
            Kind::ModelExchange
        };
        let (inst, _log) = lib.instantiate_with(kind, rng.bool());
        let api = inst.api();
        let vr_count = lib.table.info().variables.len() as u32 + 2;
        for _ in 0..calls {
            let vrs: Vec<u32> = (0..rng.usize(0..4)).map(|_| rng.u32(0..vr_count)).collect();
            let n = rng.usize(0..50);
            let mut buf = vec![0.0f64; 64];
            let values: Vec<f64> = (0..64)
                .map(|_| match rng.u8(0..6) {
                    0 => f64::NAN,
                    1 => f64::INFINITY,
                    2 => rng.f64() * 1e300,
                    _ => rng.f64() * 2.0 - 1.0,
                })
                .collect();
            let ints: Vec<u64> = (0..64).map(|_| rng.u64(0..25)).collect();
            let (mut b1, mut b2, mut b3, mut t) = (0u8, 0u8, 0u8, 0.0f64);
            let mut count = 0usize;
            let h = [0.003, -1.0, 0.0, 1e6, f64::NAN, 1e-9][rng.usize(0..6)];
            // SAFETY: every array has at least `n` <= 64 elements.
            let status = unsafe {
                match rng.u8(0..18) {
                    0 => (api.fmi3EnterInitializationMode)(
                        inst.c,
                        rng.u8(0..2),
                        1e-6,
                        0.0,
                        rng.u8(0..2),
                        rng.f64() * 10.0,
                    ),
                    1 => (api.fmi3ExitInitializationMode)(inst.c),
                    2 => (api.fmi3GetFloat64)(inst.c, vrs.as_ptr(), vrs.len(), buf.as_mut_ptr(), n),
                    3 => (api.fmi3SetFloat64)(inst.c, vrs.as_ptr(), vrs.len(), values.as_ptr(), n),
                    4 => (api.fmi3SetUInt64)(inst.c, vrs.as_ptr(), vrs.len(), ints.as_ptr(), n),
                    5 => (api.fmi3EnterConfigurationMode)(inst.c),
                    6 => (api.fmi3ExitConfigurationMode)(inst.c),
                    7 => (api.fmi3DoStep)(
                        inst.c,
                        inst_time(rng.f64()),
                        h,
                        1,
                        &mut b1,
                        &mut b2,
                        &mut b3,
                        &mut t,
                    ),
                    8 => (api.fmi3Reset)(inst.c),
                    9 => (api.fmi3Terminate)(inst.c),
                    10 => (api.fmi3GetContinuousStates)(inst.c, buf.as_mut_ptr(), n),
                    11 => (api.fmi3SetContinuousStates)(inst.c, values.as_ptr(), n),
                    12 => (api.fmi3GetContinuousStateDerivatives)(inst.c, buf.as_mut_ptr(), n),
                    13 => (api.fmi3EnterContinuousTimeMode)(inst.c),
                    14 => (api.fmi3GetNumberOfContinuousStates)(inst.c, &mut count),
                    15 => (api.fmi3GetDirectionalDerivative)(
                        inst.c,
                        vrs.as_ptr(),
                        vrs.len(),
                        vrs.as_ptr(),
                        vrs.len(),
                        values.as_ptr(),
                        n,
                        buf.as_mut_ptr(),
                        rng.usize(0..50),
                    ),
                    16 => (api.fmi3GetAdjointDerivative)(
                        inst.c,
                        vrs.as_ptr(),
                        vrs.len(),
                        vrs.as_ptr(),
                        vrs.len(),
                        values.as_ptr(),
                        n,
                        buf.as_mut_ptr(),
                        rng.usize(0..50),
                    ),
                    _ => {
                        let bytes = inst.try_serialized();
                        match bytes {
                            Some(mut b) if !b.is_empty() => {
                                let i = rng.usize(0..b.len());
                                b[i] ^= rng.u8(0..=255);
                                let mut s = std::ptr::null_mut();
                                (api.fmi3DeserializeFMUState)(inst.c, b.as_ptr(), b.len(), &mut s)
                            }
                            _ => OK,
                        }
                    }
                }
            };
            assert!((0..=3).contains(&status), "seed {seed}: status {status}");
        }
    }
}

/// A communication point near the start (most fuzzed steps are out of time).
fn inst_time(u: f64) -> f64 {
    if u < 0.5 {
        0.0
    } else {
        u
    }
}

trait TrySerialized {
    fn try_serialized(&self) -> Option<Vec<u8>>;
}

impl TrySerialized for Instance3<'_> {
    /// The serialized state when the calls succeed (never in a way that panics).
    fn try_serialized(&self) -> Option<Vec<u8>> {
        let api = self.api();
        let mut state = std::ptr::null_mut();
        // SAFETY: a live instance and its own state.
        unsafe {
            if (api.fmi3GetFMUState)(self.c, &mut state) != OK {
                return None;
            }
            let mut size = 0usize;
            let mut bytes = Vec::new();
            if (api.fmi3SerializedFMUStateSize)(self.c, state, &mut size) == OK {
                bytes = vec![0u8; size];
                if (api.fmi3SerializeFMUState)(self.c, state, bytes.as_mut_ptr(), size) != OK {
                    bytes.clear();
                }
            }
            (api.fmi3FreeFMUState)(self.c, &mut state);
            Some(bytes)
        }
    }
}

#[test]
fn lifecycles_with_outstanding_fmu_states() {
    // Under tests/valgrind.sh: fmi3FreeInstance frees the states the
    // instance handed out and the importer did not free; nothing leaks.
    let lib = Library3::load(&FLEXIBLE_BEAM);
    let cycles: usize = std::env::var("CYCLES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2000);
    for k in 0..cycles / 10 {
        let kind = if k % 2 == 0 {
            Kind::CoSimulation
        } else {
            Kind::ModelExchange
        };
        let (inst, _log) = lib.instantiate_with(kind, false);
        assert_eq!(inst.configure_modes(1 + (k as u64 % 20)), OK);
        assert_eq!(inst.initialize(), OK);
        let mut state = std::ptr::null_mut();
        // SAFETY: a live instance; the state is left to fmi3FreeInstance.
        unsafe { assert_eq!((inst.api().fmi3GetFMUState)(inst.c, &mut state), OK) };
        assert!(!state.is_null());
    }
}

/// fmusim's Model Exchange run (the Reference-FMUs' simulator, forward
/// Euler), call by call: after the initial event iteration it enters
/// Continuous-Time Mode and only then asks for the two counts; then it
/// integrates with the state getters and setters. Every call must succeed.
#[test]
fn fmusims_model_exchange_call_sequence_runs_through() {
    let lib = Library3::load(&FLEXIBLE_BEAM);
    let (inst, log) = lib.instantiate(Kind::ModelExchange);
    let api = inst.api();
    let tau = [lib.vr("tau_in")];
    let tip = [lib.vr("tip_position")];
    let (mut update, mut terminate, mut nominals, mut values, mut defined, mut next) =
        (1u8, 0u8, 0u8, 0u8, 0u8, 0.0f64);
    // SAFETY: a live instance; arrays of their sizes.
    unsafe {
        assert_eq!(inst.set_f64(&tau, &[0.1]), OK);
        assert_eq!(
            (api.fmi3EnterInitializationMode)(inst.c, 0, 0.0, 0.0, 1, 0.5),
            OK
        );
        assert_eq!((api.fmi3ExitInitializationMode)(inst.c), OK);
        while update != 0 {
            assert_eq!(
                (api.fmi3UpdateDiscreteStates)(
                    inst.c,
                    &mut update,
                    &mut terminate,
                    &mut nominals,
                    &mut values,
                    &mut defined,
                    &mut next
                ),
                OK
            );
        }
        assert_eq!((terminate, defined), (0, 0));
        assert_eq!((api.fmi3EnterContinuousTimeMode)(inst.c), OK);
        let (mut nx, mut nz) = (usize::MAX, usize::MAX);
        assert_eq!((api.fmi3GetNumberOfContinuousStates)(inst.c, &mut nx), OK);
        assert_eq!((api.fmi3GetNumberOfEventIndicators)(inst.c, &mut nz), OK);
        assert_eq!(
            (nx, nz),
            (8, 1),
            "FlexibleBeam's defaults: 2 modes and the accelerometer, the hub friction's indicator"
        );
        let mut x = vec![0.0; nx];
        let mut dx = vec![0.0; nx];
        let mut nominal = vec![0.0; nx];
        assert_eq!(
            (api.fmi3GetContinuousStates)(inst.c, x.as_mut_ptr(), nx),
            OK
        );
        assert_eq!(
            (api.fmi3GetNominalsOfContinuousStates)(inst.c, nominal.as_mut_ptr(), nx),
            OK
        );
        assert!(nominal.iter().all(|&n| n > 0.0));
        let h = 1e-3;
        for k in 1..=500 {
            assert_eq!(
                (api.fmi3GetContinuousStateDerivatives)(inst.c, dx.as_mut_ptr(), nx),
                OK
            );
            // Without friction the indicator is 1: no event.
            let mut z = [0.0];
            assert_eq!((api.fmi3GetEventIndicators)(inst.c, z.as_mut_ptr(), 1), OK);
            assert_eq!(z, [1.0]);
            for (x, dx) in x.iter_mut().zip(&dx) {
                *x += h * dx;
            }
            assert_eq!((api.fmi3SetTime)(inst.c, k as f64 * h), OK);
            assert_eq!((api.fmi3SetContinuousStates)(inst.c, x.as_ptr(), nx), OK);
            let (mut enter, mut stop) = (1u8, 1u8);
            assert_eq!(
                (api.fmi3CompletedIntegratorStep)(inst.c, 1, &mut enter, &mut stop),
                OK
            );
            assert_eq!((enter, stop), (0, 0));
        }
        // The torque turned the hub forward (the tip, non-minimum phase,
        // first moves back: its sign says nothing yet).
        let (s, y) = inst.get_f64(&[lib.vr("theta"), tip[0]], 2);
        assert_eq!(s, OK);
        assert!(
            y[0] > 0.0 && y[1].is_finite(),
            "theta {}, tip {}",
            y[0],
            y[1]
        );
        assert_eq!((api.fmi3Terminate)(inst.c), OK);
    }
    assert!(
        log.records().iter().all(|r| r.status == OK),
        "{:?}",
        log.records()
    );
}

/// FMI 3.0.2 section 2.3.5 (Event Mode: "continuous-time states") and
/// section 3.2.1 (Continuous-Time Mode: "continuous-time states"): a state
/// is set by its value reference, scalars and arrays alike, and the model
/// continues from it; non-finite values are refused. In Co-Simulation's
/// Step Mode only inputs (and tunable parameters) are settable (4.2.1).
#[test]
fn continuous_states_are_settable_by_value_reference_in_event_and_continuous_time_mode() {
    let lib = Library3::load(&FLEXIBLE_BEAM);
    let theta = lib.vr("theta");
    let q = lib.vr("q");
    let states = [
        lib.vr("theta"),
        lib.vr("q"),
        lib.vr("q_dot"),
        lib.vr("theta_dot"),
        lib.vr("tip_acceleration"),
        lib.vr("der(tip_acceleration)"),
    ];
    for continuous_time in [false, true] {
        let (inst, _log) = lib.instantiate(Kind::ModelExchange);
        assert_eq!(inst.initialize(), OK);
        if continuous_time {
            // SAFETY: a live instance.
            assert_eq!(
                unsafe { (inst.api().fmi3EnterContinuousTimeMode)(inst.c) },
                OK
            );
        }
        assert_eq!(inst.set_f64(&[theta, q], &[0.25, 0.01, -0.02]), OK);
        let (s, got) = inst.get_f64(&states, 8);
        assert_eq!(s, OK);
        assert_eq!(&got[..3], &[0.25, 0.01, -0.02]);
        let mut x = [0.0; 8];
        // SAFETY: an array of 8.
        let s = unsafe { (inst.api().fmi3GetContinuousStates)(inst.c, x.as_mut_ptr(), 8) };
        assert_eq!(s, OK);
        assert_eq!(
            x,
            got.as_slice(),
            "the state vector is the variables' values"
        );
        // A count that does not match the array, a non-finite value: refused.
        let (inst, log) = lib.instantiate(Kind::ModelExchange);
        assert_eq!(inst.initialize(), OK);
        assert_eq!(inst.set_f64(&[q], &[0.01]), ERROR);
        let (inst, log2) = lib.instantiate(Kind::ModelExchange);
        assert_eq!(inst.initialize(), OK);
        assert_eq!(inst.set_f64(&[theta], &[f64::NAN]), ERROR);
        assert!(
            log.contains("nValues") && log2.contains("theta"),
            "{:?}",
            log.records()
        );
    }
    let (inst, log) = lib.instantiate(Kind::CoSimulation);
    assert_eq!(inst.initialize(), OK);
    assert_eq!(inst.set_f64(&[theta], &[0.25]), ERROR);
    assert!(
        log.contains("cannot be set in state Step Mode"),
        "{:?}",
        log.records()
    );
}
