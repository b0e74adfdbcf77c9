//! The set-point the digital controller follows: every change of the
//! hub-angle set-point is reached along a rest-to-rest cycloid of duration
//! `slew_time`, convolved with an input shaper tuned to the loop's first
//! flexible mode (`shared/spec/system.md`).
//!
//! The cycloid c(s) = s − sin(2πs)/(2π), s = (t − t₀)/T_s on [0, 1], starts
//! and ends at rest with zero acceleration; its spectrum vanishes at the
//! frequencies 2πk/T_s (k ≥ 2), and its peak rate and acceleration are
//! 2Δ/T_s and 2πΔ/T_s². A shaper is a train of impulses A_i at delays d_i
//! (Σ A_i = 1) whose response cancels the residual vibration of a mode of
//! frequency ω and damping ζ: ZV (zero vibration) two impulses, ZVD (zero
//! vibration and derivative, robust to an error in ω) three (Singer and
//! Seering, 1990). The reference is linear in the set-point: each change Δ
//! of it at t₀ adds Δ Σ_i A_i c((t − t₀ − d_i)/T_s); `slew_time` = 0 makes
//! c a unit step.

use std::f64::consts::PI;

use crate::params::interface_enum;

/// Longest accepted `slew_time` (s): the reference keeps every set-point
/// change of the last `slew_time`, so its cost grows with it.
pub const MAX_SLEW_TIME: f64 = 1000.0;

interface_enum! {
    /// The input shaper on the set-point.
    pub enum Shaper {
        parameter: "shaper",
        about: "The input shaper on the set-point, tuned to the design loop's first flexible mode",
        allowed: "none (1), zv (2), zvd (3)",
        /// No shaping: the profile itself.
        None = 1, "none", "No shaper: the set-point follows the profile";
        /// Zero vibration: two impulses half a damped period apart.
        Zv = 2, "zv", "Zero vibration: two impulses half a damped period apart";
        /// Zero vibration and derivative: three impulses, robust to an error
        /// in the mode's frequency.
        Zvd = 3, "zvd", "Zero vibration and derivative: three impulses over a damped period, robust to a frequency error";
    }
}

impl Shaper {
    /// The impulses (delay in s, amplitude) that cancel a mode of natural
    /// frequency `omega` (rad/s) and damping `zeta`. An overdamped mode
    /// (ζ ≥ 1) has no residual oscillation: a single impulse.
    pub fn impulses(self, omega: f64, zeta: f64) -> Vec<(f64, f64)> {
        if self == Shaper::None || zeta >= 1.0 {
            return vec![(0.0, 1.0)];
        }
        let root = (1.0 - zeta * zeta).sqrt();
        let k = (-zeta * PI / root).exp();
        let half = PI / (omega * root);
        match self {
            Shaper::None => unreachable!("returned above"),
            Shaper::Zv => vec![(0.0, 1.0 / (1.0 + k)), (half, k / (1.0 + k))],
            Shaper::Zvd => {
                let d = (1.0 + k) * (1.0 + k);
                vec![(0.0, 1.0 / d), (half, 2.0 * k / d), (2.0 * half, k * k / d)]
            }
        }
    }
}

/// The shape of the reference: the profile's duration and the shaper's
/// impulses.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// T_s (s); 0: a step.
    pub slew_time: f64,
    /// (delay, amplitude) of each impulse, the first at delay 0.
    pub impulses: Vec<(f64, f64)>,
}

/// The unit cycloid c(s) and its rate dc/dt for a profile of duration
/// `slew_time` at s = t / slew_time (a step when `slew_time` is 0).
fn cycloid(t: f64, slew_time: f64) -> (f64, f64) {
    if t < 0.0 {
        return (0.0, 0.0);
    }
    if slew_time == 0.0 || t >= slew_time {
        return (1.0, 0.0);
    }
    let s = t / slew_time;
    let (sin, cos) = (2.0 * PI * s).sin_cos();
    (s - sin / (2.0 * PI), (1.0 - cos) / slew_time)
}

/// The unit cycloid's acceleration and jerk at t (0 outside the profile and
/// for a step).
fn cycloid_acceleration(t: f64, slew_time: f64) -> (f64, f64) {
    if t < 0.0 || slew_time == 0.0 || t >= slew_time {
        return (0.0, 0.0);
    }
    let w = 2.0 * PI / slew_time;
    let (sin, cos) = (w * t).sin_cos();
    (w * sin / slew_time, w * w * cos / slew_time)
}

impl Profile {
    /// The acceleration and jerk at `t` after a unit change.
    pub fn unit_acceleration(&self, t: f64) -> (f64, f64) {
        self.impulses.iter().fold((0.0, 0.0), |(a, j), &(d, amp)| {
            let (c, dc) = cycloid_acceleration(t - d, self.slew_time);
            (a + amp * c, j + amp * dc)
        })
    }

    /// How long after a change the reference is at rest again.
    pub fn duration(&self) -> f64 {
        self.slew_time + self.impulses.iter().map(|i| i.0).fold(0.0, f64::max)
    }

    /// The response (value, rate) at `t` after a unit change.
    pub fn unit(&self, t: f64) -> (f64, f64) {
        self.impulses.iter().fold((0.0, 0.0), |(x, v), &(d, a)| {
            let (c, dc) = cycloid(t - d, self.slew_time);
            (x + a * c, v + a * dc)
        })
    }
}

/// The set-point's history: the value it started from, the changes still
/// under way (their start time and size) and the last set-point seen.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReferenceState {
    /// Whether the first sample has been taken (it fixes the origin).
    pub started: bool,
    /// The reference once every change so far is complete.
    pub origin: f64,
    /// The last set-point sampled.
    pub last: f64,
    /// (start time, size) of the changes whose profile is under way.
    pub changes: Vec<(f64, f64)>,
}

impl ReferenceState {
    /// A new set-point `value` sampled; a change takes effect from `start`.
    /// The first sample starts the reference at `initial` (the measured
    /// hub angle), so that a set-point present from the start is slewed to.
    /// Changes complete at every time from `earliest` on (the earliest the
    /// reference is asked for from now) join the origin: exactly, their
    /// profile is 1 there.
    pub fn sample(
        &mut self,
        value: f64,
        initial: f64,
        earliest: f64,
        start: f64,
        profile: &Profile,
    ) {
        if !self.started {
            self.started = true;
            self.origin = initial;
            self.last = initial;
        }
        let end = profile.duration();
        let origin = &mut self.origin;
        self.changes.retain(|&(t0, delta)| {
            let done = earliest - t0 >= end;
            if done {
                *origin += delta;
            }
            !done
        });
        let delta = value - self.last;
        if delta != 0.0 {
            self.changes.push((start, delta));
            self.last = value;
        }
    }

    /// The reference's (acceleration, jerk) at `t`.
    pub fn acceleration_at(&self, t: f64, profile: &Profile) -> (f64, f64) {
        self.changes
            .iter()
            .fold((0.0, 0.0), |(a, j), &(t0, delta)| {
                let (c, dc) = profile.unit_acceleration(t - t0);
                (a + delta * c, j + delta * dc)
            })
    }

    /// The reference (value, rate) at `t`.
    pub fn at(&self, t: f64, profile: &Profile) -> (f64, f64) {
        self.changes
            .iter()
            .fold((self.origin, 0.0), |(x, v), &(t0, delta)| {
                let (c, dc) = profile.unit(t - t0);
                (x + delta * c, v + delta * dc)
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_acceleration_and_jerk_are_the_rates_derivatives() {
        // A shaped profile: central differences of (rate, acceleration)
        // against (acceleration, jerk), to the differences' O(h²) (h = 1e-5
        // s: about 1e-9 of the values here).
        let profile = Profile {
            slew_time: 10.0,
            impulses: Shaper::Zv.impulses(4.6, 0.1),
        };
        let reference = ReferenceState {
            started: true,
            origin: 0.1,
            last: 0.6,
            changes: vec![(0.5, 0.5)],
        };
        let h = 1e-5;
        for k in 1..120 {
            let t = 0.1 * k as f64;
            let (a, j) = reference.acceleration_at(t, &profile);
            let rate = |t| reference.at(t, &profile).1;
            let accel = |t| reference.acceleration_at(t, &profile).0;
            let da = (rate(t + h) - rate(t - h)) / (2.0 * h);
            let dj = (accel(t + h) - accel(t - h)) / (2.0 * h);
            // Away from each impulse's start and end, where the jerk jumps.
            let near_edge = profile
                .impulses
                .iter()
                .any(|&(d, _)| [0.5 + d, 10.5 + d].iter().any(|e| (t - e).abs() < 2.0 * h));
            if !near_edge {
                assert!((a - da).abs() < 1e-8, "{t}: {a} {da}");
                assert!((j - dj).abs() < 1e-7, "{t}: {j} {dj}");
            }
        }
    }
}
