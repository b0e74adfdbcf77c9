//! A generic FMI 2.0 export layer (Co-Simulation, and Model Exchange for
//! models that declare continuous states).
//!
//! A model provides a [`ModelInfo`] (identity and variable table) and
//! implements [`Model`] (build from parameters, compute outputs, step); the
//! layer serves it through the FMI 2.0 C ABI with the full state machine,
//! argument checks and logging. [`export_fmi2!`] exports the entry points.
//! Nothing here knows which model it serves.

#![warn(missing_docs)]

pub mod calling_sequence;
pub mod ffi;
pub mod instance;
pub mod logging;
pub mod model;
pub mod snapshot;
pub mod table;
pub mod variables;

pub use calling_sequence::{Function, Interface, State};
pub use instance::{EventInfo, Instance, LogSink, Status};
pub use logging::{Category, LOG_CATEGORIES};
pub use model::{Element, Model, StepError, Values};
pub use snapshot::Snapshot;
pub use table::{ModelTable, Slot, StateRow, TableCell};
pub use variables::{
    on, Capabilities, Causality, DefaultExperiment, Dependency, Dimension, EnumerationItem,
    EnumerationType, Initial, ModelInfo, ScalarType, Unit, Value, ValueReference, Variability,
    Variable, BASE_UNITS,
};
