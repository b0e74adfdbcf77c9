//! The FlexibleBeam FMU: the beam model of the `beam` crate served as an FMI
//! 2.0 Co-Simulation FMU by the generic `fmi2` layer. This crate only maps the
//! variable table to the model; it has no unsafe code.

#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod variables;

use beam::{BeamSystem, Output, Parameters, Simulator};
use fmi2::{InfoCell, Model, ModelInfo, Value, ValueReference, Values};
use nalgebra::{DMatrix, DVector};

use variables::*;

/// One configured beam with its simulator.
#[derive(Clone)]
pub struct FlexibleBeam {
    system: BeamSystem,
    simulator: Simulator,
    /// Cᵀ, so that each output's row is contiguous: y_i = (Cᵀ)_{·i} · x + D_i u,
    /// formed only for the outputs the importer asks for.
    c_transposed: DMatrix<f64>,
}

impl FlexibleBeam {
    /// The parameters the importer set, in the model's terms.
    pub fn parameters(values: &Values) -> Result<Parameters, String> {
        let n_modes = Parameters::n_modes_from_i64(i64::from(values.integer(N_MODES)))
            .map_err(|e| e.to_string())?;
        Ok(Parameters {
            length: values.real(L),
            ei: values.real(EI),
            rho: values.real(RHO),
            tip_mass: values.real(TIP_MASS),
            hub_inertia: values.real(HUB_INERTIA),
            n_modes,
            zeta: values.real(ZETA),
            control_enabled: values.boolean(CONTROL_ENABLED),
            zeta_c: values.real(ZETA_C),
            omega_r: values.real(OMEGA_R),
        })
    }
}

impl Model for FlexibleBeam {
    fn info_cell() -> &'static InfoCell {
        &variables::INFO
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
        Ok(FlexibleBeam {
            c_transposed: system.system().c.transpose(),
            system,
            simulator,
        })
    }

    fn compute(&self, vr: ValueReference, values: &Values) -> Result<Value, String> {
        let first_omega = FIRST_OMEGA as usize;
        match vr as usize {
            i if (FIRST_OUTPUT as usize..FIRST_OUTPUT as usize + Output::ALL.len())
                .contains(&i) =>
            {
                let row = i - FIRST_OUTPUT as usize;
                let d = self.system.system().d[row];
                let feedthrough = if d == 0.0 {
                    0.0
                } else {
                    d * values.real(TAU_IN)
                };
                let n = self.c_transposed.nrows();
                let c = &self.c_transposed.as_slice()[row * n..(row + 1) * n];
                let cx = dot(c, self.simulator.state().as_slice());
                Ok(Value::Real(cx + feedthrough))
            }
            i if (first_omega..first_omega + OMEGA_COUNT).contains(&i) => {
                let k = i - first_omega;
                let omega = self.system.model().frequencies();
                omega.get(k).map(|&w| Value::Real(w)).ok_or_else(|| {
                    format!(
                        "omega[{}] is not defined: the model has n_modes = {} flexible mode(s)",
                        k + 1,
                        omega.len()
                    )
                })
            }
            _ => Err(format!("value reference {vr} is not computed by the model")),
        }
    }

    fn export_state(&self) -> Vec<f64> {
        let mut v = Vec::with_capacity(1 + self.simulator.state().len());
        v.push(self.simulator.time());
        v.extend(self.simulator.state().iter());
        v
    }

    fn import_state(&mut self, state: &[f64]) -> Result<(), String> {
        let n = self.simulator.state().len();
        if state.len() != 1 + n {
            return Err(format!(
                "model state has {} entries; n_modes = {} needs {}",
                state.len(),
                self.system.model().n_modes(),
                1 + n
            ));
        }
        if let Some(bad) = state.iter().find(|x| !x.is_finite()) {
            return Err(format!("model state holds a non-finite value {bad}"));
        }
        self.simulator
            .set(state[0], &DVector::from_column_slice(&state[1..]))
            .map_err(|e| e.to_string())
    }

    fn partial_derivative(
        &self,
        unknown: ValueReference,
        known: ValueReference,
    ) -> Result<f64, String> {
        let first = FIRST_OUTPUT as usize;
        let row = (unknown as usize)
            .checked_sub(first)
            .filter(|&r| r < Output::ALL.len())
            .ok_or_else(|| format!("value reference {unknown} is not an output"))?;
        if known != TAU_IN {
            return Err(format!("value reference {known} is not the input tau_in"));
        }
        // y = C x + D u: at a communication point only the feedthrough D acts.
        Ok(self.system.system().d[row])
    }

    fn do_step(&mut self, values: &Values, h: f64) -> Result<(), String> {
        self.simulator
            .step(values.real(TAU_IN), h)
            .map_err(|e| e.to_string())
    }
}

/// Dot product with four independent partial sums (short vectors, hot path).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

fmi2::export_fmi2!(crate::FlexibleBeam);
