//! The tip accelerometer: the tip's tangential acceleration a as a sensor
//! reads it, through a second-order Butterworth low-pass of cut-off
//! frequency f_a (−3 dB there, ζ = 1/√2), the response of a seismic
//! accelerometer with its signal conditioning:
//!
//! ä_m + 2ζω ȧ_m + ω² a_m = ω² a,  ω = 2π f_a.
//!
//! Its two states (a_m, ȧ_m) follow the plant's: a system instrumented
//! with it ([`Accelerometer::instrument`]) has them last, driven by the
//! plant and not acting on it, and puts out a_m as
//! [`Output::TipAcceleration`], which then no longer sees the torque
//! directly. The acceleration itself is a sum over every mode whose high
//! modes do not decay in N (at the direct drive each mode's hub residue is
//! alike); through the filter mode k weighs (ω/ω_k)² and the reading
//! converges.

use nalgebra::{DMatrix, DVector};

use crate::params::ParameterError;
use crate::plant::state_space::{Output, StateSpace};

/// The damping ratio of the filter: Butterworth, flat to its cut-off.
pub const DAMPING: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// The default cut-off (Hz): a twentieth of the 3 ms sample rate, below
/// its Nyquist frequency (167 Hz) by a factor of 8, above the first three
/// flexible modes of the thesis beam at either hub.
pub const DEFAULT_BANDWIDTH: f64 = 20.0;

/// A second-order Butterworth accelerometer of cut-off `bandwidth` (Hz).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Accelerometer {
    bandwidth: f64,
}

impl Accelerometer {
    /// A filter of cut-off `bandwidth` (Hz, finite and > 0).
    pub fn new(bandwidth: f64) -> Result<Self, ParameterError> {
        if bandwidth.is_finite() && bandwidth > 0.0 {
            Ok(Accelerometer { bandwidth })
        } else {
            Err(ParameterError {
                name: "accelerometer_bandwidth",
                value: format!("{bandwidth}"),
                allowed: "finite and > 0",
            })
        }
    }

    /// The cut-off (Hz).
    pub fn bandwidth(&self) -> f64 {
        self.bandwidth
    }

    /// The filter's natural frequency ω = 2π f_a (rad/s).
    pub fn omega(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.bandwidth
    }

    /// (ȧ_m, ä_m) at the reading `state` = (a_m, ȧ_m) under the
    /// acceleration `a`.
    pub fn rates(&self, state: [f64; 2], a: f64) -> [f64; 2] {
        let w = self.omega();
        [
            state[1],
            w * w * (a - state[0]) - 2.0 * DAMPING * w * state[1],
        ]
    }

    /// The filter's own 2×2 system matrix and the column a enters by, in
    /// the coordinates (a_m, ȧ_m / s): s = 1 physical, s = ω scaled (a
    /// matrix of norm ω rather than ω², for the exponential).
    pub fn matrices(&self, s: f64) -> ([[f64; 2]; 2], [f64; 2]) {
        let w = self.omega();
        (
            [[0.0, s], [-w * w / s, -2.0 * DAMPING * w]],
            [0.0, w * w / s],
        )
    }

    /// `system` with the accelerometer's two states (a_m, ȧ_m) appended,
    /// driven by its [`Output::TipAcceleration`] row (C_a x + D_a u), and
    /// that output replaced by the reading a_m (no feedthrough). Every
    /// other output, and the plant's own states, are as they were.
    pub fn instrument(&self, system: &StateSpace) -> StateSpace {
        self.instrument_in(system, 1.0)
    }

    /// [`Accelerometer::instrument`] with the states (a_m, ȧ_m / ω), for
    /// exact stepping (the scaled modal system's convention).
    pub fn instrument_scaled(&self, system: &StateSpace) -> StateSpace {
        self.instrument_in(system, self.omega())
    }

    fn instrument_in(&self, system: &StateSpace, s: f64) -> StateSpace {
        let n = system.order();
        let row = Output::TipAcceleration.index();
        let (f, g) = self.matrices(s);
        let mut a = DMatrix::zeros(n + 2, n + 2);
        a.view_mut((0, 0), (n, n)).copy_from(&system.a);
        for j in 0..n {
            a[(n + 1, j)] = g[1] * system.c[(row, j)];
        }
        for (i, fi) in f.iter().enumerate() {
            for (j, fij) in fi.iter().enumerate() {
                a[(n + i, n + j)] = *fij;
            }
        }
        let mut b = DVector::zeros(n + 2);
        b.rows_mut(0, n).copy_from(&system.b);
        b[n + 1] = g[1] * system.d[row];
        let mut c = DMatrix::zeros(system.c.nrows(), n + 2);
        c.view_mut((0, 0), (system.c.nrows(), n))
            .copy_from(&system.c);
        c.row_mut(row).fill(0.0);
        c[(row, n)] = 1.0;
        let mut d = system.d.clone();
        d[row] = 0.0;
        StateSpace { a, b, c, d }
    }
}

impl Default for Accelerometer {
    fn default() -> Self {
        Accelerometer {
            bandwidth: DEFAULT_BANDWIDTH,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{BeamSystem, Parameters, Simulator};

    #[test]
    fn bad_bandwidths_are_refused_by_name() {
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = Accelerometer::new(bad).unwrap_err();
            assert_eq!(e.name, "accelerometer_bandwidth");
        }
    }

    #[test]
    fn the_filter_has_unit_dc_gain_and_is_3_db_down_at_its_cut_off() {
        let acc = Accelerometer::new(20.0).unwrap();
        let (f, g) = acc.matrices(1.0);
        let gain = |w: f64| {
            // H(s) = g₁ / (s² − f₁₁ s − f₁₀) at s = i w.
            let re = -w * w - f[1][0];
            let im = -f[1][1] * w;
            g[1] / (re * re + im * im).sqrt()
        };
        // Exact formulas in double precision: a few ulps.
        assert!((gain(0.0) - 1.0).abs() < 1e-14);
        assert!((gain(acc.omega()) - DAMPING).abs() < 1e-14);
    }

    #[test]
    fn the_instrumented_plant_reads_the_filtered_acceleration() {
        let system = BeamSystem::new(&Parameters::DEFAULT).unwrap();
        let plant = system.system();
        let acc = Accelerometer::default();
        let measured = acc.instrument_scaled(plant);
        let n = plant.order();
        assert_eq!(measured.order(), n + 2);
        let row = Output::TipAcceleration.index();
        assert_eq!(measured.d[row], 0.0);
        // The plant's states and its other outputs are untouched.
        assert_eq!(measured.a.view((0, 0), (n, n)), plant.a);
        assert!(measured.a.view((0, n), (n, 2)).iter().all(|&v| v == 0.0));
        for o in Output::ALL
            .iter()
            .filter(|&&o| o != Output::TipAcceleration)
        {
            let i = o.index();
            assert_eq!(
                measured.c.view((i, 0), (1, n)),
                plant.c.view((i, 0), (1, n))
            );
            assert_eq!(measured.d[i], plant.d[i]);
        }
        // Under a held torque the reading settles where the acceleration
        // does: the rigid body's a = L τ / J (the flexible modes damp out).
        // Step until both agree; the damped modes' transients (ζ = 0.01,
        // ω₁ ≈ 1 rad/s) decay as e^(−0.01 t): at 3000 s to 1e-13.
        let mut plant_sim = Simulator::new(plant.clone());
        let mut measured_sim = Simulator::new(measured);
        for _ in 0..3000 {
            plant_sim.step(0.1, 1.0).unwrap();
            measured_sim.step(0.1, 1.0).unwrap();
        }
        let truth = plant_sim.output(Output::TipAcceleration, 0.1);
        let read = measured_sim.output(Output::TipAcceleration, 0.1);
        // Relative to the 0.1 τ acceleration: the filter's lag of a
        // constant acceleration is nil, its steady error the transients'.
        assert!((read - truth).abs() < 1e-9 * truth.abs(), "{read} {truth}");
    }
}
