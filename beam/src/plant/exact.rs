//! Exact natural frequencies of the continuous beam with hub inertia and tip
//! mass, and a report of how far the assumed-modes model is from them.
//!
//! Y(x) = A cos βx + B sin βx + C cosh βx + D sinh βx, β⁴ = rho ω²/EI, with
//! Y(0) = 0, EI Y''(0) + J ω² Y'(0) = 0, Y''(L) = 0, EI Y'''(L) + m ω² Y(L) = 0.
//! With λ = βL, j = J/(rho L³), μ = m/(rho L), its positive roots λ give
//! ω = λ² √(EI/rho) / L²; they are found from a determinant in which no
//! term grows with λ ([`crate::plant::shapes::system_roots`], the `system`
//! basis's), so that they hold to the last bit up to the 20th mode with a
//! hub (the cosh-scaled form of the four coefficients loses every digit
//! there: with 0.5 kg·m² it put spurious roots near 388 rad/s).

use std::fmt;

use crate::params::{Basis, Parameters};
use crate::plant::assumed_modes::AssumedModesModel;
use crate::plant::shapes::{system_roots, SystemShape};
use crate::ModelError;

/// The first `count` exact flexible natural frequencies (rad/s) of the continuous beam.
pub fn exact_frequencies(params: &Parameters, count: usize) -> Result<Vec<f64>, ModelError> {
    params.validate()?;
    let l = params.length;
    let j = params.hub_inertia / (params.rho * l.powi(3));
    let mu = params.tip_mass / (params.rho * l);
    let scale = (params.ei / params.rho).sqrt() / (l * l);
    let roots = system_roots(count, j, mu)?;
    Ok(roots.into_iter().map(|x| x * x * scale).collect())
}

/// The exact residues of the hub's response to the torque, θ/τ =
/// Σ r_k/(s² + ω_k²) (+ the rigid mode's): r_k = s_k²/m_k for the first
/// `count` flexible modes of the free system, s_k = Y_k'(0) its hub slope
/// and m_k = ρ ∫Y_k² + tip_mass Y_k(L)² + hub_inertia s_k² its modal mass
/// ([`SystemShape`], scaled to ∫Y² = L).
pub fn exact_hub_residues(params: &Parameters, count: usize) -> Result<Vec<f64>, ModelError> {
    params.validate()?;
    let l = params.length;
    let j = params.hub_inertia / (params.rho * l.powi(3));
    let mu = params.tip_mass / (params.rho * l);
    Ok(SystemShape::modes(count, l, j, mu)?
        .iter()
        .map(|s| {
            let slope = s.hub_slope;
            let tip = s.tip_value() + slope * l;
            let modal =
                params.rho * l + params.tip_mass * tip * tip + params.hub_inertia * slope * slope;
            slope * slope / modal
        })
        .collect())
}

/// One row of a fidelity report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FidelityRow {
    /// Flexible mode number, from 1.
    pub mode: usize,
    /// Assumed-modes frequency (rad/s).
    pub assumed: f64,
    /// Exact frequency of the continuous beam (rad/s).
    pub exact: f64,
    /// (assumed − exact)/exact; ≥ 0 up to round-off (Rayleigh-Ritz bounds from above).
    pub relative_error: f64,
    /// The model's hub residue of the mode ([`AssumedModesModel::hub_residues`]).
    pub residue: f64,
    /// The free system's ([`exact_hub_residues`]).
    pub exact_residue: f64,
}

impl FidelityRow {
    /// (residue − exact)/exact: how much more (> 0) or less the hub's torque
    /// drives the mode than it should.
    pub fn residue_error(&self) -> f64 {
        (self.residue - self.exact_residue) / self.exact_residue
    }
}

/// Each assumed-modes frequency beside the exact one.
#[derive(Debug, Clone)]
pub struct FidelityReport {
    /// One row per flexible mode of the model.
    pub rows: Vec<FidelityRow>,
}

impl FidelityReport {
    /// Compares every frequency of `model` with the continuous beam's.
    pub fn new(model: &AssumedModesModel) -> Result<Self, ModelError> {
        let assumed = model.frequencies();
        let exact = exact_frequencies(model.params(), assumed.len())?;
        let exact_residues = exact_hub_residues(model.params(), assumed.len())?;
        let rows = assumed
            .iter()
            .zip(&exact)
            .zip(model.hub_residues().iter().zip(&exact_residues))
            .enumerate()
            .map(|(i, ((&a, &e), (&r, &er)))| FidelityRow {
                mode: i + 1,
                assumed: a,
                exact: e,
                relative_error: (a - e) / e,
                residue: r,
                exact_residue: er,
            })
            .collect();
        Ok(FidelityReport { rows })
    }
}

impl FidelityReport {
    /// The report of the default beam ([`Parameters::DEFAULT`]) with
    /// `n_modes` modes of `basis`, `hub_inertia` and `tip_mass`: a row of
    /// the bases' tables.
    pub fn of_default_beam(
        n_modes: usize,
        basis: Basis,
        hub_inertia: f64,
        tip_mass: f64,
    ) -> Result<Self, ModelError> {
        FidelityReport::new(&AssumedModesModel::new(&Parameters {
            n_modes,
            basis,
            hub_inertia,
            tip_mass,
            ..Parameters::DEFAULT
        })?)
    }

    /// The three relative errors the bases' tables show: of `omega[1]`, of
    /// the top mode's `omega[N]` ([`FidelityReport::top_error`]) and the
    /// worst hub residue's ([`FidelityReport::worst_residue_error`]).
    pub fn errors(&self) -> [f64; 3] {
        [
            self.rows[0].relative_error,
            self.top_error(),
            self.worst_residue_error(),
        ]
    }

    /// The relative error of the highest retained frequency, `omega[N]`:
    /// where a truncated clamped basis keeps its artefact.
    pub fn top_error(&self) -> f64 {
        self.rows.last().map_or(0.0, |r| r.relative_error)
    }

    /// The largest [`FidelityRow::residue_error`] in magnitude, with its sign.
    pub fn worst_residue_error(&self) -> f64 {
        self.rows
            .iter()
            .map(FidelityRow::residue_error)
            .max_by(|a, b| a.abs().total_cmp(&b.abs()))
            .unwrap_or(0.0)
    }
}

impl fmt::Display for FidelityReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "mode  assumed (rad/s)  exact (rad/s)  relative error  hub residue error"
        )?;
        for r in &self.rows {
            writeln!(
                f,
                "{:>4}  {:>15.6}  {:>13.6}  {:>14.3e}  {:>17.3e}",
                r.mode,
                r.assumed,
                r.exact,
                r.relative_error,
                r.residue_error()
            )?;
        }
        Ok(())
    }
}
