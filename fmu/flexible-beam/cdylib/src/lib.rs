//! The FlexibleBeam FMU's shared library: the FMI 2.0 entry points of
//! [`flexible_beam::FlexibleBeam`]. Each model crate is a library; its
//! entry points are exported here, in a crate of its own, so that tools and
//! tests can link several model crates without duplicate `fmi2*` symbols.

fmi2::export_fmi2!(flexible_beam::FlexibleBeam);
