//! The Dahlquist test equation der(x) = −k·x, as the Modelica Reference-FMUs' Dahlquist.
use fmi_export::{on, variables, Context, Model, ModelInfo, Values, Variable};

variables! {
    /// The variables, in the Reference-FMUs' order.
    pub enum Var {
        X => Variable::output("x", "the only state").start(1.0).depends_on(vec![]),
        DerX => Variable::local("der(x)", "").derivative_of(Var::X.vr())
            .depends_on(on(&[Var::X.vr()])).initially(on(&[Var::X.vr(), Var::K.vr()])),
        K => Variable::parameter("k", 1.0, ""),
    }
}

/// The model: x and k live in the value store.
#[derive(Clone)]
pub struct Dahlquist;

impl Model for Dahlquist {
    fmi_export::table_cell!();

    fn build_info() -> ModelInfo {
        ModelInfo::new("Dahlquist", Var::rows())
            .description("This model implements the Dahlquist test equation")
            .experiment(0.0, 10.0, 0.1)
            .fixed_internal_step(0.1)
    }

    fn build(_: &Values, _: &Context) -> Result<Self, String> {
        Ok(Dahlquist)
    }

    fn derivatives(&self, v: &Values, dx: &mut [f64]) {
        dx[0] = -v.real(Var::K.vr()) * v.real(Var::X.vr());
    }
}

fmi_export::export!(Dahlquist);
