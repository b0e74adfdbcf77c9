//! Transfer functions b(s)/a(s) from the model matrices: value, poles, zeros.

use beam::{transfer_function, AssumedModesModel, Output, Parameters, StateSpace};
use nalgebra::{Complex, DMatrix};

/// cᵀ (M s² + C s + K)⁻¹ e_{N+1}, straight from the second-order equations.
fn second_order_response(model: &AssumedModesModel, c: &[f64], s: Complex<f64>) -> Complex<f64> {
    let n = model.n_modes() + 1;
    let (m, cd, k) = (model.mass(), model.damping(), model.stiffness());
    let z = DMatrix::from_fn(n, n, |i, j| s * s * m[(i, j)] + s * cd[(i, j)] + k[(i, j)]);
    let mut e = nalgebra::DVector::zeros(n);
    e[n - 1] = Complex::new(1.0, 0.0);
    let q = z.lu().solve(&e).unwrap();
    c.iter().zip(q.iter()).map(|(ci, qi)| qi * *ci).sum()
}

fn setup(n: usize, tip_mass: f64) -> (AssumedModesModel, StateSpace) {
    let model = AssumedModesModel::new(&Parameters {
        n_modes: n,
        tip_mass,
        ..Default::default()
    })
    .unwrap();
    let open = StateSpace::open_loop(&model);
    (model, open)
}

#[test]
fn tip_and_hub_transfer_functions_match_the_equations_of_motion() {
    for (n, tip_mass) in [(2, 0.0), (6, 0.0), (4, 0.5)] {
        let (model, open) = setup(n, tip_mass);
        let c_tip: Vec<f64> = model.tip_position_vector().iter().copied().collect();
        let mut c_hub = vec![0.0; n + 1];
        c_hub[n] = 1.0;
        for (output, c) in [(Output::TipPosition, c_tip), (Output::Theta, c_hub)] {
            let tf = transfer_function(&model, &open, output).unwrap();
            assert_eq!(tf.denominator.degree(), 2 * n + 2);
            assert_eq!(tf.numerator.degree(), 2 * n, "b(s) has degree 2N");
            assert_eq!(tf.denominator.coeffs()[0], 1.0, "a(s) is monic");
            for s in [
                Complex::new(0.1, 2.0),
                Complex::new(-1.0, 9.0),
                Complex::new(3.0, 0.5),
            ] {
                let expected = second_order_response(&model, &c, s);
                let got = tf.eval(s);
                assert!(
                    (got - expected).norm() < 1e-10 * expected.norm(),
                    "{output:?} N={n}"
                );
            }
            // Every pole is a root of a(s), every zero a root of b(s).
            let a_scale: f64 = tf.denominator.coeffs().iter().map(|c| c.abs()).sum();
            for p in &tf.poles {
                let mag: f64 = tf
                    .denominator
                    .coeffs()
                    .iter()
                    .rev()
                    .enumerate()
                    .map(|(k, c)| c.abs() * p.norm().powi(k as i32))
                    .sum();
                assert!(tf.denominator.eval(*p).norm() < 1e-12 * mag.max(a_scale));
            }
            assert_eq!(tf.zeros.len(), 2 * n);
            for z in &tf.zeros {
                let mag: f64 = tf
                    .numerator
                    .coeffs()
                    .iter()
                    .rev()
                    .enumerate()
                    .map(|(k, c)| c.abs() * z.norm().powi(k as i32))
                    .sum();
                assert!(
                    tf.numerator.eval(*z).norm() < 1e-9 * mag,
                    "{output:?} zero {z}"
                );
            }
        }
    }
}

#[test]
fn tip_is_non_minimum_phase_hub_zeros_interlace() {
    let (model, open) = setup(3, 0.0);
    let tip = transfer_function(&model, &open, Output::TipPosition).unwrap();
    let real: Vec<f64> = tip
        .zeros
        .iter()
        .filter(|z| z.im == 0.0)
        .map(|z| z.re)
        .collect();
    assert!(
        real.iter().any(|&r| r > 0.0),
        "a right-half-plane zero: {:?}",
        tip.zeros
    );
    assert!(real.iter().any(|&r| r < 0.0));
    // The real pair is ±z up to the light structural damping.
    let pos = real
        .iter()
        .copied()
        .filter(|&r| r > 0.0)
        .fold(f64::INFINITY, f64::min);
    let neg = real
        .iter()
        .copied()
        .filter(|&r| r < 0.0)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!((pos + neg).abs() < 0.05 * pos, "±z pair: {pos}, {neg}");

    // Hub angle: zeros on (near) the imaginary axis, between consecutive poles.
    let hub = transfer_function(&model, &open, Output::Theta).unwrap();
    let mut zero_freqs: Vec<f64> = hub
        .zeros
        .iter()
        .filter(|z| z.im > 0.0)
        .map(|z| z.norm())
        .collect();
    zero_freqs.sort_by(f64::total_cmp);
    let w = model.frequencies();
    assert_eq!(zero_freqs.len(), 3);
    for z in &hub.zeros {
        assert!(
            z.re < 0.0 && z.re.abs() < 0.02 * z.norm(),
            "lightly damped: {z}"
        );
    }
    assert!(zero_freqs[0] < w[0] && w[0] < zero_freqs[1] && zero_freqs[1] < w[1]);
    assert!(w[1] < zero_freqs[2] && zero_freqs[2] < w[2]);
}

#[test]
fn zeros_of_unsupported_outputs_are_refused() {
    let (model, open) = setup(2, 0.0);
    let err = transfer_function(&model, &open, Output::Tau).unwrap_err();
    assert!(err.to_string().contains("Tau"));
}
