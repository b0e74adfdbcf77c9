//! Every entry point in every reachable state of the FMI 2.0 co-simulation
//! state machine: allowed calls succeed; any other call returns fmi2Error with
//! a message naming the function and the state, and leaves the instance as it
//! was (its serialized FMU state is the same before and after). Also every
//! entry point with a NULL instance.

use std::ffi::{c_int, c_void};

use flexible_beam::variables::*;
use fmu_tests::{Instance, Library, LogStore, ERROR, OK};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum St {
    Instantiated,
    Initialization,
    StepComplete,
    Terminated,
    Error,
}

use St::*;
const ALL: &[St] = &[
    Instantiated,
    Initialization,
    StepComplete,
    Terminated,
    Error,
];

impl St {
    fn fmi_name(self) -> &'static str {
        match self {
            Instantiated => "instantiated",
            Initialization => "initializationMode",
            StepComplete => "stepComplete",
            Terminated => "terminated",
            Error => "error",
        }
    }
}

fn drive<'a>(lib: &'a Library, st: St) -> (Instance<'a>, Box<LogStore>) {
    let (inst, log) = lib.instantiate("machine");
    let a = inst.api();
    unsafe {
        match st {
            Instantiated => {}
            Initialization => {
                assert_eq!((a.fmi2SetupExperiment)(inst.c, 0, 0.0, 0.0, 0, 0.0), OK);
                assert_eq!((a.fmi2EnterInitializationMode)(inst.c), OK);
            }
            StepComplete => assert_eq!(inst.initialize(), OK),
            Terminated => {
                assert_eq!(inst.initialize(), OK);
                assert_eq!((a.fmi2Terminate)(inst.c), OK);
            }
            Error => {
                assert_eq!(inst.set_real(&[L], &[-1.0]), OK);
                assert_eq!(inst.initialize(), ERROR);
            }
        }
    }
    log.clear();
    (inst, log)
}

type CallFn = fn(&Instance, *mut c_void) -> c_int;

struct Call {
    name: &'static str,
    /// States in which the call succeeds; an empty list: never (not provided).
    allowed: &'static [St],
    call: CallFn,
}

fn calls() -> Vec<Call> {
    vec![
        Call {
            name: "fmi2SetDebugLogging",
            allowed: ALL,
            call: |i, _| unsafe { (i.api().fmi2SetDebugLogging)(i.c, 0, 0, std::ptr::null()) },
        },
        Call {
            name: "fmi2SetupExperiment",
            allowed: &[Instantiated],
            call: |i, _| unsafe { (i.api().fmi2SetupExperiment)(i.c, 0, 0.0, 0.0, 0, 0.0) },
        },
        Call {
            name: "fmi2EnterInitializationMode",
            allowed: &[Instantiated],
            call: |i, _| unsafe { (i.api().fmi2EnterInitializationMode)(i.c) },
        },
        Call {
            name: "fmi2ExitInitializationMode",
            allowed: &[Initialization],
            call: |i, _| unsafe { (i.api().fmi2ExitInitializationMode)(i.c) },
        },
        Call {
            name: "fmi2Terminate",
            allowed: &[StepComplete],
            call: |i, _| unsafe { (i.api().fmi2Terminate)(i.c) },
        },
        Call {
            name: "fmi2Reset",
            allowed: ALL,
            call: |i, _| unsafe { (i.api().fmi2Reset)(i.c) },
        },
        Call {
            name: "fmi2GetReal",
            allowed: &[Initialization, StepComplete, Terminated, Error],
            call: |i, _| i.get_real(&[L]).0,
        },
        Call {
            name: "fmi2GetInteger",
            allowed: &[Initialization, StepComplete, Terminated, Error],
            call: |i, _| i.get_integer(&[N_MODES]).0,
        },
        Call {
            name: "fmi2GetBoolean",
            allowed: &[Initialization, StepComplete, Terminated, Error],
            call: |i, _| i.get_boolean(&[CONTROL_ENABLED]).0,
        },
        Call {
            name: "fmi2GetString",
            allowed: &[Initialization, StepComplete, Terminated, Error],
            call: |i, _| unsafe {
                (i.api().fmi2GetString)(i.c, std::ptr::null(), 0, std::ptr::null_mut())
            },
        },
        Call {
            name: "fmi2SetReal",
            allowed: &[Instantiated, Initialization, StepComplete],
            call: |i, _| i.set_real(&[TAU_IN], &[0.5]),
        },
        // A fixed parameter: settable only before initialization ends.
        Call {
            name: "fmi2SetReal",
            allowed: &[Instantiated, Initialization],
            call: |i, _| i.set_real(&[L], &[4.0]),
        },
        Call {
            name: "fmi2SetInteger",
            allowed: &[Instantiated, Initialization],
            call: |i, _| i.set_integer(&[N_MODES], &[3]),
        },
        Call {
            name: "fmi2SetBoolean",
            allowed: &[Instantiated, Initialization],
            call: |i, _| i.set_boolean(&[CONTROL_ENABLED], &[1]),
        },
        Call {
            name: "fmi2SetString",
            allowed: &[Instantiated, Initialization, StepComplete],
            call: |i, _| unsafe {
                (i.api().fmi2SetString)(i.c, std::ptr::null(), 0, std::ptr::null())
            },
        },
        Call {
            name: "fmi2GetFMUstate",
            allowed: ALL,
            call: |i, _| {
                let (s, _state) = i.get_state();
                s
            },
        },
        Call {
            name: "fmi2SetFMUstate",
            allowed: &[Instantiated, Initialization, StepComplete, Terminated],
            call: |i, donor| i.set_state(donor),
        },
        Call {
            name: "fmi2FreeFMUstate",
            allowed: ALL,
            call: |i, _| {
                let mut p = std::ptr::null_mut();
                unsafe { (i.api().fmi2FreeFMUstate)(i.c, &mut p) }
            },
        },
        Call {
            name: "fmi2SerializedFMUstateSize",
            allowed: ALL,
            call: |i, donor| {
                let mut n = 0;
                unsafe { (i.api().fmi2SerializedFMUstateSize)(i.c, donor, &mut n) }
            },
        },
        Call {
            name: "fmi2SerializeFMUstate",
            allowed: ALL,
            call: |i, donor| i.serialize(donor).err().unwrap_or(OK),
        },
        Call {
            name: "fmi2DeSerializeFMUstate",
            allowed: ALL,
            call: |i, donor| {
                let Ok(bytes) = i.serialize(donor) else {
                    return ERROR;
                };
                i.deserialize(&bytes).0
            },
        },
        Call {
            name: "fmi2GetDirectionalDerivative",
            allowed: &[Initialization, StepComplete, Terminated],
            call: |i, _| {
                i.directional_derivative(&[FIRST_OUTPUT + 4], &[TAU_IN], &[1.0])
                    .0
            },
        },
        Call {
            name: "fmi2SetRealInputDerivatives",
            allowed: &[],
            call: |i, _| unsafe {
                (i.api().fmi2SetRealInputDerivatives)(
                    i.c,
                    [TAU_IN].as_ptr(),
                    1,
                    [1].as_ptr(),
                    [0.0].as_ptr(),
                )
            },
        },
        Call {
            name: "fmi2GetRealOutputDerivatives",
            allowed: &[],
            call: |i, _| unsafe {
                (i.api().fmi2GetRealOutputDerivatives)(
                    i.c,
                    [FIRST_OUTPUT].as_ptr(),
                    1,
                    [1].as_ptr(),
                    [0.0].as_mut_ptr(),
                )
            },
        },
        Call {
            name: "fmi2DoStep",
            allowed: &[StepComplete],
            call: |i, _| i.do_step(0.0, 0.1),
        },
        Call {
            name: "fmi2CancelStep",
            allowed: &[],
            call: |i, _| unsafe { (i.api().fmi2CancelStep)(i.c) },
        },
        Call {
            name: "fmi2GetStatus",
            allowed: &[],
            call: |i, _| unsafe { (i.api().fmi2GetStatus)(i.c, 0, &mut 0) },
        },
        Call {
            name: "fmi2GetRealStatus",
            allowed: &[StepComplete, Terminated, Error],
            call: |i, _| unsafe { (i.api().fmi2GetRealStatus)(i.c, 2, &mut 0.0) },
        },
        Call {
            name: "fmi2GetIntegerStatus",
            allowed: &[],
            call: |i, _| unsafe { (i.api().fmi2GetIntegerStatus)(i.c, 0, &mut 0) },
        },
        Call {
            name: "fmi2GetBooleanStatus",
            allowed: &[StepComplete, Terminated, Error],
            call: |i, _| unsafe { (i.api().fmi2GetBooleanStatus)(i.c, 3, &mut 0) },
        },
        Call {
            name: "fmi2GetStringStatus",
            allowed: &[],
            call: |i, _| unsafe { (i.api().fmi2GetStringStatus)(i.c, 1, &mut std::ptr::null()) },
        },
    ]
}

/// The instance's complete state, as bytes.
fn fingerprint(inst: &Instance) -> Vec<u8> {
    let (s, state) = inst.get_state();
    assert_eq!(s, OK);
    inst.serialize(state.ptr).unwrap()
}

#[test]
fn every_function_in_every_state() {
    let lib = Library::load();
    let (donor, _dl) = drive(&lib, StepComplete);
    let (_, donor_state) = donor.get_state();
    let mut checked = 0;
    for call in calls() {
        for &st in ALL {
            let (inst, log) = drive(&lib, st);
            let before = fingerprint(&inst);
            let status = (call.call)(&inst, donor_state.ptr);
            if call.allowed.contains(&st) {
                assert_eq!(status, OK, "{} in {st:?}: {:?}", call.name, log.last());
            } else {
                assert_eq!(status, ERROR, "{} in {st:?} must be refused", call.name);
                let records = log.records();
                let m = records
                    .iter()
                    .rev()
                    .find(|r| r.status == ERROR)
                    .map(|r| r.message.clone());
                let m = m.unwrap_or_else(|| {
                    panic!("{} in {st:?}: refused without a message", call.name)
                });
                assert!(m.contains(call.name), "{m}");
                if !call.allowed.is_empty() {
                    assert!(m.contains(st.fmi_name()), "{} in {st:?}: {m}", call.name);
                }
                assert_eq!(
                    fingerprint(&inst),
                    before,
                    "{} in {st:?} changed the instance",
                    call.name
                );
            }
            checked += 1;
        }
    }
    assert_eq!(checked, calls().len() * ALL.len());
}

#[test]
fn every_function_with_a_null_instance() {
    let lib = Library::load();
    let a = &lib.api;
    let null = std::ptr::null_mut();
    let mut ptr = std::ptr::null_mut();
    let mut n = 0usize;
    unsafe {
        let statuses = [
            (a.fmi2SetDebugLogging)(null, 1, 0, std::ptr::null()),
            (a.fmi2SetupExperiment)(null, 0, 0.0, 0.0, 0, 0.0),
            (a.fmi2EnterInitializationMode)(null),
            (a.fmi2ExitInitializationMode)(null),
            (a.fmi2Terminate)(null),
            (a.fmi2Reset)(null),
            (a.fmi2GetReal)(null, [L].as_ptr(), 1, [0.0].as_mut_ptr()),
            (a.fmi2GetInteger)(null, [N_MODES].as_ptr(), 1, [0].as_mut_ptr()),
            (a.fmi2GetBoolean)(null, [CONTROL_ENABLED].as_ptr(), 1, [0].as_mut_ptr()),
            (a.fmi2GetString)(null, std::ptr::null(), 0, std::ptr::null_mut()),
            (a.fmi2SetReal)(null, [TAU_IN].as_ptr(), 1, [0.0].as_ptr()),
            (a.fmi2SetInteger)(null, [N_MODES].as_ptr(), 1, [2].as_ptr()),
            (a.fmi2SetBoolean)(null, [CONTROL_ENABLED].as_ptr(), 1, [0].as_ptr()),
            (a.fmi2SetString)(null, std::ptr::null(), 0, std::ptr::null()),
            (a.fmi2GetFMUstate)(null, &mut ptr),
            (a.fmi2SetFMUstate)(null, ptr),
            (a.fmi2FreeFMUstate)(null, &mut ptr),
            (a.fmi2SerializedFMUstateSize)(null, ptr, &mut n),
            (a.fmi2SerializeFMUstate)(null, ptr, std::ptr::null_mut(), 0),
            (a.fmi2DeSerializeFMUstate)(null, std::ptr::null(), 0, &mut ptr),
            (a.fmi2GetDirectionalDerivative)(
                null,
                std::ptr::null(),
                0,
                std::ptr::null(),
                0,
                std::ptr::null(),
                std::ptr::null_mut(),
            ),
            (a.fmi2SetRealInputDerivatives)(
                null,
                std::ptr::null(),
                0,
                std::ptr::null(),
                std::ptr::null(),
            ),
            (a.fmi2GetRealOutputDerivatives)(
                null,
                std::ptr::null(),
                0,
                std::ptr::null(),
                std::ptr::null_mut(),
            ),
            (a.fmi2DoStep)(null, 0.0, 0.1, 0),
            (a.fmi2CancelStep)(null),
            (a.fmi2GetStatus)(null, 0, &mut 0),
            (a.fmi2GetRealStatus)(null, 2, &mut 0.0),
            (a.fmi2GetIntegerStatus)(null, 0, &mut 0),
            (a.fmi2GetBooleanStatus)(null, 3, &mut 0),
            (a.fmi2GetStringStatus)(null, 1, &mut std::ptr::null()),
        ];
        assert!(statuses.iter().all(|&s| s == ERROR), "{statuses:?}");
        (a.fmi2FreeInstance)(null);
        // A pointer that is not an instance (zeroed memory) is recognised too.
        let mut fake = vec![0u64; 4096];
        assert_eq!((a.fmi2DoStep)(fake.as_mut_ptr().cast(), 0.0, 0.1, 0), ERROR);
        (a.fmi2FreeInstance)(fake.as_mut_ptr().cast());
    }
    assert!(ptr.is_null());
}
