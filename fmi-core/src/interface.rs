//! The interfaces of the standard a model may be served through.

/// The interface an instance was created for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    /// Model Exchange: the importer integrates the model's derivatives.
    ModelExchange = 0,
    /// Co-Simulation: the model steps itself.
    CoSimulation = 1,
}

impl Interface {
    /// From fmi2Type's C value (0 Model Exchange, 1 Co-Simulation).
    pub fn from_raw(raw: i32) -> Option<Self> {
        match raw {
            0 => Some(Interface::ModelExchange),
            1 => Some(Interface::CoSimulation),
            _ => None,
        }
    }

    /// The name the standard gives the interface.
    pub fn name(self) -> &'static str {
        match self {
            Interface::ModelExchange => "Model Exchange",
            Interface::CoSimulation => "Co-Simulation",
        }
    }
}
