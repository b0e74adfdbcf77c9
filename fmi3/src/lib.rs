//! A generic FMI 3.0 export layer (Co-Simulation, and Model Exchange for
//! models that declare continuous states), over the version-neutral
//! [`fmi_core`].
//!
//! The same table serves FMI 2.0 and 3.0; through FMI 3.0 it is seen as
//! [`fmi_core::fmi3_view`] says: one value reference per variable, arrays sized by their
//! structural parameter (so the number of continuous states is exact), the
//! independent variable `time`. [`export_fmi3!`] exports the entry points;
//! [`fmi3_functions!`] lists their signatures once. Nothing here knows which
//! model it serves.

#![warn(missing_docs)]

pub mod calling_sequence;
pub mod ffi;
pub mod instance;

pub use calling_sequence::{Function, State};
pub use instance::{Call, Instance, Snapshot};
