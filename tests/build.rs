//! Compiles the harness's importer logger, a C variadic function as the FMI
//! headers declare it (stable Rust cannot define one).
fn main() {
    println!("cargo:rerun-if-changed=abi/logger.c");
    cc::Build::new()
        .file("abi/logger.c")
        .warnings(true)
        .compile("fmu_tests_logger");
}
