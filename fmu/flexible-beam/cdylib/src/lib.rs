//! The FlexibleBeam FMU's shared library: the FMI 2.0 and FMI 3.0 entry
//! points of [`flexible_beam::FlexibleBeam`] (the symbols of the two
//! versions have different names, so one binary serves both FMUs) and its
//! description for build-fmu. The model crate is a library that the tests
//! and tools link; its entry points are exported here, in a crate of its
//! own, so that several model crates can be linked without duplicate
//! symbols.

fmi_export::export!(flexible_beam::FlexibleBeam);
