//! Which function may be called in which state: the one table of the FMI
//! 2.0 calling sequence (FMI 2.0.4, section 4.2.4 "State Machine of Calling
//! Sequence from Master to Slave", for Co-Simulation), a mask of states per
//! function, and the conditions the standard puts on the variables that the
//! getters and setters may touch in each state. Every entry point consults
//! [`check`] before it does anything.

use std::fmt;

use crate::variables::{Causality, Initial, Variability, Variable};

/// States of the FMI 2.0 co-simulation state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum State {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated = 0,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode = 1,
    /// Ready for fmi2DoStep.
    StepComplete = 2,
    /// An asynchronous step is running (never entered: steps are synchronous).
    StepInProgress = 3,
    /// fmi2DoStep returned fmi2Discard: the step was not computed.
    StepFailed = 4,
    /// A step was cancelled (never entered: steps are synchronous).
    StepCanceled = 5,
    /// After fmi2Terminate.
    Terminated = 6,
    /// After a call returned fmi2Error because the model cannot go on.
    Error = 7,
}

impl State {
    /// Every state, in the column order of the standard's table.
    pub const ALL: [State; 8] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::StepInProgress,
        State::StepFailed,
        State::StepCanceled,
        State::Terminated,
        State::Error,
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
        }
    }
}

impl fmt::Display for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The FMI 2.0 functions that take an instance.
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
}

const I: u16 = State::Instantiated.bit();
const INIT: u16 = State::InitializationMode.bit();
const DONE: u16 = State::StepComplete.bit();
const BUSY: u16 = State::StepInProgress.bit();
const FAILED: u16 = State::StepFailed.bit();
const CANCELED: u16 = State::StepCanceled.bit();
const TERM: u16 = State::Terminated.bit();
const ERR: u16 = State::Error.bit();

use Function as F;

/// One row of the table: the function, its C name, and the states in which
/// the standard allows it (a numbered cell counts as allowed; its condition
/// on the variable is checked by [`may_set`]).
#[rustfmt::skip]
const RULES: [(Function, &str, u16); 31] = [
    (F::SetDebugLogging, "fmi2SetDebugLogging", I | INIT | DONE | BUSY | FAILED | CANCELED | TERM | ERR),
    (F::FreeInstance, "fmi2FreeInstance", I | INIT | DONE | FAILED | CANCELED | TERM | ERR),
    (F::SetupExperiment, "fmi2SetupExperiment", I),
    (F::EnterInitializationMode, "fmi2EnterInitializationMode", I),
    (F::ExitInitializationMode, "fmi2ExitInitializationMode", INIT),
    (F::Terminate, "fmi2Terminate", DONE | FAILED),
    (F::Reset, "fmi2Reset", I | INIT | DONE | FAILED | CANCELED | TERM | ERR),
    (F::GetReal, "fmi2GetReal", INIT | DONE | FAILED | CANCELED | TERM | ERR),
    (F::GetInteger, "fmi2GetInteger", INIT | DONE | FAILED | CANCELED | TERM | ERR),
    (F::GetBoolean, "fmi2GetBoolean", INIT | DONE | FAILED | CANCELED | TERM | ERR),
    (F::GetString, "fmi2GetString", INIT | DONE | FAILED | CANCELED | TERM | ERR),
    (F::SetReal, "fmi2SetReal", I | INIT | DONE),
    (F::SetInteger, "fmi2SetInteger", I | INIT | DONE),
    (F::SetBoolean, "fmi2SetBoolean", I | INIT | DONE),
    (F::SetString, "fmi2SetString", I | INIT | DONE),
    (F::GetFMUstate, "fmi2GetFMUstate", I | INIT | DONE | FAILED | CANCELED | TERM | ERR),
    (F::SetFMUstate, "fmi2SetFMUstate", I | INIT | DONE | FAILED | CANCELED | TERM | ERR),
    (F::FreeFMUstate, "fmi2FreeFMUstate", I | INIT | DONE | FAILED | CANCELED | TERM | ERR),
    (F::SerializedFMUstateSize, "fmi2SerializedFMUstateSize", I | INIT | DONE | FAILED | CANCELED | TERM | ERR),
    (F::SerializeFMUstate, "fmi2SerializeFMUstate", I | INIT | DONE | FAILED | CANCELED | TERM | ERR),
    (F::DeSerializeFMUstate, "fmi2DeSerializeFMUstate", I | INIT | DONE | FAILED | CANCELED | TERM | ERR),
    (F::GetDirectionalDerivative, "fmi2GetDirectionalDerivative", INIT | DONE | FAILED | CANCELED | TERM | ERR),
    (F::SetRealInputDerivatives, "fmi2SetRealInputDerivatives", I | INIT | DONE),
    (F::GetRealOutputDerivatives, "fmi2GetRealOutputDerivatives", DONE | FAILED | CANCELED | TERM | ERR),
    (F::DoStep, "fmi2DoStep", DONE),
    (F::CancelStep, "fmi2CancelStep", BUSY),
    (F::GetStatus, "fmi2GetStatus", DONE | BUSY | FAILED | TERM),
    (F::GetRealStatus, "fmi2GetRealStatus", DONE | BUSY | FAILED | TERM),
    (F::GetIntegerStatus, "fmi2GetIntegerStatus", DONE | BUSY | FAILED | TERM),
    (F::GetBooleanStatus, "fmi2GetBooleanStatus", DONE | BUSY | FAILED | TERM),
    (F::GetStringStatus, "fmi2GetStringStatus", DONE | BUSY | FAILED | TERM),
];

/// The table, read at run time from one place (a `const` indexed at run time
/// may be copied onto the stack at every use).
static TABLE: [(Function, &str, u16); 31] = RULES;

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

    /// Whether the standard allows the function in `state`.
    #[inline]
    pub fn allowed_in(self, state: State) -> bool {
        TABLE[self as usize].2 & state.bit() != 0
    }

    /// The states in which the function is allowed.
    pub fn allowed_states(self) -> impl Iterator<Item = State> {
        State::ALL.into_iter().filter(move |s| self.allowed_in(*s))
    }
}

/// Ok when `function` may be called in `state`; else the "illegal call
/// sequence" text, naming the state and the states that allow the call.
#[inline]
pub fn check(function: Function, state: State) -> Result<(), String> {
    if function.allowed_in(state) {
        Ok(())
    } else {
        Err(illegal(function, state))
    }
}

#[cold]
fn illegal(function: Function, state: State) -> String {
    let allowed: Vec<&str> = function.allowed_states().map(State::name).collect();
    format!(
        "illegal call sequence: not allowed in state {state} (allowed in: {})",
        if allowed.is_empty() {
            "none".to_owned()
        } else {
            allowed.join(", ")
        }
    )
}

/// Ok when a setter may write `v` in `state`, by the numbered conditions of
/// the table; else why not.
///
/// - instantiated (1): a non-constant variable with initial exact or approx;
///   and, beyond the standard, inputs (fmpy sets the start values of inputs
///   before fmi2EnterInitializationMode, as FMI 3.0 allows).
/// - initializationMode (3): a non-constant variable with initial exact, or an input.
/// - stepComplete (6): an input, or a tunable parameter.
pub fn may_set(state: State, v: &Variable) -> Result<(), String> {
    use Causality as C;
    let not_constant = v.variability != Variability::Constant;
    let allowed = match (state, v.causality) {
        (_, C::Output | C::CalculatedParameter | C::Local | C::Independent) => false,
        (_, C::Input) => matches!(
            state,
            State::Instantiated | State::InitializationMode | State::StepComplete
        ),
        (State::Instantiated, _) => {
            not_constant && matches!(v.initial, Some(Initial::Exact | Initial::Approx))
        }
        (State::InitializationMode, _) => not_constant && v.initial == Some(Initial::Exact),
        (State::StepComplete, C::Parameter) => v.variability == Variability::Tunable,
        _ => false,
    };
    if allowed {
        Ok(())
    } else {
        Err(format!(
            "{} ({:?}, {:?}) cannot be set in state {state}",
            v.name, v.causality, v.variability
        ))
    }
}
