//! Every range check: the error names the parameter, the value and the range.

use beam::{AssumedModesModel, BeamSystem, ModelError, Parameters};

fn refused(p: Parameters, name: &str, value: &str) {
    let err = BeamSystem::new(&p).unwrap_err();
    let ModelError::Parameter(e) = &err else {
        panic!("expected a parameter error, got {err}");
    };
    assert_eq!(e.name, name);
    assert_eq!(e.value, value);
    let text = err.to_string();
    assert!(
        text.contains(name) && text.contains(value) && text.contains("allowed"),
        "{text}"
    );
    assert!(AssumedModesModel::new(&p).is_err());
}

#[test]
fn every_real_parameter_rejects_nan_infinity_and_out_of_range() {
    type Setter = fn(&mut Parameters, f64);
    let cases: [(&str, Setter, &[f64]); 8] = [
        ("L", |p, v| p.length = v, &[0.0, -1.0]),
        ("EI", |p, v| p.ei = v, &[0.0, -14.0]),
        ("rho", |p, v| p.rho = v, &[0.0, -0.1]),
        ("tip_mass", |p, v| p.tip_mass = v, &[-0.5]),
        ("hub_inertia", |p, v| p.hub_inertia = v, &[-1e-9]),
        ("zeta", |p, v| p.zeta = v, &[-0.01, 1.0, 2.0]),
        ("zeta_c", |p, v| p.zeta_c = v, &[0.0, 1.0, -0.5]),
        ("omega_r", |p, v| p.omega_r = v, &[0.0, -2.0]),
    ];
    for (name, set, bad) in cases {
        for &v in bad
            .iter()
            .chain(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY])
        {
            let mut p = Parameters::default();
            set(&mut p, v);
            refused(p, name, &format!("{v}"));
        }
    }
}

#[test]
fn n_modes_range() {
    for n in [0usize, 21, 1000] {
        refused(
            Parameters {
                n_modes: n,
                ..Default::default()
            },
            "n_modes",
            &n.to_string(),
        );
    }
    for v in [-1i64, 0, 21, i64::MIN] {
        let e = Parameters::n_modes_from_i64(v).unwrap_err();
        assert_eq!(
            (e.name, e.value.as_str()),
            ("n_modes", v.to_string().as_str())
        );
    }
    assert_eq!(Parameters::n_modes_from_i64(20).unwrap(), 20);
}

#[test]
fn range_edges_that_are_allowed() {
    for p in [
        Parameters {
            tip_mass: 0.0,
            hub_inertia: 0.0,
            zeta: 0.0,
            n_modes: 1,
            ..Default::default()
        },
        Parameters {
            n_modes: 20,
            zeta: 0.999,
            zeta_c: 0.999,
            control_enabled: true,
            ..Default::default()
        },
        Parameters {
            zeta_c: 1e-6,
            omega_r: 1e-3,
            control_enabled: true,
            ..Default::default()
        },
    ] {
        BeamSystem::new(&p).unwrap();
    }
}
