//! One communication step through the C ABI (fmi2SetReal of the input,
//! fmi2DoStep, fmi2GetReal of the six outputs) against the model core's bare
//! step, measured in the same run, for n_modes 2 and 20, open and closed loop.
//! Target: through the ABI ≤ 1.5 × bare + 50 ns. Run with `cargo bench -p fmu-tests`.

#[path = "../../beam/benches/timer.rs"]
mod timer;

use std::hint::black_box;

use beam::{BeamSystem, Parameters};
use flexible_beam::variables::*;
use fmu_tests::{Library, OK};

fn main() {
    let lib = Library::load();
    println!("library: {}", fmu_tests::library_path().display());
    println!(
        "{:>3} {:>7} {:>14} {:>12} {:>7} {:>16} {:>22}",
        "N",
        "loop",
        "bare step (ns)",
        "ABI (ns)",
        "ratio",
        "1.5 bare + 50",
        "set / step / get6 (ns)"
    );
    let outputs: Vec<u32> = (0..6).map(|i| FIRST_OUTPUT + i).collect();
    for n in [2usize, 20] {
        for control in [false, true] {
            let p = Parameters {
                n_modes: n,
                control_enabled: control,
                ..Default::default()
            };
            let sys = BeamSystem::new(&p).unwrap();
            let mut sim = sys.simulator();
            let h = 0.003;
            let bare = timer::time_per_call(|| sim.step(black_box(0.1), h).unwrap());

            let (inst, _log) = lib.instantiate("bench");
            assert_eq!(inst.set_integer(&[N_MODES], &[n as i32]), OK);
            assert_eq!(
                inst.set_boolean(&[CONTROL_ENABLED], &[i32::from(control)]),
                OK
            );
            assert_eq!(inst.initialize(), OK);
            let mut t = 0.0;
            let mut y = [0.0f64; 6];
            let api = inst.api();
            let abi = timer::time_per_call(|| unsafe {
                let u = [0.1];
                (api.fmi2SetReal)(inst.c, [TAU_IN].as_ptr(), 1, u.as_ptr());
                (api.fmi2DoStep)(inst.c, t, h, 1);
                (api.fmi2GetReal)(inst.c, outputs.as_ptr(), 6, y.as_mut_ptr());
                t += h;
                black_box(&y);
            });
            // The same three calls timed one by one, to show where the time goes.
            let set = timer::time_per_call(|| unsafe {
                (api.fmi2SetReal)(inst.c, [TAU_IN].as_ptr(), 1, [0.1].as_ptr());
            });
            let step = timer::time_per_call(|| unsafe {
                (api.fmi2DoStep)(inst.c, t, h, 1);
                t += h;
            });
            let get = timer::time_per_call(|| unsafe {
                (api.fmi2GetReal)(inst.c, outputs.as_ptr(), 6, y.as_mut_ptr());
            });
            let ns = |d: std::time::Duration| d.as_secs_f64() * 1e9;
            let (b, a) = (bare.as_secs_f64() * 1e9, abi.as_secs_f64() * 1e9);
            println!(
                "{n:>3} {:>7} {b:>14.1} {a:>12.1} {:>7.2} {:>16} {:>22}",
                if control { "closed" } else { "open" },
                a / b,
                if a <= 1.5 * b + 50.0 {
                    "within"
                } else {
                    "over"
                },
                format!("{:.0} / {:.0} / {:.0}", ns(set), ns(step), ns(get))
            );
        }
    }
}
