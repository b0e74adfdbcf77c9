//! The FlexibleBeam FMU's shared library: the FMI 2.0 and FMI 3.0 entry
//! points of [`flexible_beam::FlexibleBeam`] (the symbols of the two
//! versions have different names, so one binary serves both FMUs). Each
//! model crate is a library; its entry points are exported here, in a crate
//! of its own, so that tools and tests can link several model crates
//! without duplicate symbols.

fmi2::export_fmi2!(flexible_beam::FlexibleBeam);
fmi3::export_fmi3!(flexible_beam::FlexibleBeam);
