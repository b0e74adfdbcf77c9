//! The version-neutral core of the FMI export layers.
//!
//! A model provides a [`ModelInfo`] (identity and variable table, declared a
//! line per variable with [`variables!`]) and implements [`Model`] (build
//! from parameters, compute values, step; states and derivatives for Model
//! Exchange). The version layers (`fmi2`, `fmi3`) serve it through their C
//! ABI with their state machines; what is the same in every version lives
//! here: the table as a running library holds it ([`ModelTable`]), the value
//! store ([`Values`]), the FMU-state snapshot and its byte format
//! ([`Snapshot`], generic over the version's [`Mode`]), the log categories
//! and the status codes; and what FMI 3.0 sees of a table ([`fmi3_view`]:
//! one value reference per variable, arrays sized by their structural
//! parameter), which its C layer and the model-description writer share.
//! Nothing here knows a model or a C ABI.

#![warn(missing_docs)]

pub mod experiment;
pub mod fmi3_view;
pub mod fmu_states;
pub mod integrate;
pub mod interface;
pub mod logging;
pub mod model;
pub mod snapshot;
pub mod status;
pub mod table;
pub mod variables;

pub use fmu_states::FmuStates;
pub use interface::Interface;
pub use logging::{escape_html, Category, LogFilter, LogSink, LOG_CATEGORIES};
pub use model::{
    type_name, Context, Element, EventUpdate, IntermediatePoint, IntermediateUpdate, Model,
    StepControl, StepError, StepOutcome, Values,
};
pub use snapshot::{Mode, Snapshot};
pub use status::Status;
pub use table::{ModelTable, Slot, StateRow, TableCell};
pub use variables::{
    on, Alias, Capabilities, Causality, DefaultExperiment, Dependency, Dimension, EnumerationItem,
    EnumerationType, Initial, ModelInfo, ScalarType, Unit, Value, ValueReference, Variability,
    Variable, BASE_UNITS,
};
