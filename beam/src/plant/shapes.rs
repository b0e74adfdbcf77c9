//! Shape functions of a beam clamped at the hub, its free end bare
//! (clamped-free, the thesis's basis) or carrying a point mass (the
//! clamped-payload basis), with their integrals in closed form.
//!
//! Both are φ_i(η) = cosh βη − cos βη − σ (sinh βη − sin βη) with
//! σ = (cosh βL + cos βL)/(sinh βL + sin βL) (no moment at the free end,
//! φ''(L) = 0); λ_i = β_i L is the i-th root of the frequency equation of the
//! end's shear condition EI φ'''(L) = −m ω² φ(L), with μ = m/(ρ L):
//!
//! ```text
//! 1 + cos λ cosh λ + μ λ (cos λ sinh λ − sin λ cosh λ) = 0
//! ```
//!
//! (μ = 0 is cos λ cosh λ = −1). Being eigenfunctions of φ'''' = β⁴ φ with
//! these boundary conditions, the shapes of one μ are orthogonal with the
//! mass of beam and end, ∫ρ φ_i φ_j + m φ_i(L) φ_j(L) = 0 for i ≠ j, and
//! in bending, ∫φ_i'' φ_j'' = 0; their other integrals follow from
//! boundary values alone (see [`ClampedShape`]). With μ = 0 the scaling gives
//! ∫φ_i φ_j = L δ_ij and ∫φ_i'' φ_j'' = β_i⁴ L δ_ij.
//!
//! The hyperbolic terms are evaluated in a cancellation-free form, so shapes
//! stay accurate up to the 20th mode and beyond (cosh βL ≈ 10²⁶ there).
//!
//! The `system` basis ([`SystemShape`]) is the free system's modes — hub,
//! beam and end mass — seen from the hub, clamped too; [`Shape`] is one
//! shape of any basis.

use std::f64::consts::PI;

use nalgebra::Complex;

/// One shape function of a beam of length `L` clamped at η = 0, its end at
/// η = L free or carrying a point mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClampedShape {
    /// The dimensionless root λ = βL of the frequency equation.
    pub lambda: f64,
    /// β = λ / L (1/m).
    pub beta: f64,
    /// σ = (cosh λ + cos λ)/(sinh λ + sin λ).
    pub sigma: f64,
    /// μ = m/(ρ L), the end mass over the beam's (0: clamped-free).
    pub mu: f64,
    /// Coefficient g of e^{β(η−L)} in the stable form of φ.
    g: f64,
    length: f64,
}

/// The i-th root (i ≥ 1) of cos λ cosh λ = −1: 1.8751, 4.6941, 7.8548, ...
pub fn clamped_free_root(i: usize) -> f64 {
    clamped_root(i, 0.0)
}

/// The i-th root (i ≥ 1) of 1 + cos λ cosh λ + μ λ (cos λ sinh λ − sin λ
/// cosh λ) = 0, for μ ≥ 0 (finite). Divided by cosh λ the function,
/// f(λ) = cos λ + 1/cosh λ + μ λ (cos λ tanh λ − sin λ), has the sign of
/// (−1)^k at λ = kπ (k ≥ 1) and is 2 at 0, so the i-th root is the one in
/// [(i−1)π, iπ]: bisection guarded Newton.
pub fn clamped_root(i: usize, mu: f64) -> f64 {
    assert!(i >= 1, "mode numbers start at 1");
    assert!(mu.is_finite() && mu >= 0.0, "mass ratio {mu}");
    let f = |x: f64| {
        let (s, c) = x.sin_cos();
        let t = x.tanh();
        c + 1.0 / x.cosh() + mu * x * (c * t - s)
    };
    let df = |x: f64| {
        let (s, c) = x.sin_cos();
        let t = x.tanh();
        let sech = 1.0 / x.cosh();
        -s - t * sech + mu * (c * t - s) + mu * x * (-s * t + c * sech * sech - c)
    };
    let (mut lo, mut hi) = ((i - 1) as f64 * PI, i as f64 * PI);
    // The μ = 0 roots lie near (i − ½)π; a heavy end moves them towards (i − 1)π.
    let mut x = if i == 1 {
        1.875 / (1.0 + mu).sqrt().sqrt()
    } else {
        (i as f64 - 0.5) * PI
    };
    let f_lo = f(lo);
    for _ in 0..200 {
        let fx = f(x);
        if fx == 0.0 {
            return x;
        }
        // Keep the bracket [lo, hi] around the sign change.
        if (fx > 0.0) == (f_lo > 0.0) {
            lo = x;
        } else {
            hi = x;
        }
        let newton = x - fx / df(x);
        let next = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - x).abs() <= 4.0 * f64::EPSILON * x {
            return next;
        }
        x = next;
    }
    x
}

impl ClampedShape {
    /// Mode `i` (1-based) of a clamped-free beam of length `length`: the
    /// thesis's shapes.
    pub fn clamped_free(i: usize, length: f64) -> Self {
        Self::with_root(clamped_free_root(i), 0.0, length)
    }

    /// Mode `i` of a clamped beam of length `length` carrying at its end a
    /// point mass `mu` times its own (μ = m/(ρ L) ≥ 0; μ = 0 is exactly
    /// [`ClampedShape::clamped_free`]).
    pub fn clamped_payload(i: usize, length: f64, mu: f64) -> Self {
        if mu == 0.0 {
            return Self::clamped_free(i, length);
        }
        Self::with_root(clamped_root(i, mu), mu, length)
    }

    fn with_root(lambda: f64, mu: f64, length: f64) -> Self {
        let e = (-lambda).exp();
        let (s, c) = lambda.sin_cos();
        let sigma = (lambda.cosh() + c) / (lambda.sinh() + s);
        // ½ e^{βη} (1 − σ) = g e^{β(η − L)}, written without the cancellation in 1 − σ.
        let g = (s - c - e) / (1.0 - e * e + 2.0 * e * s);
        ClampedShape {
            lambda,
            beta: lambda / length,
            sigma,
            mu,
            g,
            length,
        }
    }

    /// φ(η).
    pub fn value(&self, eta: f64) -> f64 {
        let bx = self.beta * eta;
        let (s, c) = bx.sin_cos();
        self.g * (self.beta * (eta - self.length)).exp() + 0.5 * (1.0 + self.sigma) * (-bx).exp()
            - c
            + self.sigma * s
    }

    /// φ'(η).
    pub fn slope(&self, eta: f64) -> f64 {
        let bx = self.beta * eta;
        let (s, c) = bx.sin_cos();
        self.beta
            * (self.g * (self.beta * (eta - self.length)).exp()
                - 0.5 * (1.0 + self.sigma) * (-bx).exp()
                + s
                + self.sigma * c)
    }

    /// φ''(η).
    pub fn curvature(&self, eta: f64) -> f64 {
        let bx = self.beta * eta;
        let (s, c) = bx.sin_cos();
        self.beta
            * self.beta
            * (self.g * (self.beta * (eta - self.length)).exp()
                + 0.5 * (1.0 + self.sigma) * (-bx).exp()
                + c
                - self.sigma * s)
    }

    /// φ'''(η).
    pub fn third_derivative(&self, eta: f64) -> f64 {
        let bx = self.beta * eta;
        let (s, c) = bx.sin_cos();
        self.beta.powi(3)
            * (self.g * (self.beta * (eta - self.length)).exp()
                - 0.5 * (1.0 + self.sigma) * (-bx).exp()
                - s
                - self.sigma * c)
    }

    /// ∫_η^L φ(ξ) dξ = (φ'''(L) − φ'''(η)) / β⁴ (φ'''' = β⁴ φ). At η = 0
    /// it is [`ClampedShape::integral`].
    pub fn integral_beyond(&self, eta: f64) -> f64 {
        (self.tip_shear() - self.third_derivative(eta)) / self.beta.powi(4)
    }

    /// φ(L): ±2 for μ = 0.
    pub fn tip_value(&self) -> f64 {
        self.value(self.length)
    }

    /// φ'''(L) = −μ λ β³ φ(L): the shear the end mass asks for (0 when free).
    pub fn tip_shear(&self) -> f64 {
        -self.mu * self.lambda * self.beta.powi(3) * self.tip_value()
    }

    /// ∫₀ᴸ φ dη = (φ'''(L) − φ'''(0))/β⁴ = (φ'''(L) + 2σβ³)/β⁴ (2σ/β when free).
    pub fn integral(&self) -> f64 {
        if self.mu == 0.0 {
            return 2.0 * self.sigma / self.beta;
        }
        (self.tip_shear() + 2.0 * self.sigma * self.beta.powi(3)) / self.beta.powi(4)
    }

    /// ∫₀ᴸ η φ dη = [η φ''' − φ'']₀ᴸ / β⁴ = (L φ'''(L) + 2β²)/β⁴ (2/β² when free).
    pub fn first_moment(&self) -> f64 {
        let b2 = self.beta * self.beta;
        if self.mu == 0.0 {
            return 2.0 / b2;
        }
        (self.length * self.tip_shear() + 2.0 * b2) / (b2 * b2)
    }

    /// ∫₀ᴸ φ² dη (L when free). With an end mass, from the stable form
    /// φ = g E + c F − C + σ S (E = e^{β(η−L)}, F = e^{−βη}, C = cos βη,
    /// S = sin βη, c = (1 + σ)/2): every product integrates in closed form
    /// to a term of the size of L, so nothing cancels (the boundary-value
    /// identity, from F = η (β⁴ φ² + φ''² − 2 φ' φ''') + 3 φ φ''' − φ' φ''
    /// with F' = 4 β⁴ φ², cancels when the end mass is heavy).
    pub fn norm_squared(&self) -> f64 {
        if self.mu == 0.0 {
            return self.length;
        }
        let (b, l, lam) = (self.beta, self.length, self.lambda);
        let (g, sigma, c) = (self.g, self.sigma, 0.5 * (1.0 + self.sigma));
        let e = (-lam).exp();
        let (s, co) = lam.sin_cos();
        // ∫E² = ∫F², ∫EF, ∫C², ∫S², ∫CS, ∫EC, ∫ES, ∫FC, ∫FS over [0, L].
        let ee = (1.0 - e * e) / (2.0 * b);
        let ef = l * e;
        let cc = 0.5 * l + (2.0 * lam).sin() / (4.0 * b);
        let ss = 0.5 * l - (2.0 * lam).sin() / (4.0 * b);
        let cs = s * s / (2.0 * b);
        let ec = (co + s - e) / (2.0 * b);
        let es = (s - co + e) / (2.0 * b);
        let fc = (e * (s - co) + 1.0) / (2.0 * b);
        let fs = (1.0 - e * (s + co)) / (2.0 * b);
        g * g * ee + c * c * ee + cc + sigma * sigma * ss + 2.0 * g * c * ef - 2.0 * g * ec
            + 2.0 * g * sigma * es
            - 2.0 * c * fc
            + 2.0 * c * sigma * fs
            - 2.0 * sigma * cs
    }

    /// ∫_η^L (ξ − η) φ(ξ) dξ, the moment about η of the shape beyond it:
    /// with φ'''' = β⁴ φ, by parts, [(ξ − η) φ''' − φ'']_η^L / β⁴ =
    /// ((L − η) φ'''(L) + φ''(η)) / β⁴ (φ''(L) = 0). At η = 0 it is
    /// [`ClampedShape::first_moment`].
    pub fn moment_beyond(&self, eta: f64) -> f64 {
        ((self.length - eta) * self.tip_shear() + self.curvature(eta)) / self.beta.powi(4)
    }

    /// ∫₀ᴸ (φ'')² dη = β⁴ ∫φ² − φ(L) φ'''(L) (by parts twice; β⁴ L when free).
    pub fn curvature_norm_squared(&self) -> f64 {
        if self.mu == 0.0 {
            return self.beta.powi(4) * self.length;
        }
        self.beta.powi(4) * self.norm_squared() - self.tip_value() * self.tip_shear()
    }
}

/// One term c e^{a (η − η₀)} of a shape's slope written as a sum of
/// exponentials (trigonometric terms as complex ones), anchored where its
/// modulus is largest on [0, L] so that no term overflows.
#[derive(Debug, Clone, Copy)]
struct ExpTerm {
    c: Complex<f64>,
    a: Complex<f64>,
    anchor: f64,
}

/// ∫_{u₀}^{u₁} uⁿ e^{a u} du for n = 0, 1, 2, where Re(a) u ≤ 0 on the
/// interval (no growth): by the antiderivative e^{au} Σ_k (−1)^k n!/(n−k)!
/// u^{n−k}/a^{k+1}, or, when |a| (u₁ − u₀) < 2 (where that form cancels),
/// by the power series of e^{au} (40 terms: 2⁴⁰/40! < 10⁻³⁵).
fn exp_moments(a: Complex<f64>, u0: f64, u1: f64) -> [Complex<f64>; 3] {
    let span = u1 - u0;
    if a.norm() * span < 2.0 {
        let mut out = [Complex::new(0.0, 0.0); 3];
        for (n, o) in out.iter_mut().enumerate() {
            let mut coef = Complex::new(1.0, 0.0); // a^k / k!
            for k in 0..40 {
                let p = (n + k + 1) as i32;
                *o += coef * ((u1.powi(p) - u0.powi(p)) / p as f64);
                coef *= a / (k + 1) as f64;
            }
        }
        return out;
    }
    let anti = |u: f64| {
        let e = (a * u).exp();
        let (a1, a2, a3) = (a, a * a, a * a * a);
        [
            e / a1,
            e * (u / a1 - 1.0 / a2),
            e * (u * u / a1 - 2.0 * u / a2 + 2.0 / a3),
        ]
    };
    let (f1, f0) = (anti(u1), anti(u0));
    [f1[0] - f0[0], f1[1] - f0[1], f1[2] - f0[2]]
}

impl ClampedShape {
    /// φ' as four exponential terms: β [g e^{β(η−L)} − c e^{−βη}
    /// + ((σ − i)/2) e^{iβη} + ((σ + i)/2) e^{−iβη}], c = (1 + σ)/2.
    fn slope_terms(&self) -> [ExpTerm; 4] {
        let (b, s) = (self.beta, self.sigma);
        let c = 0.5 * (1.0 + s);
        let re = |x: f64| Complex::new(x, 0.0);
        [
            ExpTerm {
                c: re(b * self.g),
                a: re(b),
                anchor: self.length,
            },
            ExpTerm {
                c: re(-b * c),
                a: re(-b),
                anchor: 0.0,
            },
            ExpTerm {
                c: Complex::new(0.5 * b * s, -0.5 * b),
                a: Complex::new(0.0, b),
                anchor: 0.0,
            },
            ExpTerm {
                c: Complex::new(0.5 * b * s, 0.5 * b),
                a: Complex::new(0.0, -b),
                anchor: 0.0,
            },
        ]
    }

    /// ∫₀ᴸ (w₀ + w₂ η²) φ_a'(η) φ_b'(η) dη in closed form: the product of
    /// the two slopes is a sum of 16 exponentials, each integrated against
    /// the quadratic exactly (by the antiderivative or, for small
    /// exponents, the series), re-anchored at the end of [0, L] where it
    /// is largest, so that for high modes (e^{βL} ≈ 10²⁶)
    /// nothing overflows or cancels. It is the geometric stiffness of a
    /// rotating beam with the axial force w₀ + w₂ η² (see
    /// [`crate::plant::rotating`]).
    pub fn weighted_slope_product(&self, other: &ClampedShape, w0: f64, w2: f64) -> f64 {
        weighted_product(
            &self.slope_terms(),
            &other.slope_terms(),
            self.length,
            w0,
            w2,
        )
    }
}

/// ∫₀ᴸ (w₀ + w₂ η²) f(η) g(η) dη for f and g given as sums of exponential
/// terms: each of the products is integrated against the quadratic
/// exactly, re-anchored at the end of [0, L] where it is largest.
fn weighted_product(f: &[ExpTerm], g: &[ExpTerm], l: f64, w0: f64, w2: f64) -> f64 {
    let mut sum = Complex::new(0.0, 0.0);
    for s in f {
        for t in g {
            let a = s.a + t.a;
            let anchor = if a.re > 0.0 { l } else { 0.0 };
            // e^{a_s(η−η_s)} e^{a_t(η−η_t)} = e^{a(η−η₀)} e^{a_s(η₀−η_s) + a_t(η₀−η_t)}.
            let shift = (s.a * (anchor - s.anchor) + t.a * (anchor - t.anchor)).exp();
            let [j0, j1, j2] = exp_moments(a, -anchor, l - anchor);
            // w₀ + w₂ (u + η₀)² = (w₀ + w₂ η₀²) + 2 w₂ η₀ u + w₂ u².
            let integral = j0 * (w0 + w2 * anchor * anchor) + j1 * (2.0 * w2 * anchor) + j2 * w2;
            sum += s.c * t.c * shift * integral;
        }
    }
    sum.re
}

/// The stable 3×3 boundary determinant of the free system's frequency
/// equation (see [`SystemShape`]), in the unknowns (b, f, g) of
/// Y = g e^{β(η−L)} + f e^{−βη} + a cos βη + b sin βη once Y(0) = 0 gives
/// a = −f − g e^{−λ}; no term grows with λ. Rows: the hub's moment
/// balance, no moment at the end, the end mass's shear, each scaled by a
/// positive factor that keeps it O(1) for a heavy hub or payload.
fn system_rows(lambda: f64, j: f64, mu: f64) -> [[f64; 3]; 3] {
    let e = (-lambda).exp();
    let (s, c) = lambda.sin_cos();
    let jl3 = j * lambda.powi(3);
    let ml = mu * lambda;
    let (r1, r3) = (1.0 / (1.0 + jl3), 1.0 / (1.0 + ml));
    [
        [jl3 * r1, (2.0 - jl3) * r1, e * (2.0 + jl3) * r1],
        [-s, e + c, 1.0 + e * c],
        [
            (-c + ml * s) * r3,
            (-e - s + ml * (e - c)) * r3,
            (1.0 - e * s + ml * (1.0 - e * c)) * r3,
        ],
    ]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The first `count` roots λ = βL of the free system's frequency equation
/// ([`SystemShape`]) for a hub of `j` = J_h/(ρ L³) and an end mass of
/// `mu` = m/(ρ L) times the beam's, in increasing order.
pub fn system_roots(count: usize, j: f64, mu: f64) -> Result<Vec<f64>, crate::ModelError> {
    crate::plant::roots::scan_roots(
        |x| {
            let [r1, r2, r3] = system_rows(x, j, mu);
            dot(r1, cross(r2, r3))
        },
        count,
    )
}

/// One shape function of the `system` basis, seen from the hub.
///
/// The whole free system — a hub of inertia J_h at the beam's pinned end,
/// the beam, a point mass m at its free end — has a rigid mode Y₀ = η and
/// flexible modes Y(η) with Y'''' = β⁴ Y and
///
/// ```text
/// Y(0) = 0,  EI Y''(0) + J_h ω² Y'(0) = 0,  Y''(L) = 0,  EI Y'''(L) + m ω² Y(L) = 0,
/// ```
///
/// ω² = EI β⁴/ρ. In the model's coordinates (θ the hub's angle, u the
/// deflection from the hub's tangent, clamped at the root) a mode is
/// φ(η) = Y(η) − η Y'(0): the span of η and φ₁ … φ_N is the span of the
/// rigid mode and Y₁ … Y_N, so the Ritz solution on it has exactly the
/// frequencies and shapes of the free system's first N modes, at any N,
/// and truncation drops modes without moving those kept.
///
/// With ν = J_h/ρ and the orthogonality of the Y's with the system's mass
/// (∫ρ Y_i Y_j + m Y_i(L) Y_j(L) + J_h Y_i'(0) Y_j'(0) = 0 for i ≠ j, and
/// with the rigid mode, ∫ρ η Y + m L Y(L) + J_h Y'(0) = 0), the mass matrix
/// of φ₁ … φ_N, θ is diag(m_k) + J sᵀs in its flexible block (s_k = Y_k'(0),
/// J the rigid inertia with the hub), −J s in the θ column, J in the
/// corner; the stiffness diag(ω_k² m_k). Y is held in the stable form
/// g e^{β(η−L)} + f e^{−βη} + a cos βη + b sin βη (no term above O(1) up
/// to the 20th mode), scaled so that ∫₀ᴸ Y² = L and Y(L) ≥ 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SystemShape {
    /// The dimensionless root λ = βL of the frequency equation.
    pub lambda: f64,
    /// β = λ / L (1/m).
    pub beta: f64,
    /// μ = m/(ρ L), the end mass over the beam's.
    pub mu: f64,
    /// j = J_h/(ρ L³), the hub's inertia over the beam's scale.
    pub hub_ratio: f64,
    /// s = Y'(0): the hub's rotation per unit modal amplitude (rad/m).
    pub hub_slope: f64,
    g: f64,
    f: f64,
    a: f64,
    b: f64,
    length: f64,
}

impl SystemShape {
    /// The first `n` flexible modes of the free system of a beam of length
    /// `length` with the hub ratio `j` = J_h/(ρ L³) and the end-mass ratio
    /// `mu` = m/(ρ L).
    pub fn modes(n: usize, length: f64, j: f64, mu: f64) -> Result<Vec<Self>, crate::ModelError> {
        Ok(system_roots(n, j, mu)?
            .into_iter()
            .map(|lambda| Self::with_root(lambda, j, mu, length))
            .collect())
    }

    /// The mode of root `lambda`: (b, f, g) spans the null space of the
    /// rank-2 boundary rows, the largest of their pairwise cross products.
    fn with_root(lambda: f64, j: f64, mu: f64, length: f64) -> Self {
        let [r1, r2, r3] = system_rows(lambda, j, mu);
        let norm = |v: [f64; 3]| dot(v, v);
        let [b, f, g] = [cross(r1, r2), cross(r1, r3), cross(r2, r3)]
            .into_iter()
            .max_by(|x, y| norm(*x).total_cmp(&norm(*y)))
            .unwrap_or([0.0; 3]);
        let a = -f - g * (-lambda).exp();
        let mut shape = SystemShape {
            lambda,
            beta: lambda / length,
            mu,
            hub_ratio: j,
            hub_slope: 0.0,
            g,
            f,
            a,
            b,
            length,
        };
        let scale = (length / shape.y_norm_squared()).sqrt() * shape.y(length).signum();
        shape.g *= scale;
        shape.f *= scale;
        shape.a *= scale;
        shape.b *= scale;
        shape.hub_slope = shape.beta * (shape.g * (-lambda).exp() - shape.f + shape.b);
        shape
    }

    /// The exponentials and trigonometric terms of Y^(n)(η), n = 0 … 3:
    /// β^n (g E + (−1)^n f F + a C_n + b S_n), E = e^{β(η−L)}, F = e^{−βη}.
    fn derivative(&self, n: i32, eta: f64) -> f64 {
        let bx = self.beta * eta;
        let (s, c) = bx.sin_cos();
        let (e, f) = ((self.beta * (eta - self.length)).exp(), (-bx).exp());
        let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
        // cos⁽ⁿ⁾ and sin⁽ⁿ⁾ of βη over βⁿ.
        let (cn, sn) = match n {
            0 => (c, s),
            1 => (-s, c),
            2 => (-c, -s),
            _ => (s, -c),
        };
        self.beta.powi(n) * (self.g * e + sign * self.f * f + self.a * cn + self.b * sn)
    }

    /// Y(η), the free system's mode.
    fn y(&self, eta: f64) -> f64 {
        self.derivative(0, eta)
    }

    /// Y as four exponential terms: g e^{β(η−L)} + f e^{−βη}
    /// + ((a − i b)/2) e^{iβη} + ((a + i b)/2) e^{−iβη}.
    fn value_terms(&self) -> [ExpTerm; 4] {
        let b = self.beta;
        let re = |x: f64| Complex::new(x, 0.0);
        [
            ExpTerm {
                c: re(self.g),
                a: re(b),
                anchor: self.length,
            },
            ExpTerm {
                c: re(self.f),
                a: re(-b),
                anchor: 0.0,
            },
            ExpTerm {
                c: Complex::new(0.5 * self.a, -0.5 * self.b),
                a: Complex::new(0.0, b),
                anchor: 0.0,
            },
            ExpTerm {
                c: Complex::new(0.5 * self.a, 0.5 * self.b),
                a: Complex::new(0.0, -b),
                anchor: 0.0,
            },
        ]
    }

    /// φ' = Y' − s as five exponential terms (the last constant).
    fn slope_terms(&self) -> [ExpTerm; 5] {
        let [e, f, p, m] = self.value_terms().map(|t| ExpTerm { c: t.c * t.a, ..t });
        let constant = ExpTerm {
            c: Complex::new(-self.hub_slope, 0.0),
            a: Complex::new(0.0, 0.0),
            anchor: 0.0,
        };
        [e, f, p, m, constant]
    }

    /// ∫₀ᴸ Y² dη in closed form (the sixteen products of its terms).
    fn y_norm_squared(&self) -> f64 {
        let t = self.value_terms();
        weighted_product(&t, &t, self.length, 1.0, 0.0)
    }

    /// ∫₀ᴸ η Y dη = [η Y''' − Y'']₀ᴸ / β⁴ = (L Y'''(L) + Y''(0)) / β⁴.
    fn y_first_moment(&self) -> f64 {
        (self.length * self.derivative(3, self.length) + self.derivative(2, 0.0))
            / self.beta.powi(4)
    }

    /// φ(η) = Y(η) − s η.
    pub fn value(&self, eta: f64) -> f64 {
        self.y(eta) - self.hub_slope * eta
    }

    /// φ'(η).
    pub fn slope(&self, eta: f64) -> f64 {
        self.derivative(1, eta) - self.hub_slope
    }

    /// φ''(η) = Y''(η).
    pub fn curvature(&self, eta: f64) -> f64 {
        self.derivative(2, eta)
    }

    /// φ'''(η) = Y'''(η).
    pub fn third_derivative(&self, eta: f64) -> f64 {
        self.derivative(3, eta)
    }

    /// φ(L).
    pub fn tip_value(&self) -> f64 {
        self.value(self.length)
    }

    /// ∫_η^L φ dξ = (Y'''(L) − Y'''(η))/β⁴ − s (L² − η²)/2.
    pub fn integral_beyond(&self, eta: f64) -> f64 {
        let l = self.length;
        (self.derivative(3, l) - self.derivative(3, eta)) / self.beta.powi(4)
            - 0.5 * self.hub_slope * (l * l - eta * eta)
    }

    /// ∫₀ᴸ φ dη.
    pub fn integral(&self) -> f64 {
        self.integral_beyond(0.0)
    }

    /// ∫₀ᴸ η φ dη = ∫ η Y − s L³/3.
    pub fn first_moment(&self) -> f64 {
        self.y_first_moment() - self.hub_slope * self.length.powi(3) / 3.0
    }

    /// ∫₀ᴸ φ² dη = ∫Y² − 2 s ∫η Y + s² L³/3.
    pub fn norm_squared(&self) -> f64 {
        let s = self.hub_slope;
        self.y_norm_squared() - 2.0 * s * self.y_first_moment() + s * s * self.length.powi(3) / 3.0
    }

    /// ∫_η^L (ξ − η) φ(ξ) dξ = ((L − η) Y'''(L) + Y''(η))/β⁴
    /// − s (L³/3 − η L²/2 + η³/6).
    pub fn moment_beyond(&self, eta: f64) -> f64 {
        let l = self.length;
        ((l - eta) * self.derivative(3, l) + self.derivative(2, eta)) / self.beta.powi(4)
            - self.hub_slope * (l.powi(3) / 3.0 - eta * l * l / 2.0 + eta.powi(3) / 6.0)
    }

    /// ∫₀ᴸ (φ'')² dη = ∫ (Y'')²: by Rayleigh's quotient of the mode,
    /// EI ∫Y''² = ω² (ρ ∫Y² + m Y(L)² + J_h s²), so β⁴ (∫Y² + μ L Y(L)²
    /// + j L³ s²), a sum of positive terms.
    pub fn curvature_norm_squared(&self) -> f64 {
        let l = self.length;
        let tip = self.y(l);
        self.beta.powi(4)
            * (self.y_norm_squared()
                + self.mu * l * tip * tip
                + self.hub_ratio * l.powi(3) * self.hub_slope * self.hub_slope)
    }

    /// ∫₀ᴸ (w₀ + w₂ η²) φ_a' φ_b' dη in closed form, as
    /// [`ClampedShape::weighted_slope_product`].
    pub fn weighted_slope_product(&self, other: &SystemShape, w0: f64, w2: f64) -> f64 {
        weighted_product(
            &self.slope_terms(),
            &other.slope_terms(),
            self.length,
            w0,
            w2,
        )
    }
}

/// One assumed shape of the model, of any basis: the clamped beam's modes
/// (the thesis's and the payload basis) or the free system's seen from the
/// hub. Every shape is clamped at the root (φ(0) = φ'(0) = 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// A clamped-free or clamped-payload mode.
    Clamped(ClampedShape),
    /// A mode of the free system (the `system` basis).
    System(SystemShape),
}

macro_rules! forward {
    ($( $(#[$meta:meta])* fn $name:ident(&self $(, $arg:ident: $ty:ty)*); )*) => {
        $(
            $(#[$meta])*
            pub fn $name(&self $(, $arg: $ty)*) -> f64 {
                match self {
                    Shape::Clamped(s) => s.$name($($arg),*),
                    Shape::System(s) => s.$name($($arg),*),
                }
            }
        )*
    };
}

impl Shape {
    forward! {
        /// φ(η).
        fn value(&self, eta: f64);
        /// φ'(η).
        fn slope(&self, eta: f64);
        /// φ''(η).
        fn curvature(&self, eta: f64);
        /// φ'''(η).
        fn third_derivative(&self, eta: f64);
        /// φ(L).
        fn tip_value(&self);
        /// ∫_η^L φ dξ.
        fn integral_beyond(&self, eta: f64);
        /// ∫₀ᴸ φ dη.
        fn integral(&self);
        /// ∫₀ᴸ η φ dη.
        fn first_moment(&self);
        /// ∫₀ᴸ φ² dη.
        fn norm_squared(&self);
        /// ∫_η^L (ξ − η) φ(ξ) dξ.
        fn moment_beyond(&self, eta: f64);
        /// ∫₀ᴸ (φ'')² dη.
        fn curvature_norm_squared(&self);
    }

    /// β = λ/L (1/m).
    pub fn beta(&self) -> f64 {
        match self {
            Shape::Clamped(s) => s.beta,
            Shape::System(s) => s.beta,
        }
    }

    /// The root λ = βL of the shape's frequency equation.
    pub fn lambda(&self) -> f64 {
        match self {
            Shape::Clamped(s) => s.lambda,
            Shape::System(s) => s.lambda,
        }
    }

    /// ∫₀ᴸ (w₀ + w₂ η²) φ_a' φ_b' dη in closed form, the geometric
    /// stiffness of [`crate::plant::rotating`].
    pub fn weighted_slope_product(&self, other: &Shape, w0: f64, w2: f64) -> f64 {
        let (a, b) = (self.slope_terms(), other.slope_terms());
        weighted_product(&a, &b, self.length(), w0, w2)
    }

    fn slope_terms(&self) -> Vec<ExpTerm> {
        match self {
            Shape::Clamped(s) => s.slope_terms().to_vec(),
            Shape::System(s) => s.slope_terms().to_vec(),
        }
    }

    fn length(&self) -> f64 {
        match self {
            Shape::Clamped(s) => s.length,
            Shape::System(s) => s.length,
        }
    }
}
