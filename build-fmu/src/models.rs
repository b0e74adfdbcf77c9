//! The models of the workspace that become FMUs: where their library comes
//! from, their table, their documentation.

use std::sync::Arc;

use fmi2::ModelTable;

use crate::documentation;

/// One model that becomes an FMU.
pub struct ModelEntry {
    /// Its `modelIdentifier`.
    pub identifier: &'static str,
    /// The cargo package of its shared library.
    pub package: &'static str,
    /// The library target of that package.
    pub lib_target: &'static str,
    /// Its variable table.
    pub table: fn() -> Arc<ModelTable>,
    /// Its `documentation/index.html`.
    pub documentation: fn(&ModelTable) -> Result<String, String>,
}

/// Every model, in build order.
pub const MODELS: [ModelEntry; 2] = [
    ModelEntry {
        identifier: "FlexibleBeam",
        package: "flexible-beam-cdylib",
        lib_target: "flexible_beam_cdylib",
        table: flexible_beam::variables::table,
        documentation: documentation::flexible_beam::index_html,
    },
    ModelEntry {
        identifier: "BeamController",
        package: "beam-controller-cdylib",
        lib_target: "beam_controller_cdylib",
        table: beam_controller::variables::table,
        documentation: documentation::beam_controller::index_html,
    },
];
