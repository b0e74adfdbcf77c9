//! Exact stepping: independence of the step size, energy balance, and the
//! thesis experiment against an independent fine-step integration.

use beam::plant::state_space::physical_from_modal;
use beam::{BeamSystem, ModelError, Output, Parameters};
use nalgebra::DVector;

fn max_abs(v: &DVector<f64>) -> f64 {
    v.amax()
}

/// Largest state difference, relative to the largest state entry, between one
/// step of 0.3 s and 100 steps of 0.003 s from a state that excites every mode.
fn long_versus_short(n_modes: usize, control_enabled: bool) -> f64 {
    let p = Parameters {
        n_modes,
        tip_mass: 0.25,
        control_enabled,
        ..Default::default()
    };
    let sys = BeamSystem::new(&p).unwrap();
    let (mut one, mut many) = (sys.simulator(), sys.simulator());
    let x0 = DVector::from_fn(one.state().len(), |i, _| ((i + 1) as f64).sin() * 1e-2);
    one.set(0.0, &x0).unwrap();
    many.set(0.0, &x0).unwrap();
    one.step(0.1, 0.3).unwrap();
    for _ in 0..100 {
        many.step(0.1, 0.003).unwrap();
    }
    assert!((one.time() - 0.3).abs() < 1e-15 && (many.time() - 0.3).abs() < 1e-14);
    max_abs(&(one.state() - many.state())) / max_abs(one.state())
}

#[test]
fn one_long_step_equals_many_short_ones() {
    // The bound, 1e-12 relative: both are exact up to the round-off of
    // the scaled exponential (‖A h‖ ≤ ~330 at N = 20, h = 0.3).
    for n in [1, 2, 8, 20] {
        let e = long_versus_short(n, false);
        assert!(e <= 1e-12, "open loop, N = {n}: {e:e}");
    }
    for n in [1, 2, 8, 12] {
        let e = long_versus_short(n, true);
        assert!(e <= 1e-12, "closed loop, N = {n}: {e:e}");
    }
}

#[test]
fn closed_loop_at_twenty_modes_is_limited_by_its_conditioning() {
    // Damping the ~1100 rad/s 20th mode to zeta_c through its small modal input
    // weight takes large gains: A − BK is strongly non-normal (its eigenvector
    // matrix has condition number ~7.5e7 in energy coordinates), so any double
    // precision transition agrees with another only to ~κ·eps ≈ 1e-10 to 1e-9.
    // Measured: 3.1e-11 (N = 20), 2.1e-12 (N = 16). This guards against worse.
    for n in [16, 20] {
        let e = long_versus_short(n, true);
        assert!(e <= 1e-9, "closed loop, N = {n}: {e:e}");
    }
}

#[test]
fn work_of_the_torque_equals_the_energy_without_damping() {
    let p = Parameters {
        n_modes: 4,
        tip_mass: 0.4,
        hub_inertia: 0.2,
        zeta: 0.0,
        ..Default::default()
    };
    let sys = BeamSystem::new(&p).unwrap();
    let model = sys.model();
    let t = physical_from_modal(model);
    let (m, k) = (model.mass(), model.stiffness());
    let nq = p.n_modes + 1;
    let mut sim = sys.simulator();
    let mut work = 0.0;
    let mut peak: f64 = 0.0;
    for step in 0..2000 {
        // A held input that changes every step: W = Σ τ_k (θ_{k+1} − θ_k) exactly.
        let tau = 0.1 * (step as f64 * 0.05).sin() + 0.02;
        let theta0 = sim.output(Output::Theta, tau);
        sim.step(tau, 0.003).unwrap();
        work += tau * (sim.output(Output::Theta, tau) - theta0);
        let x = &t * sim.state();
        let (q, qd) = (x.rows(0, nq), x.rows(nq, nq));
        let energy = 0.5 * (qd.transpose() * m * qd)[0] + 0.5 * (q.transpose() * k * q)[0];
        peak = peak.max(energy.abs());
        // Round-off of a few thousand exact steps: 1e-11 of the largest energy.
        assert!(
            (work - energy).abs() <= 1e-11 * peak.max(1e-300),
            "step {step}: W = {work}, E = {energy}"
        );
    }
    assert!(peak > 1e-4, "the test moved the beam: {peak}");
}

/// Classical RK4 on M q̈ + C q̇ + K q = e τ, in plain arrays (fast unoptimised).
struct Rk4 {
    n: usize,
    minv_k: Vec<f64>,
    minv_c: Vec<f64>,
    minv_e: Vec<f64>,
}

impl Rk4 {
    fn new(sys: &BeamSystem) -> Self {
        let model = sys.model();
        let n = model.n_modes() + 1;
        let minv = model.mass().clone().try_inverse().unwrap();
        let mk = &minv * model.stiffness();
        let mc = &minv * model.damping();
        let flat = |a: &nalgebra::DMatrix<f64>| (0..n * n).map(|i| a[(i / n, i % n)]).collect();
        Rk4 {
            n,
            minv_k: flat(&mk),
            minv_c: flat(&mc),
            minv_e: (0..n).map(|i| minv[(i, n - 1)]).collect(),
        }
    }

    fn deriv(&self, y: &[f64], tau: f64, out: &mut [f64]) {
        let n = self.n;
        for i in 0..n {
            out[i] = y[n + i];
            let mut acc = self.minv_e[i] * tau;
            for j in 0..n {
                acc -= self.minv_k[i * n + j] * y[j] + self.minv_c[i * n + j] * y[n + j];
            }
            out[n + i] = acc;
        }
    }

    fn step(&self, y: &mut [f64], tau: f64, h: f64, k: &mut [Vec<f64>; 5]) {
        let m = y.len();
        self.deriv(y, tau, &mut k[0]);
        for (stage, frac) in [(1usize, 0.5), (2, 0.5), (3, 1.0)] {
            for i in 0..m {
                k[4][i] = y[i] + frac * h * k[stage - 1][i];
            }
            let (src, rest) = k.split_at_mut(4);
            self.deriv(&rest[0], tau, &mut src[stage]);
        }
        for i in 0..m {
            y[i] += h / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
        }
    }
}

#[test]
fn thesis_open_loop_experiment_matches_fine_step_integration() {
    let p = Parameters::default();
    let sys = BeamSystem::new(&p).unwrap();
    let w1 = sys.model().frequencies()[0];
    let stop = 2.0 * 2.0 * std::f64::consts::PI / w1;
    let h = 0.003;
    let steps = (stop / h).round() as usize;
    let fine = 1000;
    let tau = 0.1;
    let rk = Rk4::new(&sys);
    let nq = rk.n;
    let mut y = vec![0.0; 2 * nq];
    let mut scratch: [Vec<f64>; 5] = std::array::from_fn(|_| vec![0.0; 2 * nq]);
    let mut sim = sys.simulator();
    let tip = sys.model().tip_position_vector();
    let j = p.rigid_inertia();
    let mut peak: f64 = 0.0;
    let mut worst: f64 = 0.0;
    let mut lags = Vec::with_capacity(steps);
    for step in 1..=steps {
        sim.step(tau, h).unwrap();
        for _ in 0..fine {
            rk.step(&mut y, tau, h / fine as f64, &mut scratch);
        }
        let rk_tip: f64 = (0..nq).map(|i| tip[i] * y[i]).sum();
        let exact_tip = sim.output(Output::TipPosition, tau);
        peak = peak.max(exact_tip.abs());
        worst = worst.max((rk_tip - exact_tip).abs());
        assert!(
            (sim.output(Output::Theta, tau) - y[nq - 1]).abs() <= 1e-9 * y[nq - 1].abs().max(1e-6)
        );
        let t = step as f64 * h;
        let rigid = p.length * 0.5 * tau / j * t * t;
        let rigid_got = sim.output(Output::RigidTipPosition, tau);
        assert!(
            (rigid_got - rigid).abs() <= 1e-12 * rigid,
            "rigid link at t = {t}"
        );
        assert_eq!(sim.output(Output::Tau, tau), tau);
        lags.push(exact_tip - rigid_got);
    }
    // RK4 at ω₂ h = 6.6e-5 has truncation error far below round-off; 1e-9 of the
    // peak bounds the round-off of ~10⁶ fine steps.
    assert!(worst <= 1e-9 * peak, "worst {worst:e} of peak {peak:e}");
    // Fig. 8: the tip oscillates about a path that lags the rigid-link trajectory.
    assert!((sim.time() - stop).abs() < h);
    let lag = &lags;
    let mean = lag.iter().sum::<f64>() / lag.len() as f64;
    assert!(mean < 0.0, "the tip lags on average: {mean}");
    let crossings = lag
        .windows(2)
        .filter(|w| (w[0] - mean) * (w[1] - mean) < 0.0)
        .count();
    assert!(
        crossings >= 3,
        "two periods of oscillation: {crossings} crossings"
    );
}

#[test]
fn transitions_are_cached_per_step_size() {
    let sys = BeamSystem::new(&Parameters::default()).unwrap();
    let mut sim = sys.simulator();
    for _ in 0..10 {
        sim.step(0.1, 0.003).unwrap();
    }
    assert_eq!(sim.cached_step_sizes(), vec![0.003]);
    sim.step(0.1, 0.001).unwrap();
    sim.step(0.1, 0.003).unwrap();
    assert_eq!(sim.cached_step_sizes(), vec![0.001, 0.003]);
    for h in [0.01, 0.02, 0.04] {
        sim.step(0.1, h).unwrap();
    }
    assert_eq!(sim.cached_step_sizes(), vec![0.04, 0.02, 0.01, 0.001]);
}

#[test]
fn bad_steps_and_inputs_are_refused_without_moving() {
    let sys = BeamSystem::new(&Parameters::default()).unwrap();
    let mut sim = sys.simulator();
    sim.step(0.1, 0.01).unwrap();
    let before = sim.state().clone();
    for h in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        let err = sim.step(0.1, h).unwrap_err();
        assert!(matches!(err, ModelError::InvalidStep(_)), "{err}");
        assert!(err.to_string().contains("step size"));
    }
    for u in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let err = sim.step(u, 0.01).unwrap_err();
        assert!(matches!(err, ModelError::InvalidInput(_)) && err.to_string().contains("tau_in"));
    }
    assert_eq!(sim.state(), &before);
    assert!((sim.time() - 0.01).abs() < 1e-16);
}

#[test]
fn step_sizes_from_a_masters_time_grid_share_one_transition() {
    // fmpy-style: h = t_{k+1} − t_k with t_k = k · 0.003 in floating point.
    let sys = BeamSystem::new(&Parameters::default()).unwrap();
    let mut sim = sys.simulator();
    let mut distinct = std::collections::BTreeSet::new();
    for k in 0..919u32 {
        let h = f64::from(k + 1) * 0.003 - f64::from(k) * 0.003;
        distinct.insert(h.to_bits());
        sim.step(0.1, h).unwrap();
    }
    assert!(distinct.len() > 1, "the grid does jitter");
    assert_eq!(sim.cached_step_sizes().len(), 1);
}

#[test]
fn absurdly_long_steps_are_refused_not_looped_on() {
    // A h overflowing (or beyond 1e19) would make scaling and squaring take
    // ~2^64 squarings; such steps are refused at once.
    for control_enabled in [false, true] {
        let sys = BeamSystem::new(&Parameters {
            control_enabled,
            ..Default::default()
        })
        .unwrap();
        let mut sim = sys.simulator();
        for h in [f64::MAX, 1e300, 1e30] {
            let err = sim.step(0.1, h).unwrap_err();
            assert!(matches!(err, ModelError::InvalidStep(_)), "{err}");
        }
        // Long but sane steps still work.
        sim.step(0.1, 1e6).unwrap();
        assert!(sim.state().iter().all(|v| v.is_finite()));
    }
}

#[test]
fn a_step_that_would_overflow_the_state_is_refused_and_changes_nothing() {
    let sys = BeamSystem::new(&Parameters::default()).unwrap();
    let mut sim = sys.simulator();
    sim.step(0.1, 0.01).unwrap();
    let before = sim.state().clone();
    let cached = sim.cached_step_sizes();
    // Over 100 s the rigid-body part of Γ is ~h²/(2J) ≫ 1: f64::MAX · Γ overflows.
    let err = sim.step(f64::MAX, 100.0).unwrap_err();
    assert!(err.to_string().contains("overflow"), "{err}");
    assert_eq!(sim.state(), &before);
    // Nor does the transition of the refused step stay in the cache (it is
    // part of what an FMU state holds).
    assert_eq!(sim.cached_step_sizes(), cached);
    assert!((sim.time() - 0.01).abs() < 1e-16);
    sim.step(0.1, 0.01).unwrap();
}
