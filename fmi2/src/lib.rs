//! A generic FMI 2.0 export layer (Co-Simulation, and Model Exchange for
//! models that declare continuous states).
//!
//! A model written against [`fmi_core`] (a [`fmi_core::ModelInfo`] and a
//! [`fmi_core::Model`]) is served through the FMI 2.0 C ABI with the full
//! state machines, argument checks and logging; [`export_fmi2!`] exports the
//! entry points. Nothing here knows which model it serves; the core's types
//! are `fmi_core`'s (or `fmi_export`'s, which re-exports them), not this
//! crate's.

#![warn(missing_docs)]

pub mod calling_sequence;
pub mod ffi;
pub mod instance;

pub use calling_sequence::{Function, State};
pub use instance::{EventInfo, Instance, Snapshot};
