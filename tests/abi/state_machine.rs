//! Every entry point in every reachable state of the FMI 2.0 co-simulation
//! state machine, with the standard as the oracle: the table below is
//! transcribed from FMI 2.0.4, section 4.2.4 "State Machine of Calling
//! Sequence from Master to Slave" (the table after the state-machine figure),
//! with its numbered conditions; nothing here is taken from the
//! implementation's own table.
//!
//! A cell "x" (or a numbered condition that holds for the variable) means the
//! call must be accepted: it must not be refused as an illegal call sequence,
//! and it returns what the call's arguments ask for. An empty cell means the
//! call must be refused with fmi2Error and a message naming the function and
//! the state, leaving the instance exactly as it was (its serialized FMU
//! state is the same before and after). Where the FMU accepts more than the
//! standard asks, the case is listed in [`LENIENT`] with the reason.

use std::collections::HashMap;
use std::ffi::{c_int, c_void};

use flexible_beam::variables::*;
use fmi2::{Causality, Initial, Variability};
use fmu_tests::{Instance, Library, LogStore, DISCARD, ERROR, OK};

/// FMI 2.0.4 section 4.2.4, columns: start/end, instantiated, Initialization
/// Mode, stepComplete, stepInProgress, stepFailed, stepCanceled, terminated,
/// error, fatal.
const STANDARD: &str = "
|fmi2GetTypesPlatform         |x |x |x |x |x |x |x |x |x |  |
|fmi2GetVersion               |x |x |x |x |x |x |x |x |x |  |
|fmi2SetDebugLogging          |  |x |x |x |x |x |x |x |x |  |
|fmi2Instantiate              |x |  |  |  |  |  |  |  |  |  |
|fmi2FreeInstance             |  |x |x |x |  |x |x |x |x |  |
|fmi2SetupExperiment          |  |x |  |  |  |  |  |  |  |  |
|fmi2EnterInitializationMode  |  |x |  |  |  |  |  |  |  |  |
|fmi2ExitInitializationMode   |  |  |x |  |  |  |  |  |  |  |
|fmi2Terminate                |  |  |  |x |  |x |  |  |  |  |
|fmi2Reset                    |  |x |x |x |  |x |x |x |x |  |
|fmi2GetReal                  |  |  |2 |x |  |8 |7 |x |7 |  |
|fmi2GetInteger               |  |  |2 |x |  |8 |7 |x |7 |  |
|fmi2GetBoolean               |  |  |2 |x |  |8 |7 |x |7 |  |
|fmi2GetString                |  |  |2 |x |  |8 |7 |x |7 |  |
|fmi2SetReal                  |  |1 |3 |6 |  |  |  |  |  |  |
|fmi2SetInteger               |  |1 |3 |6 |  |  |  |  |  |  |
|fmi2SetBoolean               |  |1 |3 |6 |  |  |  |  |  |  |
|fmi2SetString                |  |1 |3 |6 |  |  |  |  |  |  |
|fmi2GetFMUstate              |  |x |x |x |  |8 |7 |x |7 |  |
|fmi2SetFMUstate              |  |x |x |x |  |x |x |x |x |  |
|fmi2FreeFMUstate             |  |x |x |x |  |x |x |x |x |  |
|fmi2SerializedFMUstateSize   |  |x |x |x |  |x |x |x |x |  |
|fmi2SerializeFMUstate        |  |x |x |x |  |x |x |x |x |  |
|fmi2DeSerializeFMUstate      |  |x |x |x |  |x |x |x |x |  |
|fmi2GetDirectionalDerivative |  |  |x |x |  |8 |7 |x |7 |  |
|fmi2SetRealInputDerivatives  |  |x |x |x |  |  |  |  |  |  |
|fmi2GetRealOutputDerivatives |  |  |  |x |  |8 |x |x |7 |  |
|fmi2DoStep                   |  |  |  |x |  |  |  |  |  |  |
|fmi2CancelStep               |  |  |  |  |x |  |  |  |  |  |
|fmi2GetStatus                |  |  |  |x |x |x |  |x |  |  |
|fmi2GetRealStatus            |  |  |  |x |x |x |  |x |  |  |
|fmi2GetIntegerStatus         |  |  |  |x |x |x |  |x |  |  |
|fmi2GetBooleanStatus         |  |  |  |x |x |x |  |x |  |  |
|fmi2GetStringStatus          |  |  |  |x |x |x |  |x |  |  |
";

/// The states of the standard's columns, in order.
const COLUMNS: [&str; 10] = [
    "start/end",
    "instantiated",
    "initializationMode",
    "stepComplete",
    "stepInProgress",
    "stepFailed",
    "stepCanceled",
    "terminated",
    "error",
    "fatal",
];

/// What a cell of the standard's table says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Cell {
    Allowed,
    NotAllowed,
    /// Allowed if the numbered condition holds for the variable.
    Condition(u8),
}

fn standard() -> HashMap<&'static str, [Cell; 10]> {
    let mut table = HashMap::new();
    for line in STANDARD.lines().filter(|l| l.starts_with('|')) {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        // "", name, ten cells, "".
        assert_eq!(cells.len(), 13, "{line}");
        let mut row = [Cell::NotAllowed; 10];
        for (r, c) in row.iter_mut().zip(&cells[2..12]) {
            *r = match *c {
                "x" => Cell::Allowed,
                "" => Cell::NotAllowed,
                n => Cell::Condition(n.parse().expect("a condition number")),
            };
        }
        table.insert(cells[1], row);
    }
    table
}

/// The numbered conditions of section 4.2.4, for one variable:
/// 1: variability ≠ constant with initial exact or approx;
/// 2: causality output, or listed under ModelStructure/InitialUnknowns;
/// 3: variability ≠ constant with initial exact, or causality input;
/// 6: causality input, or causality parameter with variability tunable;
/// 7: always (values for debugging only);
/// 8: always (values for debugging only unless terminated).
fn condition_holds(n: u8, v: &fmi2::Variable) -> bool {
    let not_constant = v.variability != Variability::Constant;
    let initial_unknown = (v.causality == Causality::Output
        && matches!(v.initial, Some(Initial::Approx | Initial::Calculated)))
        || v.causality == Causality::CalculatedParameter;
    match n {
        1 => not_constant && matches!(v.initial, Some(Initial::Exact | Initial::Approx)),
        2 => v.causality == Causality::Output || initial_unknown,
        3 => (not_constant && v.initial == Some(Initial::Exact)) || v.causality == Causality::Input,
        6 => {
            v.causality == Causality::Input
                || (v.causality == Causality::Parameter && v.variability == Variability::Tunable)
        }
        7 | 8 => true,
        other => panic!("condition {other} is not in the co-simulation table"),
    }
}

/// Where the FMU accepts a call the standard's table does not ask it to,
/// with the reason: (function, state, variable; `*` ends a prefix or stands
/// for any variable).
const LENIENT: [(&str, &str, &str, &str); 2] = [
    (
        "fmi2SetReal",
        "instantiated",
        "tau_in",
        "fmpy sets the start values of inputs before fmi2EnterInitializationMode (settable_in_instantiated), as FMI 3.0 allows",
    ),
    (
        "fmi2Get*",
        "initializationMode",
        "*",
        "libcosim reads every variable for its observers in initialization mode; section 2.1.7: the value of every variable can be determined",
    ),
];

fn lenient(function: &str, state: &str, variable: Option<&str>) -> Option<usize> {
    LENIENT.iter().position(|(f, s, v, _)| {
        let f_matches = match f.strip_suffix('*') {
            Some(prefix) => function.starts_with(prefix),
            None => function == *f,
        };
        f_matches && *s == state && (*v == "*" || Some(*v) == variable)
    })
}

/// The states this FMU can be driven to. stepInProgress and stepCanceled are
/// never entered: steps are synchronous (fmi2DoStep never returns
/// fmi2Pending, so fmi2CancelStep is always out of sequence), and fatal is
/// never returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum St {
    Instantiated,
    Initialization,
    StepComplete,
    StepFailed,
    Terminated,
    /// Reached from initialization: parameters that do not build.
    ErrorAtInitialization,
    /// Reached from a running model: a step past the stop time.
    ErrorWhileRunning,
}

use St::*;
const REACHABLE: [St; 7] = [
    Instantiated,
    Initialization,
    StepComplete,
    StepFailed,
    Terminated,
    ErrorAtInitialization,
    ErrorWhileRunning,
];

impl St {
    fn column(self) -> &'static str {
        match self {
            Instantiated => "instantiated",
            Initialization => "initializationMode",
            StepComplete => "stepComplete",
            StepFailed => "stepFailed",
            Terminated => "terminated",
            ErrorAtInitialization | ErrorWhileRunning => "error",
        }
    }
}

/// An instance driven to `st`, with an FMU state it took right after
/// instantiation (for the FMU-state calls).
struct Driven<'a> {
    inst: Instance<'a>,
    log: Box<LogStore>,
    early: *mut c_void,
}

impl Drop for Driven<'_> {
    fn drop(&mut self) {
        unsafe { (self.inst.api().fmi2FreeFMUstate)(self.inst.c, &mut self.early) };
    }
}

fn drive(lib: &Library, st: St) -> Driven<'_> {
    let (inst, log) = lib.instantiate("machine");
    let a = inst.api();
    let mut early = std::ptr::null_mut();
    assert_eq!(unsafe { (a.fmi2GetFMUstate)(inst.c, &mut early) }, OK);
    unsafe {
        let setup = |stop: Option<f64>| {
            let (defined, value) = (c_int::from(stop.is_some()), stop.unwrap_or(0.0));
            assert_eq!(
                (a.fmi2SetupExperiment)(inst.c, 0, 0.0, 0.0, defined, value),
                OK
            );
        };
        match st {
            Instantiated => {}
            Initialization => {
                setup(None);
                assert_eq!((a.fmi2EnterInitializationMode)(inst.c), OK);
            }
            StepComplete => assert_eq!(inst.initialize(), OK),
            StepFailed => {
                assert_eq!(inst.set_real(&[Var::TauIn.vr()], &[f64::MAX]), OK);
                assert_eq!(inst.initialize(), OK);
                assert_eq!(inst.do_step(0.0, 100.0), DISCARD);
            }
            Terminated => {
                assert_eq!(inst.initialize(), OK);
                assert_eq!((a.fmi2Terminate)(inst.c), OK);
            }
            ErrorAtInitialization => {
                assert_eq!(inst.set_real(&[Var::L.vr()], &[-1.0]), OK);
                assert_eq!(inst.initialize(), ERROR);
            }
            ErrorWhileRunning => {
                setup(Some(0.2));
                assert_eq!((a.fmi2EnterInitializationMode)(inst.c), OK);
                assert_eq!((a.fmi2ExitInitializationMode)(inst.c), OK);
                assert_eq!(inst.do_step(0.0, 0.1), OK);
                assert_eq!(inst.do_step(0.1, 0.2), ERROR);
            }
        }
    }
    log.clear();
    Driven { inst, log, early }
}

type CallFn = fn(&Driven) -> c_int;

/// One call of the test: the function, the variable it touches (for the
/// numbered conditions), the statuses a legal call returns, and the call.
struct Call {
    name: &'static str,
    variable: Option<&'static str>,
    legal: &'static [c_int],
    call: CallFn,
}

const OK_ONLY: &[c_int] = &[OK];
/// Optional capabilities this FMU does not provide: a legal call is refused
/// as "not supported".
const UNSUPPORTED: &[c_int] = &[ERROR];

fn calls() -> Vec<Call> {
    let c = |name, variable, legal, call| Call {
        name,
        variable,
        legal,
        call,
    };
    vec![
        c("fmi2SetDebugLogging", None, OK_ONLY, |d| unsafe {
            (d.inst.api().fmi2SetDebugLogging)(d.inst.c, 1, 0, std::ptr::null())
        }),
        c("fmi2SetupExperiment", None, OK_ONLY, |d| unsafe {
            (d.inst.api().fmi2SetupExperiment)(d.inst.c, 0, 0.0, 0.0, 0, 0.0)
        }),
        c("fmi2EnterInitializationMode", None, OK_ONLY, |d| unsafe {
            (d.inst.api().fmi2EnterInitializationMode)(d.inst.c)
        }),
        c("fmi2ExitInitializationMode", None, OK_ONLY, |d| unsafe {
            (d.inst.api().fmi2ExitInitializationMode)(d.inst.c)
        }),
        c("fmi2Terminate", None, OK_ONLY, |d| unsafe {
            (d.inst.api().fmi2Terminate)(d.inst.c)
        }),
        c("fmi2Reset", None, OK_ONLY, |d| unsafe {
            (d.inst.api().fmi2Reset)(d.inst.c)
        }),
        c("fmi2GetReal", Some("L"), OK_ONLY, |d| {
            d.inst.get_real(&[Var::L.vr()]).0
        }),
        c("fmi2GetReal", Some("tau_in"), OK_ONLY, |d| {
            d.inst.get_real(&[Var::TauIn.vr()]).0
        }),
        c("fmi2GetReal", Some("tip_position"), OK_ONLY, |d| {
            d.inst.get_real(&[Var::TipPosition.vr()]).0
        }),
        c("fmi2GetReal", Some("omega[1]"), OK_ONLY, |d| {
            d.inst.get_real(&[Var::Omega1.vr()]).0
        }),
        c("fmi2GetInteger", Some("n_modes"), OK_ONLY, |d| {
            d.inst.get_integer(&[Var::NModes.vr()]).0
        }),
        c("fmi2GetBoolean", Some("control_enabled"), OK_ONLY, |d| {
            d.inst.get_boolean(&[Var::ControlEnabled.vr()]).0
        }),
        // No String variables: an empty request.
        c("fmi2GetString", None, OK_ONLY, |d| unsafe {
            (d.inst.api().fmi2GetString)(d.inst.c, std::ptr::null(), 0, std::ptr::null_mut())
        }),
        c("fmi2SetReal", Some("tau_in"), OK_ONLY, |d| {
            d.inst.set_real(&[Var::TauIn.vr()], &[0.5])
        }),
        c("fmi2SetReal", Some("L"), OK_ONLY, |d| {
            d.inst.set_real(&[Var::L.vr()], &[4.0])
        }),
        c("fmi2SetInteger", Some("n_modes"), OK_ONLY, |d| {
            d.inst.set_integer(&[Var::NModes.vr()], &[3])
        }),
        c("fmi2SetBoolean", Some("control_enabled"), OK_ONLY, |d| {
            d.inst.set_boolean(&[Var::ControlEnabled.vr()], &[1])
        }),
        c("fmi2SetString", None, OK_ONLY, |d| unsafe {
            (d.inst.api().fmi2SetString)(d.inst.c, std::ptr::null(), 0, std::ptr::null())
        }),
        c("fmi2GetFMUstate", None, OK_ONLY, |d| d.inst.get_state().0),
        c("fmi2SetFMUstate", None, OK_ONLY, |d| {
            d.inst.set_state(d.early)
        }),
        c("fmi2FreeFMUstate", None, OK_ONLY, |d| {
            let (_, mut state) = d.inst.get_state();
            let status = unsafe { (d.inst.api().fmi2FreeFMUstate)(d.inst.c, &mut state.ptr) };
            if status == OK {
                assert!(state.ptr.is_null());
            }
            status
        }),
        c("fmi2SerializedFMUstateSize", None, OK_ONLY, |d| {
            let mut n = 0;
            unsafe { (d.inst.api().fmi2SerializedFMUstateSize)(d.inst.c, d.early, &mut n) }
        }),
        c("fmi2SerializeFMUstate", None, OK_ONLY, |d| {
            d.inst.serialize(d.early).err().unwrap_or(OK)
        }),
        c("fmi2DeSerializeFMUstate", None, OK_ONLY, |d| {
            // Bytes made by a fresh instance, so that this call alone is tested.
            let lib = Library::load();
            let (other, _l) = lib.instantiate("donor");
            let (_, st) = other.get_state();
            let bytes = other.serialize(st.ptr).unwrap();
            d.inst.deserialize(&bytes).0
        }),
        c("fmi2GetDirectionalDerivative", None, OK_ONLY, |d| {
            d.inst
                .directional_derivative(&[Var::Tau.vr()], &[Var::TauIn.vr()], &[1.0])
                .0
        }),
        c(
            "fmi2SetRealInputDerivatives",
            None,
            UNSUPPORTED,
            |d| unsafe {
                (d.inst.api().fmi2SetRealInputDerivatives)(
                    d.inst.c,
                    [Var::TauIn.vr()].as_ptr(),
                    1,
                    [1].as_ptr(),
                    [0.0].as_ptr(),
                )
            },
        ),
        c(
            "fmi2GetRealOutputDerivatives",
            None,
            UNSUPPORTED,
            |d| unsafe {
                (d.inst.api().fmi2GetRealOutputDerivatives)(
                    d.inst.c,
                    [Var::TipPosition.vr()].as_ptr(),
                    1,
                    [1].as_ptr(),
                    [0.0].as_mut_ptr(),
                )
            },
        ),
        c("fmi2DoStep", None, OK_ONLY, |d| d.inst.do_step(0.0, 0.1)),
        c("fmi2CancelStep", None, UNSUPPORTED, |d| unsafe {
            (d.inst.api().fmi2CancelStep)(d.inst.c)
        }),
        // Steps never run asynchronously: fmi2DoStepStatus is information
        // the slave cannot give (section 2.1.3: fmi2Discard).
        c("fmi2GetStatus", None, &[DISCARD], |d| unsafe {
            (d.inst.api().fmi2GetStatus)(d.inst.c, 0, &mut 0)
        }),
        c("fmi2GetRealStatus", None, OK_ONLY, |d| unsafe {
            (d.inst.api().fmi2GetRealStatus)(d.inst.c, 2, &mut 0.0)
        }),
        c("fmi2GetIntegerStatus", None, &[DISCARD], |d| unsafe {
            (d.inst.api().fmi2GetIntegerStatus)(d.inst.c, 0, &mut 0)
        }),
        c("fmi2GetBooleanStatus", None, OK_ONLY, |d| unsafe {
            (d.inst.api().fmi2GetBooleanStatus)(d.inst.c, 3, &mut 0)
        }),
        c("fmi2GetStringStatus", None, &[DISCARD], |d| unsafe {
            (d.inst.api().fmi2GetStringStatus)(d.inst.c, 1, &mut std::ptr::null())
        }),
    ]
}

/// The instance's complete state, as bytes.
fn fingerprint(inst: &Instance) -> Vec<u8> {
    let (s, state) = inst.get_state();
    assert_eq!(s, OK);
    inst.serialize(state.ptr).unwrap()
}

/// What the standard (and [`LENIENT`]) say of `call` in `st`.
fn expected(call: &Call, st: St, table: &HashMap<&str, [Cell; 10]>) -> (bool, String) {
    let column = COLUMNS.iter().position(|c| *c == st.column()).unwrap();
    let cell = table[call.name][column];
    let variable = call.variable.map(|name| {
        let t = flexible_beam::variables::table();
        t.info()
            .variables
            .iter()
            .find(|v| v.name == name)
            .cloned()
            .unwrap()
    });
    match cell {
        Cell::Allowed => (true, "x".into()),
        Cell::NotAllowed => (false, "empty cell".into()),
        Cell::Condition(n) => {
            let holds = match &variable {
                Some(v) => condition_holds(n, v),
                // A call that touches no variable (n = 0) meets every condition.
                None => true,
            };
            if holds {
                (true, format!("condition {n} holds"))
            } else if let Some(i) = lenient(call.name, st.column(), call.variable) {
                (
                    true,
                    format!(
                        "condition {n} fails; accepted (lenient {i}): {}",
                        LENIENT[i].3
                    ),
                )
            } else {
                (false, format!("condition {n} fails"))
            }
        }
    }
}

#[test]
fn the_transcribed_table_covers_every_entry_point_and_every_call_here() {
    let table = standard();
    assert_eq!(table.len(), fmu_tests::ENTRY_POINTS.len());
    for name in fmu_tests::ENTRY_POINTS {
        assert!(table.contains_key(name), "{name} in the standard's table");
    }
    for call in calls() {
        assert!(table.contains_key(call.name), "{}", call.name);
    }
    // Every function that takes an instance is called, except
    // fmi2FreeInstance (every test frees its instances).
    let called: Vec<&str> = calls().iter().map(|c| c.name).collect();
    for name in fmu_tests::ENTRY_POINTS {
        if ![
            "fmi2GetTypesPlatform",
            "fmi2GetVersion",
            "fmi2Instantiate",
            "fmi2FreeInstance",
        ]
        .contains(&name)
        {
            assert!(called.contains(&name), "{name} is called");
        }
    }
}

#[test]
fn every_function_in_every_state_as_the_standard_says() {
    let table = standard();
    let lib = Library::load();
    let mut checked = 0;
    let mut used = [false; LENIENT.len()];
    for call in calls() {
        for st in REACHABLE {
            let d = drive(&lib, st);
            let before = fingerprint(&d.inst);
            let (allowed, why) = expected(&call, st, &table);
            let status = (call.call)(&d);
            let records = d.log.records();
            let refusal = records
                .iter()
                .rev()
                .find(|r| r.status == ERROR)
                .map(|r| r.message.clone());
            let what = format!(
                "{}({}) in {st:?} ({why})",
                call.name,
                call.variable.unwrap_or("")
            );
            if allowed {
                assert!(
                    call.legal.contains(&status),
                    "{what}: returned {status}, log {records:?}"
                );
                if let Some(m) = &refusal {
                    assert!(!m.contains("illegal call sequence"), "{what}: {m}");
                    if call.legal == UNSUPPORTED {
                        assert!(m.contains("not supported"), "{what}: {m}");
                    }
                }
                if let Some(i) = (0..LENIENT.len()).find(|i| why.contains(&format!("lenient {i}")))
                {
                    used[i] = true;
                }
            } else {
                assert_eq!(status, ERROR, "{what} must be refused");
                let m = refusal.unwrap_or_else(|| panic!("{what}: refused without a message"));
                assert!(m.contains(call.name), "{what}: {m}");
                let named = match call.variable {
                    // Refused for the variable: the message names it and the state.
                    Some(v) if why.starts_with("condition") => {
                        m.contains(v) && m.contains(st.column())
                    }
                    _ => m.contains("illegal call sequence") && m.contains(st.column()),
                };
                assert!(named, "{what}: {m}");
                assert_eq!(fingerprint(&d.inst), before, "{what} changed the instance");
            }
            checked += 1;
        }
    }
    assert_eq!(checked, calls().len() * REACHABLE.len());
    assert!(
        used.iter().all(|u| *u),
        "every leniency is exercised: {used:?}"
    );
}

#[test]
fn the_unreachable_states_stay_unreachable() {
    // stepInProgress needs fmi2DoStep to return fmi2Pending; stepCanceled a
    // cancelled asynchronous step. Neither happens: every step returns at
    // once, and fmi2CancelStep is out of sequence in every reachable state.
    let lib = Library::load();
    for st in REACHABLE {
        let d = drive(&lib, st);
        let status = unsafe { (d.inst.api().fmi2CancelStep)(d.inst.c) };
        assert_eq!(status, ERROR);
        assert!(d
            .log
            .last()
            .unwrap()
            .message
            .contains("allowed in: stepInProgress"));
    }
    let d = drive(&lib, StepComplete);
    for h in [1e-9, 0.003, 1.0, 100.0] {
        let t = d.inst.get_real(&[Var::TipPosition.vr()]).0;
        assert_eq!(t, OK);
        let mut now = 0.0;
        unsafe { (d.inst.api().fmi2GetRealStatus)(d.inst.c, 2, &mut now) };
        assert_eq!(d.inst.do_step(now, h), OK, "no fmi2Pending");
    }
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
            (a.fmi2GetReal)(null, [Var::L.vr()].as_ptr(), 1, [0.0].as_mut_ptr()),
            (a.fmi2GetInteger)(null, [Var::NModes.vr()].as_ptr(), 1, [0].as_mut_ptr()),
            (a.fmi2GetBoolean)(
                null,
                [Var::ControlEnabled.vr()].as_ptr(),
                1,
                [0].as_mut_ptr(),
            ),
            (a.fmi2GetString)(null, std::ptr::null(), 0, std::ptr::null_mut()),
            (a.fmi2SetReal)(null, [Var::TauIn.vr()].as_ptr(), 1, [0.0].as_ptr()),
            (a.fmi2SetInteger)(null, [Var::NModes.vr()].as_ptr(), 1, [2].as_ptr()),
            (a.fmi2SetBoolean)(null, [Var::ControlEnabled.vr()].as_ptr(), 1, [0].as_ptr()),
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
