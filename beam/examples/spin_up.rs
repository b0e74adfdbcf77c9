//! The Kane–Ryan–Banerjee spin-up (or any hub motion of that form) of a
//! beam, printed as CSV `t,tip_deflection,tau`: the tip's deflection across
//! the hub's frame, u(L, t), and the hub torque the motion needs.
//!
//! ```text
//! cargo run --release -p beam --example spin_up -- MODEL OMEGA_S [N] [L EI RHO] [T_S STOP STEP REL_TOL]
//! ```
//!
//! MODEL is `linear`, `conventional` or `consistent`; the defaults are the
//! benchmark's: N = 4, L = 10 m, EI = 1.4e4 N·m², ρ = 1.2 kg/m, T_s = 15 s,
//! 30 s, output every 0.01 s, rel_tol 1e-8. No tip mass, hub or damping.
//! The hub's acceleration is held over each output step at its midpoint
//! value. The tests compare it with an independent chain of rigid links
//! (tests/python/rotating_reference.py).

use beam::plant::rotating::{Drive, Driven, RotatingBeam, RotationModel};
use beam::{AssumedModesModel, Parameters};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let number = |i: usize, default: f64| -> f64 {
        args.get(i).map_or(default, |a| {
            a.parse()
                .unwrap_or_else(|_| panic!("argument {} = {a:?} is not a number", i + 1))
        })
    };
    let which = match args.first().map(String::as_str) {
        Some("linear") => RotationModel::Linear,
        Some("conventional") => RotationModel::Conventional,
        Some("consistent") => RotationModel::Consistent,
        other => {
            eprintln!("MODEL must be linear, conventional or consistent, not {other:?}");
            std::process::exit(2);
        }
    };
    let omega_s = number(1, 4.0);
    let n = number(2, 4.0) as usize;
    let params = Parameters {
        length: number(3, 10.0),
        ei: number(4, 1.4e4),
        rho: number(5, 1.2),
        n_modes: n,
        zeta: 0.0,
        ..Parameters::DEFAULT
    };
    let (t_s, stop, h, rel_tol) = (
        number(6, 15.0),
        number(7, 30.0),
        number(8, 0.01),
        number(9, 1e-8),
    );
    let model = AssumedModesModel::new(&params).unwrap_or_else(|e| panic!("{e}"));
    let beam = RotatingBeam::new(&model, which).unwrap_or_else(|e| panic!("{e}"));
    let tip = model.tip_shape_values();
    let accel = |t: f64| beam::plant::rotating::spin_up_acceleration(omega_s, t_s, t);
    let mut x = vec![0.0; 2 * n + 2];
    let mut integrator = beam::plant::rotating::integrator(&model, rel_tol);
    println!("t,tip_deflection,tau");
    let steps = (stop / h).round() as usize;
    for k in 0..steps {
        let input = accel((k as f64 + 0.5) * h);
        let system = Driven {
            beam: &beam,
            drive: Drive::Motion,
            input,
        };
        if let Err(e) = integrator.advance(&system, &mut x, h) {
            // The conventional model diverges: say where, and stop.
            eprintln!("t = {}: {e}", k as f64 * h);
            std::process::exit(3);
        }
        let u: f64 = tip.iter().zip(&x[..n]).map(|(p, q)| p * q).sum();
        let tau = beam.accelerations(&x, Drive::Motion, input).tau;
        println!("{},{u},{tau}", (k + 1) as f64 * h);
    }
}
