//! Robust pole placement for systems with several inputs (the observer's
//! dual problem, one "input" per sensor), after Kautsky, Nichols and Van
//! Dooren ("Robust pole assignment in linear state feedback", Int. J.
//! Control 41, 1985) with the update of complex pairs of Tits and Yang
//! ("Globally convergent algorithms for robust pole assignment by state
//! feedback", IEEE TAC 41, 1996).
//!
//! With several inputs the gain that places the poles is not unique; the
//! method picks the closed-loop eigenvectors, each in the subspace its pole
//! allows, so that their matrix X has the largest determinant it can (its
//! columns as nearly orthogonal as possible), which makes the placed poles as
//! insensitive as the system permits. With one input it is the unique gain.
//! X is real: a complex pair contributes the real and imaginary parts of its
//! eigenvector.

use nalgebra::{Complex, DMatrix, DVector};

use crate::ModelError;

type C64 = Complex<f64>;

/// Sweeps of the eigenvector updates; each costs O(n⁴) for n states (n ≤ 42
/// here: a few milliseconds at most).
const MAX_SWEEPS: usize = 100;

/// A pole to place: real (one column of X) or a conjugate pair (two).
enum Slot {
    Real { column: usize, space: DMatrix<f64> },
    Pair { column: usize, space: DMatrix<C64> },
}

/// K with eig(A − B K) = `poles` (a set closed under conjugation, each pair
/// as (p, conj p) one after the other; real poles alone).
pub fn robust_place(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    poles: &[C64],
) -> Result<DMatrix<f64>, ModelError> {
    let n = a.nrows();
    let m = b.ncols();
    if a.ncols() != n || b.nrows() != n || poles.len() != n || m == 0 || m > n {
        return Err(ModelError::Numerical(format!(
            "pole placement needs A n×n, B n×m (1 ≤ m ≤ n) and n poles (A {}×{}, B {}×{}, {} poles)",
            a.nrows(),
            a.ncols(),
            b.nrows(),
            b.ncols(),
            poles.len()
        )));
    }
    let slots = slots(a, b, poles)?;

    // Start from the first direction each subspace allows.
    let mut x = DMatrix::<f64>::zeros(n, n);
    for slot in &slots {
        match slot {
            Slot::Real { column, space } => x.set_column(*column, &space.column(0)),
            Slot::Pair { column, space } => set_pair(&mut x, *column, &space.column(0).into()),
        }
    }
    let mut previous = log_abs_det(&x);
    for _sweep in 0..MAX_SWEEPS {
        for slot in &slots {
            update(&mut x, slot);
        }
        let now = log_abs_det(&x);
        if !now.is_finite() {
            return Err(ModelError::Numerical(
                "the closed-loop eigenvectors became dependent".into(),
            ));
        }
        if (now - previous).abs() <= 1e-10 * now.abs().max(1.0) {
            break;
        }
        previous = now;
    }

    // A − B K = X Λ X⁻¹ with Λ real block-diagonal; B K = A − X Λ X⁻¹.
    let mut lambda = DMatrix::<f64>::zeros(n, n);
    for slot in &slots {
        match slot {
            Slot::Real { column, .. } => lambda[(*column, *column)] = poles[*column].re,
            Slot::Pair { column, .. } => {
                // A (x_r, x_i) = (x_r, x_i) [[a, b], [−b, a]] for A x = (a + ib) x.
                let (j, p) = (*column, poles[*column]);
                lambda[(j, j)] = p.re;
                lambda[(j, j + 1)] = p.im;
                lambda[(j + 1, j)] = -p.im;
                lambda[(j + 1, j + 1)] = p.re;
            }
        }
    }
    let lu = x.transpose().lu();
    // X Λ X⁻¹ = (X⁻ᵀ Λᵀ Xᵀ)ᵀ, solved rather than inverted.
    let right = lu
        .solve(&(lambda.transpose() * x.transpose()))
        .ok_or_else(|| {
            ModelError::Numerical("the closed-loop eigenvectors are dependent".into())
        })?;
    let target = a - right.transpose();
    // Least squares through the QR factors of B (exact up to round-off).
    let qr = b.clone().qr();
    qr.r()
        .solve_upper_triangular(&(qr.q().transpose() * target))
        .ok_or_else(|| ModelError::Numerical("the input matrix has dependent columns".into()))
}

/// The slots of `poles`, each with the subspace its eigenvector may lie in:
/// (A − p I) x = B w, so x ∈ range((A − p I)⁻¹ B).
fn slots(a: &DMatrix<f64>, b: &DMatrix<f64>, poles: &[C64]) -> Result<Vec<Slot>, ModelError> {
    let n = a.nrows();
    let mut slots = Vec::new();
    let mut j = 0;
    while j < n {
        let p = poles[j];
        let scale = p.norm().max(1e-300);
        let subspace = |p: C64| -> Result<DMatrix<C64>, ModelError> {
            let shifted = a.map(|x| C64::new(x, 0.0)) - DMatrix::from_diagonal_element(n, n, p);
            let basis = shifted
                .lu()
                .solve(&b.map(|x| C64::new(x, 0.0)))
                .filter(|m| m.iter().all(|z| z.re.is_finite() && z.im.is_finite()))
                .ok_or_else(|| {
                    ModelError::Numerical(format!(
                        "the requested pole {p} is an eigenvalue of the open loop"
                    ))
                })?;
            orthonormal_basis(&basis, p)
        };
        if p.im.abs() <= 1e-14 * scale {
            let space = subspace(C64::new(p.re, 0.0))?.map(|z| z.re);
            slots.push(Slot::Real { column: j, space });
            j += 1;
        } else {
            match poles.get(j + 1) {
                Some(q) if (q - p.conj()).norm() <= 1e-12 * scale => {}
                _ => {
                    return Err(ModelError::Numerical(format!(
                        "pole {p} is not followed by its conjugate"
                    )))
                }
            }
            slots.push(Slot::Pair {
                column: j,
                space: subspace(p)?,
            });
            j += 2;
        }
    }
    Ok(slots)
}

/// Columns j, j + 1 of X: the real and imaginary parts of `v`, scaled so
/// that |v| = 1.
fn set_pair(x: &mut DMatrix<f64>, j: usize, v: &DVector<C64>) {
    let norm = v.norm();
    let v = v / C64::new(norm, 0.0);
    x.set_column(j, &v.map(|z| z.re));
    x.set_column(j + 1, &v.map(|z| z.im));
}

/// One update of the slot's columns: the direction(s) its subspace allows
/// that maximize |det X| with the other columns held.
fn update(x: &mut DMatrix<f64>, slot: &Slot) {
    let n = x.nrows();
    let (j, width) = match slot {
        Slot::Real { column, .. } => (*column, 1),
        Slot::Pair { column, .. } => (*column, 2),
    };
    // The rows j.. of X⁻¹ span the complement of the other columns.
    let Some(inverse) = x.clone().try_inverse() else {
        return;
    };
    let mut q = DMatrix::<f64>::zeros(n, width);
    for k in 0..width {
        let mut v = inverse.row(j + k).transpose();
        for i in 0..k {
            let proj = q.column(i).dot(&v);
            v -= q.column(i) * proj;
        }
        let norm = v.norm();
        if norm.is_nan() || norm <= 0.0 || norm.is_infinite() {
            return;
        }
        q.set_column(k, &(v / norm));
    }
    match slot {
        Slot::Real { space, .. } => {
            // det is proportional to qᵀ x: x along the projection of q.
            let v = space * (space.transpose() * q.column(0));
            let norm = v.norm();
            if norm > 0.0 {
                x.set_column(j, &(v / norm));
            }
        }
        Slot::Pair { space, .. } => {
            // With x = x_r + i x_i, det ∝ (q₁·x_r)(q₂·x_i) − (q₁·x_i)(q₂·x_r)
            // = xᴴ H x, H = (q₁q₂ᵀ − q₂q₁ᵀ)/(2i) Hermitian: x = S w with w the
            // eigenvector of SᴴHS of the largest |eigenvalue| (Tits and Yang, 6.2).
            let (q1, q2) = (q.column(0), q.column(1));
            let anti = q1 * q2.transpose() - q2 * q1.transpose();
            let h = anti.map(|v| C64::new(0.0, -0.5 * v));
            let small = space.adjoint() * h * space;
            let small = (&small + small.adjoint()) * C64::new(0.5, 0.0);
            let eigen = small.symmetric_eigen();
            let best = (0..eigen.eigenvalues.len()).max_by(|&a, &b| {
                eigen.eigenvalues[a]
                    .abs()
                    .total_cmp(&eigen.eigenvalues[b].abs())
            });
            if let Some(best) = best {
                let v = space * eigen.eigenvectors.column(best);
                if v.norm() > 0.0 {
                    set_pair(x, j, &v);
                }
            }
        }
    }
}

/// An orthonormal basis of the columns of `m` (n×r, full column rank), by
/// modified Gram-Schmidt with re-orthogonalization.
fn orthonormal_basis(m: &DMatrix<C64>, pole: C64) -> Result<DMatrix<C64>, ModelError> {
    let (n, r) = m.shape();
    let mut q = DMatrix::<C64>::zeros(n, r);
    let scale = m.norm().max(1e-300);
    for j in 0..r {
        let mut v = m.column(j).clone_owned();
        for _pass in 0..2 {
            for i in 0..j {
                let qi = q.column(i);
                let proj = qi.dotc(&v);
                v -= qi * proj;
            }
        }
        let norm = v.norm();
        if norm.is_nan() || norm <= 1e-12 * scale {
            return Err(ModelError::Numerical(format!(
                "the inputs are dependent at the requested pole {pole}: one of them adds nothing there"
            )));
        }
        q.set_column(j, &(v / C64::new(norm, 0.0)));
    }
    Ok(q)
}

fn log_abs_det(x: &DMatrix<f64>) -> f64 {
    let lu = x.clone().lu();
    let u = lu.u();
    (0..u.nrows()).map(|i| u[(i, i)].abs().ln()).sum()
}
