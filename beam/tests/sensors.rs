//! The sensor outputs: root bending moment and tip acceleration, against
//! physical coordinates and the exact quasi-static load of a uniformly
//! accelerating beam.

use beam::state_space::physical_from_modal;
use beam::{BeamSystem, Output, Parameters};
use nalgebra::DVector;

/// (q, q̇) of the simulator's state.
fn physical(sys: &BeamSystem, x: &DVector<f64>) -> DVector<f64> {
    physical_from_modal(sys.model()) * x
}

#[test]
fn root_moment_carries_the_inertial_load_of_the_accelerating_beam() {
    // Under a constant torque, once the vibration has died out, the beam
    // rotates with the uniform angular acceleration α = τ/J of the rigid link
    // and carries its own inertial load −rho η α (and −m L α at the tip).
    // Statics of the clamped-free beam: EI u''(0) = ∫ η q dη
    // = −(rho L³/3 + m L²) α. Without hub inertia the whole torque passes
    // through the root: EI u''(0) = −τ.
    // Assumed modes resolve a curvature (a second derivative) more slowly
    // than a displacement; the error falls with N, and with a payload more
    // slowly still (clamped-free shapes carry no tip shear). Measured for
    // N = 2, 4, 8, 12: 4.6e-3, 6.2e-4, 8.0e-5, 2.4e-5 without payload;
    // 2.5e-2, 6.7e-3, 1.7e-3, 7.5e-4 with 0.5 kg and 2 kg m².
    for (tip_mass, hub_inertia, bound) in [(0.0, 0.0, 5e-5), (0.5, 2.0, 1.5e-3)] {
        let mut errors = Vec::new();
        for n_modes in [2, 4, 8, 12] {
            let p = Parameters {
                n_modes,
                tip_mass,
                hub_inertia,
                zeta: 0.3,
                ..Default::default()
            };
            let sys = BeamSystem::new(&p).unwrap();
            let mut sim = sys.simulator();
            let tau = 0.1;
            // 60 s: the first mode's transient decays as exp(−0.3 ω₁ t) < 1e-30.
            sim.step(tau, 60.0).unwrap();
            let l = p.length;
            let j_beam = p.rho * l.powi(3) / 3.0 + tip_mass * l * l;
            let exact = -tau * j_beam / p.rigid_inertia();
            let got = sim.output(Output::RootMoment, tau);
            errors.push(((got - exact) / exact).abs());
        }
        assert!(errors.windows(2).all(|w| w[1] < w[0]), "{errors:?}");
        assert!(errors[3] < bound, "{errors:?}");
    }
}

#[test]
fn sensor_rows_equal_the_physical_formulas() {
    // EI Σ φ_i''(0) q_i and cᵀ q̈ with M q̈ = e τ − C q̇ − K q, evaluated in
    // physical coordinates from the same state, open and closed loop.
    for control_enabled in [false, true] {
        let p = Parameters {
            n_modes: 5,
            tip_mass: 0.3,
            hub_inertia: 0.7,
            control_enabled,
            ..Default::default()
        };
        let sys = BeamSystem::new(&p).unwrap();
        let model = sys.model();
        let mut sim = sys.simulator();
        let x0 = DVector::from_fn(sim.state().len(), |i, _| ((i + 2) as f64).cos() * 1e-2);
        sim.set(0.0, &x0).unwrap();
        let u = 0.07;
        for k in 0..40 {
            sim.step(u * (k as f64).sin(), 0.013).unwrap();
            let qq = physical(&sys, sim.state());
            let nq = p.n_modes + 1;
            let (q, qd) = (qq.rows(0, nq).clone_owned(), qq.rows(nq, nq).clone_owned());
            let curvature = model.root_curvature_values();
            let moment: f64 = (0..p.n_modes).map(|i| p.ei * curvature[i] * q[i]).sum();
            let got = sim.output(Output::RootMoment, u);
            assert!(
                (got - moment).abs() <= 1e-12 * moment.abs().max(1e-3),
                "{got} {moment}"
            );

            let tau = sim.output(Output::Tau, u);
            let mut force = -(model.damping() * &qd) - model.stiffness() * &q;
            force[nq - 1] += tau;
            let qdd = model.mass().clone().lu().solve(&force).unwrap();
            let accel = model.tip_position_vector().dot(&qdd);
            let got = sim.output(Output::TipAcceleration, u);
            assert!(
                (got - accel).abs() <= 1e-10 * accel.abs().max(1e-3),
                "control {control_enabled}: {got} {accel}"
            );
        }
        // The torque reaches the tip acceleration directly: D = cᵀ M⁻¹ e_θ.
        let mut e = DVector::zeros(p.n_modes + 1);
        e[p.n_modes] = 1.0;
        let feedthrough = model
            .tip_position_vector()
            .dot(&model.mass().clone().lu().solve(&e).unwrap());
        let d = sys.system().d[Output::TipAcceleration.index()];
        assert!((d - feedthrough).abs() <= 1e-12 * feedthrough.abs());
        // ... and to the torque itself, but to no other output.
        for o in Output::ALL {
            if !matches!(o, Output::Tau | Output::TipAcceleration) {
                assert_eq!(sys.system().d[o.index()], 0.0, "{o:?}");
            }
        }
    }
}

#[test]
fn tip_acceleration_is_the_second_derivative_of_the_tip_position() {
    let p = Parameters {
        n_modes: 4,
        control_enabled: true,
        ..Default::default()
    };
    let sys = BeamSystem::new(&p).unwrap();
    let mut sim = sys.simulator();
    let (u, h) = (0.1, 1e-4);
    sim.step(u, 0.5).unwrap();
    let mut tip = Vec::new();
    let mut accel = 0.0;
    for k in 0..3 {
        tip.push(sim.output(Output::TipPosition, u));
        if k == 1 {
            accel = sim.output(Output::TipAcceleration, u);
        }
        sim.step(u, h).unwrap();
    }
    let central = (tip[2] - 2.0 * tip[1] + tip[0]) / (h * h);
    // Central differences: O(h²) truncation (~1e-8 relative here) plus the
    // round-off of a second difference of O(0.01 m) values (~1e-16/h² ~ 1e-8).
    assert!(
        (central - accel).abs() <= 1e-5 * accel.abs(),
        "{central} {accel}"
    );
}
