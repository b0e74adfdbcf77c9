//! Clamped-free Euler-Bernoulli shape functions and their closed-form integrals.
//!
//! φ_i(η) = cosh βη − cos βη − σ (sinh βη − sin βη), with β_i L the i-th root of
//! cos x cosh x = −1 and σ = (cosh βL + cos βL)/(sinh βL + sin βL). With this
//! scaling ∫₀ᴸ φ_i φ_j dη = L δ_ij and ∫₀ᴸ φ_i'' φ_j'' dη = β_i⁴ L δ_ij.
//!
//! The hyperbolic terms are evaluated in a cancellation-free form, so shapes
//! stay accurate up to the 20th mode and beyond (cosh βL ≈ 10²⁶ there).

use std::f64::consts::PI;

/// One clamped-free shape function on a beam of length `L`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClampedFreeShape {
    /// The dimensionless root λ = βL of cos λ cosh λ = −1.
    pub lambda: f64,
    /// β = λ / L (1/m).
    pub beta: f64,
    /// σ = (cosh λ + cos λ)/(sinh λ + sin λ).
    pub sigma: f64,
    /// Coefficient g of e^{β(η−L)} in the stable form of φ.
    g: f64,
    length: f64,
}

/// The i-th root (i ≥ 1) of cos λ cosh λ = −1: 1.8751, 4.6941, 7.8548, ...
pub fn clamped_free_root(i: usize) -> f64 {
    assert!(i >= 1, "mode numbers start at 1");
    // f(λ) = cos λ + 1/cosh λ has exactly one root in [(i−1)π, iπ] (in (0, π] for i = 1).
    let f = |x: f64| x.cos() + 1.0 / x.cosh();
    let df = |x: f64| -x.sin() - x.tanh() / x.cosh();
    let (mut lo, mut hi) = ((i - 1) as f64 * PI, i as f64 * PI);
    let mut x = if i == 1 { 1.875 } else { (i as f64 - 0.5) * PI };
    let f_lo = f(lo);
    for _ in 0..100 {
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

impl ClampedFreeShape {
    /// Shape of mode `i` (1-based) of a clamped-free beam of length `length`.
    pub fn new(i: usize, length: f64) -> Self {
        let lambda = clamped_free_root(i);
        let e = (-lambda).exp();
        let (s, c) = lambda.sin_cos();
        let sigma = (lambda.cosh() + c) / (lambda.sinh() + s);
        // ½ e^{βη} (1 − σ) = g e^{β(η − L)}, written without the cancellation in 1 − σ.
        let g = (s - c - e) / (1.0 - e * e + 2.0 * e * s);
        ClampedFreeShape {
            lambda,
            beta: lambda / length,
            sigma,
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

    /// φ(L): ±2 for this scaling.
    pub fn tip_value(&self) -> f64 {
        self.value(self.length)
    }

    /// ∫₀ᴸ φ dη = 2σ/β (from φ'''' = β⁴φ and the free-end conditions).
    pub fn integral(&self) -> f64 {
        2.0 * self.sigma / self.beta
    }

    /// ∫₀ᴸ η φ dη = φ''(0)/β⁴ = 2/β².
    pub fn first_moment(&self) -> f64 {
        2.0 / (self.beta * self.beta)
    }

    /// ∫₀ᴸ φ² dη = L.
    pub fn norm_squared(&self) -> f64 {
        self.length
    }

    /// ∫₀ᴸ (φ'')² dη = β⁴ L.
    pub fn curvature_norm_squared(&self) -> f64 {
        self.beta.powi(4) * self.length
    }
}
