//! The BeamController FMU's shared library: the FMI 2.0 and FMI 3.0 entry
//! points of [`beam_controller::BeamController`], in a crate of their own
//! (see `flexible-beam-cdylib`).

fmi2::export_fmi2!(beam_controller::BeamController);
fmi3::export_fmi3!(beam_controller::BeamController);
