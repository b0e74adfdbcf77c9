//! The FlexibleBeam FMU: the beam model of the `beam` crate served as an FMI
//! 2.0 Co-Simulation FMU by the generic `fmi2` layer. This crate only maps the
//! variable table to the model; it has no unsafe code.

pub mod variables;

use beam::{BeamSystem, Output, Parameters, Simulator};
use fmi2::{Model, ModelInfo, Value, ValueReference, Values};
use nalgebra::DVector;

use variables::*;

/// One configured beam with its simulator and the output part C x at the current state.
pub struct FlexibleBeam {
    system: BeamSystem,
    simulator: Simulator,
    /// C x, refreshed after every step; an output is C_i x + D_i u.
    cx: DVector<f64>,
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

    fn refresh_outputs(&mut self) {
        self.cx
            .gemv(1.0, &self.system.system().c, self.simulator.state(), 0.0);
    }
}

impl Model for FlexibleBeam {
    fn info() -> &'static ModelInfo {
        variables::info()
    }

    fn build(values: &Values) -> Result<Self, String> {
        let params = Self::parameters(values)?;
        let system = BeamSystem::new(&params).map_err(|e| e.to_string())?;
        let simulator = system.simulator();
        let mut model = FlexibleBeam {
            cx: DVector::zeros(Output::ALL.len()),
            system,
            simulator,
        };
        model.refresh_outputs();
        Ok(model)
    }

    fn compute(&self, vr: ValueReference, values: &Values) -> Result<Value, String> {
        let first_omega = FIRST_OMEGA as usize;
        match vr as usize {
            i if (FIRST_OUTPUT as usize..FIRST_OUTPUT as usize + Output::ALL.len())
                .contains(&i) =>
            {
                let row = i - FIRST_OUTPUT as usize;
                let u = values.real(TAU_IN);
                Ok(Value::Real(self.cx[row] + self.system.system().d[row] * u))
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

    fn do_step(&mut self, values: &Values, h: f64) -> Result<(), String> {
        self.simulator
            .step(values.real(TAU_IN), h)
            .map_err(|e| e.to_string())?;
        self.refresh_outputs();
        Ok(())
    }
}

fmi2::export_fmi2!(crate::FlexibleBeam);
