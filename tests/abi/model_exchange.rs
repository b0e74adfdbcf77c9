//! FlexibleBeam as a Model Exchange FMU through its C ABI: the state vector
//! and its derivative against the second-order equations M q̈ + C q̇ + K q =
//! e_θ τ assembled by the `beam` crate (not its first-order form), the
//! Jacobian of fmi2GetDirectionalDerivative against the derivatives and the
//! declared ModelStructure, the inert entries of modes beyond `n_modes`,
//! nominals, FMU states, and bad arguments.

use beam::{AssumedModesModel, BeamSystem, Parameters, MAX_MODES};
use flexible_beam::variables::*;
use fmu_tests::{Instance, Library, LogStore, ERROR, OK};
use nalgebra::{DMatrix, DVector};

/// The size of the state vector: θ, q[1..20], q_dot[1..20], θ̇, the
/// accelerometer's reading and its rate.
const NX: usize = 2 * MAX_MODES + 4;

/// Where θ̇ is in the state vector.
const THETA_DOT: usize = 1 + 2 * MAX_MODES;

/// A Model Exchange instance with these parameters, in continuous-time mode.
fn running(
    lib: &Library,
    n_modes: i32,
    tip_mass: f64,
    control: bool,
) -> (Instance<'_>, Box<LogStore>) {
    let (inst, log) = lib.instantiate_me("me");
    assert_eq!(inst.set_integer(&[Var::NModes.vr()], &[n_modes]), OK);
    assert_eq!(inst.set_real(&[Var::TipMass.vr()], &[tip_mass]), OK);
    assert_eq!(
        inst.set_boolean(&[Var::ControlEnabled.vr()], &[i32::from(control)]),
        OK
    );
    assert_eq!(inst.initialize_me(), OK, "{:?}", log.last());
    (inst, log)
}

fn parameters(n_modes: i32, tip_mass: f64, control: bool) -> Parameters {
    Parameters {
        n_modes: n_modes as usize,
        tip_mass,
        control_enabled: control,
        ..Parameters::RECOMMENDED
    }
}

/// A state vector with every entry of the configured model set (and the
/// entries beyond `n_modes` zero).
fn some_state(n: usize) -> Vec<f64> {
    let mut x = vec![0.0; NX];
    x[0] = 0.3;
    for k in 0..n {
        x[1 + k] = 1e-3 / (k + 1) as f64;
        x[1 + MAX_MODES + k] = -2e-2 / (k + 1) as f64;
    }
    x[THETA_DOT] = -0.7;
    x
}

/// q = (q_1 … q_N, θ) and q̇ of a state vector.
fn generalized(x: &[f64], n: usize) -> (DVector<f64>, DVector<f64>) {
    let mut q = DVector::zeros(n + 1);
    let mut qd = DVector::zeros(n + 1);
    for k in 0..n {
        q[k] = x[1 + k];
        qd[k] = x[1 + MAX_MODES + k];
    }
    q[n] = x[0];
    qd[n] = x[THETA_DOT];
    (q, qd)
}

/// M⁻¹ (e_θ τ − C q̇ − K q).
fn accelerations(
    model: &AssumedModesModel,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    tau: f64,
) -> DVector<f64> {
    let n = model.n_modes();
    let mut force = -(model.damping() * qd) - model.stiffness() * q;
    force[n] += tau;
    model
        .mass()
        .clone()
        .lu()
        .solve(&force)
        .expect("M is invertible")
}

#[test]
fn the_derivatives_are_the_equations_of_motion() {
    let lib = Library::load();
    for (n, tip_mass, control) in [
        (2, 0.0, false),
        (6, 0.1, false),
        (20, 0.0, true),
        (3, 0.05, true),
    ] {
        let (inst, log) = running(&lib, n, tip_mass, control);
        let x = some_state(n as usize);
        assert_eq!(inst.set_continuous_states(&x), OK);
        assert_eq!(inst.set_real(&[Var::TauIn.vr()], &[0.8]), OK);
        let (s, dx) = inst.derivatives(NX);
        assert_eq!(s, OK, "{:?}", log.last());
        // The applied torque the FMU reports: tau_in, less K x in closed loop.
        let (_, tau) = inst.get_real(&[Var::Tau.vr()]);
        let system = BeamSystem::new(&parameters(n, tip_mass, control)).unwrap();
        let (q, qd) = generalized(&x, n as usize);
        let expected_tau = match system.control() {
            None => 0.8,
            Some(c) => {
                let mut z = DVector::zeros(q.len() + qd.len());
                z.rows_mut(0, q.len()).copy_from(&q);
                z.rows_mut(q.len(), qd.len()).copy_from(&qd);
                0.8 - c.physical_gains.dot(&z)
            }
        };
        // Two sums of the same products in another order: 1.4e-13 at
        // |tau| = 145 is reached.
        assert!(
            (tau[0] - expected_tau).abs() <= 1e-14 * (1.0 + expected_tau.abs()),
            "n = {n}: tau {} vs {expected_tau}",
            tau[0]
        );
        let acc = accelerations(system.model(), &q, &qd, expected_tau);
        let n = n as usize;
        // θ' = θ̇ and q' = q̇ exactly: they are copies.
        assert_eq!(dx[0], x[THETA_DOT]);
        for k in 0..MAX_MODES {
            assert_eq!(dx[1 + k], x[1 + MAX_MODES + k], "der(q[{}])", k + 1);
        }
        // The accelerations through the first-order form agree with M⁻¹(...)
        // to rounding: 5.3e-16 of the largest is reached (n = 20).
        let scale = acc.amax().max(1.0);
        for k in 0..n {
            let got = dx[1 + MAX_MODES + k];
            assert!(
                (got - acc[k]).abs() <= 1e-14 * scale,
                "n = {n}: der(q_dot[{}]) {got} vs {}",
                k + 1,
                acc[k]
            );
        }
        assert!(
            (dx[THETA_DOT] - acc[n]).abs() <= 1e-14 * scale,
            "der(theta_dot)"
        );
        // Modes beyond n_modes: inert.
        for k in n..MAX_MODES {
            assert_eq!((dx[1 + k], dx[1 + MAX_MODES + k]), (0.0, 0.0));
        }
        // The same values through the derivative variables.
        let (_, v) = inst.get_real(&[Var::DerThetaDot.vr(), Var::DerQDot.vr(), Var::QDot.vr()]);
        assert_eq!(v, vec![dx[THETA_DOT], dx[1 + MAX_MODES], dx[1]]);
    }
}

#[test]
fn the_accelerometer_reads_the_tip_acceleration_through_its_filter() {
    let lib = Library::load();
    let reading = state_offset(Var::TipAcceleration).unwrap();
    assert_eq!(state_offset(Var::DerTipAcceleration), Some(reading + 1));
    for (n, tip_mass, bandwidth) in [(4, 0.1, None), (20, 0.0, Some(5.0))] {
        let (inst, log) = lib.instantiate_me("me");
        assert_eq!(inst.set_integer(&[Var::NModes.vr()], &[n]), OK);
        assert_eq!(inst.set_real(&[Var::TipMass.vr()], &[tip_mass]), OK);
        if let Some(b) = bandwidth {
            assert_eq!(inst.set_real(&[Var::AccelerometerBandwidth.vr()], &[b]), OK);
        }
        assert_eq!(inst.initialize_me(), OK, "{:?}", log.last());
        let mut x = some_state(n as usize);
        x[reading] = 0.25;
        x[reading + 1] = -3.0;
        assert_eq!(inst.set_continuous_states(&x), OK);
        assert_eq!(inst.set_real(&[Var::TauIn.vr()], &[0.8]), OK);
        let (s, dx) = inst.derivatives(NX);
        assert_eq!(s, OK, "{:?}", log.last());
        let (_, y) = inst.get_real(&[
            Var::TipAcceleration.vr(),
            Var::DerTipAcceleration.vr(),
            Var::DerDerTipAcceleration.vr(),
        ]);
        // The output is the filter's state; its rate a copy.
        assert_eq!((y[0], y[1]), (0.25, -3.0));
        assert_eq!(dx[reading], -3.0);
        assert_eq!(y[2], dx[reading + 1]);
        // ä_m = ω² (a − a_m) − 2ζω ȧ_m, with a = (φ(L), L) · q̈ from M⁻¹(...).
        let model = AssumedModesModel::new(&parameters(n, tip_mass, false)).unwrap();
        let (q, qd) = generalized(&x, n as usize);
        let (tip, acc) = (
            model.tip_position_vector(),
            accelerations(&model, &q, &qd, 0.8),
        );
        let a = tip.dot(&acc);
        let magnitude = tip.abs().dot(&acc.abs());
        let w = 2.0 * std::f64::consts::PI * bandwidth.unwrap_or(20.0);
        let zeta = std::f64::consts::FRAC_1_SQRT_2;
        let expected = w * w * (a - 0.25) + 2.0 * zeta * w * 3.0;
        // The acceleration through the first-order form agrees with
        // M⁻¹(...) to rounding (as above) of the sum of the terms'
        // magnitudes (they cancel: at N = 20, 2e-15 of it is reached, 8e-13
        // of a itself); ω² scales it.
        assert!(
            (dx[reading + 1] - expected).abs() <= 1e-14 * w * w * magnitude,
            "n = {n}: {} vs {expected}",
            dx[reading + 1]
        );
    }
}

#[test]
fn the_outputs_are_functions_of_the_state() {
    let lib = Library::load();
    let (inst, _log) = running(&lib, 4, 0.1, false);
    let x = some_state(4);
    assert_eq!(inst.set_continuous_states(&x), OK);
    let model = AssumedModesModel::new(&parameters(4, 0.1, false)).unwrap();
    let tip: f64 = model
        .tip_shape_values()
        .iter()
        .enumerate()
        .map(|(k, phi)| phi * x[1 + k])
        .sum();
    let l = Parameters::RECOMMENDED.length;
    let (_, y) = inst.get_real(&[
        Var::TipDeflection.vr(),
        Var::TipPosition.vr(),
        Var::Theta.vr(),
        Var::ThetaDot.vr(),
        Var::RigidTipPosition.vr(),
    ]);
    assert!((y[0] - tip).abs() < 1e-15, "{} vs {tip}", y[0]);
    assert!((y[1] - (l * x[0] + tip)).abs() < 1e-14);
    assert_eq!((y[2], y[3]), (x[0], x[THETA_DOT]));
    // The rigid reference link: its momentum is the beam's, so θ_r = θ +
    // Σ m_kθ q_k / m_θθ (from rest).
    let m = model.mass();
    let theta_r = x[0] + (0..4).map(|k| m[(k, 4)] * x[1 + k]).sum::<f64>() / m[(4, 4)];
    assert!(
        (y[4] - l * theta_r).abs() < 1e-14,
        "{} vs {}",
        y[4],
        l * theta_r
    );
    // The states read back by value reference, element by element.
    let (_, q) = inst.get_real(&[
        Var::Q.vr(),
        Var::Q.vr() + 3,
        Var::Q.vr() + 4,
        Var::QDot.vr() + 1,
    ]);
    assert_eq!(q, vec![x[1], x[4], 0.0, x[2 + MAX_MODES]]);
}

/// ∂(derivatives, outputs)/∂(states, tau_in) through fmi2GetDirectionalDerivative,
/// one seed per known; rows in state-vector order, then the outputs.
fn jacobian(inst: &Instance) -> (DMatrix<f64>, Vec<u32>, Vec<u32>) {
    let table = table();
    let info = table.info();
    let mut derivatives = Vec::new();
    let mut states = Vec::new();
    for s in table.states() {
        let d = &info.variables[s.derivative];
        let x = &info.variables[s.state];
        for k in 0..s.size {
            derivatives.push(d.value_reference + k as u32);
            states.push(x.value_reference + k as u32);
        }
    }
    let mut unknowns = derivatives;
    unknowns.extend(outputs());
    let mut knowns = states;
    knowns.push(Var::TauIn.vr());
    let mut j = DMatrix::zeros(unknowns.len(), knowns.len());
    for (c, &known) in knowns.iter().enumerate() {
        let (s, column) = inst.directional_derivative(&unknowns, &[known], &[1.0]);
        assert_eq!(s, OK);
        j.column_mut(c).copy_from_slice(&column);
    }
    (j, unknowns, knowns)
}

#[test]
fn the_jacobian_is_the_linear_map_of_the_derivatives_and_outputs() {
    let lib = Library::load();
    for (n, control) in [(2, false), (5, true)] {
        let (inst, _log) = running(&lib, n, 0.05, control);
        let (j, _, _) = jacobian(&inst);
        // The model is linear: f(x, u) = J (x, u) for any x and u.
        let x = some_state(n as usize);
        let u = 0.4;
        assert_eq!(inst.set_continuous_states(&x), OK);
        assert_eq!(inst.set_real(&[Var::TauIn.vr()], &[u]), OK);
        let (_, dx) = inst.derivatives(NX);
        let (_, y) = inst.get_real(&outputs());
        let mut xu = DVector::from_column_slice(&x);
        xu = xu.push(u);
        let predicted = &j * xu;
        // 7.4e-16 of the largest is reached.
        let scale = predicted.amax();
        for (i, got) in dx.iter().chain(&y).enumerate() {
            assert!(
                (predicted[i] - got).abs() <= 1e-14 * scale,
                "row {i}: {got} vs {}",
                predicted[i]
            );
        }
        // A combined seed is the sum of the single ones.
        let (s, combined) = inst.directional_derivative(
            &[Var::DerThetaDot.vr(), Var::TipAcceleration.vr()],
            &[Var::Theta.vr(), Var::TauIn.vr()],
            &[2.0, -1.0],
        );
        assert_eq!(s, OK);
        let (rows, cols) = ([THETA_DOT, NX + 7], [0, NX]);
        for (r, got) in rows.iter().zip(combined) {
            let e = 2.0 * j[(*r, cols[0])] - j[(*r, cols[1])];
            assert!((got - e).abs() <= 1e-14 * e.abs().max(1.0));
        }
    }
}

#[test]
fn the_declared_dependencies_are_exactly_the_nonzeros_of_the_largest_closed_loop() {
    let md =
        model_description::from_xml(&model_description::generate(table().info()).unwrap()).unwrap();
    let lib = Library::load();
    let index = |vr: u32| vr as usize + 1;
    let listed = |deps: &Option<String>| -> Vec<usize> {
        deps.as_deref()
            .unwrap_or("")
            .split_whitespace()
            .map(|i| i.parse().unwrap())
            .collect()
    };
    let structure = md.model_structure;
    let mut declared = std::collections::HashMap::new();
    for u in structure
        .derivatives
        .unwrap()
        .unknowns
        .into_iter()
        .chain(structure.outputs.unwrap().unknowns)
    {
        declared.insert(u.index, listed(&u.dependencies));
    }
    for (n, control, exact) in [(20, true, true), (20, false, false), (3, true, false)] {
        let (inst, _log) = running(&lib, n, 0.1, control);
        let (j, unknowns, knowns) = jacobian(&inst);
        for (r, &unknown) in unknowns.iter().enumerate() {
            let deps = &declared[&index(unknown)];
            for (c, &known) in knowns.iter().enumerate() {
                let nonzero = j[(r, c)] != 0.0;
                let is_listed = deps.contains(&index(known));
                // Every nonzero is declared, in every configuration; for the
                // largest closed loop every declared one is nonzero.
                assert!(
                    !nonzero || is_listed,
                    "n = {n}: ∂{unknown}/∂{known} = {} is not declared",
                    j[(r, c)]
                );
                if exact {
                    assert!(
                        nonzero || !is_listed,
                        "∂{unknown}/∂{known} is declared but 0"
                    );
                }
            }
        }
    }
}

#[test]
fn the_open_loop_jacobian_has_the_open_loop_poles() {
    let lib = Library::load();
    let (inst, _log) = running(&lib, 3, 0.0, false);
    let (j, _, _) = jacobian(&inst);
    // The 8 × 8 block of the configured model (θ, q1..q3, q̇1..q̇3, θ̇).
    let keep: Vec<usize> = [
        0,
        1,
        2,
        3,
        1 + MAX_MODES,
        2 + MAX_MODES,
        3 + MAX_MODES,
        THETA_DOT,
    ]
    .to_vec();
    let a = DMatrix::from_fn(8, 8, |r, c| j[(keep[r], keep[c])]);
    let mut eig: Vec<_> = a.complex_eigenvalues().iter().copied().collect();
    eig.sort_by(|x, y| x.im.abs().partial_cmp(&y.im.abs()).unwrap());
    let (_, omega) = inst.get_real(&[Var::Omega.vr(), Var::Omega.vr() + 1, Var::Omega.vr() + 2]);
    let zeta = Parameters::RECOMMENDED.zeta;
    // The rigid pair at 0, a double eigenvalue of a Jordan block (its
    // computed values may split by the square root of the rounding; 2.3e-13
    // is reached); the flexible pairs to 1e-13 ω.
    assert!(eig[0].norm() < 1e-10 && eig[1].norm() < 1e-10, "{eig:?}");
    for (k, w) in omega.iter().enumerate() {
        let pole = eig[2 + 2 * k];
        let expected = nalgebra::Complex::new(-zeta * w, w * (1.0 - zeta * zeta).sqrt());
        assert!(
            (pole.im.abs() - expected.im).abs() < 1e-11 * w
                && (pole.re - expected.re).abs() < 1e-11 * w,
            "mode {}: {pole} vs {expected}",
            k + 1
        );
    }
}

#[test]
fn modes_beyond_n_modes_are_inert_and_nominals_scale_the_states() {
    let lib = Library::load();
    let (inst, log) = running(&lib, 2, 0.0, true);
    // A solver perturbs every state, the inert ones included: they keep
    // their value, have derivative 0 and act on nothing.
    let mut x = some_state(2);
    let (_, dx0) = {
        assert_eq!(inst.set_continuous_states(&x), OK);
        inst.derivatives(NX)
    };
    let (_, y0) = inst.get_real(&outputs());
    x[5] = 0.5;
    x[MAX_MODES + 7] = -0.25;
    assert_eq!(inst.set_continuous_states(&x), OK);
    let (_, dx) = inst.derivatives(NX);
    let (_, y) = inst.get_real(&outputs());
    assert_eq!((dx, y), (dx0, y0));
    assert_eq!(inst.continuous_states(NX).1, x);
    // Nominals: those of the configured model for its modes, of the model
    // description beyond; all positive.
    let (s, nominal) = inst.nominals(NX);
    assert_eq!(s, OK, "{:?}", log.last());
    let model = AssumedModesModel::new(&parameters(2, 0.0, true)).unwrap();
    let scales = beam::plant::state_space::physical_scales(&model);
    assert_eq!((nominal[1], nominal[2]), (scales[0], scales[1]));
    assert_eq!(nominal[1 + MAX_MODES], scales[3]);
    assert_eq!((nominal[0], nominal[THETA_DOT]), (1.0, 1.0));
    // The accelerometer's: 1 m/s², and ω_a m/s³ for its rate.
    let omega_a = 2.0 * std::f64::consts::PI * 20.0;
    assert_eq!(
        (nominal[THETA_DOT + 1], nominal[THETA_DOT + 2]),
        (1.0, omega_a)
    );
    let table = table();
    let q = &table.info().variables[Var::Q.row()];
    assert_eq!(nominal[1 + 10], q.nominal[10]);
    assert!(nominal.iter().all(|v| *v > 0.0 && v.is_finite()));
    // Before initialization, those of the model description.
    let (fresh, _l) = lib.instantiate_me("fresh");
    let (s, declared) = fresh.nominals(NX);
    assert_eq!(s, OK);
    assert_eq!(&declared[1..1 + MAX_MODES], q.nominal.as_slice());
}

#[test]
fn fmu_states_continue_bit_identically_in_model_exchange() {
    let lib = Library::load();
    let (inst, _log) = running(&lib, 6, 0.1, true);
    assert_eq!(inst.set_real(&[Var::TauIn.vr()], &[1.0]), OK);
    // Explicit Euler by hand, as a solver drives an FMU.
    let euler = |inst: &Instance, t0: f64, steps: usize| -> Vec<f64> {
        let h = 1e-4;
        let mut t = t0;
        for _ in 0..steps {
            let (_, x) = inst.continuous_states(NX);
            let (_, dx) = inst.derivatives(NX);
            t += h;
            assert_eq!(inst.set_time(t), OK);
            let next: Vec<f64> = x.iter().zip(&dx).map(|(x, d)| x + h * d).collect();
            assert_eq!(inst.set_continuous_states(&next), OK);
            assert_eq!(inst.completed_integrator_step(), (OK, 0, 0));
        }
        let (_, mut y) = inst.get_real(&outputs());
        y.extend(inst.continuous_states(NX).1);
        y
    };
    euler(&inst, 0.0, 50);
    let (_, state) = inst.get_state();
    let bytes = inst.serialize(state.ptr).unwrap();
    let continued = euler(&inst, 50e-4, 50);
    assert_eq!(inst.set_state(state.ptr), OK);
    assert_eq!(euler(&inst, 50e-4, 50), continued);
    // Into a fresh Model Exchange instance, parameters and mode included.
    let (fresh, log) = lib.instantiate_me("fresh");
    let (s, restored) = fresh.deserialize(&bytes);
    assert_eq!(s, OK, "{:?}", log.last());
    assert_eq!(fresh.set_state(restored.ptr), OK);
    assert_eq!(euler(&fresh, 50e-4, 50), continued);
    // Not into a Co-Simulation instance, and the other way round.
    let (cs, log) = lib.instantiate("cs");
    let (s, _) = cs.deserialize(&bytes);
    assert_eq!(s, ERROR);
    let m = log.last().unwrap().message;
    assert!(
        m.contains("Model Exchange") && m.contains("Co-Simulation"),
        "{m}"
    );
    let (_, cs_state) = cs.get_state();
    let cs_bytes = cs.serialize(cs_state.ptr).unwrap();
    assert_eq!(fresh.deserialize(&cs_bytes).0, ERROR);
}

#[test]
fn bad_model_exchange_arguments_are_refused_naming_what_was_wrong() {
    let lib = Library::load();
    let (inst, log) = running(&lib, 2, 0.0, false);
    let x = some_state(2);
    assert_eq!(inst.set_continuous_states(&x), OK);
    let refused = |status: i32, words: &[&str]| {
        assert_eq!(status, ERROR);
        let m = log.last().unwrap().message;
        for w in words {
            assert!(m.contains(w), "{m} should name {w}");
        }
    };
    refused(
        inst.set_continuous_states(&x[..NX - 1]),
        &["fmi2SetContinuousStates", "nx = 43", "44"],
    );
    refused(inst.derivatives(3).0, &["fmi2GetDerivatives", "nx = 3"]);
    refused(inst.continuous_states(45).0, &["nx = 45"]);
    refused(inst.nominals(0).0, &["nx = 0"]);
    let mut bad = x.clone();
    bad[7] = f64::NAN;
    refused(inst.set_continuous_states(&bad), &["x[7]", "NaN"]);
    refused(
        unsafe { (inst.api().fmi2GetEventIndicators)(inst.c, [0.0; 2].as_mut_ptr(), 2) },
        &["ni = 2", "1 event indicators"],
    );
    refused(inst.set_time(f64::INFINITY), &["fmi2SetTime", "inf"]);
    refused(
        inst.set_real(&[Var::Q.vr() + 1], &[f64::NAN]),
        &["q[2]", "finite"],
    );
    refused(
        inst.set_real(&[Var::DerQDot.vr()], &[1.0]),
        &["der(q_dot[1])", "continuousTimeMode"],
    );
    refused(
        inst.directional_derivative(&[Var::Q.vr()], &[Var::TauIn.vr()], &[1.0])
            .0,
        &["q[1]", "cannot be unknown"],
    );
    refused(
        inst.directional_derivative(&[Var::Tau.vr()], &[Var::L.vr()], &[1.0])
            .0,
        &["L", "cannot be known"],
    );
    refused(
        inst.directional_derivative(&[Var::Tau.vr()], &[Var::Theta.vr()], &[f64::INFINITY])
            .0,
        &["seed", "not finite"],
    );
    // Nothing was changed by any of it.
    assert_eq!(inst.continuous_states(NX).1, x);
    // A state too large for the model: its derivatives and outputs overflow,
    // which is fmi2Discard (the integrator reduces its step), not infinity.
    let mut huge = x.clone();
    huge[1] = f64::MAX;
    assert_eq!(inst.set_continuous_states(&huge), OK);
    let discarded = |status: i32, words: &[&str]| {
        assert_eq!(status, fmu_tests::DISCARD);
        let r = log.last().unwrap();
        assert_eq!(r.category, "logStatusDiscard");
        for w in words {
            assert!(r.message.contains(w), "{} should name {w}", r.message);
        }
    };
    discarded(inst.derivatives(NX).0, &["fmi2GetDerivatives", "too large"]);
    discarded(
        inst.get_real(&[Var::GaugeMoment.vr()]).0,
        &["gauge_moment = ", "inf"],
    );
    assert_eq!(inst.set_continuous_states(&x), OK);
    assert_eq!(inst.derivatives(NX).0, OK);
    // fmi2NewDiscreteStates: no events, no time events, nothing changed.
    unsafe { assert_eq!((inst.api().fmi2EnterEventMode)(inst.c), OK) };
    let (s, info) = inst.new_discrete_states();
    assert_eq!(s, OK);
    assert_eq!(
        (
            info.new_discrete_states_needed,
            info.terminate_simulation,
            info.nominals_changed,
            info.values_changed,
            info.next_event_time_defined
        ),
        (0, 0, 0, 0, 0)
    );
    // A state set by value reference in continuous-time mode goes into the
    // state vector (FMI 2.0.1 condition 5).
    unsafe { assert_eq!((inst.api().fmi2EnterContinuousTimeMode)(inst.c), OK) };
    assert_eq!(
        inst.set_real(&[Var::Q.vr() + 1, Var::Theta.vr()], &[0.125, -1.5]),
        OK
    );
    let (_, now) = inst.continuous_states(NX);
    assert_eq!((now[2], now[0]), (0.125, -1.5));
}

#[test]
fn co_simulation_serves_the_same_states_and_derivatives() {
    // A Co-Simulation instance after a few steps: its states read through
    // the getters, put into a Model Exchange instance, give the same outputs
    // and the derivative variables the same values.
    let lib = Library::load();
    let (cs, _l) = lib.instantiate("cs");
    assert_eq!(cs.set_integer(&[Var::NModes.vr()], &[4]), OK);
    assert_eq!(cs.set_boolean(&[Var::ControlEnabled.vr()], &[1]), OK);
    assert_eq!(cs.set_real(&[Var::TauIn.vr()], &[2.0]), OK);
    assert_eq!(cs.initialize(), OK);
    for k in 0..20 {
        assert_eq!(cs.do_step(k as f64 * 0.01, 0.01), OK);
    }
    let table = table();
    let mut state_vrs = Vec::new();
    let mut derivative_vrs = Vec::new();
    for s in table.states() {
        for k in 0..s.size as u32 {
            state_vrs.push(table.info().variables[s.state].value_reference + k);
            derivative_vrs.push(table.info().variables[s.derivative].value_reference + k);
        }
    }
    let (_, x) = cs.get_real(&state_vrs);
    let (_, dx_cs) = cs.get_real(&derivative_vrs);
    let (_, y_cs) = cs.get_real(&outputs());
    let (me, _l2) = running(&lib, 4, 0.0, true);
    assert_eq!(me.set_real(&[Var::TauIn.vr()], &[2.0]), OK);
    assert_eq!(me.set_continuous_states(&x), OK);
    let (_, dx) = me.derivatives(NX);
    let (_, y) = me.get_real(&outputs());
    // The modal and physical coordinates differ by one transformation each
    // way: 1.4e-13 is reached.
    for (a, b) in dx.iter().zip(&dx_cs).chain(y.iter().zip(&y_cs)) {
        assert!((a - b).abs() <= 1e-12 * (1.0 + b.abs()), "{a} vs {b}");
    }
}

#[test]
fn the_state_offsets_of_the_model_crate_are_the_tables() {
    let table = table();
    assert_eq!(table.state_count(), NX);
    for &v in Var::ALL {
        assert_eq!(
            state_offset(v),
            table.state_of(v.row()).map(|s| s.offset),
            "{v:?}"
        );
        assert_eq!(
            derivative_offset(v),
            table.derivative_of(v.row()).map(|s| s.offset),
            "{v:?}"
        );
    }
}

#[test]
fn a_time_past_the_stop_time_is_a_warning_and_the_integration_goes_on() {
    let lib = Library::load();
    let (inst, log) = lib.instantiate_me("stop");
    unsafe {
        assert_eq!(
            (inst.api().fmi2SetupExperiment)(inst.c, 0, 0.0, 0.0, 1, 1.0),
            OK
        );
        assert_eq!((inst.api().fmi2EnterInitializationMode)(inst.c), OK);
        assert_eq!((inst.api().fmi2ExitInitializationMode)(inst.c), OK);
        assert_eq!(inst.new_discrete_states().0, OK);
        assert_eq!((inst.api().fmi2EnterContinuousTimeMode)(inst.c), OK);
    }
    assert_eq!(inst.set_time(1.0), OK);
    assert_eq!(inst.set_time(1.2), fmu_tests::WARNING);
    let r = log.last().unwrap();
    assert_eq!(
        (r.status, r.category.as_str()),
        (fmu_tests::WARNING, "logStatusWarning")
    );
    assert!(
        r.message.contains("fmi2SetTime") && r.message.contains("past stopTime = 1"),
        "{}",
        r.message
    );
    // Still in continuous-time mode: a solver that looked ahead goes on.
    assert_eq!(inst.derivatives(NX).0, OK);
    assert_eq!(inst.set_time(0.99), OK);
    assert_eq!(inst.completed_integrator_step().0, OK);
}
