//! Which function may be called in which state: the one table of the FMI
//! 2.0 calling sequence, for Co-Simulation (FMI 2.0.4 section 4.2.4 "State
//! Machine of Calling Sequence from Master to Slave") and Model Exchange
//! (section 3.2.3 "State Machine of Calling Sequence"), a mask of states per
//! function and interface, and the conditions the standard puts on the
//! variables that the getters and setters may touch in each state. Every
//! entry point consults [`check`] before it does anything.

use std::fmt;

pub use fmi_core::Interface;
use fmi_core::{Causality, Initial, Mode, Variability, Variable};

/// States of the FMI 2.0 state machines (Co-Simulation and Model Exchange
/// share instantiated, initializationMode, terminated and error).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum State {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated = 0,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode = 1,
    /// Co-Simulation: ready for fmi2DoStep.
    StepComplete = 2,
    /// Co-Simulation: an asynchronous step is running (never entered: steps
    /// are synchronous).
    StepInProgress = 3,
    /// Co-Simulation: fmi2DoStep returned fmi2Discard, the step was not computed.
    StepFailed = 4,
    /// Co-Simulation: a step was cancelled (never entered: steps are synchronous).
    StepCanceled = 5,
    /// After fmi2Terminate.
    Terminated = 6,
    /// After a call returned fmi2Error because the model cannot go on.
    Error = 7,
    /// Model Exchange: at an event (after fmi2ExitInitializationMode or fmi2EnterEventMode).
    EventMode = 8,
    /// Model Exchange: integrating (after fmi2EnterContinuousTimeMode).
    ContinuousTimeMode = 9,
}

impl State {
    /// Every state: the columns of the Co-Simulation table, then Model
    /// Exchange's own.
    pub const ALL: [State; 10] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::StepInProgress,
        State::StepFailed,
        State::StepCanceled,
        State::Terminated,
        State::Error,
        State::EventMode,
        State::ContinuousTimeMode,
    ];

    const fn bit(self) -> u16 {
        1 << self as u8
    }

    /// The name the standard gives the state.
    pub fn name(self) -> &'static str {
        match self {
            State::Instantiated => "instantiated",
            State::InitializationMode => "initializationMode",
            State::StepComplete => "stepComplete",
            State::StepInProgress => "stepInProgress",
            State::StepFailed => "stepFailed",
            State::StepCanceled => "stepCanceled",
            State::Terminated => "terminated",
            State::Error => "error",
            State::EventMode => "eventMode",
            State::ContinuousTimeMode => "continuousTimeMode",
        }
    }
}

impl fmt::Display for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The FMI 2.0 functions that take an instance (both interfaces).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum Function {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetEventIndicators,
    GetContinuousStates,
    GetDerivatives,
    GetNominalsOfContinuousStates,
}

const I: u16 = State::Instantiated.bit();
const INIT: u16 = State::InitializationMode.bit();
const DONE: u16 = State::StepComplete.bit();
const BUSY: u16 = State::StepInProgress.bit();
const FAILED: u16 = State::StepFailed.bit();
const CANCELED: u16 = State::StepCanceled.bit();
const TERM: u16 = State::Terminated.bit();
const ERR: u16 = State::Error.bit();
const EVENT: u16 = State::EventMode.bit();
const CT: u16 = State::ContinuousTimeMode.bit();
const NONE: u16 = 0;

use Function as F;

/// One row of the table: the function, its C name, and the states in which
/// the standard allows it for Co-Simulation and for Model Exchange (a
/// numbered cell counts as allowed; its condition on the variable is checked
/// by [`may_set`]). A function of one interface only has no states in the
/// other.
#[rustfmt::skip]
const RULES: [(Function, &str, u16, u16); 41] = [
    //                                                       Co-Simulation                                         Model Exchange
    (F::SetDebugLogging, "fmi2SetDebugLogging",             I | INIT | DONE | BUSY | FAILED | CANCELED | TERM | ERR, I | INIT | EVENT | CT | TERM | ERR),
    (F::FreeInstance, "fmi2FreeInstance",                   I | INIT | DONE | FAILED | CANCELED | TERM | ERR,        I | INIT | EVENT | CT | TERM | ERR),
    (F::SetupExperiment, "fmi2SetupExperiment",             I,                                                     I),
    (F::EnterInitializationMode, "fmi2EnterInitializationMode", I,                                                 I),
    (F::ExitInitializationMode, "fmi2ExitInitializationMode", INIT,                                                INIT),
    (F::Terminate, "fmi2Terminate",                         DONE | FAILED,                                         EVENT | CT),
    (F::Reset, "fmi2Reset",                                 I | INIT | DONE | FAILED | CANCELED | TERM | ERR,        I | INIT | EVENT | CT | TERM | ERR),
    (F::GetReal, "fmi2GetReal",                             INIT | DONE | FAILED | CANCELED | TERM | ERR,            INIT | EVENT | CT | TERM | ERR),
    (F::GetInteger, "fmi2GetInteger",                       INIT | DONE | FAILED | CANCELED | TERM | ERR,            INIT | EVENT | CT | TERM | ERR),
    (F::GetBoolean, "fmi2GetBoolean",                       INIT | DONE | FAILED | CANCELED | TERM | ERR,            INIT | EVENT | CT | TERM | ERR),
    (F::GetString, "fmi2GetString",                         INIT | DONE | FAILED | CANCELED | TERM | ERR,            INIT | EVENT | CT | TERM | ERR),
    (F::SetReal, "fmi2SetReal",                             I | INIT | DONE,                                       I | INIT | EVENT | CT),
    (F::SetInteger, "fmi2SetInteger",                       I | INIT | DONE,                                       I | INIT | EVENT),
    (F::SetBoolean, "fmi2SetBoolean",                       I | INIT | DONE,                                       I | INIT | EVENT),
    (F::SetString, "fmi2SetString",                         I | INIT | DONE,                                       I | INIT | EVENT),
    (F::GetFMUstate, "fmi2GetFMUstate",                     I | INIT | DONE | FAILED | CANCELED | TERM | ERR,        I | INIT | EVENT | CT | TERM | ERR),
    (F::SetFMUstate, "fmi2SetFMUstate",                     I | INIT | DONE | FAILED | CANCELED | TERM | ERR,        I | INIT | EVENT | CT | TERM | ERR),
    (F::FreeFMUstate, "fmi2FreeFMUstate",                   I | INIT | DONE | FAILED | CANCELED | TERM | ERR,        I | INIT | EVENT | CT | TERM | ERR),
    (F::SerializedFMUstateSize, "fmi2SerializedFMUstateSize", I | INIT | DONE | FAILED | CANCELED | TERM | ERR,      I | INIT | EVENT | CT | TERM | ERR),
    (F::SerializeFMUstate, "fmi2SerializeFMUstate",         I | INIT | DONE | FAILED | CANCELED | TERM | ERR,        I | INIT | EVENT | CT | TERM | ERR),
    (F::DeSerializeFMUstate, "fmi2DeSerializeFMUstate",     I | INIT | DONE | FAILED | CANCELED | TERM | ERR,        I | INIT | EVENT | CT | TERM | ERR),
    (F::GetDirectionalDerivative, "fmi2GetDirectionalDerivative", INIT | DONE | FAILED | CANCELED | TERM | ERR,      INIT | EVENT | CT | TERM | ERR),
    (F::SetRealInputDerivatives, "fmi2SetRealInputDerivatives", I | INIT | DONE,                                   NONE),
    (F::GetRealOutputDerivatives, "fmi2GetRealOutputDerivatives", DONE | FAILED | CANCELED | TERM | ERR,           NONE),
    (F::DoStep, "fmi2DoStep",                               DONE,                                                  NONE),
    (F::CancelStep, "fmi2CancelStep",                       BUSY,                                                  NONE),
    (F::GetStatus, "fmi2GetStatus",                         DONE | BUSY | FAILED | TERM,                           NONE),
    (F::GetRealStatus, "fmi2GetRealStatus",                 DONE | BUSY | FAILED | TERM,                           NONE),
    (F::GetIntegerStatus, "fmi2GetIntegerStatus",           DONE | BUSY | FAILED | TERM,                           NONE),
    (F::GetBooleanStatus, "fmi2GetBooleanStatus",           DONE | BUSY | FAILED | TERM,                           NONE),
    (F::GetStringStatus, "fmi2GetStringStatus",             DONE | BUSY | FAILED | TERM,                           NONE),
    (F::EnterEventMode, "fmi2EnterEventMode",               NONE,                                                  EVENT | CT),
    (F::NewDiscreteStates, "fmi2NewDiscreteStates",         NONE,                                                  EVENT),
    (F::EnterContinuousTimeMode, "fmi2EnterContinuousTimeMode", NONE,                                              EVENT),
    (F::CompletedIntegratorStep, "fmi2CompletedIntegratorStep", NONE,                                              CT),
    (F::SetTime, "fmi2SetTime",                             NONE,                                                  CT),
    (F::SetContinuousStates, "fmi2SetContinuousStates",     NONE,                                                  CT),
    (F::GetEventIndicators, "fmi2GetEventIndicators",       NONE,                                                  INIT | EVENT | CT | TERM | ERR),
    (F::GetContinuousStates, "fmi2GetContinuousStates",     NONE,                                                  INIT | EVENT | CT | TERM | ERR),
    (F::GetDerivatives, "fmi2GetDerivatives",               NONE,                                                  INIT | EVENT | CT | TERM | ERR),
    (F::GetNominalsOfContinuousStates, "fmi2GetNominalsOfContinuousStates", NONE,                                  I | INIT | EVENT | CT | TERM | ERR),
];

/// The table, read at run time from one place (a `const` indexed at run time
/// may be copied onto the stack at every use).
static TABLE: [(Function, &str, u16, u16); 41] = RULES;

// Each row sits at the index of its function.
const _: () = {
    let mut i = 0;
    while i < RULES.len() {
        assert!(RULES[i].0 as usize == i);
        i += 1;
    }
};

impl Function {
    /// The C name, `fmi2...`.
    pub fn name(self) -> &'static str {
        TABLE[self as usize].1
    }

    /// Whether the standard allows the function in `state` for `interface`.
    #[inline]
    pub fn allowed_in(self, interface: Interface, state: State) -> bool {
        let row = &TABLE[self as usize];
        let mask = match interface {
            Interface::CoSimulation => row.2,
            Interface::ModelExchange => row.3,
        };
        mask & state.bit() != 0
    }

    /// The states in which the function is allowed for `interface`.
    pub fn allowed_states(self, interface: Interface) -> impl Iterator<Item = State> {
        State::ALL
            .into_iter()
            .filter(move |s| self.allowed_in(interface, *s))
    }
}

/// Ok when `function` may be called in `state` of an `interface` instance;
/// else the "illegal call sequence" text, naming the state and the states
/// that allow the call (or that the function is of the other interface).
#[inline]
pub fn check(function: Function, interface: Interface, state: State) -> Result<(), String> {
    if function.allowed_in(interface, state) {
        Ok(())
    } else {
        Err(illegal(function, interface, state))
    }
}

#[cold]
fn illegal(function: Function, interface: Interface, state: State) -> String {
    let allowed: Vec<&str> = function
        .allowed_states(interface)
        .map(State::name)
        .collect();
    if allowed.is_empty() {
        let other = match interface {
            Interface::CoSimulation => Interface::ModelExchange,
            Interface::ModelExchange => Interface::CoSimulation,
        };
        format!(
            "illegal call sequence: a {} function, not available to a {} instance (state {state})",
            other.name(),
            interface.name()
        )
    } else {
        format!(
            "illegal call sequence: not allowed in state {state} (allowed in: {})",
            allowed.join(", ")
        )
    }
}

/// Ok when a setter may write `v` in `state`, by the numbered conditions of
/// the table; else why not.
///
/// - instantiated (1): a non-constant variable with initial exact or approx;
///   and, beyond the standard, inputs (fmpy sets the start values of inputs
///   before fmi2EnterInitializationMode, as FMI 3.0 allows).
/// - initializationMode (3): a non-constant variable with initial exact, or an input.
/// - stepComplete (6) and eventMode (4): an input, or a tunable parameter.
/// - continuousTimeMode (5): a continuous input, or a continuous-time state
///   (`is_state`).
#[inline]
pub fn may_set(state: State, v: &Variable, element: usize, is_state: bool) -> Result<(), String> {
    use Causality as C;
    let not_constant = v.variability != Variability::Constant;
    let input = v.causality == C::Input;
    let allowed = match state {
        State::Instantiated => {
            input || (not_constant && matches!(v.initial, Some(Initial::Exact | Initial::Approx)))
        }
        State::InitializationMode => input || (not_constant && v.initial == Some(Initial::Exact)),
        State::StepComplete | State::EventMode => {
            input || (v.causality == C::Parameter && v.variability == Variability::Tunable)
        }
        State::ContinuousTimeMode => {
            is_state || (input && v.variability == Variability::Continuous)
        }
        _ => false,
    };
    if allowed {
        Ok(())
    } else {
        Err(not_settable(state, v, element))
    }
}

#[cold]
fn not_settable(state: State, v: &Variable, element: usize) -> String {
    format!(
        "{} ({:?}, {:?}) cannot be set in state {state}",
        v.element_name(element),
        v.causality,
        v.variability
    )
}

impl Mode for State {
    const MAGIC: &'static [u8; 8] = b"FMI2SNAP";
    const INSTANTIATED: State = State::Instantiated;

    fn code(self) -> u8 {
        self as u8
    }

    fn from_code(code: u8) -> Option<State> {
        State::ALL.get(usize::from(code)).copied()
    }

    fn fits(self, interface: Interface) -> bool {
        match self {
            State::StepComplete
            | State::StepInProgress
            | State::StepFailed
            | State::StepCanceled => interface == Interface::CoSimulation,
            State::EventMode | State::ContinuousTimeMode => interface == Interface::ModelExchange,
            _ => true,
        }
    }

    fn needs_model(self) -> bool {
        matches!(
            self,
            State::StepComplete
                | State::StepFailed
                | State::StepCanceled
                | State::Terminated
                | State::EventMode
                | State::ContinuousTimeMode
        )
    }
}
