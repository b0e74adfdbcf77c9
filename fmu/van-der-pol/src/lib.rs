//! The Van der Pol oscillator, as the Modelica Reference-FMUs' VanDerPol:
//! der(x0) = x1, der(x1) = μ(1 − x0²)x1 − x0, with its exact Jacobian
//! (directional and adjoint derivatives).

use fmi_export::{
    on, variables, Capabilities, Context, Element, Model, ModelInfo, Values, Variable,
};

variables! {
    /// The variables, in the Reference-FMUs' order.
    pub enum Var {
        X0 => Variable::output("x0", "the first state").start(2.0).depends_on(vec![]),
        DerX0 => Variable::local("der(x0)", "").derivative_of(Var::X0.vr())
            .depends_on(on(&[Var::X1.vr()])).initially(on(&[Var::X1.vr()])),
        X1 => Variable::output("x1", "the second state").start(0.0).depends_on(vec![]),
        DerX1 => Variable::local("der(x1)", "").derivative_of(Var::X1.vr())
            .depends_on(on(&[Var::X0.vr(), Var::X1.vr()]))
            .initially(on(&[Var::X0.vr(), Var::X1.vr(), Var::Mu.vr()])),
        Mu => Variable::parameter("mu", 1.0, ""),
    }
}

/// The model: the states and μ live in the value store.
#[derive(Clone)]
pub struct VanDerPol;

/// (x0, x1, μ) at the current state.
fn point(v: &Values) -> (f64, f64, f64) {
    (
        v.real(Var::X0.vr()),
        v.real(Var::X1.vr()),
        v.real(Var::Mu.vr()),
    )
}

impl Model for VanDerPol {
    fmi_export::table_cell!();

    fn build_info() -> ModelInfo {
        let mut info = ModelInfo::new("VanDerPol", Var::rows());
        // The Reference-FMUs' FMI 3.0 name (their FMI 2.0 one capitalises it).
        info.model_name = "van der Pol oscillator".into();
        let capabilities = Capabilities {
            directional_derivative: true,
            ..info.capabilities
        };
        info.description("This model implements the van der Pol oscillator")
            .experiment(0.0, 20.0, 1e-2)
            .fixed_internal_step(1e-2)
            .capabilities(capabilities)
    }

    fn build(_: &Values, _: &Context) -> Result<Self, String> {
        Ok(VanDerPol)
    }

    fn derivatives(&self, v: &Values, dx: &mut [f64]) {
        let (x0, x1, mu) = point(v);
        dx[0] = x1;
        dx[1] = mu * ((1.0 - x0 * x0) * x1) - x0;
    }

    /// ∂der(x)/∂x, and ∂x/∂x = 1 for the outputs (they are the states).
    fn partial_derivative(
        &self,
        (u, _): Element,
        (k, _): Element,
        v: &Values,
    ) -> Result<f64, String> {
        let (x0, x1, mu) = point(v);
        let (d0, d1, s0, s1) = (Var::DerX0.vr(), Var::DerX1.vr(), Var::X0.vr(), Var::X1.vr());
        Ok(match (u, k) {
            _ if u == d0 && k == s1 => 1.0,
            _ if u == d1 && k == s0 => -2.0 * x0 * x1 * mu - 1.0,
            _ if u == d1 && k == s1 => mu * (1.0 - x0 * x0),
            _ if u == k => 1.0,
            _ => 0.0,
        })
    }
}

fmi_export::export!(VanDerPol);
