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
    /// [`crate::rotating`]).
    pub fn weighted_slope_product(&self, other: &ClampedShape, w0: f64, w2: f64) -> f64 {
        let l = self.length;
        let mut sum = Complex::new(0.0, 0.0);
        for s in self.slope_terms() {
            for t in other.slope_terms() {
                let a = s.a + t.a;
                let anchor = if a.re > 0.0 { l } else { 0.0 };
                // e^{a_s(η−η_s)} e^{a_t(η−η_t)} = e^{a(η−η₀)} e^{a_s(η₀−η_s) + a_t(η₀−η_t)}.
                let shift = (s.a * (anchor - s.anchor) + t.a * (anchor - t.anchor)).exp();
                let [j0, j1, j2] = exp_moments(a, -anchor, l - anchor);
                // w₀ + w₂ (u + η₀)² = (w₀ + w₂ η₀²) + 2 w₂ η₀ u + w₂ u².
                let integral =
                    j0 * (w0 + w2 * anchor * anchor) + j1 * (2.0 * w2 * anchor) + j2 * w2;
                sum += s.c * t.c * shift * integral;
            }
        }
        sum.re
    }
}
