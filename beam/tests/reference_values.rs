//! The spec's reference values (shared/spec/beam-model.md) and the closed forms
//! behind the mass and stiffness matrices, checked against quadrature.

mod common;

use beam::plant::shapes::{clamped_free_root, ClampedShape};
use beam::{exact_frequencies, AssumedModesModel, FidelityReport, Parameters};
use common::quad;

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// The spec prints 5 to 6 significant digits; 1e-5 relative is one unit in the
/// last printed digit of the shortest (e.g. 21.869) and covers its rounding.
const PRINTED: f64 = 1e-5;

#[test]
fn exact_frequencies_of_the_thesis_beam() {
    let expected = [4.55418, 14.75845, 30.79234, 52.65672];
    let got = exact_frequencies(&Parameters::default(), 4).unwrap();
    for (g, e) in got.iter().zip(expected) {
        assert!(rel(*g, e) < PRINTED, "{g} vs {e}");
    }
    // (βL)² of the pinned-free beam, tan βL = tanh βL.
    let scale = (14.7917f64 / 0.27126).sqrt() / 25.0;
    for (g, bl2) in got.iter().zip([15.4182, 49.9649, 104.2477, 178.2697]) {
        assert!(rel(g / scale, bl2) < PRINTED, "{} vs {bl2}", g / scale);
    }
}

#[test]
fn assumed_modes_frequencies_for_two_and_eight_modes() {
    let two = AssumedModesModel::new(&Parameters::default()).unwrap();
    let w = two.frequencies();
    assert!(
        rel(w[0], 4.55919) < PRINTED && rel(w[1], 21.869) < PRINTED,
        "{w:?}"
    );

    let eight = AssumedModesModel::new(&Parameters {
        n_modes: 8,
        ..Default::default()
    })
    .unwrap();
    for (g, e) in eight
        .frequencies()
        .iter()
        .zip([4.55418, 14.7585, 30.7933, 52.6654])
    {
        assert!(rel(*g, e) < PRINTED, "{g} vs {e}");
    }
}

#[test]
fn tip_mass_and_hub_inertia_example() {
    let p = Parameters {
        tip_mass: 0.5,
        hub_inertia: 2.0,
        ..Default::default()
    };
    let got = exact_frequencies(&p, 4).unwrap();
    for (g, e) in got.iter().zip([2.07504, 5.70189, 15.61557, 31.5875]) {
        assert!(rel(*g, e) < PRINTED, "{g} vs {e}");
    }
}

#[test]
fn exact_solver_limits() {
    // hub_inertia → ∞: the clamped-free beam, βL = 1.8751, 4.6941, 7.8548, ...
    let clamped = Parameters {
        hub_inertia: 1e12,
        ..Default::default()
    };
    let scale = (14.7917f64 / 0.27126).sqrt() / 25.0;
    let got = exact_frequencies(&clamped, 5).unwrap();
    for (i, g) in got.iter().enumerate() {
        let bl = clamped_free_root(i + 1);
        // J/(rho L³) = 3e10: the hub moves by ~1e-10 relative.
        assert!(rel(*g, bl * bl * scale) < 1e-8, "mode {}: {g}", i + 1);
    }
    assert!(rel(clamped_free_root(1), 1.87510) < PRINTED);
    assert!(rel(clamped_free_root(2), 4.69409) < PRINTED);
    assert!(rel(clamped_free_root(3), 7.85476) < PRINTED);
    assert!(rel(clamped_free_root(4), 10.99554) < PRINTED);
    // Both zero: the pinned-free beam, roots of tan x = tanh x.
    let pinned = exact_frequencies(&Parameters::default(), 6).unwrap();
    for g in pinned {
        let x = (g / scale).sqrt();
        assert!((x.tan() - x.tanh()).abs() < 1e-9, "tan {x} != tanh {x}");
    }
}

#[test]
fn assumed_modes_converge_from_above_and_the_report_says_so() {
    for (tip_mass, hub_inertia) in [(0.0, 0.0), (0.5, 2.0)] {
        let model = AssumedModesModel::new(&Parameters {
            n_modes: 6,
            tip_mass,
            hub_inertia,
            ..Default::default()
        })
        .unwrap();
        let report = FidelityReport::new(&model).unwrap();
        assert_eq!(report.rows.len(), 6);
        for row in &report.rows {
            // Rayleigh-Ritz: an upper bound, up to the 1e-9 accuracy of the root scan.
            assert!(row.relative_error > -1e-9, "{row:?}");
        }
        // The first mode is within 1% at N = 6 even with a payload.
        assert!(report.rows[0].relative_error < 1e-2, "{report}");
        assert!(report.to_string().contains("relative error"));
    }
}

#[test]
fn closed_form_integrals_match_quadrature() {
    let l = 5.0;
    let shapes: Vec<_> = (1..=20).map(|i| ClampedShape::clamped_free(i, l)).collect();
    for (i, s) in shapes.iter().enumerate() {
        let sign = if i % 2 == 0 { 2.0 } else { -2.0 };
        assert!(
            (s.tip_value() - sign).abs() < 1e-12,
            "phi_{}(L) = {}",
            i + 1,
            s.tip_value()
        );
        let int = quad(|x| s.value(x), 0.0, l);
        let mom = quad(|x| x * s.value(x), 0.0, l);
        // Absolute 1e-11: the integrand is O(2) over [0, 5]; the closed form is exact.
        assert!((int - s.integral()).abs() < 1e-11, "∫φ_{}", i + 1);
        assert!((mom - s.first_moment()).abs() < 1e-11, "∫ηφ_{}", i + 1);
        assert!(s.value(0.0).abs() < 1e-13 && s.curvature(l).abs() < 1e-9 * s.beta.powi(2));
        for (j, t) in shapes.iter().enumerate().skip(i) {
            let m = quad(|x| s.value(x) * t.value(x), 0.0, l);
            let k = quad(|x| s.curvature(x) * t.curvature(x), 0.0, l);
            let (m_exact, k_exact) = if i == j {
                (s.norm_squared(), s.curvature_norm_squared())
            } else {
                (0.0, 0.0)
            };
            assert!((m - m_exact).abs() < 1e-10, "∫φ{}φ{} = {m}", i + 1, j + 1);
            // Relative to the larger curvature norm β⁴L (up to 1e5 at mode 20).
            let k_scale = t.curvature_norm_squared().max(1.0);
            assert!(
                (k - k_exact).abs() < 1e-10 * k_scale,
                "∫φ''{}φ''{}",
                i + 1,
                j + 1
            );
        }
    }
}

#[test]
fn mass_matrix_matches_the_energy_integrals() {
    // m_ij = ∫ rho φ_i φ_j + M_t φ_i(L) φ_j(L) for every pair (erratum of eq. 3.8).
    let p = Parameters {
        n_modes: 4,
        tip_mass: 0.7,
        hub_inertia: 0.3,
        ..Default::default()
    };
    let model = AssumedModesModel::new(&p).unwrap();
    let m = model.mass();
    let s = model.shapes();
    let l = p.length;
    for i in 0..4 {
        for j in 0..4 {
            let e = p.rho * quad(|x| s[i].value(x) * s[j].value(x), 0.0, l)
                + p.tip_mass * s[i].value(l) * s[j].value(l);
            assert!((m[(i, j)] - e).abs() < 1e-10, "m[{i}][{j}]");
        }
        let e = p.rho * quad(|x| x * s[i].value(x), 0.0, l) + p.tip_mass * l * s[i].value(l);
        assert!((m[(i, 4)] - e).abs() < 1e-10 && (m[(4, i)] - e).abs() < 1e-10);
        let k = p.ei * quad(|x| s[i].curvature(x).powi(2), 0.0, l);
        assert!(rel(model.stiffness()[(i, i)], k) < 1e-12);
        assert_eq!(model.stiffness()[(i, 4)], 0.0);
    }
    let j = p.rho * l.powi(3) / 3.0 + p.tip_mass * l * l + p.hub_inertia;
    assert!(rel(m[(4, 4)], j) < 1e-15);
}

#[test]
fn modes_are_mass_normalised_with_one_rigid_mode_and_modal_damping() {
    let p = Parameters {
        n_modes: 5,
        tip_mass: 0.2,
        hub_inertia: 0.1,
        ..Default::default()
    };
    let model = AssumedModesModel::new(&p).unwrap();
    let v = model.modes();
    let (m, k, c) = (model.mass(), model.stiffness(), model.damping());
    let vmv = v.transpose() * m * v;
    let vkv = v.transpose() * k * v;
    let vcv = v.transpose() * c * v;
    let w = model.frequencies();
    for i in 0..6 {
        for j in 0..6 {
            let id = if i == j { 1.0 } else { 0.0 };
            assert!((vmv[(i, j)] - id).abs() < 1e-12, "VᵀMV[{i}][{j}]");
            let (wk, ck) = if i == j && i > 0 {
                (w[i - 1] * w[i - 1], 2.0 * p.zeta * w[i - 1])
            } else {
                (0.0, 0.0)
            };
            assert!(
                (vkv[(i, j)] - wk).abs() < 1e-9 * w[4] * w[4],
                "VᵀKV[{i}][{j}]"
            );
            assert!((vcv[(i, j)] - ck).abs() < 1e-12 * w[4], "VᵀCV[{i}][{j}]");
        }
    }
    assert!(w.windows(2).all(|p| p[0] < p[1]));
}
