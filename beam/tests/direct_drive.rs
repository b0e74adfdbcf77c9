//! The direct drive's fixed-structure law (`beam::control::structured`)
//! holds what its documentation claims on every plant of the physical
//! robustness set at `hub_inertia` 0, with BeamController's integral
//! action: stable with a gain margin of 2 both ways and 30° of phase
//! margin, ζ₁ 0.073, the rigid pair at 0.136 rad/s; and damps the first
//! mode well beyond the default collocated design (ζ₁ 0.027 at the same
//! margins).

use beam::control::margins::Margins;
use beam::control::robustness::physical_set;
use beam::control::structured::{
    direct_drive_design, gauge_feedthrough, DampingLaw, DIRECT_DRIVE_GAUGE_FEEDTHROUGH,
};
use beam::{BeamSystem, ControllerDesign, ControllerParameters, DesignMethod, Parameters};

fn design() -> Parameters {
    direct_drive_design()
}

#[test]
fn the_design_models_gauge_feedthrough_is_the_one_the_law_takes_off() {
    let d = gauge_feedthrough(&BeamSystem::new(&design()).unwrap());
    assert!((d - DIRECT_DRIVE_GAUGE_FEEDTHROUGH).abs() < 1e-12, "{d}");
}

#[test]
fn the_tuned_law_has_its_margins_on_every_physical_plant() {
    // BeamController's structured design on the tuning's design model: the
    // law carried by similarity is the tuning itself, with the integral
    // action the controller derives.
    let structured = ControllerDesign::new(&ControllerParameters {
        design: design(),
        method: DesignMethod::Structured,
        ..ControllerParameters::DEFAULT
    })
    .unwrap();
    let tuning = structured.structured().unwrap().tuning();
    for (a, b) in tuning
        .to_vec()
        .iter()
        .zip(DampingLaw::DIRECT_DRIVE.to_vec())
    {
        assert!((a - b).abs() < 1e-12 * b.abs(), "{a} {b}");
    }
    let default = ControllerDesign::new(&ControllerParameters {
        design: Parameters {
            hub_inertia: 0.0,
            ..ControllerParameters::DEFAULT.design
        },
        ..ControllerParameters::DEFAULT
    })
    .unwrap();
    let cases = physical_set(&design());
    assert_eq!(cases.len(), 7 * 18);
    let (mut least_zeta_1, mut least_default) = (f64::INFINITY, f64::INFINITY);
    for case in &cases {
        let plant = BeamSystem::new(&case.plant).unwrap();
        let m = Margins::new(&structured, &plant).unwrap();
        let label = &case.label;
        assert!(m.radius < 1.0, "{label}: {m:?}");
        // The tuning held the loops at ×2, ×0.5 and 30° of lag to a
        // spectral radius below 1 − 1e-7: the margins' bisections find
        // them there to about 1e-6 relative (the gain) and 1e-4° (the lag).
        assert!(m.gain_up > 2.0 - 1e-5, "{label}: {m:?}");
        assert!(m.gain_down < 0.5, "{label}: {m:?}");
        assert!(m.phase > 30.0 - 1e-3, "{label}: {m:?}");
        // With the integral action the rigid pair is slower than the
        // tuning's 0.16 rad/s constraint asked (0.136 rad/s at least,
        // the example prints), still well damped; no other flexible mode
        // below ζ = 0.005.
        assert!(
            m.rigid.omega > 0.135 && m.rigid.zeta > 0.4,
            "{label}: {m:?}"
        );
        if let Some((mode, other)) = m.other_modes {
            assert!(other.zeta > 0.005, "{label}: mode {mode} {other:?}");
        }
        least_zeta_1 = least_zeta_1.min(m.first_mode.zeta);
        let d = Margins::new(&default, &plant).unwrap();
        least_default = least_default.min(d.first_mode.zeta);
    }
    // The example prints 0.0728 (its eigenvalue bands) and the tuning's
    // optimum sits there; the default collocated design reaches 0.0269.
    assert!(least_zeta_1 > 0.072, "{least_zeta_1}");
    assert!(
        least_default < 0.0275 && least_zeta_1 > 2.5 * least_default,
        "{least_default}"
    );
}
