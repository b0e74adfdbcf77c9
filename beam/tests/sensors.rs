//! The sensor outputs: the bending moments by force summation (at the root
//! and at the gauge) and the tip acceleration, against the moment
//! equilibrium of the hub, the exact quasi-static load of a uniformly
//! accelerating beam, quadrature of their weights and the physical
//! formulas.

use beam::plant::shapes::ClampedShape;
use beam::plant::state_space::physical_from_modal;
use beam::{Basis, BeamSystem, Output, Parameters};
use nalgebra::DVector;

/// (q, q̇) of the simulator's state.
fn physical(sys: &BeamSystem, x: &DVector<f64>) -> DVector<f64> {
    physical_from_modal(sys.model()) * x
}

/// q̈ = M⁻¹ (e_θ τ − C q̇ − K q) at the simulator's state.
fn accelerations(sys: &BeamSystem, x: &DVector<f64>, tau: f64) -> DVector<f64> {
    let model = sys.model();
    let nq = model.n_modes() + 1;
    let z = physical(sys, x);
    let (q, qd) = (z.rows(0, nq).clone_owned(), z.rows(nq, nq).clone_owned());
    let mut force = -(model.damping() * &qd) - model.stiffness() * &q;
    force[nq - 1] += tau;
    model.mass().clone().lu().solve(&force).unwrap()
}

/// A simulator of `p` started in a state with every mode excited.
fn excited(p: &Parameters) -> (BeamSystem, beam::Simulator) {
    let sys = BeamSystem::new(p).unwrap();
    let mut sim = sys.simulator();
    let x0 = DVector::from_fn(sim.state().len(), |i, _| ((i + 2) as f64).cos() * 1e-2);
    sim.set(0.0, &x0).unwrap();
    (sys, sim)
}

#[test]
fn force_summation_at_the_root_weighs_the_accelerations_with_the_theta_row_of_m() {
    // w(0) = (ρ ∫ ξ φ_i + m L φ_i(L), ρ L³/3 + m L²): the θ row of M less
    // the hub inertia, so the root moment by force summation is
    // (M q̈)_θ − J_h θ̈ = τ − J_h θ̈: the model writes it so. The closed
    // forms of the two (plant/shapes.rs: moment_beyond and first_moment) agree to
    // a few ulps.
    for basis in Basis::ALL {
        for (tip_mass, hub_inertia) in [(0.0, 0.0), (0.5, 0.0), (0.3, 0.7)] {
            for n_modes in [1, 3, 20] {
                let p = Parameters {
                    n_modes,
                    tip_mass,
                    hub_inertia,
                    basis,
                    ..Default::default()
                };
                let model = beam::AssumedModesModel::new(&p).unwrap();
                let mut row = model.mass().row(n_modes).transpose();
                row[n_modes] -= hub_inertia;
                let w = model.moment_weights(0.0);
                assert!(
                    (w - &row).amax() <= 4.0 * f64::EPSILON * row.amax(),
                    "{basis:?} N = {n_modes}"
                );
            }
        }
    }
}

#[test]
fn the_root_moment_is_the_torque_less_the_hubs_inertial_moment_at_any_n() {
    // Moment equilibrium of the hub: τ − M(0) = J_h θ̈. The θ row of M q̈ = τ
    // (K and C have no θ row), so force summation gives it exactly: the
    // error is the rounding of the sum of its terms w_i q̈_i (and in closed
    // loop of the feedback's terms): measured 8.5e-14 of their magnitude at
    // worst (closed loop, N = 20), for any N, either basis, with or without
    // payload.
    for basis in Basis::ALL {
        for (tip_mass, hub_inertia) in [(0.0, 0.0), (0.5, 0.0), (0.3, 0.7)] {
            for n_modes in [1, 2, 7, 20] {
                for control_enabled in [false, true] {
                    let p = Parameters {
                        n_modes,
                        tip_mass,
                        hub_inertia,
                        basis,
                        control_enabled,
                        ..Default::default()
                    };
                    let (sys, mut sim) = excited(&p);
                    for k in 0..20 {
                        let u = 0.07 * (k as f64).sin();
                        sim.step(u, 0.013).unwrap();
                        let tau = sim.output(Output::Tau, u);
                        let qdd = accelerations(&sys, sim.state(), tau);
                        let want = tau - hub_inertia * qdd[n_modes];
                        let got = sim.output(Output::RootMoment, u);
                        let w = sys.model().moment_weights(0.0);
                        let terms: f64 = w.iter().zip(qdd.iter()).map(|(a, b)| (a * b).abs()).sum();
                        // In closed loop τ = u − K x: the feedback's terms
                        // (gains up to 1e12 at N = 20) round too.
                        let feedback: f64 = sys.control().map_or(0.0, |c| {
                            c.modal_gains
                                .iter()
                                .zip(sim.state().iter())
                                .map(|(k, x)| (k * x).abs())
                                .sum()
                        });
                        let scale = terms.max(feedback).max(tau.abs());
                        assert!(
                            (got - want).abs() <= 3e-13 * scale,
                            "{basis:?} N = {n_modes}, m {tip_mass}, J {hub_inertia}: {got} vs {want}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn the_moments_carry_the_exact_inertial_load_of_the_accelerating_beam() {
    // Under a constant torque, once the vibration has died out, the beam
    // rotates with the uniform angular acceleration α = τ/J and stands still
    // in the rotating frame: each point accelerates by ξ α, and the moment
    // about η of the load beyond it is, exactly,
    //   M(η) = α [ρ (L³/3 − η L²/2 + η³/6) + m (L − η) L].
    // Force summation reproduces it at every N (measured 4e-16 of the
    // torque); the mode-displacement sum −EI Σ φ_i''(η) q_i (the sign of the
    // convention) only converges: at the root it errs by 4.6e-3 at N = 2
    // down to 2.4e-5 at N = 12 without payload; with 0.5 kg and 2 kg·m²,
    // 2.5e-2 to 7.5e-4 in the clamped-free basis (its shapes carry no tip
    // shear), 2.9e-3 to 1.2e-5 in the payload basis.
    for (tip_mass, hub_inertia, basis) in [
        (0.0, 0.0, Basis::ClampedPayload),
        (0.5, 2.0, Basis::ClampedFree),
        (0.5, 2.0, Basis::ClampedPayload),
    ] {
        let mut displacement_errors = Vec::new();
        for n_modes in [2, 4, 8, 12] {
            for gauge_position in [0.0, 0.5, 2.0, 4.9, 5.0] {
                let p = Parameters {
                    n_modes,
                    tip_mass,
                    hub_inertia,
                    basis,
                    gauge_position,
                    zeta: 0.3,
                    ..Default::default()
                };
                let sys = BeamSystem::new(&p).unwrap();
                let mut sim = sys.simulator();
                let tau = 0.1;
                // 60 s: the first mode's transient decays as exp(−0.3 ω₁ t) < 1e-30.
                sim.step(tau, 60.0).unwrap();
                let (l, eta, rho) = (p.length, gauge_position, p.rho);
                let alpha = tau / p.rigid_inertia();
                let exact = alpha
                    * (rho * (l.powi(3) / 3.0 - eta * l * l / 2.0 + eta.powi(3) / 6.0)
                        + tip_mass * (l - eta) * l);
                let got = sim.output(Output::GaugeMoment, tau);
                let scale = alpha * p.rigid_inertia();
                assert!(
                    (got - exact).abs() <= 1e-14 * scale,
                    "N = {n_modes}, eta = {eta}: {got} vs {exact}"
                );
                if gauge_position == 0.0 {
                    assert!((sim.output(Output::RootMoment, tau) - exact).abs() <= 1e-14 * scale);
                    let q = physical(&sys, sim.state());
                    let curvature = sys.model().curvature_values(0.0);
                    let md: f64 = -(0..n_modes)
                        .map(|i| p.ei * curvature[i] * q[i])
                        .sum::<f64>();
                    displacement_errors.push(((md - exact) / exact).abs());
                }
            }
        }
        assert!(
            displacement_errors.windows(2).all(|w| w[1] < w[0]) && displacement_errors[3] > 1e-6,
            "the mode-displacement sum converges, slowly: {displacement_errors:?}"
        );
    }
}

/// ∫_η^L (ξ − η) φ(ξ) dξ by composite Simpson on `n` intervals.
fn simpson_moment(shape: &ClampedShape, l: f64, eta: f64, n: usize) -> f64 {
    let h = (l - eta) / n as f64;
    let f = |x: f64| (x - eta) * shape.value(x);
    let mut sum = f(eta) + f(l);
    for i in 1..n {
        sum += f(eta + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    sum * h / 3.0
}

#[test]
fn the_moment_weights_equal_their_integrals_by_quadrature() {
    // The closed form ((L − η) φ'''(L) + φ''(η)) / β⁴ against Simpson's rule
    // on 4000 intervals: O(h⁴) with h⁴ φ'''' ~ (β h)⁴ ≈ 1e-9 relative for
    // mode 20 on a 5 m beam, far less for the low modes; of
    // the shape's scale L² at worst (6e-12 measured).
    let l = 5.0;
    for mu in [0.0, 0.37, 5.0] {
        for i in 1..=20 {
            let shape = ClampedShape::clamped_payload(i, l, mu);
            for eta in [0.0, 0.5, 1.7, 4.0] {
                let closed = shape.moment_beyond(eta);
                let quad = simpson_moment(&shape, l, eta, 4000);
                assert!(
                    (closed - quad).abs() <= 1e-9 * l * l,
                    "mu {mu}, mode {i}, eta {eta}: {closed} vs {quad}"
                );
            }
        }
    }
}

#[test]
fn sensor_rows_equal_the_physical_formulas() {
    // w(η)ᵀ q̈ and cᵀ q̈ with M q̈ = e τ − C q̇ − K q, evaluated in physical
    // coordinates from the same state, open and closed loop.
    for control_enabled in [false, true] {
        let p = Parameters {
            n_modes: 5,
            tip_mass: 0.3,
            hub_inertia: 0.7,
            control_enabled,
            gauge_position: 1.3,
            ..Default::default()
        };
        let (sys, mut sim) = excited(&p);
        let model = sys.model();
        let u = 0.07;
        for k in 0..40 {
            sim.step(u * (k as f64).sin(), 0.013).unwrap();
            let tau = sim.output(Output::Tau, u);
            let qdd = accelerations(&sys, sim.state(), tau);
            for (output, weights) in [
                (Output::GaugeMoment, model.moment_weights(p.gauge_position)),
                (Output::RootMoment, model.moment_weights(0.0)),
                (Output::TipAcceleration, model.tip_position_vector()),
            ] {
                let want = weights.dot(&qdd);
                let got = sim.output(output, u);
                assert!(
                    (got - want).abs() <= 1e-10 * want.abs().max(1e-3),
                    "control {control_enabled}, {output:?}: {got} {want}"
                );
            }
        }
        // The torque reaches the accelerations directly: D = wᵀ M⁻¹ e_θ.
        let mut e = DVector::zeros(p.n_modes + 1);
        e[p.n_modes] = 1.0;
        let unit = model.mass().clone().lu().solve(&e).unwrap();
        for (output, weights) in [
            (Output::GaugeMoment, model.moment_weights(p.gauge_position)),
            (Output::RootMoment, model.moment_weights(0.0)),
            (Output::TipAcceleration, model.tip_position_vector()),
        ] {
            let want = weights.dot(&unit);
            let d = sys.system().d[output.index()];
            assert!((d - want).abs() <= 1e-12 * want.abs(), "{output:?}");
        }
        // ... and the torque itself, but no other output.
        for o in Output::ALL {
            if !matches!(
                o,
                Output::Tau | Output::TipAcceleration | Output::RootMoment | Output::GaugeMoment
            ) {
                assert_eq!(sys.system().d[o.index()], 0.0, "{o:?}");
            }
        }
    }
}

#[test]
fn without_a_hub_the_root_moment_is_the_torque() {
    // Exactly, in both coordinates: no row, a feedthrough of 1.
    for n_modes in [1, 6, 20] {
        let p = Parameters {
            n_modes,
            ..Default::default()
        };
        let sys = BeamSystem::new(&p).unwrap();
        for system in [sys.open_loop().clone(), sys.physical_system()] {
            assert_eq!(system.d[Output::RootMoment.index()], 1.0);
            assert_eq!(system.c.row(Output::RootMoment.index()).amax(), 0.0);
        }
    }
}

#[test]
fn the_beam_rate_is_the_angular_momentum_over_the_rigid_inertia() {
    // (M q̇)_θ / m_θθ at any state, open and closed loop, in both coordinates
    // (the modal row uses the rigid mode alone: the flexible modes carry no
    // momentum, to rounding); and from rest under a held torque the momentum
    // is τ t, so the rate is τ t / J.
    for control_enabled in [false, true] {
        let p = Parameters {
            n_modes: 6,
            tip_mass: 0.3,
            hub_inertia: 0.7,
            control_enabled,
            ..Default::default()
        };
        let (sys, mut sim) = excited(&p);
        let m = sys.model().mass().clone();
        let nq = p.n_modes + 1;
        for _ in 0..10 {
            sim.step(0.05, 0.017).unwrap();
            let z = physical(&sys, sim.state());
            let want = (m.row(nq - 1) * z.rows(nq, nq))[0] / m[(nq - 1, nq - 1)];
            let got = sim.output(Output::BeamRate, 0.05);
            assert!((got - want).abs() <= 1e-13 * z.amax(), "{got} {want}");
            let physical_row = sys.physical_system().output(Output::BeamRate, &z, 0.05);
            assert!((physical_row - want).abs() <= 1e-13 * z.amax());
        }
    }
    let p = Parameters {
        n_modes: 8,
        ..Default::default()
    };
    let sys = BeamSystem::new(&p).unwrap();
    let mut sim = sys.simulator();
    for k in 1..=100 {
        sim.step(0.4, 0.03).unwrap();
        let want = 0.4 * 0.03 * f64::from(k) / p.rigid_inertia();
        assert!(
            (sim.output(Output::BeamRate, 0.4) - want).abs() <= 1e-14,
            "{k}"
        );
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
