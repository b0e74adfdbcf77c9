//! The FlexibleBeam FMU: the beam model of the `beam` crate served as an FMI
//! 2.0 Co-Simulation FMU by the generic `fmi2` layer. This crate only maps the
//! variable table to the model; it has no unsafe code, and exports no entry
//! points (`flexible-beam-cdylib` does).

#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod variables;

use std::sync::Arc;

use beam::{BeamSystem, ModelError, Output, Parameters, Simulator};
use fmi2::{Model, ModelInfo, StepError, TableCell, Value, ValueReference, Values};
use nalgebra::DVector;

use variables::*;

/// One configured beam with its simulator (the configuration is shared
/// between clones: an FMU state copies only what evolves).
pub struct FlexibleBeam {
    system: Arc<BeamSystem>,
    simulator: Simulator,
    /// C x at the current state, formed in one pass after every step (and
    /// build or restore); an output is C_i x + D_i u.
    cx: [f64; Output::ALL.len()],
    /// The feedthrough D, per output.
    d: [f64; Output::ALL.len()],
}

impl Clone for FlexibleBeam {
    fn clone(&self) -> Self {
        FlexibleBeam {
            system: Arc::clone(&self.system),
            simulator: self.simulator.clone(),
            cx: self.cx,
            d: self.d,
        }
    }

    /// Reuses the target's buffers: restoring an FMU state allocates nothing.
    fn clone_from(&mut self, source: &Self) {
        self.system.clone_from(&source.system);
        self.simulator.clone_from(&source.simulator);
        self.cx = source.cx;
        self.d = source.d;
    }
}

impl FlexibleBeam {
    /// The parameters the importer set, in the model's terms.
    pub fn parameters(values: &Values) -> Result<Parameters, String> {
        let n_modes = Parameters::n_modes_from_i64(i64::from(values.integer(Var::NModes.vr())))
            .map_err(|e| e.to_string())?;
        let real = |v: Var| values.real(v.vr());
        Ok(Parameters {
            length: real(Var::L),
            ei: real(Var::Ei),
            rho: real(Var::Rho),
            tip_mass: real(Var::TipMass),
            hub_inertia: real(Var::HubInertia),
            n_modes,
            zeta: real(Var::Zeta),
            control_enabled: values.boolean(Var::ControlEnabled.vr()),
            zeta_c: real(Var::ZetaC),
            omega_r: real(Var::OmegaR),
        })
    }
}

impl FlexibleBeam {
    /// cx = C x, column by column (C is column-major with six rows, so each
    /// column is contiguous and the inner loop vectorises).
    fn refresh_outputs(&mut self) {
        let c = self.system.system().c.as_slice();
        let mut cx = [0.0; Output::ALL.len()];
        for (column, &x) in c
            .chunks_exact(Output::ALL.len())
            .zip(self.simulator.state().iter())
        {
            for (acc, &cij) in cx.iter_mut().zip(column) {
                *acc += cij * x;
            }
        }
        self.cx = cx;
    }
}

impl Model for FlexibleBeam {
    fn cell() -> &'static TableCell {
        &variables::TABLE
    }

    fn build_info() -> ModelInfo {
        variables::build_info()
    }

    fn build(values: &Values, start_time: f64) -> Result<Self, String> {
        let params = Self::parameters(values)?;
        let system = BeamSystem::new(&params).map_err(|e| e.to_string())?;
        let mut simulator = system.simulator();
        // On the master's clock, so that the step cache's tolerance follows
        // the resolution of the master's time points.
        let rest = DVector::zeros(simulator.state().len());
        simulator
            .set(start_time, &rest)
            .map_err(|e| e.to_string())?;
        let mut d = [0.0; Output::ALL.len()];
        d.copy_from_slice(system.system().d.as_slice());
        let mut model = FlexibleBeam {
            cx: [0.0; Output::ALL.len()],
            d,
            system: Arc::new(system),
            simulator,
        };
        model.refresh_outputs();
        Ok(model)
    }

    #[inline]
    fn compute(&self, vr: ValueReference, values: &Values) -> Result<Value, String> {
        if let Some(row) = OUTPUT_ROW.get(vr as usize).copied().flatten() {
            let d = self.d[row];
            let feedthrough = if d == 0.0 {
                0.0
            } else {
                d * values.real(Var::TauIn.vr())
            };
            return Ok(Value::Real(self.cx[row] + feedthrough));
        }
        match Var::from_vr(vr) {
            Some(v @ (Var::Omega1 | Var::Omega2)) => {
                // A mode the configured model does not have (k > n_modes) reads 0.
                let k = OMEGAS.iter().position(|w| *w == v).unwrap_or(0);
                let omega = self.system.model().frequencies();
                Ok(Value::Real(omega.get(k).copied().unwrap_or(0.0)))
            }
            _ => Err(format!("value reference {vr} is not computed by the model")),
        }
    }

    /// Time, the state vector, then the step sizes of the cached transitions
    /// (a jittered step reuses a cached one, so the cache decides the last bits).
    fn export_state(&self) -> Vec<f64> {
        let cached = self.simulator.cached_step_sizes();
        let mut v = Vec::with_capacity(2 + self.simulator.state().len() + cached.len());
        v.push(self.simulator.time());
        v.extend(self.simulator.state().iter());
        v.extend(cached);
        v
    }

    fn import_state(&mut self, state: &[f64]) -> Result<(), String> {
        let n = self.simulator.state().len();
        if state.len() < 1 + n {
            return Err(format!(
                "model state has {} entries; n_modes = {} needs at least {}",
                state.len(),
                self.system.model().n_modes(),
                1 + n
            ));
        }
        if let Some(bad) = state.iter().find(|x| !x.is_finite()) {
            return Err(format!("model state holds a non-finite value {bad}"));
        }
        let (time, rest) = (state[0], &state[1..]);
        let (x, cached) = rest.split_at(n);
        if let Some(h) = cached.iter().find(|h| **h <= 0.0) {
            return Err(format!("cached step size {h} is not positive"));
        }
        self.simulator
            .set(time, &DVector::from_column_slice(x))
            .map_err(|e| e.to_string())?;
        self.simulator
            .restore_cache(cached)
            .map_err(|e| e.to_string())?;
        self.refresh_outputs();
        Ok(())
    }

    fn partial_derivative(
        &self,
        unknown: ValueReference,
        known: ValueReference,
    ) -> Result<f64, String> {
        let row = OUTPUT_ROW
            .get(unknown as usize)
            .copied()
            .flatten()
            .ok_or_else(|| format!("value reference {unknown} is not an output"))?;
        if known != Var::TauIn.vr() {
            return Err(format!("value reference {known} is not the input tau_in"));
        }
        // y = C x + D u: at a communication point only the feedthrough D acts.
        Ok(self.d[row])
    }

    fn do_step(&mut self, values: &Values, h: f64) -> Result<(), StepError> {
        self.simulator
            .step(values.real(Var::TauIn.vr()), h)
            .map_err(|e| match e {
                // The layer passes only finite inputs and h > 0: what is left
                // is a step the model cannot compute (A h too large, a state
                // that would overflow). Nothing was changed.
                ModelError::InvalidInput(_) => StepError::Refused(e.to_string()),
                _ => StepError::Discard(e.to_string()),
            })?;
        self.refresh_outputs();
        Ok(())
    }
}
