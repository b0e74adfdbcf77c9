//! Repeated lifecycles and FMU-state cycles. Natively these only check that
//! every call succeeds; tests/valgrind.sh runs them under valgrind, which
//! fails on any leaked block or invalid access.

use flexible_beam::variables::*;
use fmu_tests::{Library, OK};

fn cycles() -> usize {
    std::env::var("CYCLES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10_000)
}

#[test]
fn instantiate_initialize_step_free() {
    let lib = Library::load();
    for k in 0..cycles() {
        let (inst, _log) = lib.instantiate("cycle");
        assert_eq!(inst.set_real(&[Var::TauIn.vr()], &[0.1]), OK);
        assert_eq!(inst.initialize(), OK);
        assert_eq!(inst.do_step(0.0, 0.003), OK, "cycle {k}");
        assert_eq!(inst.get_real(&[Var::TipPosition.vr()]).0, OK);
        // Dropping the instance calls fmi2FreeInstance.
    }
}

#[test]
fn get_and_free_fmu_states() {
    let lib = Library::load();
    let (inst, _log) = lib.instantiate("states");
    assert_eq!(inst.initialize(), OK);
    assert_eq!(inst.do_step(0.0, 0.003), OK);
    for _ in 0..cycles() {
        let (s, state) = inst.get_state();
        assert_eq!(s, OK);
        assert!(!state.ptr.is_null());
        // Dropping the state calls fmi2FreeFMUstate.
    }
    for _ in 0..cycles() / 10 {
        let (_, state) = inst.get_state();
        let bytes = inst.serialize(state.ptr).unwrap();
        let (s, copy) = inst.deserialize(&bytes);
        assert_eq!(s, OK);
        assert_eq!(inst.set_state(copy.ptr), OK);
    }
}

#[test]
fn states_left_unfreed_go_with_their_instance() {
    // fmi2FreeInstance frees the FMU states the instance handed out; under
    // valgrind a state that outlived its instance would be a lost block.
    let lib = Library::load();
    for _ in 0..cycles() / 10 {
        let (inst, _log) = lib.instantiate("leftover");
        assert_eq!(inst.initialize(), OK);
        assert_eq!(inst.do_step(0.0, 0.003), OK);
        for _ in 0..3 {
            let mut p = std::ptr::null_mut();
            assert_eq!(unsafe { (inst.api().fmi2GetFMUstate)(inst.c, &mut p) }, OK);
        }
        // Dropping the instance calls fmi2FreeInstance; the states are not freed here.
    }
}

#[test]
fn load_use_and_unload_the_library() {
    // fmpy unloads the library after every run. The model table is built
    // with the first instance and freed with the last, so nothing is left
    // when the library goes (no platform finalizer is involved).
    for _ in 0..(cycles() / 50).max(1) {
        let lib = Library::load();
        let (inst, _log) = lib.instantiate("load");
        assert_eq!(inst.initialize(), OK);
        drop(inst);
        drop(lib);
    }
}
