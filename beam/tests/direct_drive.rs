//! The direct drive's fixed-structure law (`beam::control::structured`)
//! holds what its documentation claims on every plant of the physical
//! robustness set at `hub_inertia` 0: stable with a gain margin of 2 both
//! ways and 30° of phase margin, ζ₁ 0.084, the rigid pair at 0.16 rad/s;
//! and the default collocated design does not.

use beam::control::collocated::SampledPlant;
use beam::control::margins::Margins;
use beam::control::robustness::physical_set;
use beam::control::structured::{
    gauge_feedthrough, loop_matrix, DampingLaw, DIRECT_DRIVE_GAUGE_FEEDTHROUGH,
};
use beam::{Basis, BeamSystem, ControllerDesign, ControllerParameters, Parameters};

const T: f64 = 0.003;

fn design() -> Parameters {
    Parameters {
        hub_inertia: 0.0,
        n_modes: 4,
        basis: Basis::System,
        ..Parameters::DEFAULT
    }
}

#[test]
fn the_design_models_gauge_feedthrough_is_the_one_the_law_takes_off() {
    let d = gauge_feedthrough(&BeamSystem::new(&design()).unwrap());
    assert!((d - DIRECT_DRIVE_GAUGE_FEEDTHROUGH).abs() < 1e-12, "{d}");
}

#[test]
fn the_tuned_law_has_its_margins_on_every_physical_plant() {
    let law = DampingLaw::DIRECT_DRIVE.linear(DIRECT_DRIVE_GAUGE_FEEDTHROUGH, T);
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
        let sampled = SampledPlant::new(&plant, T).unwrap();
        let g0 = loop_matrix(&sampled, &law, 0.0);
        let g1 = loop_matrix(&sampled, &law, 1.0);
        let m = Margins::of_loop(&g0, &g1, &plant, T);
        let label = &case.label;
        assert!(m.radius < 1.0, "{label}: {m:?}");
        // The tuning held the loops at ×2, ×0.5 and 30° of lag to a
        // spectral radius below 1 − 1e-7: the margins' bisections find
        // them there to about 1e-6 relative (the gain) and 1e-4° (the lag).
        assert!(m.gain_up > 2.0 - 1e-5, "{label}: {m:?}");
        assert!(m.gain_down < 0.5, "{label}: {m:?}");
        assert!(m.phase > 30.0 - 1e-3, "{label}: {m:?}");
        // The tuning's own constraints: the rigid pair at 0.16 rad/s or
        // more, well damped; no other flexible mode below ζ = 0.005.
        assert!(
            m.rigid.omega > 0.159 && m.rigid.zeta > 0.4,
            "{label}: {m:?}"
        );
        if let Some((mode, other)) = m.other_modes {
            assert!(other.zeta > 0.005, "{label}: mode {mode} {other:?}");
        }
        least_zeta_1 = least_zeta_1.min(m.first_mode.zeta);
        let d = Margins::new(&default, &plant).unwrap();
        least_default = least_default.min(d.first_mode.zeta);
    }
    // The example prints 0.0839 (its eigenvalue bands) and the tuning's
    // optimum sits there; the default collocated design reaches 0.0222.
    assert!(least_zeta_1 > 0.083, "{least_zeta_1}");
    assert!(
        least_default < 0.023 && least_zeta_1 > 3.5 * least_default,
        "{least_default}"
    );
}
