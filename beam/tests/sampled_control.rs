//! The digital controller against what `shared/spec/system.md` says of it:
//! the sampled closed loop's eigenvalues, the set-point gain, convergence to
//! the continuous closed loop as T shrinks, the robustness study's verdicts,
//! and refused parameters.

use beam::robustness;
use beam::{
    BeamSystem, ControllerDesign, ControllerParameters, ControllerState, Output, Parameters,
    Sensors,
};
use nalgebra::Complex;

/// The largest distance from each wanted value to a distinct computed one,
/// relative to the wanted value's modulus (absolute for the pole at 0).
fn worst_match(computed: &[Complex<f64>], wanted: &[Complex<f64>]) -> f64 {
    assert_eq!(computed.len(), wanted.len());
    let mut used = vec![false; computed.len()];
    let mut worst = 0.0f64;
    for w in wanted {
        let (i, e) = computed
            .iter()
            .enumerate()
            .filter(|(i, _)| !used[*i])
            .map(|(i, c)| (i, (c - w).norm() / w.norm().max(1.0e-3)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        used[i] = true;
        worst = worst.max(e);
    }
    worst
}

fn design(n_modes: usize, tip_mass: f64, hub_inertia: f64) -> ControllerDesign {
    ControllerDesign::new(&ControllerParameters {
        design: Parameters {
            n_modes,
            tip_mass,
            hub_inertia,
            ..Parameters::DEFAULT
        },
        ..ControllerParameters::DEFAULT
    })
    .unwrap()
}

#[test]
fn the_sampled_loop_has_the_poles_the_spec_names() {
    // Measured worst relative errors (default controller, T = 3 ms, observer
    // x4), the larger of no payload and 0.5 kg with 2 kg m²:
    //   feedback eig(Φ − ΓK):  1.3e-12 at worst, for every N ≤ 10;
    //   observer eig(Φ − LCΦ): 8e-14 (N ≤ 3), 5e-13 (N = 4), 1.6e-9 (N = 6),
    //                          7.9e-7 (N = 8), 1.3e-2 (N = 10): the highest
    //                          observer poles of N = 10 lie past the Nyquist
    //                          frequency (4 |Im s| T > π) and fold onto the
    //                          others, which makes them ill-conditioned;
    //   the whole loop (plant, delay, observer, feedback) as one matrix:
    //                          5e-11 (N ≤ 3), 6e-9 (N ≤ 5), 1.8e-4 (N ≤ 8),
    //                          6.4e-2 (N ≤ 10): as sensitive as the observer's.
    // The bounds sit a factor of 8 to 30 above.
    for (tip_mass, hub_inertia) in [(0.0, 0.0), (0.5, 2.0)] {
        for n in 1..=10 {
            let c = design(n, tip_mass, hub_inertia);
            let (phi, gamma) = c.sampled_plant();
            let feedback = phi - gamma * c.feedback_gain();
            let fb: Vec<_> = feedback.complex_eigenvalues().iter().copied().collect();
            let e_fb = worst_match(&fb, c.feedback_poles());
            assert!(
                e_fb <= 3e-11,
                "N = {n}, payload {tip_mass}: feedback {e_fb:e}"
            );

            let observer = phi - c.observer_gain() * c.sensor_rows() * phi;
            let ob: Vec<_> = observer.complex_eigenvalues().iter().copied().collect();
            let e_ob = worst_match(&ob, c.observer_poles());
            let bound = match n {
                1..=3 => 1e-12,
                4 => 1e-11,
                5..=6 => 3e-8,
                7..=8 => 1e-5,
                _ => 0.3,
            };
            assert!(
                e_ob <= bound,
                "N = {n}, payload {tip_mass}: observer {e_ob:e}"
            );

            let g = c.sampled_loop(c.system()).unwrap();
            let all: Vec<_> = g.complex_eigenvalues().iter().copied().collect();
            let mut wanted = c.feedback_poles().to_vec();
            wanted.push(Complex::new(0.0, 0.0)); // the delay
            wanted.extend_from_slice(c.observer_poles());
            let e_all = worst_match(&all, &wanted);
            let bound = match n {
                1..=3 => 1e-9,
                4..=5 => 1e-7,
                6..=8 => 3e-3,
                _ => 0.5,
            };
            assert!(
                e_all <= bound,
                "N = {n}, payload {tip_mass}: loop {e_all:e}"
            );
        }
    }
}

/// Plant `plant` under controller `c` from rest, sampled every T, for
/// `steps` samples with references (r, theta_ref); a disturbance torque
/// `pulse(t)` is added to the command on its way to the plant. Returns per
/// sample (t, tip position, tip deflection, theta, estimated deflection,
/// command).
fn cosimulate(
    plant: &BeamSystem,
    c: &ControllerDesign,
    steps: usize,
    r: f64,
    theta_ref: f64,
    pulse: impl Fn(f64) -> f64,
) -> Vec<[f64; 6]> {
    let t_s = c.params().sample_period;
    let mut sim = plant.simulator();
    let mut state: ControllerState = c.rest();
    let mut rows = Vec::with_capacity(steps);
    for k in 0..steps {
        let t = k as f64 * t_s;
        let command = state.command;
        let y: Vec<f64> = c
            .params()
            .sensors
            .outputs()
            .iter()
            .map(|o| sim.output(*o, command))
            .collect();
        rows.push([
            t,
            sim.output(Output::TipPosition, command),
            sim.output(Output::TipDeflection, command),
            sim.output(Output::Theta, command),
            c.tip_deflection_estimate(&state),
            command,
        ]);
        c.sample(&mut state, &y, r, theta_ref);
        sim.step(command + pulse(t), t_s).unwrap();
    }
    rows
}

#[test]
fn theta_settles_at_theta_ref_and_the_vibration_is_damped() {
    let c = design(2, 0.0, 0.0);
    // 10 s: the rigid pair (omega_r = 2, zeta_c = 0.5) settles as exp(−t).
    let rows = cosimulate(c.system(), &c, 3334, 0.0, 0.5, |_| 0.0);
    let last = rows.last().unwrap();
    // e^−10 of a 0.5 rad slew: 2e-5 rad left; 1e-4 holds it.
    assert!((last[3] - 0.5).abs() < 1e-4, "theta = {}", last[3]);
    let peak = rows.iter().map(|r| r[2].abs()).fold(0.0, f64::max);
    let tail = rows[3000..].iter().map(|r| r[2].abs()).fold(0.0, f64::max);
    assert!(
        peak > 1e-3 && tail < 1e-3 * peak,
        "deflection peak {peak}, tail {tail}"
    );
    // The command respects the limit it never reaches here.
    assert!(rows.iter().all(|r| r[5].abs() <= 10.0));
}

#[test]
fn the_sampled_loop_converges_to_the_continuous_closed_loop_at_first_order() {
    // The thesis step r = 0.1 N·m with plant = design model: the observer
    // starts exact and stays exact, so what differs from FlexibleBeam's
    // continuous closed loop (control_enabled) is the sampling and the delay,
    // both O(T).
    let continuous = BeamSystem::new(&Parameters {
        control_enabled: true,
        ..Parameters::DEFAULT
    })
    .unwrap();
    let duration = 2.7;
    let mut errors = Vec::new();
    for t_s in [0.003, 0.001, 0.0003] {
        let c = ControllerDesign::new(&ControllerParameters {
            sample_period: t_s,
            ..ControllerParameters::DEFAULT
        })
        .unwrap();
        let steps = (duration / t_s).round() as usize;
        let rows = cosimulate(c.system(), &c, steps, 0.1, 0.0, |_| 0.0);
        let mut reference = continuous.simulator();
        let mut worst = 0.0f64;
        let mut peak = 0.0f64;
        for row in &rows {
            let want = reference.output(Output::TipPosition, 0.1);
            worst = worst.max((row[1] - want).abs());
            peak = peak.max(want.abs());
            reference.step(0.1, t_s).unwrap();
        }
        errors.push(worst / peak);
    }
    // Measured: 4.3e-2, 1.4e-2, 4.2e-3 of the peak: ratios 3.0 and 3.3,
    // those of the step sizes (first order).
    assert!(errors[0] < 6e-2, "{errors:?}");
    let ratios = [errors[0] / errors[1], errors[1] / errors[2]];
    assert!(
        (2.5..3.5).contains(&ratios[0]) && (2.8..3.8).contains(&ratios[1]),
        "{errors:?} {ratios:?}"
    );
}

#[test]
fn the_observer_recovers_from_a_torque_it_does_not_know() {
    let c = design(2, 0.0, 0.0);
    let pulse = |t: f64| if (1.0..1.1).contains(&t) { 0.05 } else { 0.0 };
    let rows = cosimulate(c.system(), &c, 1500, 0.0, 0.5, pulse);
    let error = |r: &[f64; 6]| (r[4] - r[2]).abs();
    let before = rows[..333].iter().map(error).fold(0.0, f64::max);
    let during = rows[333..400].iter().map(error).fold(0.0, f64::max);
    let after = rows[1300..].iter().map(error).fold(0.0, f64::max);
    assert!(before < 1e-12, "exact before the pulse: {before}");
    assert!(during > 1e-4, "the estimate leaves the truth: {during}");
    // At the observer's rate: its slowest poles (the rigid pair x4) decay as
    // exp(−4 zeta_c omega_r t) = exp(−4 t); 3 s after the pulse: e^−12.
    assert!(
        after < 1e-4 * during,
        "and returns to it: {after} of {during}"
    );
}

#[test]
fn the_robustness_study_names_where_the_loop_is_stable() {
    let table = robustness::study(&ControllerParameters::DEFAULT).unwrap();
    println!("{table}");
    let radius = |choice: usize, case: &str| {
        let j = table.cases.iter().position(|c| c.label == case).unwrap();
        table.radius[choice][j]
    };
    // The design model itself: stable.
    let c = ControllerDesign::new(&ControllerParameters::DEFAULT).unwrap();
    assert!(c.spectral_radius(c.system()).unwrap() < 1.0);
    // The thesis's choice with a fast observer on every sensor: the first
    // unmodelled mode destabilises it, and so does a 0.05 kg payload.
    assert!(radius(0, "+1 mode") > 1.3);
    assert!(radius(0, "+0.05 kg payload") > 1.0);
    // Collocated sensors, a slow observer, little active damping: stable
    // against every unmodelled mode of the study ...
    let robust = table.choices.len() - 1;
    assert_eq!(table.choices[robust].params.sensors, Sensors::Collocated);
    for extra in [
        "+1 mode", "+2 modes", "+3 modes", "+4 modes", "+5 modes", "+6 modes",
    ] {
        assert!(
            radius(robust, extra) < 1.0,
            "{extra}: {}",
            radius(robust, extra)
        );
    }
    // ... but not against the 0.2 kg payload. A slow observer on every
    // sensor tolerates both payloads (modelled in the plant's own
    // payload-aware basis) but no unmodelled mode: no choice is stable in
    // every case of the study.
    assert!(radius(robust, "+0.2 kg payload") > 1.0);
    let slow_all = table
        .choices
        .iter()
        .position(|c| c.label == "all sensors, observer x0.25")
        .unwrap();
    assert!(
        radius(slow_all, "+0.05 kg payload") < 1.0 && radius(slow_all, "+0.2 kg payload") < 1.0
    );
    assert!(radius(slow_all, "+1 mode") > 1.0);
    for choice in 0..table.choices.len() {
        assert!(
            table.radius[choice].iter().any(|r| *r > 1.0),
            "{} is stable in every case",
            table.choices[choice].label
        );
    }
}

#[test]
fn bad_controller_parameters_are_refused_with_their_name() {
    for (params, name) in [
        (
            ControllerParameters {
                sample_period: 0.0,
                ..ControllerParameters::DEFAULT
            },
            "sample_period",
        ),
        (
            ControllerParameters {
                sample_period: f64::NAN,
                ..ControllerParameters::DEFAULT
            },
            "sample_period",
        ),
        (
            ControllerParameters {
                observer_factor: -1.0,
                ..ControllerParameters::DEFAULT
            },
            "observer_factor",
        ),
        (
            ControllerParameters {
                torque_limit: f64::INFINITY,
                ..ControllerParameters::DEFAULT
            },
            "torque_limit",
        ),
        (
            ControllerParameters {
                flexible_damping: 1.0,
                ..ControllerParameters::DEFAULT
            },
            "zeta_flex",
        ),
        (
            ControllerParameters {
                design: Parameters {
                    n_modes: 0,
                    ..Parameters::DEFAULT
                },
                ..ControllerParameters::DEFAULT
            },
            "n_modes",
        ),
    ] {
        let e = ControllerDesign::new(&params).unwrap_err().to_string();
        assert!(
            e.contains(&format!("parameter {name} =")) && e.contains("allowed"),
            "{e}"
        );
    }
}
