//! The first character of a file shipped in the FMU, as the Modelica
//! Reference-FMUs' Resource: `y` is the code of the first byte of
//! `resources/y.txt`, read when the model is built from the resource
//! location the importer gives.

use fmi_export::{
    variables, Context, Element, Model, ModelInfo, ScalarType, Value, Values, Variable,
};

variables! {
    /// The variables, as in the Reference-FMUs.
    pub enum Var {
        Y => Variable::output("y", "Value of the first character in resources/y.txt")
            .of_type(ScalarType::Int32).initially(vec![]),
    }
}

/// The model: the character read.
#[derive(Clone)]
pub struct Resource {
    y: i32,
}

impl Model for Resource {
    fmi_export::table_cell!();

    fn build_info() -> ModelInfo {
        ModelInfo::new("Resource", Var::rows())
            .description("This model loads data from a resource file")
            .experiment(0.0, 1.0, None)
            .fixed_internal_step(1.0)
    }

    /// Reads the file; the error names it (or says that no resource
    /// location was given).
    fn build(_: &Values, context: &Context) -> Result<Self, String> {
        let path = context.resource("y.txt")?;
        let bytes = std::fs::read(&path)
            .map_err(|e| format!("failed to open the resource file {}: {e}", path.display()))?;
        let first = bytes
            .first()
            .ok_or_else(|| format!("the resource file {} is empty", path.display()))?;
        Ok(Resource {
            // C's char: the byte as a signed value, as the original reads it.
            y: i32::from(*first as i8),
        })
    }

    fn compute(&self, _: Element, _: &Values) -> Result<Value, String> {
        Ok(Value::Int32(self.y))
    }
}

fmi_export::export!(Resource);
