//! Pole placement: closed-loop eigenvalues for every N, the thesis's canonical
//! gains, and the invariance of the transfer-function numerator under feedback.

use beam::{place_poles, transfer_function, BeamSystem, Output, Parameters, StateSpace};
use nalgebra::{Complex, DMatrix, DVector};

/// Largest relative distance from each requested pole to the nearest eigenvalue
/// of A − B K, and the converse (so no pole is matched twice by a cluster).
fn worst_pole_error(a: &DMatrix<f64>, desired: &[Complex<f64>]) -> f64 {
    let eig: Vec<Complex<f64>> = a.clone().complex_eigenvalues().iter().copied().collect();
    let nearest = |z: &Complex<f64>, set: &[Complex<f64>]| {
        set.iter()
            .map(|e| (e - z).norm() / z.norm())
            .fold(f64::INFINITY, f64::min)
    };
    let forward = desired.iter().map(|d| nearest(d, &eig)).fold(0.0, f64::max);
    let backward = eig.iter().map(|e| nearest(e, desired)).fold(0.0, f64::max);
    forward.max(backward)
}

#[test]
fn closed_loop_poles_for_every_n_with_and_without_tip_mass() {
    for (tip_mass, hub_inertia) in [(0.0, 0.0), (0.5, 2.0), (2.0, 0.0)] {
        for n in 1..=20 {
            let p = Parameters {
                n_modes: n,
                tip_mass,
                hub_inertia,
                control_enabled: true,
                ..Default::default()
            };
            let sys = BeamSystem::new(&p).unwrap();
            let placement = sys.control().unwrap();
            assert_eq!(placement.desired_poles.len(), 2 * n + 2);
            let err = worst_pole_error(&sys.system().a, &placement.desired_poles);
            // The requirement: within 1e-6 relative, for every N up to 20.
            assert!(
                err < 1e-6,
                "N = {n}, tip {tip_mass}, hub {hub_inertia}: {err:e}"
            );
        }
    }
}

#[test]
fn requested_poles_follow_the_spec() {
    let p = Parameters {
        n_modes: 3,
        zeta_c: 0.4,
        omega_r: 1.5,
        control_enabled: true,
        ..Default::default()
    };
    let sys = BeamSystem::new(&p).unwrap();
    let w = sys.model().frequencies();
    let pl = sys.control().unwrap();
    let pair = |z: Complex<f64>| (z.norm(), -z.re / z.norm());
    let (wr, zr) = pair(pl.desired_poles[0]);
    assert!((wr - 1.5).abs() < 1e-14 && (zr - 0.4).abs() < 1e-14);
    for (k, &w_k) in w.iter().enumerate() {
        let (wk, zk) = pair(pl.desired_poles[2 + 2 * k]);
        assert!((wk - w_k).abs() < 1e-12 * w_k && (zk - 0.4).abs() < 1e-14);
        assert_eq!(
            pl.desired_poles[3 + 2 * k],
            pl.desired_poles[2 + 2 * k].conj()
        );
    }
}

#[test]
fn physical_gains_are_the_same_law() {
    // τ = u − K_phys (q, q̇) must give the same closed loop as the modal gains.
    let p = Parameters {
        n_modes: 4,
        tip_mass: 0.3,
        control_enabled: true,
        ..Default::default()
    };
    let sys = BeamSystem::new(&p).unwrap();
    let model = sys.model();
    let t = beam::plant::state_space::physical_from_modal(model);
    let pl = sys.control().unwrap();
    let x = DVector::from_fn(10, |i, _| (i as f64 * 0.37).sin());
    let modal = pl.modal_gains.dot(&x);
    let physical = pl.physical_gains.dot(&(&t * &x));
    assert!((modal - physical).abs() < 1e-10 * modal.abs().max(1.0));
}

#[test]
fn canonical_gains_are_the_characteristic_polynomial_difference() {
    let p = Parameters {
        control_enabled: true,
        ..Default::default()
    };
    let sys = BeamSystem::new(&p).unwrap();
    let pl = sys.control().unwrap();
    let w = sys.model().frequencies();
    let (z, zc, wr) = (p.zeta, p.zeta_c, p.omega_r);
    // Thesis eq. 6.19 and 6.23 with ω₃ → the rigid pair (ω_r, ζ_c):
    let a1 = 2.0 * z * (w[0] + w[1]);
    let k1 = -a1 + 2.0 * zc * (w[0] + w[1] + wr);
    let k6 = wr * wr * w[0] * w[0] * w[1] * w[1];
    let k5 = 2.0
        * zc
        * (w[0] * w[0] * w[1] * w[1] * wr
            + w[1] * w[1] * wr * wr * w[0]
            + w[0] * w[0] * wr * wr * w[1]);
    let k = &pl.canonical_gains;
    assert_eq!(k.len(), 6);
    assert!((k[0] - k1).abs() < 1e-12 * k1.abs());
    assert!((k[4] - k5).abs() < 1e-12 * k5.abs());
    assert!((k[5] - k6).abs() < 1e-12 * k6.abs());
    // The companion form F − G K has exactly the requested poles.
    let n = 6;
    let a = pl.open_loop_polynomial.coeffs();
    let mut f = DMatrix::zeros(n, n);
    for i in 0..n {
        f[(0, i)] = -a[i + 1] - k[i];
        if i + 1 < n {
            f[(i + 1, i)] = 1.0;
        }
    }
    assert!(worst_pole_error(&f, &pl.desired_poles) < 1e-9);
}

/// C (sI − A)⁻¹ B + D at a complex point.
fn frequency_response(sys: &StateSpace, output: Output, s: Complex<f64>) -> Complex<f64> {
    let n = sys.order();
    let m = DMatrix::from_fn(n, n, |i, j| {
        let id = if i == j { s } else { Complex::new(0.0, 0.0) };
        id - Complex::new(sys.a[(i, j)], 0.0)
    });
    let b = sys.b.map(|v| Complex::new(v, 0.0));
    let x = m.lu().solve(&b).unwrap();
    let c = sys.c.row(output.index()).map(|v| Complex::new(v, 0.0));
    (c * x)[0] + sys.d[output.index()]
}

#[test]
fn feedback_keeps_the_zeros_and_moves_the_poles() {
    // State feedback leaves b(s) unchanged: closed-loop tip response = b(s)/a'(s).
    for n in [2, 5] {
        let p = Parameters {
            n_modes: n,
            control_enabled: true,
            ..Default::default()
        };
        let sys = BeamSystem::new(&p).unwrap();
        let tf = transfer_function(sys.model(), sys.open_loop(), Output::TipPosition).unwrap();
        let a_cl = &sys.control().unwrap().closed_loop_polynomial;
        for s in [
            Complex::new(0.3, 1.1),
            Complex::new(-0.5, 7.0),
            Complex::new(2.0, 0.0),
        ] {
            let expected = tf.numerator.eval(s) / a_cl.eval(s);
            let got = frequency_response(sys.system(), Output::TipPosition, s);
            assert!(
                (got - expected).norm() < 1e-9 * expected.norm(),
                "N = {n}, s = {s}"
            );
        }
    }
}

#[test]
fn placement_reports_uncontrollable_never() {
    // Every flexible mode of a hub-driven beam is controllable; the check exists
    // for degenerate inputs. A hub that is nearly clamped (huge inertia) still is.
    let p = Parameters {
        n_modes: 3,
        hub_inertia: 1e6,
        control_enabled: true,
        ..Default::default()
    };
    let model = beam::AssumedModesModel::new(&p).unwrap();
    let open = StateSpace::open_loop(&model);
    let pl = place_poles(&model, &open).unwrap();
    let closed = open.with_feedback(&pl.modal_gains);
    assert!(worst_pole_error(&closed.a, &pl.desired_poles) < 1e-6);
}
