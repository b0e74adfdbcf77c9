//! The rotating beam (`beam::plant::rotating`): the geometric stiffness against
//! quadrature, the rotating cantilever's Southwell coefficient from the
//! literature, the spinning frequencies of shared/spec/system.md, the
//! exact Jacobian against finite differences, energy conservation, the
//! linear case (with and without the accelerometer) against the exact
//! linear step, the beam with the accelerometer's Jacobian, the motion
//! drive against the torque drive, and the conventional model's divergence.

use beam::plant::accelerometer::Accelerometer;
use beam::plant::implicit::{Integrator, System};
use beam::plant::rotating::{
    measured_integrator, Drive, Driven, Measured, RotatingBeam, RotationModel,
};
use beam::{AssumedModesModel, Basis, Parameters};
use nalgebra::DMatrix;

fn thesis(n: usize, basis: Basis, tip_mass: f64) -> AssumedModesModel {
    AssumedModesModel::new(&Parameters {
        n_modes: n,
        basis,
        tip_mass,
        ..Parameters::DEFAULT
    })
    .unwrap()
}

/// [`thesis`] on a hub of 0.5 kg·m² whose bearing has the viscous
/// friction `hub_damping`.
fn on_a_damped_hub(n: usize, hub_damping: f64) -> AssumedModesModel {
    AssumedModesModel::new(&Parameters {
        n_modes: n,
        basis: Basis::ClampedPayload,
        tip_mass: 0.3,
        hub_inertia: 0.5,
        hub_damping,
        ..Parameters::DEFAULT
    })
    .unwrap()
}

/// ∫₀ᴸ (w₀ + w₂ η²) φ_i' φ_j' by composite 8-point Gauss–Legendre on 400
/// panels: the 20th mode's slope has some 10 half-waves, so each panel
/// sees a fraction of one and the rule is exact to rounding.
fn quadrature(model: &AssumedModesModel, i: usize, j: usize, w0: f64, w2: f64) -> f64 {
    let (x_nodes, weights) = gauss_legendre_8();
    let l = model.params().length;
    let (a, b) = (&model.shapes()[i], &model.shapes()[j]);
    let panels = 400;
    let h = l / panels as f64;
    let mut sum = 0.0;
    for p in 0..panels {
        let mid = (p as f64 + 0.5) * h;
        for (x, w) in x_nodes.iter().zip(weights) {
            for eta in [mid - 0.5 * h * x, mid + 0.5 * h * x] {
                sum += 0.5 * h * w * (w0 + w2 * eta * eta) * a.slope(eta) * b.slope(eta);
            }
        }
    }
    sum
}

#[test]
fn the_geometric_stiffness_in_closed_form_is_the_integral() {
    for (basis, tip) in [
        (Basis::ClampedFree, 0.0),
        (Basis::ClampedFree, 0.2),
        (Basis::ClampedPayload, 0.5),
        (Basis::System, 0.0),
        (Basis::System, 0.3),
    ] {
        let model = thesis(20, basis, tip);
        let beam = RotatingBeam::new(&model, RotationModel::Consistent).unwrap();
        let p = model.params();
        let (w0, w2) = (
            0.5 * p.rho * p.length.powi(2) + p.tip_mass * p.length,
            -0.5 * p.rho,
        );
        let kg = beam.geometric_stiffness();
        for i in 0..20 {
            for j in 0..20 {
                let q = quadrature(&model, i, j, w0, w2);
                // Both to rounding: the entries reach ~1e2 (the 20th
                // mode's slope is ~60/L), the quadrature sums 6400 terms.
                let scale = (kg[(i, i)] * kg[(j, j)]).sqrt();
                assert!(
                    (kg[(i, j)] - q).abs() <= 1e-11 * scale,
                    "{basis:?} {i} {j}: {} vs {q}",
                    kg[(i, j)]
                );
            }
        }
        assert_eq!(kg.clone(), kg.transpose());
    }
}

#[test]
fn the_rotating_cantilevers_first_frequency_rises_by_the_southwell_coefficient() {
    // A uniform cantilever spun about its root (no hub radius) bends
    // flapwise with ω² = ω₀² + K₁ Ω², K₁ = 1.1933 at small Ω (Wright,
    // Smith, Thresher and Wang 1982; Hodges 1981). In the plane of
    // rotation (this model) the transverse share of the rotation takes
    // Ω² off: ω² = ω₀² + (K₁ − 1) Ω².
    let model = thesis(10, Basis::ClampedFree, 0.0);
    let beam = RotatingBeam::new(&model, RotationModel::Consistent).unwrap();
    let w0 = beam.spinning_frequencies(0.0, true)[0];
    let rate = 1e-3;
    let w = beam.spinning_frequencies(rate, true)[0];
    let k1 = (w * w - w0 * w0) / (rate * rate) + 1.0;
    // The literature's four digits; 10 modes converge the Rayleigh
    // quotient far below that.
    assert!((k1 - 1.1933).abs() < 1e-4, "K1 = {k1}");
}

#[test]
fn the_linear_models_frequencies_err_as_the_spec_tabulates() {
    // shared/spec/system.md, "Validity of the linear model": the error of
    // the linear model's first frequency against the consistent model, %.
    let rates = [0.1, 0.25, 0.5, 1.0, 2.0];
    let locked: [f64; 5] = [-0.09, -0.55, -2.1, -7.5, -20.0];
    let free: [f64; 5] = [-0.13, -0.8, -3.1, -10.9, -30.0];
    let model = thesis(10, Basis::ClampedPayload, 0.0);
    let beam = RotatingBeam::new(&model, RotationModel::Consistent).unwrap();
    for (k, &rate) in rates.iter().enumerate() {
        for (hub_locked, table) in [(true, locked), (false, free)] {
            let linear = beam.spinning_frequencies(0.0, hub_locked)[0];
            let consistent = beam.spinning_frequencies(rate, hub_locked)[0];
            let error = 100.0 * (linear / consistent - 1.0);
            // The table's values are rounded to the digits shown.
            let digits: f64 = if table[k].abs() < 1.0 {
                0.005
            } else if table[k].abs() < 15.0 {
                0.05
            } else {
                0.5
            };
            assert!(
                (error - table[k]).abs() <= digits * 1.0001,
                "rate {rate} locked {hub_locked}: {error:.4} % vs {} %",
                table[k]
            );
        }
    }
}

/// A deflected, spinning state of the N-mode beam.
fn state(n: usize) -> Vec<f64> {
    let mut x = vec![0.0; 2 * n + 2];
    for k in 0..n {
        x[k] = 0.05 / (k + 1) as f64 * if k % 2 == 0 { 1.0 } else { -1.0 };
        x[n + 1 + k] = 0.3 / (k + 1) as f64;
    }
    x[n] = 0.7;
    x[2 * n + 1] = 1.5;
    x
}

/// The state and input moved by ±h in entry `j` (j = x.len(): the input).
fn perturbed(x: &[f64], input: f64, j: usize, h: f64) -> [(Vec<f64>, f64); 2] {
    [h, -h].map(|d| {
        let mut y = x.to_vec();
        let mut u = input;
        match y.get_mut(j) {
            Some(v) => *v += d,
            None => u += d,
        }
        (y, u)
    })
}

#[test]
fn the_jacobian_is_exact() {
    for drive in [Drive::Torque, Drive::Motion] {
        for which in [
            RotationModel::Linear,
            RotationModel::Conventional,
            RotationModel::Consistent,
        ] {
            for model in [
                thesis(4, Basis::ClampedPayload, 0.3),
                on_a_damped_hub(4, 0.2),
            ] {
                let beam = RotatingBeam::new(&model, which).unwrap();
                let x = state(4);
                let input = 0.4;
                let (a, b, dtau, dtau_du) = beam.jacobian(&x, drive, input);
                let s = x.len();
                // ẋ and then τ, against (A, B) and (∂τ/∂x, ∂τ/∂input).
                let eval = |x: &[f64], u: f64| {
                    let mut dx = vec![0.0; s + 1];
                    dx[s] = beam.rates(x, drive, u, &mut dx[..s]);
                    dx
                };
                let exact = |i: usize, j: usize| match (i < s, j < s) {
                    (true, true) => a[(i, j)],
                    (true, false) => b[i],
                    (false, true) => dtau[j],
                    (false, false) => dtau_du,
                };
                assert_central_differences(eval, &x, input, exact, &format!("{drive:?} {which:?}"));
            }
        }
    }
}

/// Central differences of `eval` (at the state `x` and the input) in each
/// entry of x and in the input (column x.len()) against `exact(i, j)`:
/// the truncation error of a smooth rational function is h²·f''' ~ 1e-8
/// at h = 1e-5 of the entry's scale, rounding 1e-16/h ~ 1e-11.
fn assert_central_differences(
    eval: impl Fn(&[f64], f64) -> Vec<f64>,
    x: &[f64],
    input: f64,
    exact: impl Fn(usize, usize) -> f64,
    label: &str,
) {
    let h = 1e-5;
    for j in 0..=x.len() {
        let [(xp, up), (xm, um)] = perturbed(x, input, j, h);
        let (fp, fm) = (eval(&xp, up), eval(&xm, um));
        for (i, (p, m)) in fp.iter().zip(&fm).enumerate() {
            let fd = (p - m) / (2.0 * h);
            let e = exact(i, j);
            assert!(
                (fd - e).abs() <= 1e-6 * (1.0 + e.abs()),
                "{label} d{i}/d{j}: {e} vs {fd}"
            );
        }
    }
}

#[test]
fn the_motion_drives_torque_gives_the_motion_under_the_torque_drive() {
    let model = thesis(5, Basis::ClampedFree, 0.2);
    let beam = RotatingBeam::new(&model, RotationModel::Consistent).unwrap();
    let x = state(5);
    let motion = beam.accelerations(&x, Drive::Motion, 0.8);
    let torque = beam.accelerations(&x, Drive::Torque, motion.tau);
    // Two solves of the same equations (Cholesky of M_qq, LU with
    // Sherman–Morrison): to rounding.
    assert!((torque.theta - 0.8).abs() < 1e-12, "{}", torque.theta);
    assert!((&torque.q - &motion.q).amax() < 1e-11 * motion.q.amax());
}

fn undamped(n: usize) -> AssumedModesModel {
    AssumedModesModel::new(&Parameters {
        n_modes: n,
        zeta: 0.0,
        tip_mass: 0.1,
        hub_inertia: 0.2,
        ..Parameters::DEFAULT
    })
    .unwrap()
}

#[test]
fn without_damping_and_torque_the_energy_and_the_angular_momentum_are_conserved() {
    let model = undamped(4);
    let beam = RotatingBeam::new(&model, RotationModel::Consistent).unwrap();
    let mut x = state(4);
    let scales = vec![1.0; x.len()];
    let mut integrator = Integrator::new(1e-10, scales);
    let system = Driven {
        beam: &beam,
        drive: Drive::Torque,
        input: 0.0,
    };
    let momentum = |x: &[f64]| {
        // ∂T/∂θ̇ = (J_r + qᵀDq) θ̇ + mᵀ q̇: θ is cyclic.
        let n = 4;
        let q = nalgebra::DVector::from_column_slice(&x[..n]);
        let zd = nalgebra::DVector::from_column_slice(&x[n + 1..]);
        (beam.mass_at(&q) * zd)[n]
    };
    let (e0, p0) = (beam.energy(&x), momentum(&x));
    for _ in 0..100 {
        integrator.advance(&system, &mut x, 0.05).unwrap();
    }
    let (e1, p1) = (beam.energy(&x), momentum(&x));
    // Radau IIA is not symplectic: its drift is of the size of the local
    // errors accumulated, rel_tol 1e-10 over ~10³ steps.
    assert!((e1 - e0).abs() < 1e-7 * e0, "energy {e0} -> {e1}");
    assert!((p1 - p0).abs() < 1e-7 * p0.abs(), "momentum {p0} -> {p1}");
    assert!(integrator.accepted > 50);
}

#[test]
fn the_linear_model_integrated_is_the_exact_linear_step() {
    let params = Parameters {
        n_modes: 3,
        ..Parameters::DEFAULT
    };
    let model = AssumedModesModel::new(&params).unwrap();
    let beam = RotatingBeam::new(&model, RotationModel::Linear).unwrap();
    let system = beam::BeamSystem::new(&params).unwrap().physical_system();
    let driven = Driven {
        beam: &beam,
        drive: Drive::Torque,
        input: 0.1,
    };
    let plain = |tol| Integrator::new(tol, beam::plant::state_space::physical_scales(&model));
    assert_integrates_to_the_exact_step(&driven, &system, &state(3), plain);
    // With the accelerometer: its two states after the beam's.
    let accelerometer = Accelerometer::default();
    let measured = Measured {
        driven,
        accelerometer,
    };
    assert_integrates_to_the_exact_step(
        &measured,
        &accelerometer.instrument(&system),
        &measured_state(3),
        |tol| measured_integrator(&model, &accelerometer, tol),
    );
}

/// `system` integrated over 0.5 s from `x0` at rel_tol 1e-6 and 1e-9 by the
/// integrators `integrator(tol)` is the exact step of ż = A z + B u of the
/// same equations, `linear` (u the system's input, 0.1), to the accuracy
/// rel_tol stands for.
fn assert_integrates_to_the_exact_step(
    system: &impl System,
    linear: &beam::StateSpace,
    x0: &[f64],
    integrator: impl Fn(f64) -> Integrator,
) {
    // The exact step over 0.5 s: exp of the augmented matrix.
    let s = x0.len();
    let mut aug = DMatrix::zeros(s + 1, s + 1);
    aug.view_mut((0, 0), (s, s)).copy_from(&linear.a);
    aug.view_mut((0, s), (s, 1)).copy_from(&linear.b);
    let ext = (aug * 0.5).exp() * nalgebra::DVector::from_column_slice(x0).push(0.1);
    for tol in [1e-6, 1e-9] {
        let mut x = x0.to_vec();
        let mut integrator = integrator(tol);
        let scales = integrator.scales.clone();
        integrator.advance(system, &mut x, 0.5).unwrap();
        for i in 0..s {
            // rel_tol bounds each internal step's local error; over the
            // 40 (1e-6) to 130 (1e-9) steps of 0.5 s they add up to 10 to
            // 80 times it (reached: 76, on the third mode's rate).
            assert!(
                (x[i] - ext[i]).abs() <= 100.0 * tol * (scales[i] + ext[i].abs()),
                "tol {tol} state {i}: {} vs {}",
                x[i],
                ext[i]
            );
        }
    }
}

/// Kane, Ryan and Banerjee's spin-up (J. Guidance 10(2), 1987): L = 10 m,
/// EI = 1.4e4 N·m², ρ = 1.2 kg/m, no tip mass or hub, undamped; the hub's
/// rate θ̇ = ω_s/T_s (t − T_s/(2π) sin(2πt/T_s)) up to T_s = 15 s, then ω_s.
fn spin_up(
    which: RotationModel,
    omega_s: f64,
    n: usize,
    rel_tol: f64,
    stop: f64,
    h: f64,
) -> Result<Vec<(f64, f64)>, String> {
    let model = AssumedModesModel::new(&Parameters {
        length: 10.0,
        ei: 1.4e4,
        rho: 1.2,
        n_modes: n,
        zeta: 0.0,
        ..Parameters::DEFAULT
    })
    .unwrap();
    let beam = RotatingBeam::new(&model, which).unwrap();
    let tip = model.tip_shape_values();
    let accel = |t: f64| beam::plant::rotating::spin_up_acceleration(omega_s, 15.0, t);
    let mut x = vec![0.0; 2 * n + 2];
    let mut integrator = beam::plant::rotating::integrator(&model, rel_tol);
    let mut out = Vec::new();
    let steps = (stop / h).round() as usize;
    for k in 0..steps {
        // The input held over each step at its midpoint value (the
        // profile's error is h²/24 of θ⃛: < 1e-6 rad/s in θ̇ at h = 0.01).
        let system = Driven {
            beam: &beam,
            drive: Drive::Motion,
            input: accel((k as f64 + 0.5) * h),
        };
        integrator
            .advance(&system, &mut x, h)
            .map_err(|e| e.to_string())?;
        let deflection: f64 = tip.iter().zip(&x[..n]).map(|(p, q)| p * q).sum();
        out.push(((k + 1) as f64 * h, deflection));
    }
    Ok(out)
}

#[test]
fn spun_up_past_the_first_frequency_the_consistent_beam_holds_and_the_conventional_diverges() {
    let consistent = spin_up(RotationModel::Consistent, 10.0, 4, 1e-7, 30.0, 0.01).unwrap();
    let peak = consistent.iter().map(|(_, u)| u.abs()).fold(0.0, f64::max);
    // A bounded response, within a tenth of the 10 m length (the
    // independent reference, tests/python/test_rotating.py, gives the
    // value).
    assert!(peak < 1.0, "consistent peak {peak}");
    // The conventional model's stiffness K − θ̇² M_qq is indefinite past
    // θ̇ = ω_c1 (3.80 rad/s here): the deflection grows without bound.
    let conventional = spin_up(RotationModel::Conventional, 10.0, 4, 1e-7, 30.0, 0.01);
    let diverged = match conventional {
        Err(_) => true,
        Ok(run) => run.iter().any(|(_, u)| u.abs() > 10.0),
    };
    assert!(diverged, "the conventional model stayed bounded");
    let beam = RotatingBeam::new(
        &thesis(4, Basis::ClampedFree, 0.0),
        RotationModel::Conventional,
    )
    .unwrap();
    let w1 = beam.spinning_frequencies(0.0, true)[0];
    assert!(beam.spinning_frequencies(1.01 * w1, true)[0] < 0.0);
}

#[test]
fn halving_the_tolerance_converges_the_spin_up() {
    // Steps of 0.5 s (the input held over each), so that the tolerance,
    // not the step, decides the internal steps.
    let reference = spin_up(RotationModel::Consistent, 4.0, 4, 1e-12, 20.0, 0.5).unwrap();
    let mut errors = Vec::new();
    for tol in [1e-5, 1e-6, 1e-7] {
        let run = spin_up(RotationModel::Consistent, 4.0, 4, tol, 20.0, 0.5).unwrap();
        let e = run
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a.1 - b.1).abs())
            .fold(0.0, f64::max);
        errors.push(e);
    }
    let peak = reference.iter().map(|(_, u)| u.abs()).fold(0.0, f64::max);
    // Each tenfold tighter tolerance: a smaller global error, and each
    // within a few hundred times the tolerance of the peak (2000 steps'
    // local errors, which add up).
    assert!(errors[1] < errors[0] && errors[2] < errors[1], "{errors:?}");
    for (e, tol) in errors.iter().zip([1e-5, 1e-6, 1e-7]) {
        assert!(*e < 300.0 * tol * peak, "{e} at {tol} (peak {peak})");
    }
}

#[test]
fn where_the_linear_model_holds_the_consistent_one_agrees_with_it() {
    // The thesis experiment (0.1 N·m from rest, 3 ms steps, 0.9 s) on the
    // system's 0.5 kg·m² hub: θ̇ stays below 0.03 rad/s, a tenth of the
    // validity limit, where the frequencies differ by < 0.01 %.
    let params = Parameters {
        n_modes: 4,
        hub_inertia: 0.5,
        ..Parameters::DEFAULT
    };
    let model = AssumedModesModel::new(&params).unwrap();
    let beam = RotatingBeam::new(&model, RotationModel::Consistent).unwrap();
    let mut integrator = beam::plant::rotating::integrator(&model, 1e-9);
    let system = Driven {
        beam: &beam,
        drive: Drive::Torque,
        input: 0.1,
    };
    let mut sim = beam::BeamSystem::new(&params).unwrap().simulator();
    let mut x = vec![0.0; 10];
    for _ in 0..300 {
        integrator.advance(&system, &mut x, 0.003).unwrap();
        sim.step(0.1, 0.003).unwrap();
    }
    let linear = sim.output(beam::Output::Theta, 0.1);
    let relative = (x[4] - linear).abs() / linear;
    // Reached 7.8e-5 at N = 2, 7.0e-5 at N = 20: the rotation effects at these rates, far above the
    // integrator's 1e-9.
    assert!(
        relative < 1e-4 && relative > 1e-6,
        "θ {} vs {linear}: {relative:e}",
        x[4]
    );
}

/// Gains of a state feedback in physical coordinates, for the tests: any
/// values of the size a pole placement gives.
fn some_gains(n: usize) -> nalgebra::DVector<f64> {
    nalgebra::DVector::from_fn(2 * n + 2, |i, _| 0.3 + 0.1 * i as f64)
}

#[test]
fn the_outputs_jacobian_is_exact_with_and_without_feedback() {
    for drive in [Drive::Torque, Drive::Motion] {
        for which in [RotationModel::Linear, RotationModel::Consistent] {
            for feedback in [false, true] {
                let model = thesis(4, Basis::ClampedPayload, 0.3);
                let mut beam = RotatingBeam::new(&model, which).unwrap();
                if feedback {
                    beam = beam.with_feedback(&some_gains(4));
                }
                let x = state(4);
                let input = 0.4;
                let (c, d) = beam.output_jacobian(&x, drive, input);
                let eval = |x: &[f64], u: f64| beam.outputs(x, &beam.accelerations(x, drive, u));
                let s = x.len();
                for j in 0..=s {
                    // As in the_jacobian_is_exact: central differences, h²
                    // f''' ~ 1e-8 of the entry's scale.
                    let h = 1e-5;
                    let [(xp, up), (xm, um)] = perturbed(&x, input, j, h);
                    let (yp, ym) = (eval(&xp, up), eval(&xm, um));
                    for i in 0..yp.len() {
                        let fd = (yp[i] - ym[i]) / (2.0 * h);
                        let exact = if j < s { c[(i, j)] } else { d[i] };
                        assert!(
                            (fd - exact).abs() <= 1e-6 * (1.0 + exact.abs()),
                            "{drive:?} {which:?} feedback {feedback} dy{i}/d{j}: {exact} vs {fd}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn the_linear_models_outputs_are_the_physical_state_spaces() {
    // RotationModel::Linear under the torque drive is the thesis's model:
    // its outputs and their Jacobian are C z + D u and (C, D) of
    // StateSpace::physical_open_loop, in open and closed loop, to rounding
    // (the two solve M z̈ = r by different factorizations: 1e-12 of the
    // largest entry).
    for (feedback, hub_damping) in [(false, 0.0), (true, 0.0), (false, 0.2), (true, 0.2)] {
        let model = if hub_damping > 0.0 {
            on_a_damped_hub(6, hub_damping)
        } else {
            thesis(6, Basis::ClampedPayload, 0.2)
        };
        let mut system = beam::StateSpace::physical_open_loop(&model).with_hub_damping(hub_damping);
        let mut rotating = RotatingBeam::new(&model, RotationModel::Linear).unwrap();
        if feedback {
            let g = some_gains(6);
            system = system.with_feedback(&g);
            rotating = rotating.with_feedback(&g);
        }
        let x = state(6);
        let u = 0.7;
        let y = rotating.outputs(&x, &rotating.accelerations(&x, Drive::Torque, u));
        let (c, d) = rotating.output_jacobian(&x, Drive::Torque, u);
        let xv = nalgebra::DVector::from_column_slice(&x);
        let expected = &system.c * &xv + &system.d * u;
        let scale = system.c.amax().max(system.d.amax());
        for i in 0..y.len() {
            assert!(
                (y[i] - expected[i]).abs() <= 1e-12 * scale * (1.0 + xv.amax()),
                "feedback {feedback} output {i}: {} vs {}",
                y[i],
                expected[i]
            );
        }
        assert!(
            (&c - &system.c).amax() <= 1e-12 * scale,
            "feedback {feedback}: C"
        );
        assert!(
            (&d - &system.d).amax() <= 1e-12 * scale,
            "feedback {feedback}: D"
        );
    }
}

#[test]
fn the_gauges_centrifugal_moment_is_its_integral() {
    // h(η)_i = ∫_η^L ρ (η φ_i(ξ) − ξ φ_i(η)) dξ + m_t (η φ_i(L) − L φ_i(η)),
    // by composite Gauss–Legendre on [η, L] (exact to rounding on the
    // smooth shapes, as `quadrature`), at the root (0), inside, at the tip.
    let model = thesis(8, Basis::ClampedPayload, 0.4);
    let p = model.params();
    let (l, rho, mt) = (p.length, p.rho, p.tip_mass);
    for eta in [0.0, 0.3 * l, 0.5 * l, 0.9 * l, l] {
        let h = model.centrifugal_moment_weights(eta);
        for (i, s) in model.shapes().iter().enumerate() {
            let (x, w) = gauss_legendre_8();
            let panels = 200;
            let width = (l - eta) / panels as f64;
            let mut integral = 0.0;
            for k in 0..panels {
                let mid = eta + (k as f64 + 0.5) * width;
                for (x, w) in x.iter().zip(w) {
                    for xi in [mid - 0.5 * width * x, mid + 0.5 * width * x] {
                        integral += 0.5 * width * w * rho * (eta * s.value(xi) - xi * s.value(eta));
                    }
                }
            }
            let expected = integral + mt * (eta * s.tip_value() - l * s.value(eta));
            assert!(
                (h[i] - expected).abs() <= 1e-10 * (1.0 + expected.abs()),
                "eta {eta} mode {i}: {} vs {expected}",
                h[i]
            );
        }
    }
}

/// The positive nodes and weights of the 8-point Gauss–Legendre rule.
fn gauss_legendre_8() -> ([f64; 4], [f64; 4]) {
    (
        [
            0.183_434_642_495_649_8,
            0.525_532_409_916_329,
            0.796_666_477_413_626_7,
            0.960_289_856_497_536_3,
        ],
        [
            0.362_683_783_378_362,
            0.313_706_645_877_887_3,
            0.222_381_034_453_374_5,
            0.101_228_536_290_376_3,
        ],
    )
}

/// The beam with the accelerometer (its filter states last) at `x`.
fn measured_state(n: usize) -> Vec<f64> {
    let mut x = state(n);
    x.extend([0.8, -12.0]);
    x
}

#[test]
fn the_measured_beams_jacobian_is_exact() {
    let accelerometer = Accelerometer::new(5.0).unwrap();
    for drive in [Drive::Torque, Drive::Motion] {
        for which in [RotationModel::Linear, RotationModel::Consistent] {
            let model = thesis(4, Basis::ClampedPayload, 0.3);
            let beam = RotatingBeam::new(&model, which).unwrap();
            let x = measured_state(4);
            let input = 0.4;
            let at = |u: f64| Measured {
                driven: Driven {
                    beam: &beam,
                    drive,
                    input: u,
                },
                accelerometer,
            };
            let (a, b, c, d) = at(input).linearization(&x);
            let s = x.len();
            assert_eq!(at(input).dimension(), s);
            // ẋ and then the outputs, against (A, B) and (C, D); the
            // filter's rows are scaled by ω_a² ≈ 1e3.
            let eval = |x: &[f64], u: f64| {
                let mut dx = vec![0.0; s];
                at(u).rates(x, &mut dx);
                dx.extend(at(u).outputs(x));
                dx
            };
            let exact = |i: usize, j: usize| match (i < s, j < s) {
                (true, true) => a[(i, j)],
                (true, false) => b[i],
                (false, true) => c[(i - s, j)],
                (false, false) => d[i - s],
            };
            assert_central_differences(eval, &x, input, exact, &format!("{drive:?} {which:?}"));
            // The reading is the filter's state; it sees nothing else.
            let row = beam::Output::TipAcceleration.index();
            assert_eq!(at(input).outputs(&x)[row], x[s - 2]);
            assert_eq!(d[row], 0.0);
        }
    }
}
