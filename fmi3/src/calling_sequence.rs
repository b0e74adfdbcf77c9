//! Which FMI 3.0 function may be called in which state, in one place: the
//! "Allowed Function Calls" of each state of FMI 3.0.2 sections 2.3
//! (common states, the super states FMU State Settable and Initialized),
//! 3.2 (Continuous-Time Mode) and 4.2 (Step Mode), for the two interfaces
//! this layer serves. A call outside them returns fmi3Error and, as every
//! fmi3Error in the super state FMU State Settable does, moves the
//! instance to Terminated (section 2.3).

use std::fmt;

pub use fmi_core::Interface;
use fmi_core::{Causality, Initial, Mode, Variability, Variable};

/// The states of the FMI 3.0 state machine this layer can be in
/// (Reconfiguration Mode and Clock Activation Mode need tunable structural
/// parameters or clocks, which no model of this layer has; Intermediate
/// Update Mode is the callback itself, during which the importer may call
/// nothing: no variable is an intermediate one).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum State {
    /// After instantiation or fmi3Reset.
    Instantiated = 0,
    /// Structural parameters may be set (fmi3EnterConfigurationMode).
    ConfigurationMode = 1,
    /// Between fmi3EnterInitializationMode and fmi3ExitInitializationMode.
    InitializationMode = 2,
    /// Discrete updates (Model Exchange; Co-Simulation with eventModeUsed).
    EventMode = 3,
    /// Co-Simulation: ready for fmi3DoStep.
    StepMode = 4,
    /// Model Exchange: the importer integrates.
    ContinuousTimeMode = 5,
    /// After fmi3Terminate, or any fmi3Error.
    Terminated = 6,
}

impl State {
    /// Every state, in code order.
    pub const ALL: [State; 7] = [
        State::Instantiated,
        State::ConfigurationMode,
        State::InitializationMode,
        State::EventMode,
        State::StepMode,
        State::ContinuousTimeMode,
        State::Terminated,
    ];

    /// The standard's name.
    pub fn name(self) -> &'static str {
        match self {
            State::Instantiated => "Instantiated",
            State::ConfigurationMode => "Configuration Mode",
            State::InitializationMode => "Initialization Mode",
            State::EventMode => "Event Mode",
            State::StepMode => "Step Mode",
            State::ContinuousTimeMode => "Continuous-Time Mode",
            State::Terminated => "Terminated",
        }
    }

    const fn bit(self) -> u8 {
        1 << self as u8
    }
}

impl fmt::Display for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl Mode for State {
    const MAGIC: &'static [u8; 8] = b"FMI3SNAP";
    const INSTANTIATED: State = State::Instantiated;

    fn code(self) -> u8 {
        self as u8
    }

    fn from_code(code: u8) -> Option<State> {
        State::ALL.get(usize::from(code)).copied()
    }

    fn fits(self, interface: Interface) -> bool {
        match self {
            State::StepMode => interface == Interface::CoSimulation,
            State::EventMode | State::ContinuousTimeMode => interface == Interface::ModelExchange,
            _ => true,
        }
    }

    fn needs_model(self) -> bool {
        matches!(
            self,
            State::EventMode | State::StepMode | State::ContinuousTimeMode
        )
    }
}

/// The FMI 3.0 functions that take an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Function {
    /// fmi3SetDebugLogging.
    SetDebugLogging,
    /// fmi3FreeInstance.
    FreeInstance,
    /// fmi3Reset.
    Reset,
    /// fmi3GetFMUState, fmi3SetFMUState, fmi3FreeFMUState, the serialization functions.
    FmuState,
    /// fmi3EnterConfigurationMode.
    EnterConfigurationMode,
    /// fmi3ExitConfigurationMode.
    ExitConfigurationMode,
    /// fmi3EnterInitializationMode.
    EnterInitializationMode,
    /// fmi3ExitInitializationMode.
    ExitInitializationMode,
    /// fmi3Get{VariableType}.
    Get,
    /// fmi3Set{VariableType}.
    Set,
    /// fmi3GetNumberOfContinuousStates, fmi3GetNumberOfEventIndicators.
    GetNumberOf,
    /// fmi3GetContinuousStates, fmi3GetContinuousStateDerivatives, fmi3GetEventIndicators.
    GetStates,
    /// fmi3GetNominalsOfContinuousStates.
    GetNominals,
    /// fmi3GetDirectionalDerivative, fmi3GetAdjointDerivative.
    Derivatives,
    /// fmi3GetNumberOfVariableDependencies, fmi3GetVariableDependencies.
    Dependencies,
    /// fmi3GetClock, fmi3SetClock.
    Clocks,
    /// fmi3GetIntervalDecimal, fmi3GetIntervalFraction, fmi3GetShiftDecimal,
    /// fmi3GetShiftFraction and their setters.
    IntervalsAndShifts,
    /// fmi3EvaluateDiscreteStates, fmi3UpdateDiscreteStates.
    DiscreteStates,
    /// fmi3EnterContinuousTimeMode.
    EnterContinuousTimeMode,
    /// fmi3EnterStepMode.
    EnterStepMode,
    /// fmi3EnterEventMode.
    EnterEventMode,
    /// fmi3Terminate.
    Terminate,
    /// fmi3SetTime, fmi3SetContinuousStates, fmi3CompletedIntegratorStep.
    Integrate,
    /// fmi3DoStep.
    DoStep,
    /// fmi3GetOutputDerivatives.
    GetOutputDerivatives,
    /// fmi3ActivateModelPartition (Scheduled Execution).
    ActivateModelPartition,
}

use State as S;
const I: u8 = S::Instantiated.bit();
const CONF: u8 = S::ConfigurationMode.bit();
const INIT: u8 = S::InitializationMode.bit();
const EVENT: u8 = S::EventMode.bit();
const STEP: u8 = S::StepMode.bit();
const CT: u8 = S::ContinuousTimeMode.bit();
const TERM: u8 = S::Terminated.bit();
const EVERY: u8 = I | CONF | INIT | EVENT | STEP | CT | TERM;
const NONE: u8 = 0;

/// Per function: (Co-Simulation states, Model Exchange states). Sources:
/// FMU State Settable (every state): fmi3SetDebugLogging, fmi3Reset,
/// fmi3FreeInstance, the FMU-state functions. Instantiated: Set,
/// fmi3EnterConfigurationMode, fmi3GetNumberOf* (ME),
/// fmi3EnterInitializationMode, and Get of start values (its table of
/// equations). Configuration Mode: Set, fmi3ExitConfigurationMode.
/// Initialization Mode: Set, Get, fmi3GetContinuousStates and
/// ...Derivatives, fmi3GetNominals..., fmi3GetEventIndicators (ME), the
/// derivatives, the interval and shift functions, fmi3ExitInitializationMode.
/// Initialized (Event, Step, Continuous-Time Mode): fmi3GetNominals...
/// (ME), fmi3Terminate. Event Mode (ME): Set, Get, fmi3GetClock and
/// fmi3SetClock, the interval functions, the derivatives,
/// the state getters, fmi3GetNumberOf*, the discrete-state functions,
/// fmi3EnterContinuousTimeMode. Continuous-Time Mode: fmi3SetTime, Set,
/// Get, fmi3SetContinuousStates, the state getters,
/// fmi3CompletedIntegratorStep, fmi3EnterEventMode, the derivatives. Step
/// Mode: Set, Get, fmi3GetOutputDerivatives, the derivatives, fmi3DoStep,
/// fmi3EnterEventMode. Event Mode in Co-Simulation (2.3.5, with
/// eventModeUsed): as in Model Exchange but fmi3EnterStepMode for
/// fmi3EnterContinuousTimeMode and no state functions. Terminated: Get, the state getters and nominals
/// (ME), the derivatives, fmi3GetOutputDerivatives (CS). The per-element
/// dependencies may be asked for from initialization on. The derivatives
/// in Continuous-Time Mode: section 2.2.11 defines their unknowns there
/// (the lists of section 3.2 omit them). fmi3GetNumberOfContinuousStates
/// and fmi3GetNumberOfEventIndicators are answered in every Model Exchange
/// state, not only in Instantiated and Event Mode as the lists say: they
/// change nothing, the Reference-FMUs answer them anywhere, and fmusim
/// calls them right after fmi3EnterContinuousTimeMode. fmi3EnterConfigurationMode from
/// Event or Step Mode (to Reconfiguration Mode) needs a tunable structural
/// parameter, which this layer does not have, so it is refused as out of
/// sequence. fmi3EnterEventMode in Co-Simulation needs eventModeUsed
/// (section 4.2.1), a rule of the instance, not of the state
/// ([`crate::Instance::enter_event_mode`]).
#[rustfmt::skip]
const RULES: [(Function, u8, u8); 26] = [
    //                                    Co-Simulation                        Model Exchange
    (Function::SetDebugLogging,          EVERY,                               EVERY),
    (Function::FreeInstance,             EVERY,                               EVERY),
    (Function::Reset,                    EVERY,                               EVERY),
    (Function::FmuState,                 EVERY,                               EVERY),
    (Function::EnterConfigurationMode,   I,                                   I),
    (Function::ExitConfigurationMode,    CONF,                                CONF),
    (Function::EnterInitializationMode,  I,                                   I),
    (Function::ExitInitializationMode,   INIT,                                INIT),
    (Function::Get,                      I | INIT | EVENT | STEP | TERM,      I | INIT | EVENT | CT | TERM),
    (Function::Set,                      I | CONF | INIT | EVENT | STEP,      I | CONF | INIT | EVENT | CT),
    (Function::GetNumberOf,              NONE,                                EVERY),
    (Function::GetStates,                NONE,                                INIT | EVENT | CT | TERM),
    (Function::GetNominals,              NONE,                                INIT | EVENT | CT | TERM),
    (Function::Derivatives,              INIT | EVENT | STEP | TERM,          INIT | EVENT | CT | TERM),
    (Function::Dependencies,             INIT | EVENT | STEP | TERM,          INIT | EVENT | CT | TERM),
    (Function::Clocks,                   EVENT,                               EVENT),
    (Function::IntervalsAndShifts,       INIT | EVENT,                        INIT | EVENT),
    (Function::DiscreteStates,           EVENT,                               EVENT),
    (Function::EnterContinuousTimeMode,  NONE,                                EVENT),
    (Function::EnterStepMode,            EVENT,                               NONE),
    (Function::EnterEventMode,           STEP,                                CT),
    (Function::Terminate,                EVENT | STEP,                        EVENT | CT),
    (Function::Integrate,                NONE,                                CT),
    (Function::DoStep,                   STEP,                                NONE),
    (Function::GetOutputDerivatives,     STEP | TERM,                         NONE),
    (Function::ActivateModelPartition,   NONE,                                NONE),
];

static TABLE: [(Function, u8, u8); 26] = RULES;

// Each row sits at the index of its function.
const _: () = {
    let mut i = 0;
    while i < RULES.len() {
        assert!(RULES[i].0 as usize == i);
        i += 1;
    }
};

/// Ok when `function` (named `name` in messages) may be called in `state`
/// of an `interface` instance; else the "illegal call sequence" text.
pub fn check(
    function: Function,
    name: &str,
    interface: Interface,
    state: State,
) -> Result<(), String> {
    let row = &TABLE[function as usize];
    let mask = match interface {
        Interface::CoSimulation => row.1,
        Interface::ModelExchange => row.2,
    };
    if mask & state.bit() != 0 {
        return Ok(());
    }
    let allowed: Vec<&str> = State::ALL
        .iter()
        .filter(|s| mask & s.bit() != 0)
        .map(|s| s.name())
        .collect();
    Err(if allowed.is_empty() {
        format!(
            "illegal call sequence: {name} is not available to a {} instance (state {state})",
            interface.name()
        )
    } else {
        format!(
            "illegal call sequence: {name} is not allowed in state {state} (allowed in: {})",
            allowed.join(", ")
        )
    })
}

/// Whether a variable may be set in `state` (FMI 3.0.2 sections 2.3, 3.2.1
/// and 4.2.1, the "Allowed Function Calls" of fmi3Set{VariableType} per
/// state; `is_state`: the variable is a continuous-time state of a Model
/// Exchange instance):
/// - Instantiated: a non-constant variable with initial exact or approx
///   that is not a structural parameter (those need Configuration Mode),
///   or an input.
/// - Configuration Mode: a structural parameter only.
/// - Initialization Mode: a non-constant variable with initial exact that
///   is not a structural parameter, or an input.
/// - Event Mode (2.3.5): an input, a tunable parameter, a continuous-time
///   state.
/// - Continuous-Time Mode (3.2.1): a continuous input, a continuous-time
///   state.
/// - Step Mode (4.2.1): an input, a tunable parameter.
#[inline]
pub fn may_set(state: State, v: &Variable, structural: bool, is_state: bool) -> Result<(), String> {
    let not_constant = v.variability != Variability::Constant;
    let input = v.causality == Causality::Input;
    let tunable =
        v.causality == Causality::Parameter && v.variability == Variability::Tunable && !structural;
    let allowed = match state {
        State::Instantiated => {
            input
                || (!structural
                    && not_constant
                    && matches!(v.initial, Some(Initial::Exact | Initial::Approx)))
        }
        State::ConfigurationMode => structural,
        State::InitializationMode => {
            input || (!structural && not_constant && v.initial == Some(Initial::Exact))
        }
        State::EventMode => input || tunable || is_state,
        State::ContinuousTimeMode => {
            (input && v.variability == Variability::Continuous) || is_state
        }
        State::StepMode => input || tunable,
        State::Terminated => false,
    };
    if allowed {
        Ok(())
    } else {
        Err(not_settable(state, v, structural))
    }
}

#[cold]
fn not_settable(state: State, v: &Variable, structural: bool) -> String {
    if structural {
        format!(
            "{} is a structural parameter: it can be set in Configuration Mode only (fmi3EnterConfigurationMode from Instantiated), not in state {state}",
            v.name
        )
    } else {
        format!(
            "{} ({:?}, {:?}) cannot be set in state {state}",
            v.name, v.causality, v.variability
        )
    }
}
