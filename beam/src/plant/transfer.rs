//! Transfer functions from the joint torque to the tip and hub outputs
//! (thesis eq. 4.16–4.22 and 6.1, generalised to N modes).

use nalgebra::{Complex, DMatrix, DVector};

use crate::plant::assumed_modes::AssumedModesModel;
use crate::plant::state_space::{Output, StateSpace};
use crate::ModelError;

/// A real polynomial, coefficients in descending powers (as the thesis and numpy write them).
#[derive(Debug, Clone, PartialEq)]
pub struct Polynomial {
    coeffs: Vec<f64>,
}

impl Polynomial {
    /// From coefficients in descending powers; leading zeros are kept as given.
    pub fn new(coeffs: Vec<f64>) -> Self {
        assert!(
            !coeffs.is_empty(),
            "a polynomial needs at least one coefficient"
        );
        Polynomial { coeffs }
    }

    /// Coefficients in descending powers.
    pub fn coeffs(&self) -> &[f64] {
        &self.coeffs
    }

    /// Degree as stored (number of coefficients − 1).
    pub fn degree(&self) -> usize {
        self.coeffs.len() - 1
    }

    /// Product of two polynomials.
    pub fn mul(&self, other: &Polynomial) -> Polynomial {
        let mut out = vec![0.0; self.coeffs.len() + other.coeffs.len() - 1];
        for (i, a) in self.coeffs.iter().enumerate() {
            for (j, b) in other.coeffs.iter().enumerate() {
                out[i + j] += a * b;
            }
        }
        Polynomial { coeffs: out }
    }

    /// Sum, aligned at the constant term.
    pub fn add(&self, other: &Polynomial) -> Polynomial {
        let n = self.coeffs.len().max(other.coeffs.len());
        let mut out = vec![0.0; n];
        for c in [&self.coeffs, &other.coeffs] {
            // Descending powers: align the last (constant) coefficients.
            for (o, v) in out[n - c.len()..].iter_mut().zip(c) {
                *o += v;
            }
        }
        Polynomial { coeffs: out }
    }

    /// Without leading coefficients that are exactly zero (a zero polynomial keeps one).
    pub fn trimmed(&self) -> Polynomial {
        let first = self
            .coeffs
            .iter()
            .position(|&c| c != 0.0)
            .unwrap_or(self.coeffs.len() - 1);
        Polynomial {
            coeffs: self.coeffs[first..].to_vec(),
        }
    }

    /// Multiplied by a scalar.
    pub fn scale(&self, factor: f64) -> Polynomial {
        Polynomial {
            coeffs: self.coeffs.iter().map(|c| c * factor).collect(),
        }
    }

    /// Value at a complex point (Horner).
    pub fn eval(&self, s: Complex<f64>) -> Complex<f64> {
        self.coeffs
            .iter()
            .fold(Complex::new(0.0, 0.0), |acc, &c| acc * s + c)
    }
}

/// b(s)/a(s) with its poles and zeros.
#[derive(Debug, Clone)]
pub struct TransferFunction {
    /// b(s), degree ≤ 2N.
    pub numerator: Polynomial,
    /// a(s) = s² Π (s² + 2ζω_k s + ω_k²), monic, degree 2N + 2.
    pub denominator: Polynomial,
    /// Roots of a(s).
    pub poles: Vec<Complex<f64>>,
    /// Roots of b(s), from the constrained second-order eigenproblem.
    pub zeros: Vec<Complex<f64>>,
}

impl TransferFunction {
    /// H(s) = b(s)/a(s).
    pub fn eval(&self, s: Complex<f64>) -> Complex<f64> {
        self.numerator.eval(s) / self.denominator.eval(s)
    }
}

/// The open-loop transfer function from τ to a position output: `TipPosition`,
/// `TipDeflection` or `Theta`.
///
/// b(s) comes from the modal residues, (c₀ + c₁s) b₀ Π d_k + s² Σ_k (c_{a,k} ω_k + c_{b,k} s) b_k Π_{j≠k} d_j
/// with d_k = s² + 2ζω_k s + ω_k²; the zeros are the eigenvalues of the
/// motion with the output held at zero: (Ms² + Cs + K) q = e τ with cᵀ q = 0,
/// projected onto the null space of cᵀ and onto the rows free of τ.
pub fn transfer_function(
    model: &AssumedModesModel,
    open: &StateSpace,
    output: Output,
) -> Result<TransferFunction, ModelError> {
    let c_q = output_vector(model, output)?;
    let omega = model.frequencies();
    let zeta = model.params().zeta;
    let row = open.c.row(output.index());
    let d: Vec<Polynomial> = omega
        .iter()
        .map(|&w| Polynomial::new(vec![1.0, 2.0 * zeta * w, w * w]))
        .collect();
    let product_except = |skip: Option<usize>| {
        d.iter()
            .enumerate()
            .filter(|(j, _)| Some(*j) != skip)
            .fold(Polynomial::new(vec![1.0]), |acc, (_, p)| acc.mul(p))
    };
    let s2 = Polynomial::new(vec![1.0, 0.0, 0.0]);

    let mut numerator =
        Polynomial::new(vec![row[1] * open.b[1], row[0] * open.b[1]]).mul(&product_except(None));
    for (k, &w) in omega.iter().enumerate() {
        let (ia, ib) = (2 * k + 2, 2 * k + 3);
        let term = Polynomial::new(vec![row[ib] * open.b[ib], row[ia] * w * open.b[ib]]);
        numerator = numerator.add(&s2.mul(&term).mul(&product_except(Some(k))));
    }
    let numerator = numerator.trimmed();
    let denominator = s2.mul(&product_except(None));

    let mut poles = vec![Complex::new(0.0, 0.0); 2];
    for &w in omega {
        let pole = Complex::new(-zeta * w, w * (1.0 - zeta * zeta).sqrt());
        poles.extend([pole, pole.conj()]);
    }
    let zeros = constrained_zeros(model, &c_q)?;
    Ok(TransferFunction {
        numerator,
        denominator,
        poles,
        zeros,
    })
}

/// c with y = cᵀ q for the position outputs.
fn output_vector(model: &AssumedModesModel, output: Output) -> Result<DVector<f64>, ModelError> {
    let n = model.n_modes();
    match output {
        Output::TipPosition => Ok(model.tip_position_vector()),
        Output::TipDeflection => {
            let mut c = model.tip_position_vector();
            c[n] = 0.0;
            Ok(c)
        }
        Output::Theta => {
            let mut c = DVector::zeros(n + 1);
            c[n] = 1.0;
            Ok(c)
        }
        other => Err(ModelError::Unsupported(format!(
            "transfer function zeros are defined for tip position, tip deflection and theta, not {other:?}"
        ))),
    }
}

/// Zeros of cᵀ (Ms² + Cs + K)⁻¹ e_{N+1}.
fn constrained_zeros(
    model: &AssumedModesModel,
    c: &DVector<f64>,
) -> Result<Vec<Complex<f64>>, ModelError> {
    let nq = c.len();
    let n = nq - 1;
    // Basis Z of {q : cᵀq = 0}: eliminate the largest component of c.
    let j = c.iamax();
    let mut z = DMatrix::zeros(nq, n);
    for (col, i) in (0..nq).filter(|&i| i != j).enumerate() {
        z[(i, col)] = 1.0;
        z[(j, col)] = -c[i] / c[j];
    }
    // Rows 0..N do not see the torque (it enters the θ row only).
    let project = |m: &DMatrix<f64>| m.rows(0, n) * &z;
    let (mm, cc, kk) = (
        project(model.mass()),
        project(model.damping()),
        project(model.stiffness()),
    );
    let lu = mm.lu();
    let m_inv_k = lu
        .solve(&kk)
        .ok_or_else(|| ModelError::Numerical("constrained mass matrix is singular".into()))?;
    let m_inv_c = lu
        .solve(&cc)
        .ok_or_else(|| ModelError::Numerical("constrained mass matrix is singular".into()))?;
    let mut companion = DMatrix::zeros(2 * n, 2 * n);
    companion
        .view_mut((0, n), (n, n))
        .copy_from(&DMatrix::identity(n, n));
    companion.view_mut((n, 0), (n, n)).copy_from(&(-m_inv_k));
    companion.view_mut((n, n), (n, n)).copy_from(&(-m_inv_c));
    let mut zeros: Vec<Complex<f64>> = companion.complex_eigenvalues().iter().copied().collect();
    zeros.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    Ok(zeros)
}
