//! The payload-aware basis: its shapes and closed-form integrals against
//! quadrature and their boundary conditions, its frequencies against the
//! exact beam (`shared/spec/beam-model.md`), the thesis basis it reduces to
//! without a tip mass, and the block-diagonal open-loop step against the
//! dense one.

mod common;

use beam::plant::accelerometer::Accelerometer;
use beam::plant::shapes::{clamped_root, ClampedShape};
use beam::{
    exact_frequencies, AssumedModesModel, Basis, BeamSystem, Output, Parameters, Simulator,
};
use common::quad;
use nalgebra::DVector;

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// The spec's payload example: the thesis beam with 0.5 kg at the tip and
/// a 2 kg·m² hub.
fn payload(n_modes: usize, basis: Basis) -> Parameters {
    Parameters {
        tip_mass: 0.5,
        hub_inertia: 2.0,
        n_modes,
        basis,
        ..Parameters::DEFAULT
    }
}

#[test]
fn the_payload_shapes_are_the_clamped_beams_modes_with_the_tip_mass() {
    let l = 5.0;
    for mu in [0.01, 0.3687, 5.0] {
        let shapes: Vec<_> = (1..=20)
            .map(|i| ClampedShape::clamped_payload(i, l, mu))
            .collect();
        for (i, s) in shapes.iter().enumerate() {
            let scale = s.tip_value().abs().max(1.0);
            // Clamped at the hub, no moment at the end, and the end mass's
            // shear: EI φ'''(L) = −m ω² φ(L) ⟺ φ'''(L) = −μ λ β³ φ(L)
            // (φ''' by a central difference of φ'': 1e-7 relative).
            assert!(
                s.value(0.0).abs() < 1e-12 * scale && s.slope(0.0).abs() < 1e-12 * s.beta * scale
            );
            assert!(
                s.curvature(l).abs() < 1e-13 * s.beta.powi(2) * scale,
                "mode {}",
                i + 1
            );
            let d = 1e-5 * l;
            let third = (s.curvature(l + d) - s.curvature(l - d)) / (2.0 * d);
            let shear = -mu * s.lambda * s.beta.powi(3) * s.tip_value();
            assert!(
                (third - shear).abs() < 1e-6 * s.beta.powi(3) * scale,
                "mu {mu} mode {}: {third} vs {shear}",
                i + 1
            );
            // λ_i in [(i−1)π, iπ], a root of the frequency equation.
            assert!(
                s.lambda > i as f64 * std::f64::consts::PI
                    && s.lambda < (i + 1) as f64 * std::f64::consts::PI
            );
        }
        // The closed forms against quadrature (400 Gauss panels, ~1e-14).
        for s in &shapes {
            let b4 = s.beta.powi(4);
            let checks = [
                (
                    "∫φ²",
                    s.norm_squared(),
                    quad(|x| s.value(x).powi(2), 0.0, l),
                    l,
                ),
                (
                    "∫ηφ",
                    s.first_moment(),
                    quad(|x| x * s.value(x), 0.0, l),
                    l * l,
                ),
                ("∫φ", s.integral(), quad(|x| s.value(x), 0.0, l), l),
                (
                    "∫φ''²",
                    s.curvature_norm_squared(),
                    quad(|x| s.curvature(x).powi(2), 0.0, l),
                    b4 * l,
                ),
            ];
            for (what, closed, numeric, scale) in checks {
                // 6.7e-13 of the integral's scale is reached (∫ηφ and ∫φ,
                // through boundary values at the 20th mode; the others 5e-15).
                assert!(
                    (closed - numeric).abs() < 2e-12 * scale,
                    "mu {mu} λ {}: {what} {closed} vs {numeric}",
                    s.lambda
                );
            }
        }
        // Orthogonal with the mass of beam and end together, and in bending
        // (3.3e-13 and 2.9e-14 of the norms are reached).
        for i in 0..20 {
            for j in 0..i {
                let (a, b) = (&shapes[i], &shapes[j]);
                let mass = quad(|x| a.value(x) * b.value(x), 0.0, l) / l
                    + mu * a.tip_value() * b.tip_value();
                let bending = quad(|x| a.curvature(x) * b.curvature(x), 0.0, l)
                    / (l * a.beta.powi(2) * b.beta.powi(2));
                assert!(
                    mass.abs() < 1e-12 && bending.abs() < 1e-12,
                    "{i} {j}: {mass} {bending}"
                );
            }
        }
    }
}

#[test]
fn without_a_tip_mass_the_payload_basis_is_the_thesis_basis() {
    for n in [1, 2, 8, 20] {
        let free = AssumedModesModel::new(&Parameters {
            n_modes: n,
            basis: Basis::ClampedFree,
            ..Parameters::DEFAULT
        })
        .unwrap();
        let payload = AssumedModesModel::new(&Parameters {
            n_modes: n,
            basis: Basis::ClampedPayload,
            ..Parameters::DEFAULT
        })
        .unwrap();
        // Bit for bit: μ = 0 is the clamped-free frequency equation and shapes.
        assert_eq!(free.mass(), payload.mass());
        assert_eq!(free.stiffness(), payload.stiffness());
        assert_eq!(free.frequencies(), payload.frequencies());
        assert_eq!(free.modes(), payload.modes());
    }
    // And the payload formulas are continuous there: a tip mass of μ = 1e-10
    // of the beam's moves everything at first order in μ (the first moment
    // most, by −μ L² φ(L): 4e3 μ relative at mode 20).
    for i in 1..=20 {
        let free = ClampedShape::clamped_free(i, 5.0);
        let light = ClampedShape::clamped_payload(i, 5.0, 1e-10);
        assert!(rel(light.lambda, free.lambda) < 1e-9);
        assert!(rel(light.norm_squared(), free.norm_squared()) < 1e-9);
        assert!(rel(light.first_moment(), free.first_moment()) < 1e-6);
        assert!(
            rel(
                light.curvature_norm_squared(),
                free.curvature_norm_squared()
            ) < 1e-9
        );
    }
    assert_eq!(
        clamped_root(3, 0.0),
        beam::plant::shapes::clamped_free_root(3)
    );
}

#[test]
fn the_payload_basis_converges_to_the_exact_frequencies_far_faster() {
    let exact = exact_frequencies(&payload(2, Basis::ClampedPayload), 2).unwrap();
    // The spec's digits (its exact equation and a finite-element model agree).
    assert!(rel(exact[0], 2.07504) < 1e-5 && rel(exact[1], 5.70189) < 1e-5);
    let error = |n: usize, basis: Basis| -> [f64; 2] {
        let m = AssumedModesModel::new(&payload(n, basis)).unwrap();
        let w = m.frequencies();
        [rel(w[0], exact[0]), rel(w[1], exact[1])]
    };
    // The bounds: 1e-5 at N = 4, 1e-6 at N = 6 (1.3e-6, 3.2e-6 and
    // 7.4e-8, 1.8e-7 are reached) ...
    for e in error(4, Basis::ClampedPayload) {
        assert!(e < 1e-5, "{e}");
    }
    for e in error(6, Basis::ClampedPayload) {
        assert!(e < 1e-6, "{e}");
    }
    // ... where the clamped-free basis is at 2.8e-4, 1.8e-3 and 8.8e-5, 5.3e-4.
    assert!(error(4, Basis::ClampedFree)[0] > 2e-4 && error(6, Basis::ClampedFree)[0] > 8e-5);
    // Both are upper bounds (Rayleigh-Ritz), decreasing with N (the system
    // basis is exact at every N: tests/system_basis.rs).
    for basis in [Basis::ClampedFree, Basis::ClampedPayload] {
        let mut last = [f64::INFINITY; 2];
        for n in 2..=10 {
            let m = AssumedModesModel::new(&payload(n, basis)).unwrap();
            let w = m.frequencies();
            for k in 0..2 {
                assert!(
                    w[k] >= exact[k] * (1.0 - 1e-12) && w[k] <= last[k],
                    "{basis:?} N = {n}"
                );
                last[k] = w[k];
            }
        }
    }
}

/// The thesis experiment (0.1 N·m from rest for two periods of the first
/// mode, every 3 ms) with the spec's payload: the outputs.
fn step_response(n_modes: usize) -> Vec<[f64; 3]> {
    let system = BeamSystem::new(&payload(n_modes, Basis::ClampedPayload)).unwrap();
    let w1 = system.model().frequencies()[0];
    let steps = (2.0 * 2.0 * std::f64::consts::PI / w1 / 0.003) as usize;
    let mut sim = system.simulator();
    (0..steps)
        .map(|_| {
            sim.step(0.1, 0.003).unwrap();
            [
                sim.output(Output::TipPosition, 0.1),
                sim.output(Output::TipDeflection, 0.1),
                sim.output(Output::Theta, 0.1),
            ]
        })
        .collect()
}

#[test]
fn four_payload_modes_give_the_step_response_of_twenty() {
    let (four, twenty) = (step_response(4), step_response(20));
    for k in 0..3 {
        let peak = twenty.iter().map(|r| r[k].abs()).fold(0.0, f64::max);
        let error = four
            .iter()
            .zip(&twenty)
            .map(|(a, b)| (a[k] - b[k]).abs())
            .fold(0.0, f64::max);
        // The bound: 1e-4 of the peak (8.6e-6 is reached).
        assert!(error < 1e-4 * peak, "output {k}: {error} of {peak}");
    }
}

#[test]
fn the_open_loop_steps_block_by_block_as_exactly_as_the_dense_step() {
    for n in 1..=20 {
        for (tip_mass, basis) in [(0.0, Basis::ClampedFree), (0.5, Basis::ClampedPayload)] {
            let system = BeamSystem::new(&Parameters {
                n_modes: n,
                tip_mass,
                basis,
                ..Parameters::DEFAULT
            })
            .unwrap();
            assert!(system.system().is_block_diagonal());
            // The plant alone, and with the accelerometer downstream (a
            // tail of two states driven by every block) at two cut-offs,
            // each with the bound the dense step meets. The bound is
            // 1e-12 of the state's scale (the plant: 1.6e-13 is reached; at
            // 20 Hz 1.4e-12). At 2 kHz, ‖A h‖ = 3800 at h = 0.3 s, it is the
            // dense exponential that loses bits: against a step 1024 times
            // finer it errs by 1.1e-11, the block step by 3.6e-12.
            let instrumented = |bandwidth: f64| {
                Accelerometer::new(bandwidth)
                    .unwrap()
                    .instrument_scaled(system.system())
            };
            let plants = [
                (system.system().clone(), 1e-12),
                (instrumented(20.0), 2e-12),
                (instrumented(2000.0), 3e-11),
            ];
            for (plant, bound) in plants {
                for (h, steps) in [(0.003, 100), (0.3, 10)] {
                    let mut blocks = Simulator::new(plant.clone());
                    let mut dense = Simulator::dense(plant.clone());
                    // From a state that excites every mode, under an input.
                    let x0 = DVector::from_fn(blocks.state().len(), |i, _| {
                        ((i + 1) as f64).sin() * 1e-2
                    });
                    blocks.set(0.0, &x0).unwrap();
                    dense.set(0.0, &x0).unwrap();
                    for k in 0..steps {
                        let u = 0.1 * (k as f64).cos();
                        blocks.step(u, h).unwrap();
                        dense.step(u, h).unwrap();
                    }
                    let scale = dense.state().amax();
                    let error = (blocks.state() - dense.state()).amax();
                    assert!(
                        error < bound * scale,
                        "N = {n}, h = {h}, order {}: {error:e} of {scale:e}",
                        plant.order()
                    );
                }
            }
        }
    }
    // The closed loop is not block diagonal: it keeps the dense step.
    let closed = BeamSystem::new(&Parameters {
        control_enabled: true,
        ..Parameters::DEFAULT
    })
    .unwrap();
    assert!(!closed.system().is_block_diagonal());
}

#[test]
fn a_basis_outside_the_items_is_refused_naming_them() {
    assert_eq!(Basis::from_value(1), Ok(Basis::ClampedFree));
    assert_eq!(Basis::from_value(2), Ok(Basis::ClampedPayload));
    assert_eq!(Basis::from_value(3), Ok(Basis::System));
    for bad in [0, 4, -1, i32::MAX] {
        let e = Basis::from_value(bad).unwrap_err().to_string();
        assert!(
            e.contains(&format!("basis = {bad}"))
                && e.contains("clamped_free (1), clamped_payload (2), system (3)"),
            "{e}"
        );
    }
}
