//! The BeamController FMU: the digital controller of the `beam` crate
//! ([`beam::ControllerDesign`]) as a model of the version-neutral
//! `fmi_core`, served as a Co-Simulation FMU by the FMI layers. This crate
//! only maps the variable table to the controller; it has no unsafe code and
//! exports no entry points (`beam-controller-cdylib` does).
//!
//! A communication step of any length holds the inputs (the plant's
//! sensors, the references) and takes every sample t_k = t₀ + k T inside
//! it: the command put out from t_{k+1} is computed from the inputs at
//! t_k (one sample of computation delay), so no output depends on an input
//! set at the same communication point, and the commands at the sample
//! points do not depend on the step.

#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod documentation;
pub mod variables;

use std::sync::{Arc, OnceLock};

use beam::control::margins::Margins;
use beam::control::positioning::{Estimate, Identification};
use beam::control::setpoint::ReferenceState;
use beam::{
    ControllerDesign, ControllerParameters, ControllerState, DesignMethod, Inputs, Parameters,
    Shaper,
};
use fmi_core::{
    Context, Element, Model, ModelInfo, ModelTable, StepError, StepOutcome, TableCell, Value,
    Values,
};
use nalgebra::DVector;

use variables::*;

/// One configured controller with its state (the design is shared between
/// clones: an FMU state copies only what evolves).
pub struct BeamController {
    design: Arc<ControllerDesign>,
    /// The design loop's margins, computed when first asked for (shared
    /// between clones, as the design).
    margins: Arc<OnceLock<Result<Margins, String>>>,
    state: ControllerState,
    /// Time since the start (s): the controller's own clock.
    time: f64,
}

impl Clone for BeamController {
    fn clone(&self) -> Self {
        BeamController {
            design: Arc::clone(&self.design),
            margins: Arc::clone(&self.margins),
            state: self.state.clone(),
            time: self.time,
        }
    }

    /// Reuses the target's buffers: restoring an FMU state allocates nothing
    /// (but for a set-point history that grew).
    fn clone_from(&mut self, source: &Self) {
        self.design.clone_from(&source.design);
        self.margins.clone_from(&source.margins);
        self.state.clone_from(&source.state);
        self.time = source.time;
    }
}

impl BeamController {
    /// The parameters the importer set, in the controller's terms.
    pub fn parameters(values: &Values) -> Result<ControllerParameters, String> {
        let n_modes = Parameters::n_modes_from_i64(i64::from(values.integer(Var::NModes.vr())))
            .map_err(|e| e.to_string())?;
        let real = |v: Var| values.real(v.vr());
        let text = |e: beam::ParameterError| e.to_string();
        Ok(ControllerParameters {
            design: Parameters {
                length: real(Var::L),
                ei: real(Var::Ei),
                rho: real(Var::Rho),
                tip_mass: real(Var::TipMass),
                hub_inertia: real(Var::HubInertia),
                // The design model has no friction: the controller cannot
                // know the plant's.
                hub_damping: 0.0,
                hub_friction: 0.0,
                n_modes,
                basis: beam::Basis::from_value(values.integer(Var::Basis.vr())).map_err(text)?,
                zeta: real(Var::Zeta),
                control_enabled: false,
                zeta_c: real(Var::ZetaC),
                omega_r: real(Var::OmegaR),
                gauge_position: real(Var::GaugePosition),
            },
            method: DesignMethod::from_value(values.integer(Var::Design.vr())).map_err(text)?,
            sample_period: real(Var::SamplePeriod),
            observer_factor: real(Var::ObserverFactor),
            torque_limit: real(Var::TorqueLimit),
            flexible_damping: real(Var::ZetaFlex),
            slew_time: real(Var::SlewTime),
            shaper: Shaper::from_value(values.integer(Var::Shaper.vr())).map_err(text)?,
            integral_factor: real(Var::IntegralFactor),
            identify: values.boolean(Var::Identify.vr()),
        })
    }

    /// The inputs as the master set them.
    fn inputs(values: &Values) -> Inputs {
        let input = |v: Var| values.real(v.vr());
        Inputs {
            theta: input(Var::Theta),
            theta_dot: input(Var::ThetaDot),
            gauge_moment: input(Var::GaugeMoment),
            r: input(Var::R),
            theta_ref: input(Var::ThetaRef),
        }
    }
}

impl BeamController {
    /// The design loop's margins ([`Margins`]), on the design model.
    fn margins(&self) -> Result<&Margins, String> {
        self.margins
            .get_or_init(|| {
                Margins::new(&self.design, self.design.system()).map_err(|e| e.to_string())
            })
            .as_ref()
            .map_err(Clone::clone)
    }
}

impl Model for BeamController {
    fn cell() -> &'static TableCell {
        &variables::TABLE
    }

    fn build_info() -> ModelInfo {
        variables::build_info()
    }

    fn documentation(_table: &ModelTable) -> Result<String, String> {
        documentation::sections()
    }

    fn build(values: &Values, _context: &Context) -> Result<Self, String> {
        let params = Self::parameters(values)?;
        let design = ControllerDesign::new(&params).map_err(|e| e.to_string())?;
        Ok(BeamController {
            state: design.rest(),
            design: Arc::new(design),
            margins: Arc::new(OnceLock::new()),
            time: 0.0,
        })
    }

    fn compute(&self, (vr, _): Element, _values: &Values) -> Result<Value, String> {
        let design = &self.design;
        let gains = design.collocated().map(|c| c.gains);
        let structured = design.structured().map(|l| *l.tuning());
        let of_structured = |f: fn(&beam::control::structured::DampingLaw) -> f64| {
            structured.as_ref().map_or(0.0, f)
        };
        let value = match Var::from_vr(vr) {
            Some(Var::Tau) => design.command_at(&self.state, self.time),
            Some(Var::TipDeflectionEst) => design.estimate_at(&self.state, self.time),
            Some(Var::ThetaSet) => design.set_point_at(&self.state, self.time),
            Some(Var::SetPointGain) => design.set_point_gain(),
            Some(Var::PayloadEst) => design.payload_estimate(&self.state),
            Some(Var::FrictionEst) => design.estimate(&self.state).friction,
            Some(Var::Kp) => gains.map_or(of_structured(|l| l.kp), |g| g.kp),
            Some(Var::Kd) => gains.map_or(of_structured(|l| l.kd), |g| g.kd),
            Some(Var::RateFilter) => gains.map_or(of_structured(|l| l.rate_corner), |g| {
                g.rate_filter.unwrap_or(0.0)
            }),
            Some(Var::Ki) => design.integral_gain(),
            Some(Var::LeadZero) => of_structured(|l| l.lead_zero),
            Some(Var::LeadPole) => of_structured(|l| l.lead_pole),
            Some(Var::PpfGain) => of_structured(|l| l.ppf_gain),
            Some(Var::PpfFrequency) => of_structured(|l| l.ppf_frequency),
            Some(Var::PpfDamping) => of_structured(|l| l.ppf_damping),
            Some(Var::GaugeFeedthrough) => design.gauge_feedthrough(),
            Some(Var::Omega1) => design.first_mode().omega,
            Some(Var::Zeta1) => design.first_mode().zeta,
            Some(Var::GainMargin) => self.margins()?.gain_up,
            Some(Var::GainReductionMargin) => self.margins()?.gain_down,
            Some(Var::PhaseMargin) => self.margins()?.phase,
            _ => return Err(format!("value reference {vr} is not computed by the model")),
        };
        Ok(Value::Float64(value))
    }

    fn do_step(&mut self, values: &mut Values, h: f64) -> Result<StepOutcome, StepError> {
        let inputs = Self::inputs(values);
        let until = self.time + h;
        let mut next = self.state.clone();
        self.design.advance(&mut next, &inputs, until);
        let finite = next.commands.iter().all(|x| x.is_finite())
            && next.estimates.iter().all(|x| x.is_finite())
            && next.law.iter().all(|x| x.is_finite())
            && next
                .reference
                .at(until, self.design.profile())
                .0
                .is_finite();
        if !finite {
            return Err(StepError::Discard(format!(
                "the controller's state would overflow (inputs {inputs:?}); the step was not taken"
            )));
        }
        self.state = next;
        self.time = until;
        Ok(StepOutcome::OK)
    }

    /// The clock, the next sample, the commands and estimates, the law's
    /// state, the integral, the identification's sums and the estimate in
    /// use (tip mass, friction, whether identified), then the set-point's
    /// history (started, origin, last value, then each change's start and
    /// size).
    fn export_state(&self) -> Vec<f64> {
        let s = &self.state;
        let r = &s.reference;
        let mut v = vec![self.time, s.sample as f64];
        v.extend(s.commands);
        v.extend(s.estimates);
        v.extend(s.law.iter());
        v.push(s.integral);
        v.extend(s.identification.to_vec());
        v.extend([
            s.estimate.tip_mass,
            s.estimate.friction,
            f64::from(u8::from(s.estimate.identified)),
        ]);
        v.extend([f64::from(u8::from(r.started)), r.origin, r.last]);
        for &(t0, delta) in &r.changes {
            v.extend([t0, delta]);
        }
        v
    }

    fn import_state(&mut self, state: &[f64]) -> Result<(), String> {
        if let Some(bad) = state.iter().find(|x| !x.is_finite()) {
            return Err(format!("controller state holds a non-finite value {bad}"));
        }
        let n = self.design.law_state_len();
        let id = 6 + n + 1;
        let used = id + Identification::LEN;
        let history = used + 3;
        let fixed = history + 3;
        if state.len() < fixed || !(state.len() - fixed).is_multiple_of(2) {
            return Err(format!(
                "controller state has {} entries; its design needs {fixed} and two per set-point change",
                state.len()
            ));
        }
        let sample = state[1];
        if !(sample >= 0.0 && sample.fract() == 0.0 && sample < 2f64.powi(53)) {
            return Err(format!(
                "controller state's sample index {sample} is not a count"
            ));
        }
        let flag = |x: f64, what: &str| {
            if x == 0.0 {
                Ok(false)
            } else if x == 1.0 {
                Ok(true)
            } else {
                Err(format!(
                    "controller state's {what} flag is {x}, neither 0 nor 1"
                ))
            }
        };
        let started = flag(state[history], "started")?;
        let identified = flag(state[used + 2], "identified")?;
        let identification = Identification::from_slice(&state[id..used]).ok_or_else(|| {
            "controller state's identification flag is neither 0 nor 1".to_string()
        })?;
        let tip_mass = state[used];
        self.time = state[0];
        self.state = ControllerState {
            sample: sample as u64,
            commands: [state[2], state[3]],
            estimates: [state[4], state[5]],
            law: DVector::from_column_slice(&state[6..6 + n]),
            integral: state[6 + n],
            identification,
            estimate: Estimate {
                tip_mass,
                inertia: self.design.inertia_with(tip_mass),
                friction: state[used + 1],
                identified,
            },
            reference: ReferenceState {
                started,
                origin: state[history + 1],
                last: state[history + 2],
                changes: state[fixed..]
                    .chunks_exact(2)
                    .map(|c| (c[0], c[1]))
                    .collect(),
            },
        };
        Ok(())
    }

    fn partial_derivative(
        &self,
        (unknown, _): Element,
        (known, _): Element,
        _values: &Values,
    ) -> Result<f64, String> {
        match (Var::from_vr(unknown), Var::from_vr(known)) {
            // The outputs are computed from earlier samples: no input reaches
            // them at the same communication point.
            (
                Some(
                    Var::Tau
                    | Var::TipDeflectionEst
                    | Var::ThetaSet
                    | Var::PayloadEst
                    | Var::FrictionEst,
                ),
                Some(_),
            ) => Ok(0.0),
            _ => Err(format!(
                "the pair ({unknown}, {known}) is not an output and an input"
            )),
        }
    }
}
