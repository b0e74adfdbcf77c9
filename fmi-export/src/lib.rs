//! The FMI exporter for a Rust model: depend on this crate, declare the
//! variables with [`variables!`], implement [`Model`] (a constructor and the
//! equations; everything else has a default), and export it with one line:
//!
//! ```ignore
//! fmi_export::export!(Dahlquist);
//! ```
//!
//! The model's crate is a `cdylib` (and an `rlib` for its tests) with
//! `[package.metadata.fmu]` in its `Cargo.toml`; `cargo run --release -p
//! build-fmu -- --model Dahlquist` packages it as an FMI 2.0 and an FMI 3.0
//! FMU (Co-Simulation and Model Exchange) from what the library describes
//! of itself ([`description`]). `cargo run --release -p build-fmu -- new
//! NAME` writes such a crate to start from.

#![warn(missing_docs)]

pub mod description;

pub use fmi2;
pub use fmi3;
pub use fmi_core::*;

/// Exports `model` (a type implementing [`Model`]) from the crate's shared
/// library: the FMI 2.0 and FMI 3.0 entry points (their names differ, so
/// one binary serves both FMUs) and the description build-fmu packages it
/// from.
#[macro_export]
macro_rules! export {
    ($model:ty) => {
        $crate::fmi2::export_fmi2!($model);
        $crate::fmi3::export_fmi3!($model);
        $crate::export_description!($model);
    };
}
