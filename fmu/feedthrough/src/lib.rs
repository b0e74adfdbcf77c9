//! Every type, causality and variability, as the Modelica Reference-FMUs'
//! Feedthrough: each output is its input (Float32, Float64 continuous and
//! discrete, Int8 to UInt64, Boolean, String, Binary, an Enumeration), and
//! two parameters, one fixed and one tunable. FMI 2.0 serves the Float64,
//! Int32, Boolean, String and Enumeration variables; FMI 3.0 all.

use fmi_export::{
    on, variables, Context, Element, EnumerationType, Model, ModelInfo, ScalarType, Value, Values,
    Variable,
};

/// An output that is its input, computed from it.
fn through(name: &str, t: ScalarType, input: Var) -> Variable {
    Variable::output(name, "")
        .of_type(t)
        .depends_on(on(&[input.vr()]))
        .initially(on(&[input.vr()]))
}

variables! {
    /// The variables, in the Reference-FMUs' order.
    pub enum Var {
        F32CIn => Variable::input("Float32_continuous_input", 0.0f32, ""),
        F32COut => through("Float32_continuous_output", ScalarType::Float32, Var::F32CIn).continuous(),
        F32DIn => Variable::input("Float32_discrete_input", 0.0f32, "").discrete(),
        F32DOut => through("Float32_discrete_output", ScalarType::Float32, Var::F32DIn).discrete(),
        F64Fixed => Variable::parameter("Float64_fixed_parameter", 0.0, ""),
        F64Tunable => Variable::parameter("Float64_tunable_parameter", 0.0, "").tunable(),
        F64CIn => Variable::input("Float64_continuous_input", 0.0, ""),
        F64COut => through("Float64_continuous_output", ScalarType::Float64, Var::F64CIn),
        F64DIn => Variable::input("Float64_discrete_input", 0.0, "").discrete(),
        F64DOut => through("Float64_discrete_output", ScalarType::Float64, Var::F64DIn).discrete(),
        I8In => Variable::input("Int8_input", 0i8, ""),
        I8Out => through("Int8_output", ScalarType::Int8, Var::I8In),
        U8In => Variable::input("UInt8_input", 0u8, ""),
        U8Out => through("UInt8_output", ScalarType::UInt8, Var::U8In),
        I16In => Variable::input("Int16_input", 0i16, ""),
        I16Out => through("Int16_output", ScalarType::Int16, Var::I16In),
        U16In => Variable::input("UInt16_input", 0u16, ""),
        U16Out => through("UInt16_output", ScalarType::UInt16, Var::U16In),
        I32In => Variable::input("Int32_input", 0i32, ""),
        I32Out => through("Int32_output", ScalarType::Int32, Var::I32In),
        U32In => Variable::input("UInt32_input", 0u32, ""),
        U32Out => through("UInt32_output", ScalarType::UInt32, Var::U32In),
        I64In => Variable::input("Int64_input", 0i64, ""),
        I64Out => through("Int64_output", ScalarType::Int64, Var::I64In),
        U64In => Variable::input("UInt64_input", 0u64, ""),
        U64Out => through("UInt64_output", ScalarType::UInt64, Var::U64In),
        BoolIn => Variable::input("Boolean_input", false, ""),
        BoolOut => through("Boolean_output", ScalarType::Boolean, Var::BoolIn),
        StrIn => Variable::input("String_input", "Set me!", ""),
        StrOut => through("String_output", ScalarType::String, Var::StrIn),
        BinIn => Variable::input("Binary_input", b"foo".to_vec(), ""),
        BinOut => through("Binary_output", ScalarType::Binary, Var::BinIn),
        EnumIn => Variable::input("Enumeration_input", 1, "").enumerated("Option"),
        EnumOut => through("Enumeration_output", ScalarType::Int32, Var::EnumIn).enumerated("Option"),
    }
}

/// The model: everything is in the value store.
#[derive(Clone)]
pub struct Feedthrough;

impl Model for Feedthrough {
    fmi_export::table_cell!();

    fn build_info() -> ModelInfo {
        ModelInfo::new("Feedthrough", Var::rows())
            .description("A model to test different variable types, causalities, and variabilities")
            .enumerations(vec![EnumerationType::new(
                "Option",
                "",
                &[
                    ("Option 1", 1, "First option"),
                    ("Option 2", 2, "Second option"),
                ],
            )])
            .experiment(0.0, 2.0, None)
            .fixed_internal_step(0.1)
    }

    fn build(_: &Values, _: &Context) -> Result<Self, String> {
        Ok(Feedthrough)
    }

    /// An output: the value of the input before it in the table.
    fn compute(&self, (vr, _): Element, v: &Values) -> Result<Value, String> {
        match Var::from_vr(vr) {
            Some(out) if out.row() > 0 => Ok(v.value(Var::ALL[out.row() - 1].vr())),
            _ => Err(format!("value reference {vr} is not an output")),
        }
    }
}

fmi_export::export!(Feedthrough);
