//! How far the digital controller tolerates a plant that is not its design
//! model: the spectral radius of the sampled loop (plant, delay, feedback,
//! observer) below 1 is stable, above 1 it grows (until the torque limit).
//!
//! The robustness set of `shared/spec/system.md`: FlexibleBeam with
//! `n_modes` from the design's to 20, a payload of 0 to 0.5 kg the design
//! does not know, both bases, at the hub inertia the design knows. Its
//! converged plants (20 modes) are the physical beam; the truncated ones
//! carry in their highest assumed mode an artefact (at N = 8 it sits at
//! 336 rad/s where the beam's 8th mode is 198, with 25 times the hub
//! residue), which a plant FMU run at that `n_modes` has too.
//!
//! This makes the thesis's conclusion 2 ("flexibility limits the system
//! performance achieved by feedback control") quantitative: the thesis's
//! pole choice through an observer is destabilised by the modes it does not
//! model; the collocated law holds everywhere, at a damping the hub's
//! inertia decides ([`crate::control::collocated`]).

use std::fmt;

use crate::control::digital::{ControllerDesign, ControllerParameters, DesignMethod};
use crate::control::structured::direct_drive_design;
use crate::params::{Basis, Parameters};
use crate::{BeamSystem, ModelError, MAX_MODES};

/// The payloads (kg, beyond the design's) of the robustness set.
pub const PAYLOADS: [f64; 7] = [0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5];

/// The payloads of the converged-plant columns.
pub const CONVERGED_PAYLOADS: [f64; 3] = [0.0, 0.2, 0.5];

/// A plant of the study.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// What differs from the design model.
    pub label: String,
    /// The plant's parameters.
    pub plant: Parameters,
}

/// The plant of the design model with `n_modes`, `basis` and `payload` more
/// at the tip.
fn case(design: &Parameters, n_modes: usize, basis: Basis, payload: f64) -> Case {
    Case {
        label: format!("n_modes {n_modes}, {}, +{payload} kg", basis.name()),
        plant: Parameters {
            n_modes,
            basis,
            tip_mass: design.tip_mass + payload,
            control_enabled: false,
            ..*design
        },
    }
}

/// The converged plants: 20 modes in the payload basis, with each of
/// [`CONVERGED_PAYLOADS`].
pub fn converged_plants(design: &Parameters) -> Vec<Case> {
    CONVERGED_PAYLOADS
        .iter()
        .map(|&m| case(design, MAX_MODES, Basis::ClampedPayload, m))
        .collect()
}

/// The robustness set: every `n_modes` from the design's to 20, both bases,
/// every payload of [`PAYLOADS`].
pub fn robustness_set(design: &Parameters) -> Vec<Case> {
    let mut cases = Vec::new();
    for basis in Basis::ALL {
        for &m in &PAYLOADS {
            for n in design.n_modes..=MAX_MODES {
                cases.push(case(design, n, basis, m));
            }
        }
    }
    cases
}

/// The physical robustness set of `shared/spec/system.md` ("Positioning,
/// margins and the plant basis"): the `system` basis, whose retained modes
/// are all exact, at every `n_modes` from the design's to 20, and the
/// converged clamped-payload plant (20 modes), each with every payload of
/// [`PAYLOADS`] the design does not know. No plant of it has an artefact
/// mode.
pub fn physical_set(design: &Parameters) -> Vec<Case> {
    let mut cases = Vec::new();
    for &m in &PAYLOADS {
        for n in design.n_modes..=MAX_MODES {
            cases.push(case(design, n, Basis::System, m));
        }
        cases.push(case(design, MAX_MODES, Basis::ClampedPayload, m));
    }
    cases
}

/// One controller against the plants.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The controller.
    pub params: ControllerParameters,
    /// The spectral radius against each converged plant.
    pub converged: Vec<f64>,
    /// The largest spectral radius over the robustness set, and its plant.
    pub worst: (f64, String),
}

/// The study: a row per controller.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The controllers, each with its results.
    pub rows: Vec<Row>,
}

/// The controllers of the study: every law at its defaults, on the design
/// model of `base` at each of `hub_inertias` (the structured law on its
/// tuning's kind of model, N = 4 in the system basis).
pub fn controllers(base: &ControllerParameters, hub_inertias: &[f64]) -> Vec<ControllerParameters> {
    let mut out = Vec::new();
    for &hub_inertia in hub_inertias {
        for method in DesignMethod::ALL {
            let mut design = Parameters {
                hub_inertia,
                ..base.design
            };
            if method == DesignMethod::Structured {
                let tuned = direct_drive_design();
                design.n_modes = tuned.n_modes;
                design.basis = tuned.basis;
            }
            out.push(ControllerParameters {
                method,
                design,
                ..*base
            });
        }
    }
    out
}

/// The spectral radius of each controller against the converged plants and
/// the worst over the robustness set.
pub fn study(controllers: &[ControllerParameters]) -> Result<Table, ModelError> {
    let rows = controllers
        .iter()
        .map(|params| {
            let controller = ControllerDesign::new(params)?;
            let radius = |c: &Case| controller.spectral_radius(&BeamSystem::new(&c.plant)?);
            let converged = converged_plants(&params.design)
                .iter()
                .map(radius)
                .collect::<Result<Vec<_>, _>>()?;
            let mut worst = (0.0, String::new());
            for c in robustness_set(&params.design) {
                let r = radius(&c)?;
                if r > worst.0 {
                    worst = (r, c.label);
                }
            }
            Ok(Row {
                params: *params,
                converged,
                worst,
            })
        })
        .collect::<Result<Vec<_>, ModelError>>()?;
    Ok(Table { rows })
}

impl fmt::Display for Table {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:<16} {:>12}", "design", "hub_inertia")?;
        for m in CONVERGED_PAYLOADS {
            write!(f, " {:>18}", format!("N=20, +{m} kg"))?;
        }
        writeln!(f, "  worst over the robustness set")?;
        for row in &self.rows {
            write!(
                f,
                "{:<16} {:>12}",
                row.params.method.name(),
                row.params.design.hub_inertia
            )?;
            for r in &row.converged {
                let verdict = if *r < 1.0 { "stable" } else { "UNSTABLE" };
                write!(f, " {r:>9.6} {verdict:>8}")?;
            }
            writeln!(f, "  {:.6} ({})", row.worst.0, row.worst.1)?;
        }
        Ok(())
    }
}
