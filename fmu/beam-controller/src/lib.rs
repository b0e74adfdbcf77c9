//! The BeamController FMU: the digital controller of the `beam` crate
//! ([`beam::ControllerDesign`]) as a model of the version-neutral
//! `fmi_core`, served as a Co-Simulation FMU by the FMI layers. This crate
//! only maps the variable table to the controller; it has no unsafe code and
//! exports no entry points (`beam-controller-cdylib` does).
//!
//! A communication step from t_k holds the inputs (the plant's sensors, the
//! references) and runs one sample per sample period in it: the command put
//! out at t_{k+1} is computed from the inputs at t_k (one sample of
//! computation delay), so no output depends on an input set at the same
//! communication point.

#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod variables;

use std::sync::Arc;

use beam::{ControllerDesign, ControllerParameters, ControllerState, Parameters, Sensors};
use fmi_core::{Element, Interface, Model, ModelInfo, StepError, TableCell, Value, Values};
use nalgebra::DVector;

use variables::*;

/// A communication step must be a whole number of sample periods to this
/// relative precision (shared/spec/system.md).
const WHOLE_SAMPLES: f64 = 1e-9;

/// One configured controller with its state (the design is shared between
/// clones: an FMU state copies only what evolves).
pub struct BeamController {
    design: Arc<ControllerDesign>,
    state: ControllerState,
}

impl Clone for BeamController {
    fn clone(&self) -> Self {
        BeamController {
            design: Arc::clone(&self.design),
            state: self.state.clone(),
        }
    }

    /// Reuses the target's buffers: restoring an FMU state allocates nothing.
    fn clone_from(&mut self, source: &Self) {
        self.design.clone_from(&source.design);
        self.state.clone_from(&source.state);
    }
}

impl BeamController {
    /// The parameters the importer set, in the controller's terms.
    pub fn parameters(values: &Values) -> Result<ControllerParameters, String> {
        let n_modes = Parameters::n_modes_from_i64(i64::from(values.integer(Var::NModes.vr())))
            .map_err(|e| e.to_string())?;
        let real = |v: Var| values.real(v.vr());
        Ok(ControllerParameters {
            design: Parameters {
                length: real(Var::L),
                ei: real(Var::Ei),
                rho: real(Var::Rho),
                tip_mass: real(Var::TipMass),
                hub_inertia: real(Var::HubInertia),
                n_modes,
                basis: beam::Basis::from_value(values.integer(Var::Basis.vr()))
                    .map_err(|e| e.to_string())?,
                zeta: real(Var::Zeta),
                control_enabled: false,
                zeta_c: real(Var::ZetaC),
                omega_r: real(Var::OmegaR),
            },
            sample_period: real(Var::SamplePeriod),
            observer_factor: real(Var::ObserverFactor),
            torque_limit: real(Var::TorqueLimit),
            flexible_damping: real(Var::ZetaFlex),
            sensors: if values.boolean(Var::UseRootMoment.vr()) {
                Sensors::All
            } else {
                Sensors::Collocated
            },
        })
    }

    /// The number of samples in a step of `h`, or why `h` is not a whole
    /// number of sample periods.
    fn samples(&self, h: f64) -> Result<u64, String> {
        let t = self.design.params().sample_period;
        let m = (h / t).round();
        if m >= 1.0 && (h - m * t).abs() <= WHOLE_SAMPLES * h {
            Ok(m as u64)
        } else {
            Err(format!(
                "communicationStepSize = {h} is not a whole multiple of sample_period = {t} (to 1e-9 relative): the controller samples every sample_period"
            ))
        }
    }
}

impl Model for BeamController {
    fn cell() -> &'static TableCell {
        &variables::TABLE
    }

    fn build_info() -> ModelInfo {
        variables::build_info()
    }

    fn build(values: &Values, _start_time: f64, _interface: Interface) -> Result<Self, String> {
        let params = Self::parameters(values)?;
        let design = ControllerDesign::new(&params).map_err(|e| e.to_string())?;
        Ok(BeamController {
            state: design.rest(),
            design: Arc::new(design),
        })
    }

    fn compute(&self, (vr, _): Element, _values: &Values) -> Result<Value, String> {
        match Var::from_vr(vr) {
            Some(Var::Tau) => Ok(Value::Real(self.state.command)),
            Some(Var::TipDeflectionEst) => Ok(Value::Real(
                self.design.tip_deflection_estimate(&self.state),
            )),
            Some(Var::SetPointGain) => Ok(Value::Real(self.design.set_point_gain())),
            _ => Err(format!("value reference {vr} is not computed by the model")),
        }
    }

    fn do_step(&mut self, values: &Values, h: f64) -> Result<(), StepError> {
        let samples = self.samples(h).map_err(StepError::Refused)?;
        let input = |v: Var| values.real(v.vr());
        let sensors: Vec<f64> = match self.design.params().sensors {
            Sensors::All => vec![
                input(Var::Theta),
                input(Var::ThetaDot),
                input(Var::RootMoment),
            ],
            Sensors::Collocated => vec![input(Var::Theta), input(Var::ThetaDot)],
        };
        let (r, theta_ref) = (input(Var::R), input(Var::ThetaRef));
        let mut next = self.state.clone();
        for _ in 0..samples {
            self.design.sample(&mut next, &sensors, r, theta_ref);
        }
        if !(next.command.is_finite() && next.estimate.iter().all(|x| x.is_finite())) {
            return Err(StepError::Discard(format!(
                "the observer's estimate would overflow (sensors {sensors:?}); the step was not taken"
            )));
        }
        self.state = next;
        Ok(())
    }

    /// The estimate, then the command.
    fn export_state(&self) -> Vec<f64> {
        let mut v = self.state.estimate.as_slice().to_vec();
        v.push(self.state.command);
        v
    }

    fn import_state(&mut self, state: &[f64]) -> Result<(), String> {
        let n = self.design.order();
        if state.len() != n + 1 {
            return Err(format!(
                "controller state has {} entries; its design model needs {}",
                state.len(),
                n + 1
            ));
        }
        if let Some(bad) = state.iter().find(|x| !x.is_finite()) {
            return Err(format!("controller state holds a non-finite value {bad}"));
        }
        self.state = ControllerState {
            estimate: DVector::from_column_slice(&state[..n]),
            command: state[n],
        };
        Ok(())
    }

    fn partial_derivative(
        &self,
        (unknown, _): Element,
        (known, _): Element,
    ) -> Result<f64, String> {
        match (Var::from_vr(unknown), Var::from_vr(known)) {
            // The outputs are computed from earlier samples: no input reaches
            // them at the same communication point.
            (Some(Var::Tau | Var::TipDeflectionEst), Some(_)) => Ok(0.0),
            _ => Err(format!(
                "the pair ({unknown}, {known}) is not an output and an input"
            )),
        }
    }
}
