//! The control of the beam: the thesis's continuous pole placement
//! (`pole_placement`) and the robust multi-input placement it rests on
//! (`robust_placement`); the digital controller that sees only the sensors,
//! its timing, laws and state (`digital`), its collocated design
//! (`collocated`) and its set-point, profile and shapers (`setpoint`); and
//! the studies of a loop: its modes (`loop_modes`), its margins at the
//! plant's input (`margins`), the loop on a plant and
//! the slew's measures (`closed_loop`), robustness (`robustness`); and the
//! direct drive's fixed-structure law with the loop of any linear law on
//! the sensors (`structured`).

pub mod closed_loop;
pub mod collocated;
pub mod digital;
pub mod loop_modes;
pub mod margins;
pub mod pole_placement;
pub mod positioning;
pub mod robust_placement;
pub mod robustness;
pub mod setpoint;
pub mod structured;
