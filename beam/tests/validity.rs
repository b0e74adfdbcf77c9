//! The validity envelope of the linear model (`shared/spec/system.md`):
//! the hub-locked first frequency it is built on, and its verdicts.

use beam::validity::Quantity;
use beam::{exact_frequencies, Envelope, Parameters};

#[test]
fn the_envelope_of_the_thesis_beam_is_the_specs() {
    // The hub-locked first frequency of the thesis beam: 1.87510² / L² ·
    // √(EI / rho) = 1.0385 rad/s (spec, 5 digits).
    let e = Envelope::new(&Parameters::DEFAULT);
    assert!((e.hub_locked_frequency - 1.0385).abs() < 5e-5, "{e:?}");
    assert_eq!(e.rate_limit, e.hub_locked_frequency / 4.0);
    assert_eq!(e.deflection_limit, 0.5);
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
    assert_eq!(e.check(0.25, 0.49), None);
    assert_eq!(e.check(-0.25, -0.49), None);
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
    assert_eq!((defl.quantity, defl.limit), (Quantity::TipDeflection, 0.5));
    assert!(defl.to_string().contains("u(L) = 0.600000 m"), "{defl}");
    // Both out: the rate is named first.
    assert_eq!(e.check(1.0, 1.0).unwrap().quantity, Quantity::BeamRate);
}
