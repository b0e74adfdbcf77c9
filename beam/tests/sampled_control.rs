//! The digital controller against what `shared/spec/system.md` says of it:
//! the collocated design's gains and its robustness, the pole-placement
//! loop's eigenvalues, the set-point profile and shaper, any communication
//! step, convergence to the continuous closed loop as T shrinks, the
//! estimates, and refused parameters.

use beam::control::closed_loop::{self, LoopSample};
use beam::control::robustness;
use beam::control::setpoint::Shaper;
use beam::{
    BeamSystem, ControllerDesign, ControllerParameters, DesignMethod, Inputs, Output, Parameters,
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

fn params(
    method: DesignMethod,
    n_modes: usize,
    tip_mass: f64,
    hub_inertia: f64,
) -> ControllerParameters {
    ControllerParameters {
        method,
        design: Parameters {
            n_modes,
            tip_mass,
            hub_inertia,
            ..Parameters::DEFAULT
        },
        ..ControllerParameters::DEFAULT
    }
}

fn design(
    method: DesignMethod,
    n_modes: usize,
    tip_mass: f64,
    hub_inertia: f64,
) -> ControllerDesign {
    ControllerDesign::new(&params(method, n_modes, tip_mass, hub_inertia)).unwrap()
}

#[test]
fn the_pole_placement_loop_has_the_poles_the_spec_names() {
    // Measured worst relative errors (T = 3 ms, observer x4 on theta,
    // theta_dot and the gauge moment at 0.1 L), the larger of no payload
    // and 0.5 kg with 2 kg m²:
    //   feedback eig(Φ − ΓK):  2.3e-12 at worst, for every N ≤ 10;
    //   observer eig(Φ − LCΦ): 2.4e-14 (N ≤ 4), 8.7e-14 (N = 5), 4.6e-12
    //                          (6), 1.9e-11 (7), 1.2e-9 (8), 2e-8 (9),
    //                          1.8e-6 (10): from N = 8 the highest observer
    //                          poles lie past the Nyquist frequency
    //                          (4 |Im s| T > π) and fold onto the others,
    //                          which makes them ill-conditioned (with the
    //                          root moment instead of the gauge: 1.3e-2 at
    //                          N = 10);
    //   the whole loop (plant, delay, observer, feedback) as one matrix:
    //                          4.5e-14 (1), 1e-11 (≤ 3), 6.1e-10 (4),
    //                          7.3e-9 (5), 4.4e-8 (6), 5.2e-7 (7),
    //                          1.7e-5 (8), 2.7e-4 (9), 2.5e-3 (10).
    // The bounds sit a factor of 10 to 30 above.
    for (tip_mass, hub_inertia) in [(0.0, 0.0), (0.5, 2.0)] {
        for n in 1..=10 {
            let c = design(DesignMethod::PolePlacement, n, tip_mass, hub_inertia);
            let o = c.observer().unwrap();
            let (phi, gamma) = o.sampled_plant();
            let feedback = phi - gamma * o.feedback_gain();
            let fb: Vec<_> = feedback.complex_eigenvalues().iter().copied().collect();
            let e_fb = worst_match(&fb, o.feedback_poles());
            assert!(
                e_fb <= 3e-11,
                "N = {n}, payload {tip_mass}: feedback {e_fb:e}"
            );

            let observer = phi - o.observer_gain() * o.sensor_rows() * phi;
            let ob: Vec<_> = observer.complex_eigenvalues().iter().copied().collect();
            let e_ob = worst_match(&ob, o.observer_poles());
            let bound = match n {
                1..=4 => 3e-13,
                5 => 1e-12,
                6 => 1e-10,
                7 => 3e-10,
                8 => 3e-8,
                9 => 3e-7,
                _ => 3e-5,
            };
            assert!(
                e_ob <= bound,
                "N = {n}, payload {tip_mass}: observer {e_ob:e}"
            );

            let g = c.sampled_loop(c.system()).unwrap();
            let mut all: Vec<_> = g.complex_eigenvalues().iter().copied().collect();
            // The delay and the command before it: a double pole at 0, a
            // Jordan pair, so computed as ±√(ε ‖G‖) (2.8e-7 measured with
            // ‖G‖ ≈ 360); a factor of 4 holds it.
            all.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
            let jordan = 4.0 * (f64::EPSILON * g.amax() * g.nrows() as f64).sqrt();
            assert!(
                all[0].norm() < jordan && all[1].norm() < jordan,
                "{:?} {jordan}",
                &all[..2]
            );
            let mut wanted = o.feedback_poles().to_vec();
            wanted.extend_from_slice(o.observer_poles());
            let e_all = worst_match(&all[2..], &wanted);
            let bound = match n {
                1 => 1e-12,
                2..=3 => 3e-10,
                4 => 1e-8,
                5 => 1e-7,
                6 => 1e-6,
                7 => 1e-5,
                8 => 3e-4,
                9 => 3e-3,
                _ => 3e-2,
            };
            assert!(
                e_all <= bound,
                "N = {n}, payload {tip_mass}: loop {e_all:e}"
            );
        }
    }
}

/// Whether `c`'s loop, its integral included, meets the spec's margins
/// (gain ×2 and ×0.5 and 30° of lag stable) on every plant of the physical
/// robustness set of its design model, broken at the plant's input.
fn meets_physical_margins(c: &ControllerDesign) -> Result<(), String> {
    for case in robustness::physical_set(&c.params().design) {
        let plant = BeamSystem::new(&case.plant).unwrap();
        let g0 = c.sampled_loop_with_input_gain(&plant, 0.0).unwrap();
        let g1 = c.sampled_loop_with_input_gain(&plant, 1.0).unwrap();
        if !beam::control::margins::meets_margins(&g0, &(&g1 - &g0)) {
            return Err(case.label);
        }
    }
    Ok(())
}

#[test]
fn the_collocated_gains_follow_from_the_design_model() {
    let t = 0.003;
    for hub_inertia in [0.0, 0.1, 0.5, 2.0] {
        let c = design(DesignMethod::Collocated, 2, 0.0, hub_inertia);
        let d = *c.collocated().unwrap();
        let j = c.system().model().params().rigid_inertia();
        // The rigid pair's damping zeta_c through kp = kd² / (4 zeta_c² J) ...
        let zeta_c = 0.5;
        assert!(
            (d.gains.kp - d.gains.kd.powi(2) / (4.0 * zeta_c * zeta_c * j)).abs()
                <= 1e-14 * d.gains.kp
        );
        // ... with the spec's margins on every physical plant ...
        meets_physical_margins(&c).unwrap_or_else(|p| panic!("J_h = {hub_inertia}: {p}"));
        // ... and the first flexible mode's zeta_c on the design loop where
        // the margins allow it (a heavy hub: bisection to 40 halvings of a
        // grid step, 1e-12), else the largest rate gain that keeps them: 1 %
        // more breaks them on some plant (the bisection stops at 0.3 %), or
        // the gain of the first mode's largest damping where that is below
        // zeta_c and within the margins.
        if (d.first_mode.zeta - zeta_c).abs() < 1e-9 {
            assert_eq!(d.gains.rate_filter, None, "J_h = {hub_inertia}");
            continue;
        }
        let more = beam::control::collocated::CollocatedGains {
            kp: d.gains.kp * 1.01 * 1.01,
            kd: d.gains.kd * 1.01,
            rate_filter: d.gains.rate_filter,
        };
        let nominal = beam::control::collocated::SampledPlant::new(c.system(), t).unwrap();
        let loop_of = |plant: &beam::control::collocated::SampledPlant| {
            beam::control::collocated::loop_matrix(plant, &more, t)
        };
        let rigid =
            beam::control::loop_modes::carrying_mode(&loop_of(&nominal), nominal.order(), 0, t);
        let ki_t = more.kp * c.params().integral_factor * rigid.omega * t;
        let breaks = robustness::physical_set(&c.params().design)
            .iter()
            .any(|case| {
                let plant = BeamSystem::new(&case.plant).unwrap();
                let sampled = beam::control::collocated::SampledPlant::new(&plant, t).unwrap();
                let n = sampled.order();
                let theta = plant
                    .open_loop()
                    .c
                    .row(beam::Output::Theta.index())
                    .transpose();
                let g1 =
                    beam::control::positioning::with_integral(&loop_of(&sampled), &theta, n, ki_t);
                let mut g0 = g1.clone();
                g0.view_mut((0, n), (n, 1)).fill(0.0);
                !beam::control::margins::meets_margins(&g0, &(&g1 - &g0))
            });
        if breaks {
            continue;
        }
        // Or no rate gain reaches zeta_c and the margins allow the one of
        // the largest damping: a maximum (either side is less damped).
        for factor in [0.99, 1.01] {
            let other = beam::control::collocated::CollocatedGains {
                kp: d.gains.kp * factor * factor,
                kd: d.gains.kd * factor,
                rate_filter: d.gains.rate_filter,
            };
            let g = beam::control::collocated::loop_matrix(&nominal, &other, t);
            let m = beam::control::loop_modes::carrying_mode(&g, nominal.order(), 1, t);
            assert!(
                m.zeta < d.first_mode.zeta,
                "J_h = {hub_inertia}, {factor}: {m:?} vs {d:?}"
            );
        }
    }
    // With a hub of 0.5 kg.m² the margins allow zeta_c; without one (the
    // thesis's direct drive) the rate goes through a low-pass at omega_1,
    // at a gain that leaves little damping (the limit: see
    // crate::control::collocated).
    let c = design(DesignMethod::Collocated, 2, 0.0, 0.5);
    let d = c.collocated().unwrap();
    assert!((d.first_mode.zeta - 0.5).abs() < 1e-9, "{d:?}");
    let c = design(DesignMethod::Collocated, 2, 0.0, 0.0);
    let d = c.collocated().unwrap();
    let w1 = c.system().model().frequencies()[0];
    assert_eq!(d.gains.rate_filter, Some(w1));
    assert!(
        d.first_mode.zeta > 0.01 && d.first_mode.zeta < 0.05,
        "{d:?}"
    );
}

#[test]
fn the_robustness_study_names_where_the_loop_is_stable() {
    let controllers = robustness::controllers(&ControllerParameters::DEFAULT, &[0.0, 0.5]);
    let table = robustness::study(&controllers).unwrap();
    println!("{table}");
    for row in &table.rows {
        match row.params.method {
            // The default holds on every plant of the robustness set, at
            // both hub inertias.
            DesignMethod::Collocated => {
                assert!(row.worst.0 < 1.0, "{row:?}");
                assert!(row.converged.iter().all(|r| *r < 1.0));
            }
            // The thesis's poles through an observer hold on their design
            // model only: every converged plant destabilises them.
            DesignMethod::PolePlacement => {
                assert!(row.converged.iter().all(|r| *r > 1.0), "{row:?}");
                let c = ControllerDesign::new(&row.params).unwrap();
                assert!(c.spectral_radius(c.system()).unwrap() < 1.0);
            }
            // The direct drive's law holds on the converged plants at both
            // hubs (and with its margins on the physical set,
            // beam/tests/direct_drive.rs), not on every truncated
            // clamped-free model: their artefact modes (issue 22) reach
            // 1.009 with 8 modes and 0.5 kg.
            DesignMethod::Structured => {
                assert!(row.converged.iter().all(|r| *r < 1.0), "{row:?}");
            }
        }
    }
}

/// The loop from rest (see [`beam::control::closed_loop::run`]).
fn cosimulate(
    plant: &BeamSystem,
    c: &ControllerDesign,
    steps: usize,
    r: f64,
    theta_ref: f64,
    pulse: impl Fn(f64) -> f64,
) -> Vec<LoopSample> {
    closed_loop::run(plant, c, steps, r, |_| theta_ref, pulse).unwrap()
}

#[test]
fn any_communication_step_samples_at_the_grid_with_the_inputs_held() {
    // A master steps the controller by h (fixed or irregular), setting the
    // inputs from a signal at each communication point. The controller
    // samples at every t_k = k T inside each step with the inputs held, so
    // its commands equal, bit for bit, those of a controller sampled once
    // per T with, at each t_k, the input of the last communication point at
    // or before t_k; the command it puts out at the end of a step is the
    // one in effect then.
    for method in DesignMethod::ALL {
        let c = design(method, 2, 0.0, 0.5);
        let t_s = c.params().sample_period;
        let signal = |t: f64| Inputs {
            theta: 0.01 * (t * 3.0).sin(),
            theta_dot: 0.02 * (t * 4.3).cos(),
            gauge_moment: 0.05 * (t * 2.3).sin(),
            r: 0.01,
            theta_ref: if t >= 0.05 { 0.5 } else { 0.0 },
        };
        for steps in [
            vec![t_s],
            vec![t_s / 3.0],
            vec![2.5 * t_s],
            vec![0.0011, 0.0041, 0.003, 0.0002, 0.0076],
        ] {
            let mut points = vec![0.0];
            while *points.last().unwrap() < 1.2 {
                let h = steps[(points.len() - 1) % steps.len()];
                points.push(points.last().unwrap() + h);
            }
            // The reference: per sample, the input of the last point ≤ t_k.
            let mut reference = c.rest();
            let mut commands = vec![0.0];
            let mut estimates = vec![0.0];
            for k in 0..400u64 {
                let t = k as f64 * t_s;
                let last = points
                    .iter()
                    .rev()
                    .find(|&&p| p <= t + 1e-6 * t_s)
                    .copied()
                    .unwrap();
                c.advance(&mut reference, &signal(last), t + t_s);
                commands.push(reference.commands[1]);
                estimates.push(reference.estimates[1]);
            }
            let mut state = c.rest();
            for w in points.windows(2) {
                let (t, end) = (w[0], w[1]);
                if end > 399.0 * t_s {
                    break;
                }
                c.advance(&mut state, &signal(t), end);
                let j = ((end + 1e-6 * t_s) / t_s).floor() as usize;
                assert_eq!(
                    c.command_at(&state, end).to_bits(),
                    commands[j].to_bits(),
                    "{method:?} {steps:?} at {end}"
                );
                assert_eq!(c.estimate_at(&state, end).to_bits(), estimates[j].to_bits());
            }
        }
    }
}

#[test]
fn the_default_slew_stays_in_the_linear_range_and_settles() {
    // The system's default (shared/spec/system.md): a 0.5 kg.m² hub on plant
    // and design model, a 1 N.m limit, theta_ref = 0.5 rad along the 10 s
    // cycloid with the rigid-body feedforward; the plant converged (20 modes).
    let p = params(DesignMethod::Collocated, 2, 0.0, 0.5);
    let c = ControllerDesign::new(&p).unwrap();
    let plant = BeamSystem::new(&Parameters {
        n_modes: 20,
        ..p.design
    })
    .unwrap();
    let envelope = beam::Envelope::new(&plant.model().params().clone());
    let rows = cosimulate(&plant, &c, 8000, 0.0, 0.5, |_| 0.0); // 24 s
    let l = p.design.length;
    let peak_deflection = rows
        .iter()
        .map(|r| r.tip_deflection.abs())
        .fold(0.0, f64::max);
    let peak_command = rows.iter().map(|r| r.command.abs()).fold(0.0, f64::max);
    // The cycloid's peak acceleration 2 pi 0.5 / 10² = 0.031 rad/s² bends the
    // beam quasi-statically by 11 rho L⁵ / (120 EI) = 5.25 m per rad/s² times
    // it: 0.165 m (measured 0.174 m, 3.5 % of L); its peak rate is
    // 2 x 0.5 / 10 = 0.1 rad/s (the hub's, lagging: 0.086) against the
    // limit 0.26; the command 11.8 kg.m² x 0.031 = 0.37 N.m against 1.
    assert!(
        peak_deflection < 0.05 * l && peak_deflection > 0.03 * l,
        "{peak_deflection}"
    );
    assert!(peak_command < 0.5 * p.torque_limit, "{peak_command}");
    let peak_rate = rows.iter().map(|r| r.theta_dot.abs()).fold(0.0, f64::max);
    assert!(
        peak_rate < envelope.rate_limit && peak_rate > 0.08,
        "{peak_rate}"
    );
    // Settled: 10 s after the profile ends (the rigid-body feedforward
    // leaves the hub 0.02 rad past the target, which the slow hub loop,
    // about 0.3 rad/s, takes back) the tip is within 2 % of the slew of its
    // place and theta within 1 % of the slew.
    let tail = &rows[6700..];
    assert!(tail
        .iter()
        .all(|r| (r.tip_position - l * 0.5).abs() < 0.02 * l * 0.5));
    assert!(tail.iter().all(|r| (r.theta - 0.5).abs() < 0.01 * 0.5));
    assert!(tail.iter().all(|r| r.command.abs() < 0.02 * p.torque_limit));
    // The set-point is the cycloid from t_1 (the change is sampled at t_0):
    // 0.5 (s − sin(2 pi s) / (2 pi)), s = (t − T) / 10.
    for row in rows.iter().step_by(97) {
        let s = ((row.t - p.sample_period) / 10.0).clamp(0.0, 1.0);
        let want =
            0.5 * (s - (2.0 * std::f64::consts::PI * s).sin() / (2.0 * std::f64::consts::PI));
        assert!((row.set_point - want).abs() < 1e-15, "{row:?} {want}");
    }
}

#[test]
fn the_collocated_estimate_follows_the_deflection_from_the_hub_motion() {
    // With the design model as plant the estimate is the exact response of
    // the clamped beam to the measured hub motion, but for the first-order
    // hold of theta_dot between samples and its extrapolation over the
    // next: O(T²) of the hub acceleration's change (measured 2.8e-5 of the
    // peak deflection; 7.3e-5 with the pulse).
    let c = design(DesignMethod::Collocated, 4, 0.0, 0.5);
    let rows = cosimulate(c.system(), &c, 5000, 0.0, 0.5, |_| 0.0);
    let peak = rows
        .iter()
        .map(|r| r.tip_deflection.abs())
        .fold(0.0, f64::max);
    let worst = rows
        .iter()
        .map(|r| (r.estimate - r.tip_deflection).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-4 * peak, "{worst} of {peak}");
    // It needs no torque: a disturbance the controller does not know shows
    // in it as in the plant.
    let pulse = |t: f64| if (3.0..3.1).contains(&t) { 0.3 } else { 0.0 };
    let rows = cosimulate(c.system(), &c, 2000, 0.0, 0.5, pulse);
    let worst = rows
        .iter()
        .map(|r| (r.estimate - r.tip_deflection).abs())
        .fold(0.0, f64::max);
    let peak = rows
        .iter()
        .map(|r| r.tip_deflection.abs())
        .fold(0.0, f64::max);
    assert!(worst < 3e-4 * peak, "{worst} of {peak}");
}

#[test]
fn the_shapers_take_out_the_residual_vibration_of_the_lightly_damped_loop() {
    // Without a hub the feedback damps the first flexible mode by little
    // (zeta_1 ≈ 0.02): the set-point must not excite it. A 0.02 rad slew in
    // 2 s (about 1.5 periods of the 4.6 rad/s mode: it excites it; the
    // quasi-static deflection stays under 0.17 m) with each shaper, on the
    // design model and on a plant with 0.2 kg it does not know, on one
    // window from the latest set-point rest. Measured residual vibration
    // (the ring about the slow motion), of the unshaped: ZV 1.1 %, ZVD
    // 0.33 % on the design model; ZV 25 %, ZVD 7.3 % with 0.2 kg.
    let base = ControllerParameters {
        slew_time: 2.0,
        ..params(DesignMethod::Collocated, 2, 0.0, 0.0)
    };
    let mut table = Vec::new();
    for tip_mass in [0.0, 0.2] {
        let mut runs = Vec::new();
        for shaper in Shaper::ALL {
            let c = ControllerDesign::new(&ControllerParameters { shaper, ..base }).unwrap();
            let plant = BeamSystem::new(&Parameters {
                tip_mass,
                n_modes: 8,
                ..base.design
            })
            .unwrap();
            let rows = cosimulate(&plant, &c, 3000, 0.0, 0.02, |_| 0.0);
            runs.push((c, rows));
        }
        // One window for the three: from the latest set-point rest (ZVD's).
        let from = runs
            .iter()
            .map(|(c, _)| closed_loop::rest_time(c))
            .fold(0.0, f64::max);
        let row: Vec<f64> = runs
            .iter()
            .map(|(c, rows)| {
                closed_loop::residual_vibration(rows, from, closed_loop::first_mode_period(c))
            })
            .collect();
        println!("residual vibration (m), +{tip_mass} kg: none, zv, zvd = {row:?}");
        table.push(row);
    }
    // On the design model: a small fraction of the unshaped residual; with
    // an unknown payload ZVD, robust to the frequency error, does better
    // than ZV.
    let (nominal, payload) = (&table[0], &table[1]);
    assert!(
        nominal[1] < 0.03 * nominal[0] && nominal[2] < 0.03 * nominal[0],
        "{nominal:?}"
    );
    assert!(
        payload[2] < 0.15 * payload[0] && payload[1] < 0.5 * payload[0],
        "{payload:?}"
    );
}

#[test]
fn the_shaper_impulses_cancel_the_mode_they_are_tuned_to() {
    // A train of impulses A_i at d_i cancels a mode (omega, zeta) when
    // Σ A_i exp(zeta omega d_i) exp(i omega_d d_i) = 0 (ZV), and its
    // derivative in omega too (ZVD); Σ A_i = 1.
    let (w, z) = (4.6, 0.02);
    let wd = w * (1.0f64 - z * z).sqrt();
    for shaper in [Shaper::Zv, Shaper::Zvd] {
        let imp = shaper.impulses(w, z);
        let sum: f64 = imp.iter().map(|i| i.1).sum();
        assert!((sum - 1.0).abs() < 1e-15);
        let v: Complex<f64> = imp
            .iter()
            .map(|&(d, a)| a * (z * w * d).exp() * Complex::new(0.0, wd * d).exp())
            .sum();
        assert!(v.norm() < 1e-14, "{shaper:?}: {v}");
        if shaper == Shaper::Zvd {
            let dv: Complex<f64> = imp
                .iter()
                .map(|&(d, a)| a * d * (z * w * d).exp() * Complex::new(0.0, wd * d).exp())
                .sum();
            assert!(dv.norm() < 1e-14, "{dv}");
        }
    }
    assert_eq!(Shaper::Zv.impulses(w, 1.0), vec![(0.0, 1.0)]);
}

#[test]
fn the_sampled_loop_converges_to_the_continuous_closed_loop_at_first_order() {
    // The thesis step r = 0.1 N·m with plant = design model under pole
    // placement: the observer starts exact and stays exact, so what differs
    // from FlexibleBeam's continuous closed loop (control_enabled) is the
    // sampling and the delay, both O(T).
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
            torque_limit: 10.0,
            ..params(DesignMethod::PolePlacement, 2, 0.0, 0.0)
        })
        .unwrap();
        let steps = (duration / t_s).round() as usize;
        let rows = cosimulate(c.system(), &c, steps, 0.1, 0.0, |_| 0.0);
        let mut reference = continuous.simulator();
        let mut worst = 0.0f64;
        let mut peak = 0.0f64;
        for row in &rows {
            let want = reference.output(Output::TipPosition, 0.1);
            worst = worst.max((row.tip_position - want).abs());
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
    let c = ControllerDesign::new(&ControllerParameters {
        slew_time: 0.0,
        torque_limit: 10.0,
        ..params(DesignMethod::PolePlacement, 2, 0.0, 0.0)
    })
    .unwrap();
    let pulse = |t: f64| if (1.0..1.1).contains(&t) { 0.05 } else { 0.0 };
    let rows = cosimulate(c.system(), &c, 1500, 0.0, 0.5, pulse);
    let error = |r: &LoopSample| (r.estimate - r.tip_deflection).abs();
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
fn bad_controller_parameters_are_refused_with_their_name() {
    let d = ControllerParameters::DEFAULT;
    for (params, name) in [
        (
            ControllerParameters {
                sample_period: 0.0,
                ..d
            },
            "sample_period",
        ),
        (
            ControllerParameters {
                sample_period: f64::NAN,
                ..d
            },
            "sample_period",
        ),
        (
            ControllerParameters {
                observer_factor: -1.0,
                ..d
            },
            "observer_factor",
        ),
        (
            ControllerParameters {
                torque_limit: f64::INFINITY,
                ..d
            },
            "torque_limit",
        ),
        (
            ControllerParameters {
                flexible_damping: 1.0,
                ..d
            },
            "zeta_flex",
        ),
        (
            ControllerParameters {
                slew_time: -1.0,
                ..d
            },
            "slew_time",
        ),
        (
            ControllerParameters {
                slew_time: 1e4,
                ..d
            },
            "slew_time",
        ),
        (
            ControllerParameters {
                design: Parameters {
                    n_modes: 0,
                    ..Parameters::DEFAULT
                },
                ..d
            },
            "n_modes",
        ),
        (
            ControllerParameters {
                design: Parameters {
                    gauge_position: 5.5,
                    ..Parameters::DEFAULT
                },
                ..d
            },
            "gauge_position",
        ),
    ] {
        let e = ControllerDesign::new(&params).unwrap_err().to_string();
        assert!(
            e.contains(&format!("parameter {name} =")) && e.contains("allowed"),
            "{e}"
        );
    }
    for (e, name) in [
        (DesignMethod::from_value(4).unwrap_err(), "design"),
        (Shaper::from_value(0).unwrap_err(), "shaper"),
    ] {
        let text = e.to_string();
        assert!(text.contains(&format!("parameter {name} = ")), "{text}");
    }
}
