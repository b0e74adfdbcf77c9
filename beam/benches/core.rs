//! Speed of the model core: building a model (parameters to ready-to-step,
//! including the transition for h = 0.003 s), one exact step, and that step
//! against a bare dense matrix-vector product of the same size, measured in
//! the same run; the open-loop step block by block against the dense exact
//! step of the same system; and, per basis and N = 1 to 10, the error of
//! omega[1] and omega[2] against the exact beam with a payload, with the
//! step's cost; the rotating beam's consistent model (issue 18's
//! stiffening, Radau IIA with error control) beside the exact linear step,
//! per N. Run with `cargo bench -p beam`.

mod timer;

use std::hint::black_box;

use beam::{exact_frequencies, Basis, BeamSystem, Parameters, Simulator};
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
    open_loop_steps();
    fidelity();
    rotation_cost();
}

/// One step of the rotating beam's consistent model (Radau IIA with error
/// control, rel_tol 1e-8, the accuracy the tests reach) against the exact
/// linear step of the same beam, measured in the same run: the thesis
/// experiment's 3 ms step (0.1 N·m, from its state at 1 s, on the system's
/// 0.5 kg·m² hub: without one the first-order model needs a hub, see
/// `beam::plant::rotating`) and the Kane–Ryan–Banerjee spin-up's 10 ms step
/// (from 4 rad/s, at rest in the hub's frame, after 15 s).
fn rotation_cost() {
    use beam::plant::rotating::{Drive, Driven, RotatingBeam, RotationModel};
    use beam::AssumedModesModel;
    println!();
    println!(
        "{:>3} {:>10} {:>16} {:>16} {:>10} {:>14}",
        "N", "case", "linear (us)", "consistent (us)", "ratio", "internal steps"
    );
    let hub = Parameters {
        hub_inertia: 0.5,
        ..Default::default()
    };
    let krb = Parameters {
        length: 10.0,
        ei: 1.4e4,
        rho: 1.2,
        zeta: 0.0,
        ..Default::default()
    };
    for n in [2usize, 4, 10, 20] {
        let cases: [(&str, Parameters, Drive, f64, f64, f64); 2] = [
            ("thesis", hub, Drive::Torque, 0.1, 0.003, 1.0),
            ("spin-up", krb, Drive::Motion, 0.0, 0.01, 15.0),
        ];
        for (case, base, drive, input, h, warm) in cases {
            let p = Parameters { n_modes: n, ..base };
            let model = AssumedModesModel::new(&p).unwrap();
            let beam = RotatingBeam::new(&model, RotationModel::Consistent).unwrap();
            let mut integrator = beam::plant::rotating::integrator(&model, 1e-8);
            let mut x = vec![0.0; 2 * n + 2];
            if case == "spin-up" {
                // Spun up to 4 rad/s: θ̇ = 4, at rest in the rotating frame.
                x[2 * n + 1] = 4.0;
            }
            let system = Driven {
                beam: &beam,
                drive,
                input,
            };
            for _ in 0..(warm / h).round() as usize {
                integrator.advance(&system, &mut x, h).unwrap();
            }
            let start = x.clone();
            let before = integrator.accepted;
            let mut y = start.clone();
            integrator.advance(&system, &mut y, h).unwrap();
            let internal = integrator.accepted - before;
            let consistent = timer::time_per_call(|| {
                let mut y = start.clone();
                let mut it = integrator.clone();
                it.advance(&system, &mut y, black_box(h)).unwrap();
                black_box(y);
            });
            let sys = BeamSystem::new(&p).unwrap();
            let mut sim = sys.simulator();
            sim.step(input, h).unwrap();
            let linear = timer::time_per_call(|| {
                sim.step(black_box(input), h).unwrap();
            });
            println!(
                "{n:>3} {case:>10} {:>16.2} {:>16.2} {:>10.0} {:>14}",
                linear.as_secs_f64() * 1e6,
                consistent.as_secs_f64() * 1e6,
                consistent.as_secs_f64() / linear.as_secs_f64(),
                internal
            );
        }
    }
}

/// The open-loop step block by block against the dense exact step of the
/// same system (the baseline, measured in the same run).
fn open_loop_steps() {
    println!();
    println!(
        "{:>3} {:>16} {:>16} {:>10}",
        "N", "blocks (ns)", "dense (ns)", "ratio"
    );
    for n in [2usize, 10, 20] {
        let sys = BeamSystem::new(&Parameters {
            n_modes: n,
            ..Default::default()
        })
        .unwrap();
        let mut blocks = sys.simulator();
        let mut dense = Simulator::dense(sys.system().clone());
        blocks.step(0.1, 0.003).unwrap();
        dense.step(0.1, 0.003).unwrap();
        let b = timer::time_per_call(|| blocks.step(black_box(0.1), 0.003).unwrap());
        let d = timer::time_per_call(|| dense.step(black_box(0.1), 0.003).unwrap());
        println!(
            "{n:>3} {:>16.1} {:>16.1} {:>10.3}",
            b.as_secs_f64() * 1e9,
            d.as_secs_f64() * 1e9,
            b.as_secs_f64() / d.as_secs_f64()
        );
    }
}

/// The thesis beam with tip_mass 0.5 kg and hub_inertia 2 kg·m²: per basis
/// and N, the relative error of the first two frequencies against the
/// exact beam, and the open-loop step's cost.
fn fidelity() {
    let payload = Parameters {
        tip_mass: 0.5,
        hub_inertia: 2.0,
        ..Default::default()
    };
    let exact = exact_frequencies(&payload, 2).unwrap();
    println!();
    println!(
        "tip_mass 0.5 kg, hub_inertia 2 kg.m2: exact omega[1] = {:.6}, omega[2] = {:.6} rad/s",
        exact[0], exact[1]
    );
    println!(
        "{:>16} {:>3} {:>14} {:>14} {:>12}",
        "basis", "N", "omega[1] err", "omega[2] err", "step (ns)"
    );
    for basis in Basis::ALL {
        for n in 1..=10 {
            let sys = BeamSystem::new(&Parameters {
                n_modes: n,
                basis,
                ..payload
            })
            .unwrap();
            let w = sys.model().frequencies();
            let err = |k: usize| match w.get(k) {
                Some(v) => format!("{:.2e}", (v - exact[k]) / exact[k]),
                None => "-".into(),
            };
            let mut sim = sys.simulator();
            sim.step(0.1, 0.003).unwrap();
            let step = timer::time_per_call(|| sim.step(black_box(0.1), 0.003).unwrap());
            println!(
                "{:>16} {n:>3} {:>14} {:>14} {:>12.1}",
                basis.name(),
                err(0),
                err(1),
                step.as_secs_f64() * 1e9
            );
        }
    }
}
