//! Speed of the model core: building a model (parameters to ready-to-step,
//! including the transition for h = 0.003 s), one exact step, and that step
//! against a bare dense matrix-vector product of the same size, measured in
//! the same run. Run with `cargo bench -p beam`.

mod timer;

use std::hint::black_box;

use beam::{BeamSystem, Parameters};
use nalgebra::{DMatrix, DVector};

fn main() {
    // `cargo bench` passes --bench; `cargo test --benches` passes nothing: both just run.
    println!(
        "{:>3} {:>7} {:>14} {:>12} {:>14} {:>12}",
        "N", "loop", "build (us)", "step (ns)", "bare gemv (ns)", "step/gemv"
    );
    for n in [2usize, 10, 20] {
        for control_enabled in [false, true] {
            let p = Parameters {
                n_modes: n,
                control_enabled,
                ..Default::default()
            };
            let build = timer::time_per_call(|| {
                let sys = BeamSystem::new(black_box(&p)).unwrap();
                let mut sim = sys.simulator();
                sim.step(0.0, 0.003).unwrap();
                black_box(sim);
            });
            let sys = BeamSystem::new(&p).unwrap();
            let mut sim = sys.simulator();
            sim.step(0.1, 0.003).unwrap();
            let step = timer::time_per_call(|| {
                sim.step(black_box(0.1), 0.003).unwrap();
            });
            let dim = sys.system().order();
            let a = DMatrix::from_fn(dim, dim, |i, j| ((i * dim + j) as f64).sin() * 1e-3);
            let x = DVector::from_fn(dim, |i, _| (i as f64).cos());
            let mut y = DVector::zeros(dim);
            let bare = timer::time_per_call(|| {
                y.gemv(1.0, black_box(&a), black_box(&x), 0.0);
                black_box(&y);
            });
            println!(
                "{n:>3} {:>7} {:>14.1} {:>12.1} {:>14.1} {:>12.2}",
                if control_enabled { "closed" } else { "open" },
                build.as_secs_f64() * 1e6,
                step.as_secs_f64() * 1e9,
                bare.as_secs_f64() * 1e9,
                step.as_secs_f64() / bare.as_secs_f64()
            );
        }
    }
}
