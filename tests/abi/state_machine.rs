//! Every entry point in every reachable state of the FMI 2.0 state
//! machines, Co-Simulation and Model Exchange, with the standard as the
//! oracle: the tables below are transcribed from FMI 2.0.4, section 4.2.4
//! "State Machine of Calling Sequence from Master to Slave" and section
//! 3.2.3 "State Machine of Calling Sequence" (the tables after the
//! state-machine figures), with their numbered conditions; nothing here is
//! taken from the implementation's own table.
//!
//! A cell "x" (or a numbered condition that holds for the variable) means the
//! call must be accepted: it must not be refused as an illegal call sequence,
//! and it returns what the call's arguments ask for. An empty cell means the
//! call must be refused with fmi2Error and a message naming the function and
//! the state, leaving the instance exactly as it was (its serialized FMU
//! state is the same before and after). A function that is not in an
//! interface's table belongs to the other interface only (section 3.2.3:
//! the functions marked in yellow "are only available for Model Exchange,
//! the other functions are available both for Model Exchange and
//! Co-Simulation"; section 4.2.4 lists Co-Simulation's), and is refused in
//! every state. Where the FMU accepts more than the standard asks, the case
//! is listed in [`LENIENT`] with the reason.

use std::collections::HashMap;
use std::ffi::{c_int, c_void};

use flexible_beam::variables::*;
use fmi_core::{Causality, Initial, Variability};
use fmu_tests::{Instance, Library, LogStore, DISCARD, ERROR, OK};

/// The number of states of the widest table.
const MAX_COLUMNS: usize = 10;

/// FMI 2.0.4 section 4.2.4, columns: start/end, instantiated, Initialization
/// Mode, stepComplete, stepInProgress, stepFailed, stepCanceled, terminated,
/// error, fatal.
const CO_SIMULATION: &str = "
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

/// The states of the Co-Simulation table's columns, in order.
const CO_SIMULATION_COLUMNS: &[&str] = &[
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

/// FMI 2.0.4 section 3.2.3, columns: start/end, instantiated,
/// Initialization Mode, Event Mode, Continuous-Time Mode, terminated, error,
/// fatal.
const MODEL_EXCHANGE: &str = "
|fmi2GetTypesPlatform              |x |x |x |x |x |x |x |  |
|fmi2GetVersion                    |x |x |x |x |x |x |x |  |
|fmi2SetDebugLogging               |  |x |x |x |x |x |x |  |
|fmi2Instantiate                   |x |  |  |  |  |  |  |  |
|fmi2FreeInstance                  |  |x |x |x |x |x |x |  |
|fmi2SetupExperiment               |  |x |  |  |  |  |  |  |
|fmi2EnterInitializationMode       |  |x |  |  |  |  |  |  |
|fmi2ExitInitializationMode        |  |  |x |  |  |  |  |  |
|fmi2Terminate                     |  |  |  |x |x |  |  |  |
|fmi2Reset                         |  |x |x |x |x |x |x |  |
|fmi2GetReal                       |  |  |2 |x |x |x |7 |  |
|fmi2GetInteger                    |  |  |2 |x |x |x |7 |  |
|fmi2GetBoolean                    |  |  |2 |x |x |x |7 |  |
|fmi2GetString                     |  |  |2 |x |x |x |7 |  |
|fmi2SetReal                       |  |1 |3 |4 |5 |  |  |  |
|fmi2SetInteger                    |  |1 |3 |4 |  |  |  |  |
|fmi2SetBoolean                    |  |1 |3 |4 |  |  |  |  |
|fmi2SetString                     |  |1 |3 |4 |  |  |  |  |
|fmi2GetFMUstate                   |  |x |x |x |x |x |7 |  |
|fmi2SetFMUstate                   |  |x |x |x |x |x |x |  |
|fmi2FreeFMUstate                  |  |x |x |x |x |x |x |  |
|fmi2SerializedFMUstateSize        |  |x |x |x |x |x |x |  |
|fmi2SerializeFMUstate             |  |x |x |x |x |x |x |  |
|fmi2DeSerializeFMUstate           |  |x |x |x |x |x |x |  |
|fmi2GetDirectionalDerivative      |  |  |x |x |x |x |7 |  |
|fmi2EnterEventMode                |  |  |  |x |x |  |  |  |
|fmi2NewDiscreteStates             |  |  |  |x |  |  |  |  |
|fmi2EnterContinuousTimeMode       |  |  |  |x |  |  |  |  |
|fmi2CompletedIntegratorStep       |  |  |  |  |x |  |  |  |
|fmi2SetTime                       |  |  |  |8 |x |  |  |  |
|fmi2SetContinuousStates           |  |  |  |  |x |  |  |  |
|fmi2GetEventIndicators            |  |  |x |x |x |x |7 |  |
|fmi2GetContinuousStates           |  |  |x |x |x |x |7 |  |
|fmi2GetDerivatives                |  |  |x |x |x |x |7 |  |
|fmi2GetNominalsOfContinuousStates |  |x |x |x |x |x |7 |  |
";

/// The states of the Model Exchange table's columns, in order.
const MODEL_EXCHANGE_COLUMNS: &[&str] = &[
    "start/end",
    "instantiated",
    "initializationMode",
    "eventMode",
    "continuousTimeMode",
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

/// A transcribed table: per function, its cells (the columns of the
/// interface, then unused ones).
type Table = HashMap<&'static str, [Cell; MAX_COLUMNS]>;

fn parse(text: &'static str, columns: usize) -> Table {
    let mut table = HashMap::new();
    for line in text.lines().filter(|l| l.starts_with('|')) {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        // "", name, the cells, "".
        assert_eq!(cells.len(), columns + 3, "{line}");
        let mut row = [Cell::NotAllowed; MAX_COLUMNS];
        for (r, c) in row.iter_mut().zip(&cells[2..2 + columns]) {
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

/// The table of `interface`, with the other interface's functions (those of
/// the library that its table does not list) refused in every state.
fn standard(interface: &Interface) -> Table {
    let mut table = parse(interface.text, interface.columns.len());
    for name in fmu_tests::ENTRY_POINTS {
        table.entry(name).or_insert([Cell::NotAllowed; MAX_COLUMNS]);
    }
    table
}

/// An interface: its transcribed table, its columns, the conditions of its
/// numbered cells and the states this FMU can be driven to in it.
struct Interface {
    name: &'static str,
    text: &'static str,
    columns: &'static [&'static str],
    /// Whether condition n holds for the variable a call touches (None:
    /// the call touches none, and meets every condition on variables).
    condition: fn(u8, Option<&fmi_core::Variable>) -> bool,
    reachable: &'static [St],
    me: bool,
}

/// What the numbered conditions ask of a variable beyond its attributes,
/// read from the model description's ModelStructure as the standard defines
/// it (section 2.2.8).
struct Facts {
    /// A continuous-time state: some derivative names it.
    state: bool,
    /// Listed under ModelStructure/InitialUnknowns: outputs and states and
    /// derivatives with initial approx or calculated, calculated parameters.
    initial_unknown: bool,
}

fn facts(v: &fmi_core::Variable) -> Facts {
    let t = flexible_beam::variables::table();
    let vars = &t.info().variables;
    let state = vars.iter().any(|d| d.derivative == Some(v.value_reference));
    let calculated = matches!(v.initial, Some(Initial::Approx | Initial::Calculated));
    Facts {
        state,
        initial_unknown: (calculated
            && (v.causality == Causality::Output || state || v.derivative.is_some()))
            || v.causality == Causality::CalculatedParameter,
    }
}

/// The numbered conditions of section 4.2.4, for one variable:
/// 1: variability ≠ constant with initial exact or approx;
/// 2: causality output, or listed under ModelStructure/InitialUnknowns;
/// 3: variability ≠ constant with initial exact, or causality input;
/// 6: causality input, or causality parameter with variability tunable;
/// 7: always (values for debugging only);
/// 8: always (values for debugging only unless terminated).
fn co_simulation_condition(n: u8, v: Option<&fmi_core::Variable>) -> bool {
    let Some(v) = v else {
        return true;
    };
    let f = facts(v);
    let not_constant = v.variability != Variability::Constant;
    match n {
        1 => not_constant && matches!(v.initial, Some(Initial::Exact | Initial::Approx)),
        2 => v.causality == Causality::Output || f.initial_unknown,
        3 => (not_constant && v.initial == Some(Initial::Exact)) || v.causality == Causality::Input,
        6 => {
            v.causality == Causality::Input
                || (v.causality == Causality::Parameter && v.variability == Variability::Tunable)
        }
        7 | 8 => true,
        other => panic!("condition {other} is not in the co-simulation table"),
    }
}

/// The numbered conditions of section 3.2.3, for one variable:
/// 1, 2, 3 as in Co-Simulation;
/// 4: causality input, or causality parameter with variability tunable;
/// 5: causality input with variability continuous, and a continuous-time
///    state (the clarification of FMI 2.0.1);
/// 7: always (values for debugging only);
/// 8: only for a Pure Discrete-Time FMU, which this is not (it has
///    continuous states).
fn model_exchange_condition(n: u8, v: Option<&fmi_core::Variable>) -> bool {
    match (n, v) {
        // A property of the FMU, whatever the call touches.
        (8, _) => false,
        (_, None) => true,
        (1..=3, v) => co_simulation_condition(n, v),
        (4, v) => co_simulation_condition(6, v),
        (5, Some(v)) => {
            (v.causality == Causality::Input && v.variability == Variability::Continuous)
                || facts(v).state
        }
        (7, _) => true,
        (other, _) => panic!("condition {other} is not in the model-exchange table"),
    }
}

const CS: Interface = Interface {
    name: "Co-Simulation",
    text: CO_SIMULATION,
    columns: CO_SIMULATION_COLUMNS,
    condition: co_simulation_condition,
    reachable: &[
        Instantiated,
        Initialization,
        StepComplete,
        StepFailed,
        Terminated,
        ErrorAtInitialization,
        ErrorWhileRunning,
    ],
    me: false,
};

const ME: Interface = Interface {
    name: "Model Exchange",
    text: MODEL_EXCHANGE,
    columns: MODEL_EXCHANGE_COLUMNS,
    condition: model_exchange_condition,
    reachable: &[
        Instantiated,
        Initialization,
        EventMode,
        ContinuousTimeMode,
        Terminated,
        // A time past stopTime is a warning in Model Exchange (the
        // integrator's look-ahead): the error state is reached from
        // initialization only.
        ErrorAtInitialization,
    ],
    me: true,
};

/// Where the FMU accepts a call the standard's table does not ask it to,
/// with the reason: (function, state, variable; `*` ends a prefix or stands
/// for any variable). Both interfaces.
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

/// The states this FMU can be driven to. In Co-Simulation, stepInProgress
/// and stepCanceled are never entered: steps are synchronous (fmi2DoStep
/// never returns fmi2Pending, so fmi2CancelStep is always out of sequence),
/// and fatal is never returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum St {
    Instantiated,
    Initialization,
    StepComplete,
    StepFailed,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    /// Reached from initialization: parameters that do not build.
    ErrorAtInitialization,
    /// Reached from a running model: a step past the stop time (Co-Simulation).
    ErrorWhileRunning,
}

use St::*;

impl St {
    fn column(self) -> &'static str {
        match self {
            Instantiated => "instantiated",
            Initialization => "initializationMode",
            StepComplete => "stepComplete",
            StepFailed => "stepFailed",
            EventMode => "eventMode",
            ContinuousTimeMode => "continuousTimeMode",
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
    me: bool,
}

impl Drop for Driven<'_> {
    fn drop(&mut self) {
        unsafe { (self.inst.api().fmi2FreeFMUstate)(self.inst.c, &mut self.early) };
    }
}

fn drive<'a>(lib: &'a Library, interface: &Interface, st: St) -> Driven<'a> {
    let (inst, log) = if interface.me {
        lib.instantiate_me("machine")
    } else {
        lib.instantiate("machine")
    };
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
        match (st, interface.me) {
            (Instantiated, _) => {}
            (Initialization, _) => {
                setup(None);
                assert_eq!((a.fmi2EnterInitializationMode)(inst.c), OK);
            }
            (StepComplete, false) | (EventMode, true) => assert_eq!(inst.initialize(), OK),
            (StepFailed, false) => {
                assert_eq!(inst.set_real(&[Var::TauIn.vr()], &[f64::MAX]), OK);
                assert_eq!(inst.initialize(), OK);
                assert_eq!(inst.do_step(0.0, 100.0), DISCARD);
            }
            (ContinuousTimeMode, true) => assert_eq!(inst.initialize_me(), OK),
            (Terminated, me) => {
                if me {
                    assert_eq!(inst.initialize_me(), OK);
                } else {
                    assert_eq!(inst.initialize(), OK);
                }
                assert_eq!((a.fmi2Terminate)(inst.c), OK);
            }
            (ErrorAtInitialization, _) => {
                assert_eq!(inst.set_real(&[Var::L.vr()], &[-1.0]), OK);
                assert_eq!(inst.initialize(), ERROR);
            }
            (ErrorWhileRunning, false) => {
                setup(Some(0.2));
                assert_eq!((a.fmi2EnterInitializationMode)(inst.c), OK);
                assert_eq!((a.fmi2ExitInitializationMode)(inst.c), OK);
                assert_eq!(inst.do_step(0.0, 0.1), OK);
                assert_eq!(inst.do_step(0.1, 0.2), ERROR);
            }
            (st, me) => panic!("{st:?} is not a state of the interface (model exchange: {me})"),
        }
    }
    log.clear();
    Driven {
        inst,
        log,
        early,
        me: interface.me,
    }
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

/// The size of the state vector.
const NX: usize = 2 * beam::MAX_MODES + 4;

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
            d.inst.get_real(&[Var::Omega.vr()]).0
        }),
        c("fmi2GetReal", Some("q[2]"), OK_ONLY, |d| {
            d.inst.get_real(&[Var::Q.vr() + 1]).0
        }),
        // A derivative that does not see the input (in stepFailed the input
        // is f64::MAX, how this FMU gets there, and the accelerations it
        // drives overflow: fmi2Discard).
        c("fmi2GetReal", Some("q_dot[2]"), OK_ONLY, |d| {
            d.inst.get_real(&[Var::QDot.vr() + 1]).0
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
        c("fmi2SetReal", Some("q[2]"), OK_ONLY, |d| {
            d.inst.set_real(&[Var::Q.vr() + 1], &[1e-3])
        }),
        c("fmi2SetReal", Some("theta"), OK_ONLY, |d| {
            d.inst.set_real(&[Var::Theta.vr()], &[0.25])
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
            // Bytes made by a fresh instance of the same interface, so that
            // this call alone is tested.
            let lib = Library::load();
            let (other, _l) = if d.me {
                lib.instantiate_me("donor")
            } else {
                lib.instantiate("donor")
            };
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
        c("fmi2EnterEventMode", None, OK_ONLY, |d| unsafe {
            (d.inst.api().fmi2EnterEventMode)(d.inst.c)
        }),
        c("fmi2NewDiscreteStates", None, OK_ONLY, |d| {
            d.inst.new_discrete_states().0
        }),
        c("fmi2EnterContinuousTimeMode", None, OK_ONLY, |d| unsafe {
            (d.inst.api().fmi2EnterContinuousTimeMode)(d.inst.c)
        }),
        c("fmi2CompletedIntegratorStep", None, OK_ONLY, |d| {
            d.inst.completed_integrator_step().0
        }),
        c("fmi2SetTime", None, OK_ONLY, |d| d.inst.set_time(0.05)),
        c("fmi2SetContinuousStates", None, OK_ONLY, |d| {
            let mut x = [0.0; NX];
            x[0] = 0.1;
            d.inst.set_continuous_states(&x)
        }),
        // One event indicator, the hub friction's stick_slip.
        c("fmi2GetEventIndicators", None, OK_ONLY, |d| unsafe {
            (d.inst.api().fmi2GetEventIndicators)(d.inst.c, [0.0].as_mut_ptr(), 1)
        }),
        c("fmi2GetContinuousStates", None, OK_ONLY, |d| {
            d.inst.continuous_states(NX).0
        }),
        c("fmi2GetDerivatives", None, OK_ONLY, |d| {
            d.inst.derivatives(NX).0
        }),
        c("fmi2GetNominalsOfContinuousStates", None, OK_ONLY, |d| {
            d.inst.nominals(NX).0
        }),
    ]
}

/// The instance's complete state, as bytes.
fn fingerprint(inst: &Instance) -> Vec<u8> {
    let (s, state) = inst.get_state();
    assert_eq!(s, OK);
    inst.serialize(state.ptr).unwrap()
}

/// The table row of a variable named `name` (`omega[1]` is element 1 of the
/// array row `omega`).
fn variable(name: &str) -> fmi_core::Variable {
    let t = flexible_beam::variables::table();
    let row = t
        .info()
        .variables
        .iter()
        .find(|v| (0..v.size()).any(|k| v.element_name(k) == name));
    row.cloned()
        .unwrap_or_else(|| panic!("{name} is not a variable"))
}

/// What the standard (and [`LENIENT`]) say of `call` in `st`.
fn expected(call: &Call, interface: &Interface, st: St, table: &Table) -> (bool, String) {
    let column = interface
        .columns
        .iter()
        .position(|c| *c == st.column())
        .unwrap();
    let cell = table[call.name][column];
    let touched = call.variable.map(variable);
    match cell {
        Cell::Allowed => (true, "x".into()),
        Cell::NotAllowed => (false, "empty cell".into()),
        Cell::Condition(n) => {
            let holds = (interface.condition)(n, touched.as_ref());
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
fn the_transcribed_tables_cover_every_entry_point_and_every_call_here() {
    for interface in [CS, ME] {
        let transcribed = parse(interface.text, interface.columns.len());
        for name in transcribed.keys() {
            assert!(
                fmu_tests::ENTRY_POINTS.contains(name),
                "{}: {name} is an entry point",
                interface.name
            );
        }
        let table = standard(&interface);
        assert_eq!(table.len(), fmu_tests::ENTRY_POINTS.len());
        for call in calls() {
            assert!(table.contains_key(call.name), "{}", call.name);
        }
    }
    // Together the two tables list every entry point: a function is of
    // one interface or of both.
    let cs = parse(CO_SIMULATION, CO_SIMULATION_COLUMNS.len());
    let me = parse(MODEL_EXCHANGE, MODEL_EXCHANGE_COLUMNS.len());
    for name in fmu_tests::ENTRY_POINTS {
        assert!(cs.contains_key(name) || me.contains_key(name), "{name}");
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

fn every_function_in_every_state(interface: Interface) {
    let table = standard(&interface);
    let lib = Library::load();
    let mut checked = 0;
    let mut used = [false; LENIENT.len()];
    for call in calls() {
        for &st in interface.reachable {
            let d = drive(&lib, &interface, st);
            let before = fingerprint(&d.inst);
            let (allowed, why) = expected(&call, &interface, st, &table);
            let status = (call.call)(&d);
            let records = d.log.records();
            let refusal = records
                .iter()
                .rev()
                .find(|r| r.status == ERROR)
                .map(|r| r.message.clone());
            let what = format!(
                "{}: {}({}) in {st:?} ({why})",
                interface.name,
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
    assert_eq!(checked, calls().len() * interface.reachable.len());
    assert!(
        used.iter().all(|u| *u),
        "{}: every leniency is exercised: {used:?}",
        interface.name
    );
}

#[test]
fn every_function_in_every_co_simulation_state_as_the_standard_says() {
    every_function_in_every_state(CS);
}

#[test]
fn every_function_in_every_model_exchange_state_as_the_standard_says() {
    every_function_in_every_state(ME);
}

#[test]
fn the_unreachable_states_stay_unreachable() {
    // stepInProgress needs fmi2DoStep to return fmi2Pending; stepCanceled a
    // cancelled asynchronous step. Neither happens: every step returns at
    // once, and fmi2CancelStep is out of sequence in every reachable state.
    let lib = Library::load();
    for &st in CS.reachable {
        let d = drive(&lib, &CS, st);
        let status = unsafe { (d.inst.api().fmi2CancelStep)(d.inst.c) };
        assert_eq!(status, ERROR);
        assert!(d
            .log
            .last()
            .unwrap()
            .message
            .contains("allowed in: stepInProgress"));
    }
    let d = drive(&lib, &CS, StepComplete);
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
            (a.fmi2EnterEventMode)(null),
            (a.fmi2NewDiscreteStates)(null, &mut fmu_tests::EventInfo::default()),
            (a.fmi2EnterContinuousTimeMode)(null),
            (a.fmi2CompletedIntegratorStep)(null, 1, &mut 0, &mut 0),
            (a.fmi2SetTime)(null, 0.0),
            (a.fmi2SetContinuousStates)(null, [0.0; NX].as_ptr(), NX),
            (a.fmi2GetEventIndicators)(null, [0.0].as_mut_ptr(), 1),
            (a.fmi2GetContinuousStates)(null, [0.0; NX].as_mut_ptr(), NX),
            (a.fmi2GetDerivatives)(null, [0.0; NX].as_mut_ptr(), NX),
            (a.fmi2GetNominalsOfContinuousStates)(null, [0.0; NX].as_mut_ptr(), NX),
        ];
        assert_eq!(statuses.len(), fmu_tests::ENTRY_POINTS.len() - 4);
        assert!(statuses.iter().all(|&s| s == ERROR), "{statuses:?}");
        (a.fmi2FreeInstance)(null);
        // A pointer that is not an instance (zeroed memory) is recognised too.
        let mut fake = vec![0u64; 4096];
        assert_eq!((a.fmi2DoStep)(fake.as_mut_ptr().cast(), 0.0, 0.1, 0), ERROR);
        (a.fmi2FreeInstance)(fake.as_mut_ptr().cast());
    }
    assert!(ptr.is_null());
}
