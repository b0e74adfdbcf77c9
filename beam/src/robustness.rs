//! How far the digital controller tolerates a plant that is not its design
//! model: the spectral radius of the sampled loop (plant, delay, observer,
//! feedback) for plants with more modes than the design (spill-over) and
//! with a payload the design does not know, for the controller's choices.
//! Below 1 the loop is stable, above 1 it grows (until the torque limit).
//!
//! This makes the thesis's conclusion 2 ("flexibility limits the system
//! performance achieved by feedback control") quantitative: the thesis's
//! pole choice with a fast observer that reads every sensor is destabilised
//! by the first mode it does not model; robustness is bought by giving up
//! performance (collocated sensors only, a slow observer, little active
//! damping), and a payload error still destabilises it.

use std::fmt;

use crate::params::Parameters;
use crate::sampled::{ControllerDesign, ControllerParameters, Sensors};
use crate::{BeamSystem, ModelError};

/// A controller variant of the study.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Choice {
    /// What it is, in words.
    pub label: &'static str,
    /// Its parameters.
    pub params: ControllerParameters,
}

/// A plant of the study.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// What differs from the design model.
    pub label: String,
    /// The plant's parameters.
    pub plant: Parameters,
}

/// The study: spectral radius per choice (rows) and case (columns).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The controller variants.
    pub choices: Vec<Choice>,
    /// The plants.
    pub cases: Vec<Case>,
    /// The spectral radius, `radius[choice][case]`.
    pub radius: Vec<Vec<f64>>,
}

/// The controller variants compared: the default design (the thesis's pole
/// choice, every sensor, observer 4× the design poles), a slower observer,
/// the collocated sensors only, and their combination with less active
/// damping of the flexible modes.
pub fn choices(base: &ControllerParameters) -> Vec<Choice> {
    let with = |label, f: f64, sensors: Sensors, zeta_flex: f64| Choice {
        label,
        params: ControllerParameters {
            observer_factor: f,
            sensors,
            flexible_damping: zeta_flex,
            ..*base
        },
    };
    let zeta_c = base.design.zeta_c;
    vec![
        with(
            "default: all sensors, observer x4, zeta_flex = zeta_c",
            base.observer_factor,
            Sensors::All,
            zeta_c,
        ),
        with("all sensors, observer x1", 1.0, Sensors::All, zeta_c),
        with("all sensors, observer x0.25", 0.25, Sensors::All, zeta_c),
        with(
            "collocated (theta, theta_dot), observer x4",
            base.observer_factor,
            Sensors::Collocated,
            zeta_c,
        ),
        with(
            "collocated, observer x0.25",
            0.25,
            Sensors::Collocated,
            zeta_c,
        ),
        with(
            "collocated, observer x0.25, zeta_flex = 0.1",
            0.25,
            Sensors::Collocated,
            0.1,
        ),
    ]
}

/// The plants compared: the design model with 1 to 6 more modes, and with
/// 0.05 kg and 0.2 kg more payload at the tip.
pub fn cases(design: &Parameters) -> Vec<Case> {
    let mut cases: Vec<Case> = (1..=6)
        .filter(|extra| design.n_modes + extra <= crate::MAX_MODES)
        .map(|extra| Case {
            label: format!("+{extra} mode{}", if extra == 1 { "" } else { "s" }),
            plant: Parameters {
                n_modes: design.n_modes + extra,
                control_enabled: false,
                ..*design
            },
        })
        .collect();
    for payload in [0.05, 0.2] {
        cases.push(Case {
            label: format!("+{payload} kg payload"),
            plant: Parameters {
                tip_mass: design.tip_mass + payload,
                control_enabled: false,
                ..*design
            },
        });
    }
    cases
}

/// The spectral radius of every choice against every case.
pub fn study(base: &ControllerParameters) -> Result<Table, ModelError> {
    let choices = choices(base);
    let cases = cases(&base.design);
    let plants = cases
        .iter()
        .map(|c| BeamSystem::new(&c.plant))
        .collect::<Result<Vec<_>, _>>()?;
    let radius = choices
        .iter()
        .map(|choice| {
            let controller = ControllerDesign::new(&choice.params)?;
            plants
                .iter()
                .map(|p| controller.spectral_radius(p))
                .collect::<Result<Vec<_>, _>>()
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Table {
        choices,
        cases,
        radius,
    })
}

impl fmt::Display for Table {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:<52}", "controller")?;
        for c in &self.cases {
            write!(f, " {:>17}", c.label)?;
        }
        writeln!(f)?;
        for (choice, row) in self.choices.iter().zip(&self.radius) {
            write!(f, "{:<52}", choice.label)?;
            for r in row {
                let verdict = if *r < 1.0 { "stable" } else { "UNSTABLE" };
                write!(f, " {:>8.5} {:>8}", r, verdict)?;
            }
            writeln!(f)?;
        }
        Ok(())
    }
}
