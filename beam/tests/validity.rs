//! The validity envelope of the linear model (`shared/spec/system.md`):
//! the hub-locked first frequency it is built on, and its verdicts.

use beam::plant::validity::{quasi_static_slope_ratio, Quantity};
use beam::{exact_frequencies, AssumedModesModel, Basis, Envelope, Parameters};

#[test]
fn the_envelope_of_the_thesis_beam_is_the_specs() {
    // The hub-locked first frequency of the thesis beam: 1.87510² / L² ·
    // √(EI / rho) = 1.0385 rad/s (spec, 5 digits).
    let e = Envelope::new(&Parameters::DEFAULT);
    assert!((e.hub_locked_frequency - 1.0385).abs() < 5e-5, "{e:?}");
    assert_eq!(e.rate_limit, e.hub_locked_frequency / 4.0);
    // ψ₁ L / r(0) = 0.081992 · 5 / (15/11) = 0.30064 m, 0.060 L.
    assert!((e.deflection_limit - 0.300_64).abs() < 5e-6, "{e:?}");
}

#[test]
fn the_slope_limit_is_where_the_small_slope_kinematics_err_by_one_percent() {
    let psi = beam::plant::validity::SLOPE_LIMIT;
    // (1 + ψ²)^(−3/2) = 0.99, to rounding.
    assert!(((1.0 + psi * psi).powf(-1.5) - 0.99).abs() < 1e-15);
}

#[test]
fn the_quasi_static_shapes_slope_ratio_is_the_models() {
    // Under a steady hub acceleration the quasi-static deflection is
    // K_qq q = −m_qθ θ̈ (the beam's and the payload's inertia loads); its
    // tip slope over u(L)/L from 20 modes of the model, against the
    // closed form r(μ) of the two cantilever loads. 20 modes of the
    // payload basis give the tip's slope of the static shape to 1.6e-8
    // (the bare beam; 7.8e-10 with a payload of 5 beams).
    for tip_mass in [0.0, 0.1, 0.5, 5.0] {
        let p = Parameters {
            tip_mass,
            n_modes: 20,
            basis: Basis::ClampedPayload,
            ..Parameters::DEFAULT
        };
        let model = AssumedModesModel::new(&p).unwrap();
        let n = p.n_modes;
        let k = model.stiffness().view((0, 0), (n, n)).clone_owned();
        let load = -model.mass().view((0, n), (n, 1)).clone_owned();
        let q = k.lu().solve(&load).unwrap();
        let (mut slope, mut tip) = (0.0, 0.0);
        for (s, qi) in model.shapes().iter().zip(q.iter()) {
            slope += s.slope(p.length) * qi;
            tip += s.tip_value() * qi;
        }
        let ratio = slope * p.length / tip;
        let closed = quasi_static_slope_ratio(tip_mass / (p.rho * p.length));
        assert!(
            (ratio / closed - 1.0).abs() < 3e-8,
            "{tip_mass}: {ratio} vs {closed}"
        );
    }
    assert!((quasi_static_slope_ratio(0.0) - 15.0 / 11.0).abs() < 1e-15);
    assert!((quasi_static_slope_ratio(1e12) - 1.5).abs() < 1e-11);
}

#[test]
fn the_measure_is_the_larger_ratio_to_a_limit() {
    let e = Envelope::new(&Parameters::DEFAULT);
    let (r, d) = (e.rate_limit, e.deflection_limit);
    assert_eq!(e.measure(0.5 * r, -0.25 * d), 0.5);
    assert_eq!(e.measure(0.1 * r, -2.0 * d), 2.0);
    assert_eq!(e.measure_rotating(-2.0 * d), 2.0);
    assert_eq!(e.measure_rotating(0.5 * d), 0.5);
    // Inside exactly where check finds nothing.
    for (rate, defl) in [(0.99 * r, 0.99 * d), (1.01 * r, 0.0), (0.0, -1.01 * d)] {
        assert_eq!(e.measure(rate, defl) > 1.0, e.check(rate, defl).is_some());
    }
}

#[test]
fn the_hub_locked_frequency_is_the_exact_beam_with_the_hub_held() {
    // The exact boundary determinant with an immovable hub (J_h → ∞) and
    // the payload: the clamped beam carrying the tip mass. Measured
    // agreement 5e-12 to 4e-11, growing with the payload (a hub of 1e12
    // kg·m² is not quite immovable: its root moves by ~ rho L³ / J_h).
    for tip_mass in [0.0, 0.2, 0.5, 3.0] {
        let p = Parameters {
            tip_mass,
            ..Parameters::DEFAULT
        };
        let held = Parameters {
            hub_inertia: 1e12,
            ..p
        };
        let exact = exact_frequencies(&held, 1).unwrap()[0];
        let got = Envelope::new(&p).hub_locked_frequency;
        assert!(
            (got - exact).abs() <= 1e-10 * exact,
            "{tip_mass}: {got} vs {exact}"
        );
    }
}

#[test]
fn the_envelope_names_what_left_it() {
    let e = Envelope::new(&Parameters::DEFAULT);
    assert_eq!(e.check(0.25, 0.29), None);
    assert_eq!(e.check(-0.25, -0.29), None);
    let rate = e.check(-0.3, 0.0).unwrap();
    assert_eq!(
        (rate.quantity, rate.value, rate.limit),
        (Quantity::BeamRate, -0.3, e.rate_limit)
    );
    let text = rate.to_string();
    assert!(
        text.contains("rate (its angular momentum over its rigid inertia) -0.300000 rad/s")
            && text.contains("0.259"),
        "{text}"
    );
    let defl = e.check(0.1, 0.6).unwrap();
    assert_eq!(
        (defl.quantity, defl.limit),
        (Quantity::TipDeflection, e.deflection_limit)
    );
    assert!(defl.to_string().contains("u(L) = 0.600000 m"), "{defl}");
    // Both out: the rate is named first.
    assert_eq!(e.check(1.0, 1.0).unwrap().quantity, Quantity::BeamRate);
}
