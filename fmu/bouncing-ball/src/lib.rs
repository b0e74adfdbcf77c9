//! A ball dropped from 1 m that bounces until it rests, as the Modelica
//! Reference-FMUs' BouncingBall: der(h) = v, der(v) = g; when h reaches 0
//! falling, v := −e·v (and the ball rests, g := 0, once v < v_min). The
//! state event is the indicator h, with the Reference-FMUs' hysteresis.

use fmi_export::{
    on, variables, Context, EventUpdate, Model, ModelInfo, ModelTable, Unit, Values, Variable,
};

variables! {
    /// The variables, in the Reference-FMUs' order.
    pub enum Var {
        H => Variable::output("h", "Position of the ball").start(1.0).unit("m").depends_on(vec![])
            .alias("h_ft", "Position in feet", Some("ft")),
        DerH => Variable::local("der(h)", "Derivative of h").unit("m/s")
            .derivative_of(Var::H.vr()).depends_on(on(&[Var::V.vr()]))
            .initially(on(&[Var::V.vr()])),
        V => Variable::output("v", "Velocity of the ball").start(0.0).unit("m/s").depends_on(vec![]),
        DerV => Variable::local("der(v)", "Derivative of v").unit("m/s2")
            .derivative_of(Var::V.vr()).depends_on(on(&[Var::G.vr()]))
            .initially(on(&[Var::G.vr()])),
        G => Variable::parameter("g", -9.81, "Gravity acting on the ball").unit("m/s2"),
        E => Variable::parameter("e", 0.7, "Coefficient of restitution").tunable().min(0.5).max(1.0),
        VMin => Variable::constant("v_min", 0.1, "Velocity below which the ball stops bouncing").unit("m/s"),
    }
}

/// The hysteresis of the event indicator: a ball leaving the floor (h just
/// below 0, rising) reads −ε, not h, so that the bounce is one event.
const EVENT_EPSILON: f64 = 1e-10;

/// The model: h, v and the parameters live in the value store.
#[derive(Clone)]
pub struct BouncingBall;

impl Model for BouncingBall {
    fmi_export::table_cell!();

    fn build_info() -> ModelInfo {
        ModelInfo::new("BouncingBall", Var::rows())
            .description("This model calculates the trajectory, over time, of a ball dropped from a height of 1 m")
            .units(vec![
                Unit::si("m", [0, 1, 0, 0, 0, 0, 0, 0]).display("ft", 3.280839895),
                Unit::si("m/s", [0, 1, -1, 0, 0, 0, 0, 0]),
                Unit::si("m/s2", [0, 1, -2, 0, 0, 0, 0, 0]),
            ])
            .experiment(0.0, 3.0, 1e-2)
            .fixed_internal_step(1e-3)
            .event_indicators(&[Var::H.vr()])
    }

    fn documentation(_: &ModelTable) -> Result<String, String> {
        Ok(include_str!("../documentation.html").to_owned())
    }

    fn build(_: &Values, _: &Context) -> Result<Self, String> {
        Ok(BouncingBall)
    }

    fn derivatives(&self, v: &Values, dx: &mut [f64]) {
        dx[0] = v.real(Var::V.vr());
        dx[1] = v.real(Var::G.vr());
    }

    fn event_indicators(&self, v: &Values, z: &mut [f64]) {
        let (h, vel) = (v.real(Var::H.vr()), v.real(Var::V.vr()));
        z[0] = if h > -EVENT_EPSILON && h <= 0.0 && vel > 0.0 {
            -EVENT_EPSILON
        } else {
            h
        };
    }

    /// The bounce: a falling ball at the floor is put just above it
    /// (`f64::MIN_POSITIVE`, no second crossing) with v := −e·v; slower
    /// than v_min it rests, and gravity no longer acts (g := 0).
    fn update_discrete_states(&mut self, v: &mut Values) -> Result<EventUpdate, String> {
        let (h, vel) = (v.real(Var::H.vr()), v.real(Var::V.vr()));
        let bounce = h <= 0.0 && vel < 0.0;
        if bounce {
            let after = -vel * v.real(Var::E.vr());
            v.store(Var::H.vr(), f64::MIN_POSITIVE);
            if after < v.real(Var::VMin.vr()) {
                v.store(Var::V.vr(), 0.0);
                v.store(Var::G.vr(), 0.0);
            } else {
                v.store(Var::V.vr(), after);
            }
        }
        Ok(EventUpdate {
            values_of_continuous_states_changed: bounce,
            ..EventUpdate::default()
        })
    }
}

fmi_export::export!(BouncingBall);
