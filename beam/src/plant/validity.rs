//! Where the linear model holds (`shared/spec/system.md`, "Validity of the
//! linear model"): the model has no geometric (centrifugal) stiffening and
//! assumes small deflections. Against a consistent first-order rotating-beam
//! model its natural frequencies err by about 1 % once the beam turns at a
//! quarter of the hub-locked first frequency. The deflection is held to the
//! same 1 %: the model's kinematics take the slope ψ = u' of the centre
//! line as small (sin ψ ≈ tan ψ ≈ ψ, cos ψ ≈ 1, the curvature u''), and
//! the largest of the terms it drops, the curvature's factor
//! (1 + ψ²)^(−3/2) ≈ 1 − 3ψ²/2, departs from 1 by 1 % at ψ₁ = 0.0820 rad
//! ([`SLOPE_LIMIT`]). The tip's slope is the largest along the beam for the
//! shapes a slew bends it into; in the quasi-static shape under a hub
//! acceleration (the beam's own inertia, a load growing linearly to the
//! tip, and the payload's at the tip) it is ψ(L) = r(μ) u(L)/L with
//! r = (1/8 + μ/2)/(11/120 + μ/3), μ = tip_mass/(ρL): 1.364 for the bare
//! beam, 1.5 for a payload that dominates. So |u(L)| ≤ ψ₁ L / r(μ), 0.060 L
//! for the thesis beam (a tenth of the length, the earlier limit, is a tip
//! slope of 0.14 rad, where the dropped terms reach 2.7 %). The envelope is
//! those two limits, for the configured beam and payload.
//!
//! The rate is the beam's: its angular momentum over its rigid inertia,
//! θ̇_r = (M q̇)_θ / m_θθ ([`crate::Output::BeamRate`]), the rate of the
//! rigid link of the same momentum. In a steady spin it is the hub rate θ̇; in a
//! transient the hub rate rings at the high modes' frequencies, the more so
//! the lighter the hub: with no hub inertia the thesis step's θ̇ peaks at
//! 0.1 rad/s with 2 modes, 0.34 with 8 and 0.85 with 20 (every mode of the
//! pinned-free beam moves the hub alike, and the highest of a truncated
//! model more), while θ̇_r rises smoothly to 0.024 rad/s at any N.

use std::fmt;

use crate::params::Parameters;
use crate::plant::shapes::clamped_root;

/// The tip slope (rad) at which the linear model's small-slope kinematics
/// err by 1 %: (1 + ψ²)^(−3/2) = 0.99.
pub const SLOPE_LIMIT: f64 = 0.081_992_198_523_910_29;

/// ψ(L) L / u(L) of the quasi-static shape under a hub acceleration: the
/// cantilever under its own inertia load, growing linearly to the tip (tip
/// slope q L³/(8 EI), deflection 11 q L⁴/(120 EI)), and the payload's at the
/// tip (P L²/(2 EI), P L³/(3 EI)), μ = tip_mass/(ρL).
pub fn quasi_static_slope_ratio(mu: f64) -> f64 {
    (1.0 / 8.0 + mu / 2.0) / (11.0 / 120.0 + mu / 3.0)
}

/// The limits of the linear model's range for one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Envelope {
    /// The hub-locked first natural frequency ω_c1 (rad/s): the first mode
    /// of the beam clamped at the hub, carrying the tip mass.
    pub hub_locked_frequency: f64,
    /// |θ̇_r| ≤ ω_c1 / 4 (rad/s).
    pub rate_limit: f64,
    /// |u(L)| ≤ ψ₁ L / r(μ) (m): the tip slope of the quasi-static shape at
    /// [`SLOPE_LIMIT`].
    pub deflection_limit: f64,
}

/// What left the envelope.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// The beam's rate θ̇_r.
    BeamRate,
    /// The tip deflection u(L).
    TipDeflection,
}

/// A value outside the envelope.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Excursion {
    /// Which quantity.
    pub quantity: Quantity,
    /// Its value.
    pub value: f64,
    /// The limit its magnitude passed.
    pub limit: f64,
    /// The envelope it left.
    pub envelope: Envelope,
}

impl Envelope {
    /// The envelope of the beam of `params` (valid parameters).
    pub fn new(params: &Parameters) -> Self {
        let mu = params.tip_mass / (params.rho * params.length);
        let lambda = clamped_root(1, mu);
        let w = lambda * lambda / (params.length * params.length) * (params.ei / params.rho).sqrt();
        Envelope {
            hub_locked_frequency: w,
            rate_limit: w / 4.0,
            deflection_limit: SLOPE_LIMIT * params.length / quasi_static_slope_ratio(mu),
        }
    }

    /// How far into the envelope the state is: the larger of |rate| /
    /// rate_limit and |tip_deflection| / deflection_limit; above 1 it is
    /// outside.
    pub fn measure(&self, rate: f64, tip_deflection: f64) -> f64 {
        (rate.abs() / self.rate_limit).max(tip_deflection.abs() / self.deflection_limit)
    }

    /// [`Envelope::measure`] for the rotating-beam model, which keeps the
    /// rotation effects: the deflection's alone.
    pub fn measure_rotating(&self, tip_deflection: f64) -> f64 {
        tip_deflection.abs() / self.deflection_limit
    }

    /// The first limit that a beam rate `rate` (θ̇_r) and tip deflection
    /// `tip_deflection` pass, if any (the rate first).
    pub fn check(&self, rate: f64, tip_deflection: f64) -> Option<Excursion> {
        let excursion = |quantity, value, limit| Excursion {
            quantity,
            value,
            limit,
            envelope: *self,
        };
        if rate.abs() > self.rate_limit {
            Some(excursion(Quantity::BeamRate, rate, self.rate_limit))
        } else if tip_deflection.abs() > self.deflection_limit {
            Some(excursion(
                Quantity::TipDeflection,
                tip_deflection,
                self.deflection_limit,
            ))
        } else {
            None
        }
    }
}

impl Envelope {
    /// The limit of the consistent first-order rotating-beam model
    /// ([`crate::plant::rotating`]) that a tip deflection passes, if it does: the
    /// model keeps the rotation effects, so the rate is not limited; the
    /// deflection is, as in the linear model (the model is first order in
    /// it). Its torque drive's hub is checked once, at build
    /// ([`crate::plant::rotating::RotatingBeam::torque_drive_holds`]), against
    /// this same deflection.
    pub fn check_rotating(&self, tip_deflection: f64) -> Option<Excursion> {
        self.check(0.0, tip_deflection)
    }
}

impl fmt::Display for Excursion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.quantity {
            Quantity::BeamRate => write!(
                f,
                "the beam's rate (its angular momentum over its rigid inertia) {:.6} rad/s left the linear model's range, at most {:.6} rad/s (a quarter of the hub-locked first frequency {:.6} rad/s: beyond it the missing centrifugal stiffening moves the natural frequencies by more than 1 %)",
                self.value, self.limit, self.envelope.hub_locked_frequency
            ),
            Quantity::TipDeflection => write!(
                f,
                "the tip deflection u(L) = {:.6} m left the linear model's range |u(L)| <= {:.6} m (where the quasi-static shape's tip slope reaches 0.082 rad: beyond it the small-slope kinematics err by more than 1 %)",
                self.value, self.limit
            ),
        }
    }
}
