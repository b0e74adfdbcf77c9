//! The `system` basis: the free system's modes (hub, beam, tip mass) seen
//! from the hub. Its shapes against their boundary conditions, its closed
//! forms against quadrature, its orthogonality, and its frequencies and hub
//! residues against the exact beam (an independent determinant,
//! [`beam::exact_frequencies`]) at every N.

mod common;

use beam::plant::shapes::{Shape, SystemShape};
use beam::{exact_frequencies, AssumedModesModel, Basis, Parameters, MAX_MODES};
use common::quad;

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// The thesis beam with a hub and a tip mass, in the given basis.
fn beam(n_modes: usize, basis: Basis, hub_inertia: f64, tip_mass: f64) -> Parameters {
    Parameters {
        n_modes,
        basis,
        hub_inertia,
        tip_mass,
        ..Parameters::DEFAULT
    }
}

/// (j, μ) of the thesis beam (ρ L³ = 33.9, ρ L = 1.356) with no hub or
/// payload, the 0.5 kg·m² hub, 0.3 kg, both, and a heavy hub and payload.
fn ratios() -> Vec<(f64, f64)> {
    let p = Parameters::DEFAULT;
    let (rl3, rl) = (p.rho * p.length.powi(3), p.rho * p.length);
    vec![
        (0.0, 0.0),
        (0.5 / rl3, 0.0),
        (0.0, 0.3 / rl),
        (0.5 / rl3, 0.3 / rl),
        (100.0, 5.0),
    ]
}

#[test]
fn the_shapes_meet_the_free_systems_boundary_conditions() {
    let l = 5.0;
    for (j, mu) in ratios() {
        for (i, s) in SystemShape::modes(20, l, j, mu).unwrap().iter().enumerate() {
            let (b, sl) = (s.beta, s.hub_slope);
            let y_tip = s.tip_value() + sl * l;
            let scale = y_tip.abs().max(1.0).max(sl.abs() * l);
            let what = format!("j {j} mu {mu} mode {}", i + 1);
            // Clamped in the hub's frame: φ(0) = φ'(0) = 0.
            assert!(s.value(0.0).abs() < 1e-12 * scale, "{what}");
            assert!(s.slope(0.0).abs() < 1e-12 * b * scale, "{what}");
            // The hub's balance, EI Y''(0) + J_h ω² Y'(0) = 0 ⟺
            // Y''(0) + j L³ β⁴ Y'(0) = 0 (Y'' = φ'').
            let hub = s.curvature(0.0) + j * l.powi(3) * b.powi(4) * sl;
            assert!(
                hub.abs() < 1e-12 * b * b * scale * (1.0 + j * (b * l).powi(3)),
                "{what}: {hub}"
            );
            // No moment at the end; the end mass's shear, EI Y'''(L) =
            // −m ω² Y(L) ⟺ Y'''(L) = −μ λ β³ Y(L), Y''' by a central
            // difference of φ'' (1e-7 of β³ is what the difference reaches).
            assert!(s.curvature(l).abs() < 1e-12 * b * b * scale, "{what}");
            let d = 1e-5 * l;
            let third = (s.curvature(l + d) - s.curvature(l - d)) / (2.0 * d);
            let shear = -mu * s.lambda * b.powi(3) * y_tip;
            assert!(
                (third - shear).abs() < 1e-6 * b.powi(3) * scale * (1.0 + mu * s.lambda),
                "{what}: {third} vs {shear}"
            );
            // Scaled to ∫Y² = L (Y = φ + s η), Y(L) ≥ 0.
            let y2 = quad(|x| (s.value(x) + sl * x).powi(2), 0.0, l);
            assert!(rel(y2, l) < 1e-12 && y_tip >= 0.0, "{what}");
        }
    }
}

#[test]
fn the_closed_forms_match_quadrature() {
    let l = 5.0;
    for (j, mu) in ratios() {
        let shapes: Vec<Shape> = SystemShape::modes(20, l, j, mu)
            .unwrap()
            .into_iter()
            .map(Shape::System)
            .collect();
        for s in &shapes {
            let scale = 1.0 + s.tip_value().abs();
            let b4 = s.beta().powi(4);
            let mut checks = vec![
                (
                    "∫φ²",
                    s.norm_squared(),
                    quad(|x| s.value(x).powi(2), 0.0, l),
                    l * scale * scale,
                ),
                (
                    "∫ηφ",
                    s.first_moment(),
                    quad(|x| x * s.value(x), 0.0, l),
                    l * l * scale,
                ),
                ("∫φ", s.integral(), quad(|x| s.value(x), 0.0, l), l * scale),
                (
                    "∫φ''²",
                    s.curvature_norm_squared(),
                    quad(|x| s.curvature(x).powi(2), 0.0, l),
                    b4 * l * scale * scale,
                ),
            ];
            for eta in [0.0, 0.5, 2.3, l] {
                checks.push((
                    "∫(ξ−η)φ beyond η",
                    s.moment_beyond(eta),
                    quad(|x| (x - eta) * s.value(x), eta, l),
                    l * l * scale,
                ));
                checks.push((
                    "∫φ beyond η",
                    s.integral_beyond(eta),
                    quad(|x| s.value(x), eta, l),
                    l * scale,
                ));
            }
            for (what, closed, numeric, size) in checks {
                // The closed forms reach 1e-13 of the integral's size (the
                // first moment, through boundary values at the 20th mode).
                assert!(
                    (closed - numeric).abs() < 1e-12 * size,
                    "j {j} mu {mu} λ {}: {what} {closed} vs {numeric}",
                    s.lambda()
                );
            }
        }
        // The rotating beam's geometric stiffness, N(η) = w₀ + w₂ η².
        let (w0, w2) = (0.5 * l * l + mu * l, -0.5);
        for a in [0, 3, 19] {
            for b in [0, 7, 19] {
                let (sa, sb) = (&shapes[a], &shapes[b]);
                let closed = sa.weighted_slope_product(sb, w0, w2);
                let numeric = quad(|x| (w0 + w2 * x * x) * sa.slope(x) * sb.slope(x), 0.0, l);
                let size = w0
                    * sa.beta()
                    * sb.beta()
                    * l
                    * (1.0 + sa.tip_value().abs())
                    * (1.0 + sb.tip_value().abs());
                assert!(
                    (closed - numeric).abs() < 1e-12 * size,
                    "K_G {a} {b}: {closed} vs {numeric}"
                );
            }
        }
    }
}

#[test]
fn the_modes_are_orthogonal_with_the_systems_mass_and_in_bending() {
    let l = 5.0;
    for (j, mu) in ratios() {
        let shapes = SystemShape::modes(20, l, j, mu).unwrap();
        let y = |s: &SystemShape, x: f64| s.value(x) + s.hub_slope * x;
        // With the mass of hub, beam and end (over ρ): ∫Y_a Y_b + μ L
        // Y_a(L) Y_b(L) + j L³ Y_a'(0) Y_b'(0), and the rigid mode η among them.
        let mass = |a: &SystemShape, b: &dyn Fn(f64) -> f64, b_slope: f64| {
            quad(|x| y(a, x) * b(x), 0.0, l)
                + mu * l * y(a, l) * b(l)
                + j * l.powi(3) * a.hub_slope * b_slope
        };
        for (i, a) in shapes.iter().enumerate() {
            let size = l * (1.0 + mu * l + j * l.powi(3) * a.hub_slope.powi(2)).max(1.0);
            // 1.3e-12 is reached (a heavy hub and payload, mode 11).
            let rigid = mass(a, &|x| x, 1.0) / (size * l);
            assert!(
                rigid.abs() < 3e-12,
                "j {j} mu {mu} mode {} against the rigid mode: {rigid}",
                i + 1
            );
            for (k, b) in shapes.iter().enumerate().take(i) {
                let m = mass(a, &|x| y(b, x), b.hub_slope) / size;
                let bending = quad(|x| a.curvature(x) * b.curvature(x), 0.0, l)
                    / (l * a.beta.powi(2) * b.beta.powi(2));
                assert!(
                    m.abs() < 1e-12 && bending.abs() < 1e-11,
                    "j {j} mu {mu} {i} {k}: {m} {bending}"
                );
            }
        }
    }
}

/// The residue of θ/τ of each flexible mode, V_θk² with V mass-normalised:
/// how strongly the hub torque drives it and the hub sees it.
fn hub_residues(m: &AssumedModesModel) -> Vec<f64> {
    let n = m.n_modes();
    (1..=n).map(|k| m.modes()[(n, k)].powi(2)).collect()
}

/// λ = βL of the first 20 roots of the free system's frequency equation,
/// (hub kg·m², tip kg) of the thesis beam: the 4×4 boundary determinant in
/// cos, sin, cosh, sinh at 60 digits (mpmath), its sign changes on a 0.01
/// grid refined by mpmath's findroot (`beam/tests/data/system_roots.py`).
// mpmath's 17 significant digits, rounded to the nearest double by the compiler.
#[allow(clippy::excessive_precision)]
const MPMATH_ROOTS: [(f64, f64, [f64; 20]); 3] = [
    (
        0.5,
        0.3,
        [
            3.2306806277213485,
            5.0546876199951618,
            7.4872455745797051,
            10.449285938093938,
            13.522221296917653,
            16.627446076417273,
            19.746199800324418,
            22.871948918023407,
            26.001824785033336,
            29.134360033995189,
            32.268720059941744,
            35.404391998764763,
            38.541041704450147,
            41.678441293958501,
            44.816429559067397,
            47.954888987527080,
            51.093731749932957,
            54.232890796366479,
            57.372314000540505,
            60.511960192873486,
        ],
    ),
    (
        0.0,
        0.3,
        [
            3.5144552583206778,
            6.5347537905298600,
            9.6129099103842756,
            12.716174575979488,
            15.832258680675503,
            18.955701408691701,
            22.083738720355457,
            25.214830149108499,
            28.348051963826504,
            31.482817632496448,
            34.618737251664246,
            37.755541714717834,
            40.893039388846452,
            44.031090155788321,
            47.169589218508515,
            50.308456646451194,
            53.447630422081891,
            56.587061694560837,
            59.726711465098045,
            62.866548224738143,
        ],
    ),
    (
        0.5,
        0.0,
        [
            3.5191030912526701,
            5.3640073851579285,
            8.0058667318202472,
            11.048436946106190,
            14.161624958582446,
            17.292048600906346,
            20.428370578314213,
            23.567152726685700,
            26.707110218511760,
            29.847687038640584,
            32.988615442246148,
            36.129755492511273,
            39.271029143244675,
            42.412390503013013,
            45.553811375809353,
            48.695273782913670,
            51.836765890293006,
            54.978279690994428,
            58.119809635319633,
            61.261351793999969,
        ],
    ),
];

#[test]
fn the_roots_are_the_frequency_equations_to_the_last_bits() {
    let p = Parameters::DEFAULT;
    for (hub, tip, expected) in MPMATH_ROOTS {
        let (j, mu) = (hub / (p.rho * p.length.powi(3)), tip / (p.rho * p.length));
        let roots = beam::plant::shapes::system_roots(20, j, mu).unwrap();
        for (k, (r, e)) in roots.iter().zip(expected).enumerate() {
            // 4e-16 is reached: the bisection's last bit.
            assert!(
                rel(*r, e) < 2e-15,
                "hub {hub} tip {tip} root {}: {r} vs {e}",
                k + 1
            );
        }
    }
}

#[test]
fn every_retained_frequency_and_hub_residue_is_exact_at_any_n() {
    let p = Parameters::DEFAULT;
    let scale = (p.ei / p.rho).sqrt() / p.length.powi(2);
    for (hub, tip, roots) in MPMATH_ROOTS.into_iter().chain([(0.0, 0.0, [0.0; 20])]) {
        let exact: Vec<f64> = if tip == 0.0 && hub == 0.0 {
            exact_frequencies(&beam(MAX_MODES, Basis::System, hub, tip), MAX_MODES).unwrap()
        } else {
            roots.iter().map(|x| x * x * scale).collect()
        };
        let full = AssumedModesModel::new(&beam(MAX_MODES, Basis::System, hub, tip)).unwrap();
        let full_residues = hub_residues(&full);
        for n in 1..=MAX_MODES {
            let m = AssumedModesModel::new(&beam(n, Basis::System, hub, tip)).unwrap();
            for (k, (w, e)) in m.frequencies().iter().zip(&exact).enumerate() {
                // The Ritz solution on the exact modes' span: 8e-13 is
                // reached (the eigen-solution of M and K at the 20th mode).
                assert!(
                    rel(*w, *e) < 2e-12,
                    "hub {hub} tip {tip} N {n} mode {}: {w} vs {e}",
                    k + 1
                );
            }
            // Truncation drops modes and moves none: the residues at N are
            // those at 20 (9e-12 relative is reached, at the top modes).
            for (k, (r, f)) in hub_residues(&m).iter().zip(&full_residues).enumerate() {
                assert!(
                    rel(*r, *f) < 3e-11,
                    "hub {hub} tip {tip} N {n} residue {}: {r} vs {f}",
                    k + 1
                );
            }
        }
        // The residue is the free system's own, s_k² / m_k with the
        // modal mass m_k = ρ ∫Y² + m Y(L)² + J_h s_k².
        let (j, mu) = (hub / (p.rho * p.length.powi(3)), tip / (p.rho * p.length));
        for (k, s) in SystemShape::modes(MAX_MODES, p.length, j, mu)
            .unwrap()
            .iter()
            .enumerate()
        {
            let y_tip = s.tip_value() + s.hub_slope * p.length;
            let modal = p.rho * p.length + tip * y_tip * y_tip + hub * s.hub_slope.powi(2);
            let exact = s.hub_slope.powi(2) / modal;
            assert!(
                rel(full_residues[k], exact) < 1e-10,
                "hub {hub} tip {tip} mode {}",
                k + 1
            );
        }
    }
}

#[test]
fn the_clamped_bases_converge_to_the_system_basis() {
    // A Ritz solution of 20 clamped-payload modes is converged in its low
    // modes (an independent check of the system basis's roots and shapes):
    // the first three frequencies within 5.3e-8 and residues within 3.1e-7
    // are reached (the spec's 3e-6 without a hub).
    for hub in [0.0, 0.5] {
        for tip in [0.0, 0.3] {
            let system = AssumedModesModel::new(&beam(4, Basis::System, hub, tip)).unwrap();
            let clamped =
                AssumedModesModel::new(&beam(MAX_MODES, Basis::ClampedPayload, hub, tip)).unwrap();
            let (rs, rc) = (hub_residues(&system), hub_residues(&clamped));
            for k in 0..3 {
                let (ws, wc) = (system.frequencies()[k], clamped.frequencies()[k]);
                assert!(
                    wc >= ws * (1.0 - 1e-12) && rel(wc, ws) < 1e-7,
                    "hub {hub} tip {tip} mode {}: {wc} vs {ws}",
                    k + 1
                );
                assert!(
                    rel(rc[k], rs[k]) < 5e-7,
                    "hub {hub} tip {tip} residue {}: {} vs {}",
                    k + 1,
                    rc[k],
                    rs[k]
                );
            }
            // Without a hub the clamped basis's top mode is an artefact, far
            // above the system's 20th frequency (75 % without a payload, the
            // spec's figure); a hub of 0.5 kg·m² holds the root of the high
            // modes nearly still and the clamped top mode is within 1.4e-9.
            let exact = AssumedModesModel::new(&beam(MAX_MODES, Basis::System, hub, tip)).unwrap();
            let top = clamped.frequencies()[19] / exact.frequencies()[19] - 1.0;
            if hub == 0.0 {
                assert!(top > 0.7, "hub {hub} tip {tip}: {top}");
            } else {
                assert!((0.0..1e-8).contains(&top), "hub {hub} tip {tip}: {top}");
            }
        }
    }
}

#[test]
fn the_system_basis_without_hub_or_payload_is_the_pinned_free_beam() {
    // tan λ = tanh λ: the pinned-free beam (mpmath's findroot at 30 digits).
    let shapes = SystemShape::modes(3, 5.0, 0.0, 0.0).unwrap();
    let expected = [
        3.926_602_312_047_919,
        7.068_582_745_628_732,
        10.210_176_122_813_031,
    ];
    for (s, e) in shapes.iter().zip(expected) {
        assert!(rel(s.lambda, e) < 1e-15, "{} vs {e}", s.lambda);
    }
}
