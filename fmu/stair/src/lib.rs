//! A counter that steps up every second, as the Modelica Reference-FMUs'
//! Stair: `counter` starts at 1 and is incremented by a time event at
//! t = 1, 2, …; at 10 the model asks to terminate the simulation.

use fmi_export::{variables, Context, EventUpdate, Model, ModelInfo, ScalarType, Values, Variable};

variables! {
    /// The variables, as in the Reference-FMUs.
    pub enum Var {
        Counter => Variable::output("counter", "counts the seconds")
            .of_type(ScalarType::Int32).start(1).max(10.0),
    }
}

/// Two times this close are the same instant (the Reference-FMUs' isClose).
const CLOSE: f64 = 1e-5;

/// The model: the counter lives in the value store; the next time event is
/// at t = counter.
#[derive(Clone)]
pub struct Stair;

impl Model for Stair {
    fmi_export::table_cell!();

    fn build_info() -> ModelInfo {
        ModelInfo::new("Stair", Var::rows())
            .description("This model generates a stair signal using time events")
            .experiment(0.0, 10.0, 0.2)
            .fixed_internal_step(0.2)
    }

    fn build(_: &Values, _: &Context) -> Result<Self, String> {
        Ok(Stair)
    }

    /// At t = counter (the time event), counter + 1; the next event a
    /// second later; at 10 the simulation ends.
    fn update_discrete_states(&mut self, v: &mut Values) -> Result<EventUpdate, String> {
        let mut counter = v.integer(Var::Counter.vr());
        let due = f64::from(counter);
        if (v.time - due).abs() <= CLOSE * due.abs().max(1.0) {
            counter += 1;
            v.store(Var::Counter.vr(), counter);
        }
        if counter > 10 {
            return Err(format!(
                "counter = {counter}: it cannot be incremented for values >= 10"
            ));
        }
        Ok(EventUpdate {
            terminate_simulation: counter >= 10,
            next_event_time: Some(f64::from(counter)),
            ..EventUpdate::default()
        })
    }
}

fmi_export::export!(Stair);
