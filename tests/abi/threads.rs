//! 16 threads, each with its own instances and parameters, give bit-identical
//! results to the same runs done one after another.

use flexible_beam::variables::*;
use fmu_tests::{Library, OK};

/// Every output, in the order of `beam::Output::ALL`.
const OUTPUTS: [u32; beam::Output::ALL.len()] = outputs();

/// One run, configured by its index: its own parameters and input signal.
fn run(lib: &Library, k: usize) -> Vec<u64> {
    let (inst, _log) = lib.instantiate(&format!("thread {k}"));
    let n_modes = 1 + (k % 8) as i32 * 2;
    assert_eq!(inst.set_integer(&[Var::NModes.vr()], &[n_modes]), OK);
    assert_eq!(
        inst.set_boolean(&[Var::ControlEnabled.vr()], &[(k % 2) as i32]),
        OK
    );
    assert_eq!(
        inst.set_real(
            &[Var::TipMass.vr(), Var::HubInertia.vr()],
            &[0.1 * k as f64, 0.05 * (k % 3) as f64]
        ),
        OK
    );
    assert_eq!(inst.initialize(), OK);
    let mut out = Vec::with_capacity(6 * 400);
    let mut t = 0.0;
    for step in 0..400 {
        let h = if step % 7 == 0 { 0.005 } else { 0.003 };
        assert_eq!(
            inst.set_real(
                &[Var::TauIn.vr()],
                &[(0.01 * (k + 1) as f64) * (t * (1.0 + k as f64)).sin()]
            ),
            OK
        );
        assert_eq!(inst.do_step(t, h), OK);
        t += h;
        let (s, y) = inst.get_real(&OUTPUTS);
        assert_eq!(s, OK);
        out.extend(y.iter().map(|v| v.to_bits()));
    }
    out
}

#[test]
fn sixteen_threads_match_the_sequential_runs_bit_for_bit() {
    let lib = Library::load();
    let sequential: Vec<Vec<u64>> = (0..16).map(|k| run(&lib, k)).collect();
    let parallel: Vec<Vec<u64>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..16)
            .map(|k| {
                let lib = &lib;
                scope.spawn(move || run(lib, k))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("thread ran"))
            .collect()
    });
    for (k, (s, p)) in sequential.iter().zip(&parallel).enumerate() {
        assert!(s == p, "run {k} differs between threads and sequence");
    }
    // The runs differ from each other: each thread really had its own parameters.
    assert!(sequential.windows(2).all(|w| w[0] != w[1]));
}
