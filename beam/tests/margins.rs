//! The margins of the digital controller's loop at the plant's input
//! (`beam::control::margins`): the loop with the input gain is affine in
//! it, and each margin is where its definition says the loop goes
//! unstable, on the design model and on a physical plant it does not know.

use beam::control::loop_modes::spectral_radius;
use beam::control::margins::{complex_spectral_radius, Margins};
use beam::{Basis, BeamSystem, ControllerDesign, ControllerParameters, DesignMethod, Parameters};
use nalgebra::{Complex, DMatrix};

fn controller(hub_inertia: f64) -> ControllerDesign {
    let d = ControllerParameters::DEFAULT;
    ControllerDesign::new(&ControllerParameters {
        method: DesignMethod::Collocated,
        design: Parameters {
            hub_inertia,
            ..d.design
        },
        ..d
    })
    .unwrap()
}

#[test]
fn the_margins_are_where_the_loop_goes_unstable() {
    for hub_inertia in [0.0, 0.5] {
        let c = controller(hub_inertia);
        let converged = BeamSystem::new(&Parameters {
            n_modes: 20,
            basis: Basis::System,
            tip_mass: 0.3,
            ..c.params().design
        })
        .unwrap();
        for plant in [c.system(), &converged] {
            let m = Margins::new(&c, plant).unwrap();
            let g = |k: f64| c.sampled_loop_with_input_gain(plant, k).unwrap();
            // Affine in the gain: G(k) = G(0) + k (G(1) − G(0)), to rounding.
            let (g0, g1) = (g(0.0), g(1.0));
            let d = &g1 - &g0;
            assert!((g(2.5) - (&g0 + &d * 2.5)).abs().max() < 1e-12 * g1.abs().max());
            assert_eq!(m.radius, spectral_radius(&g1));
            assert!(m.radius < 1.0);
            // The gain margin: stable just below it, not just above (the
            // bisection's 1e-12 relative; 1e-9 of slack).
            assert!(m.gain_up > 1.0 && m.gain_up < 1e3, "{m:?}");
            assert!(spectral_radius(&g(m.gain_up * (1.0 - 1e-9))) < 1.0);
            assert!(spectral_radius(&g(m.gain_up * (1.0 + 1e-9))) >= 1.0);
            // With the integral action the loop is conditionally stable:
            // below the gain reduction margin the rigid pair and the
            // integral's pole leave the unit circle.
            assert!(m.gain_down > 0.0 && m.gain_down < 0.5, "{m:?}");
            assert!(spectral_radius(&g(m.gain_down * (1.0 + 1e-9))) < 1.0);
            assert!(spectral_radius(&g(m.gain_down * (1.0 - 1e-9))) >= 1.0);
            // The phase margin: the complex gain e^(−iφ) at the same point.
            let rotated = |deg: f64| {
                let k = Complex::from_polar(1.0, -deg.to_radians());
                let m: DMatrix<Complex<f64>> =
                    g0.map(|x| Complex::new(x, 0.0)) + d.map(|x| Complex::new(x, 0.0) * k);
                complex_spectral_radius(m)
            };
            assert!(m.phase > 0.0 && m.phase < 180.0, "{m:?}");
            assert!(
                rotated(m.phase - 1e-6) < 1.0 && rotated(m.phase + 1e-6) >= 1.0,
                "{m:?}"
            );
            // No lag at all is the nominal loop.
            assert!((rotated(0.0) - m.radius).abs() < 1e-10);
        }
    }
}

#[test]
fn the_default_design_has_the_margins_the_study_reports() {
    // `cargo run --release -p beam --example margins` on the design models
    // (N = 2, system basis, with the default integral action): hub 0: ζ₁
    // 0.0282, gain margin 193.7, phase margin 50.2°; hub 0.5: ζ₁ 0.4999,
    // 48.05, 47.6°. The design holds the spec's margins on the physical
    // plants; short of the target on the direct drive (ζ₁ ≥ 0.10).
    for (hub_inertia, zeta, gain, phase) in [(0.0, 0.0282, 193.7, 50.2), (0.5, 0.4999, 48.05, 47.6)]
    {
        let c = controller(hub_inertia);
        let m = Margins::new(&c, c.system()).unwrap();
        assert!((m.first_mode.zeta - zeta).abs() < 5e-4, "{m:?}");
        assert!((m.gain_up - gain).abs() < 0.1, "{m:?}");
        assert!((m.phase - phase).abs() < 0.1, "{m:?}");
        // The collocated design's first mode is its loop's without the
        // integral, which moves it by 5e-4 relative at most (hub 0.5:
        // ω₁ 4.1620 against 4.1641 rad/s, ζ₁ 0.49986 against 0.5).
        let (a, b) = (m.first_mode, c.first_mode());
        assert!((a.omega - b.omega).abs() < 1e-3 * b.omega, "{a:?} {b:?}");
        assert!((a.zeta - b.zeta).abs() < 1e-3 * b.zeta, "{a:?} {b:?}");
    }
}
