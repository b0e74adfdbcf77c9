//! The BeamController FMU's shared library: the FMI 2.0 and FMI 3.0 entry
//! points of [`beam_controller::BeamController`] and its description for
//! build-fmu, in a crate of their own (see `flexible-beam-cdylib`).

fmi_export::export!(beam_controller::BeamController);
