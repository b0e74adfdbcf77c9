//! The flexible slewing beam of the thesis "System modeling and vibration
//! reduction of a flexible beam under rotary motion": an Euler-Bernoulli beam
//! with tip mass on a rotating hub, modelled by N clamped-free assumed modes and
//! Lagrange's equations, with pole-placement state feedback.
//!
//! This crate is the physics and control core; it knows nothing of FMI.
//! The plant (the beam, its models and their exact stepping) is in
//! [`plant`], its control (pole placement, the digital controller, its
//! set-point and the studies of a loop) in [`control`]; the parameters both
//! share in [`params`]. Start with [`BeamSystem::new`].

#![warn(missing_docs)]
#![forbid(unsafe_code)]

use std::sync::Arc;

pub mod control;
pub mod params;
pub mod plant;

pub use control::digital::{
    ControllerDesign, ControllerParameters, ControllerState, DesignMethod, Inputs,
};
pub use control::pole_placement::{place_poles, PolePlacement};
pub use control::robust_placement::robust_place;
pub use control::setpoint::Shaper;
pub use params::{Basis, ParameterError, Parameters, MAX_MODES};
pub use plant::assumed_modes::AssumedModesModel;
pub use plant::exact::{exact_frequencies, exact_hub_residues, FidelityReport};
pub use plant::simulation::{BlockDiscretization, Discretization, Simulator};
pub use plant::state_space::{Output, StateSpace};
pub use plant::transfer::{transfer_function, Polynomial, TransferFunction};
pub use plant::validity::{Envelope, Excursion};

/// Why a model could not be built or stepped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A parameter outside its range.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// A step size that is not finite and positive, or so long that the
    /// exponential overflows (largest entry of A h above 1e19).
    #[error("step size h = {0} is invalid: allowed finite, > 0 and short enough that A h stays below 1e19 (about 1e16 s)")]
    InvalidStep(f64),
    /// An input that is not finite.
    #[error("input tau_in = {0} is invalid: allowed finite values")]
    InvalidInput(f64),
    /// A flexible mode the torque cannot reach, so its poles cannot be moved.
    #[error("flexible mode {mode} is not controllable from the hub torque")]
    Uncontrollable {
        /// Mode number, from 1.
        mode: usize,
    },
    /// A question the model cannot answer.
    #[error("{0}")]
    Unsupported(String),
    /// A numerical failure (should not happen for valid parameters).
    #[error("numerical failure: {0}")]
    Numerical(String),
}

/// A configured beam, ready to simulate: the model, its open loop, the
/// feedback law when control is enabled, and the system that is stepped.
#[derive(Debug, Clone)]
pub struct BeamSystem {
    model: AssumedModesModel,
    open_loop: StateSpace,
    control: Option<PolePlacement>,
    system: Arc<StateSpace>,
}

impl BeamSystem {
    /// Validates the parameters and builds everything needed to step.
    pub fn new(params: &Parameters) -> Result<Self, ModelError> {
        let model = AssumedModesModel::new(params)?;
        // The pole placement is designed on the beam without the hub's
        // friction, which the plant then has.
        let design = StateSpace::open_loop(&model);
        let open_loop = design.with_hub_damping(params.hub_damping);
        let (control, system) = if params.control_enabled {
            let placement = place_poles(&model, &design)?;
            let closed = open_loop.with_feedback(&placement.modal_gains);
            (Some(placement), closed)
        } else {
            (None, open_loop.clone())
        };
        Ok(BeamSystem {
            model,
            open_loop,
            control,
            system: Arc::new(system),
        })
    }

    /// The assumed-modes model.
    pub fn model(&self) -> &AssumedModesModel {
        &self.model
    }

    /// The open-loop state space, with the hub's friction.
    pub fn open_loop(&self) -> &StateSpace {
        &self.open_loop
    }

    /// The feedback law, when control is enabled.
    pub fn control(&self) -> Option<&PolePlacement> {
        self.control.as_ref()
    }

    /// The system that is simulated: open or closed loop.
    pub fn system(&self) -> &StateSpace {
        &self.system
    }

    /// [`BeamSystem::system`] in physical coordinates (q₁ … q_N, θ, q̇₁ …
    /// q̇_N, θ̇): [`StateSpace::physical_open_loop`] with the hub's friction, under the same feedback
    /// in closed loop.
    pub fn physical_system(&self) -> StateSpace {
        let open = StateSpace::physical_open_loop(&self.model)
            .with_hub_damping(self.model.params().hub_damping);
        match &self.control {
            Some(c) => open.with_feedback(&c.physical_gains),
            None => open,
        }
    }

    /// A simulator of [`BeamSystem::system`] at rest at t = 0 (sharing the system).
    pub fn simulator(&self) -> Simulator {
        Simulator::new(Arc::clone(&self.system))
    }
}
