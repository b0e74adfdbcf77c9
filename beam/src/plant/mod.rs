//! The plant: the flexible beam on its hub. Its shapes and their integrals
//! (`shapes`, the frequency equations' roots in `roots`), the assumed-modes
//! model (`assumed_modes`), its state space with the sensors (`state_space`)
//! and the tip accelerometer's filter (`accelerometer`), exact stepping
//! (`simulation`), the exact beam it is measured against
//! (`exact`), the hub's Coulomb friction, stick and slip (`friction`),
//! transfer functions (`transfer`), where the linear model holds
//! (`validity`), and the rotation effects (`rotating`) with their
//! integrator (`implicit`).

pub mod accelerometer;
pub mod assumed_modes;
pub mod exact;
pub mod friction;
pub mod implicit;
pub(crate) mod roots;
pub mod rotating;
pub mod shapes;
pub mod simulation;
pub mod state_space;
pub mod transfer;
pub mod validity;
