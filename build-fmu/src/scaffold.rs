//! `build-fmu new NAME`: a model crate to start from, in `fmu/<name>/`,
//! that builds, tests and packages as it is: a first-order lag
//! T·der(y) = k·u − y (an input, an output that is a state, two
//! parameters, a unit), its documentation prose, and a test of its step
//! response. Nothing else of the workspace is edited: `fmu/*` are members,
//! and build-fmu finds the crate by its `[package.metadata.fmu]`.

use std::path::{Path, PathBuf};

use crate::workspace::is_identifier;

/// The package name of model `identifier`: kebab case (`MyModel` → `my-model`).
pub fn package_name(identifier: &str) -> String {
    let mut out = String::new();
    let chars: Vec<char> = identifier.chars().collect();
    for (i, &c) in chars.iter().enumerate() {
        if c == '_' {
            out.push('-');
        } else if c.is_ascii_uppercase() {
            let after_lower =
                i > 0 && (chars[i - 1].is_ascii_lowercase() || chars[i - 1].is_ascii_digit());
            let before_lower = i > 0
                && chars[i - 1].is_ascii_uppercase()
                && chars.get(i + 1).is_some_and(|n| n.is_ascii_lowercase());
            if (after_lower || before_lower) && !out.ends_with('-') {
                out.push('-');
            }
            out.push(c.to_ascii_lowercase());
        } else {
            out.push(c);
        }
    }
    out.trim_matches('-').to_owned()
}

const CARGO_TOML: &str = r#"[package]
name = "@PACKAGE@"
description = "@NAME@: a model exported as an FMU with fmi-export."
edition.workspace = true
version.workspace = true
license.workspace = true
publish = false

[lib]
# The shared library of the FMUs, and a library for the model's tests.
crate-type = ["cdylib", "rlib"]

[dependencies]
fmi-export = { path = "../../fmi-export" }

# build-fmu packages every crate with this table: `cargo run --release -p
# build-fmu -- --model @NAME@` writes target/fmu/@NAME@.fmu (FMI 2.0) and
# target/fmu/fmi3/@NAME@.fmu. A folder `resources/` beside this file is
# shipped as the FMU's resources (or name another: resources = "data").
[package.metadata.fmu]
identifier = "@NAME@"
"#;

const LIB_RS: &str = r#"//! @NAME@: a first-order lag, T·der(y) = k·u − y. Written by `build-fmu new`:
//! change the variables and the equations to your model's.

use fmi_export::{
    on, variables, Context, Model, ModelInfo, ModelTable, Unit, Values, Variable,
};

variables! {
    /// The variables, in the model description's order (the value
    /// references follow from it).
    pub enum Var {
        U => Variable::input("u", 1.0, "Input"),
        Y => Variable::output("y", "Output, the lag's state").start(0.0).depends_on(vec![]),
        DerY => Variable::local("der(y)", "The derivative of y")
            .derivative_of(Var::Y.vr())
            .depends_on(on(&[Var::U.vr(), Var::Y.vr()])),
        K => Variable::parameter("k", 2.0, "Gain"),
        T => Variable::parameter("T", 0.5, "Time constant").unit("s").min(0.0),
    }
}

/// The model. Its values (the state y, the parameters, the input) live in
/// the layer's value store, so the struct holds nothing: FMU state,
/// Model Exchange's state vector and Co-Simulation's step (forward Euler at
/// the fixed internal step) come from the `Model` trait's defaults.
#[derive(Clone)]
pub struct @NAME@;

impl Model for @NAME@ {
    fmi_export::table_cell!();

    fn build_info() -> ModelInfo {
        ModelInfo::new("@NAME@", Var::rows())
            .description("A first-order lag: T der(y) = k u - y")
            .units(vec![Unit::si("s", [0, 0, 1, 0, 0, 0, 0, 0])])
            .experiment(0.0, 5.0, 0.01)
            .fixed_internal_step(1e-3)
    }

    fn documentation(_table: &ModelTable) -> Result<String, String> {
        Ok(include_str!("../documentation.html").to_owned())
    }

    /// Checks the parameters: the error names the parameter, its value and
    /// what is allowed.
    fn build(values: &Values, _context: &Context) -> Result<Self, String> {
        let t = values.real(Var::T.vr());
        if !(t.is_finite() && t > 0.0) {
            return Err(format!("T = {t} is invalid: allowed finite and > 0"));
        }
        Ok(@NAME@)
    }

    fn derivatives(&self, v: &Values, dx: &mut [f64]) {
        let (u, y) = (v.real(Var::U.vr()), v.real(Var::Y.vr()));
        dx[0] = (v.real(Var::K.vr()) * u - y) / v.real(Var::T.vr());
    }
}

fmi_export::export!(@NAME@);

#[cfg(test)]
mod tests {
    use super::*;
    use fmi_export::Interface;

    /// The default Co-Simulation step follows the exact step response
    /// y = k u (1 − e^(−t/T)).
    #[test]
    fn the_step_response_is_the_lags() {
        let table = @NAME@::table();
        let mut values = Values::defaults(&table);
        let context = Context {
            start_time: 0.0,
            interface: Interface::CoSimulation,
            resources: None,
        };
        let mut model = @NAME@::build(&values, &context).unwrap();
        for _ in 0..100 {
            model.do_step(&mut values, 0.01).unwrap();
        }
        let y = values.real(Var::Y.vr());
        let exact = 2.0 * (1.0 - (-1.0f64 / 0.5).exp());
        // Forward Euler's global error at h = 1 ms, t = 1 s:
        // h t/(2T²) k u e^(−t/T) = 5.4e-4 (to first order in h).
        assert!((y - exact).abs() < 6e-4, "y(1) = {y}, exact {exact}");
        // A time constant that is not positive is refused, named.
        values.store(Var::T.vr(), 0.0);
        let e = @NAME@::build(&values, &context).err().unwrap();
        assert!(e.contains("T = 0"), "{e}");
    }
}
"#;

const DOCUMENTATION: &str = r#"<h2>What it is</h2>
<p>@NAME@ is a first-order lag: the output <code>y</code> follows <code>k·u</code> with the time constant
<code>T</code>, T·der(y) = k·u − y, from y(0) = 0. Replace this text with your model's: what it
represents, its equations, where it holds.</p>
"#;

/// Writes the crate of model `identifier` into `fmu/` of `workspace`; the
/// crate's folder.
pub fn new_model(workspace: &Path, identifier: &str) -> Result<PathBuf, String> {
    if !is_identifier(identifier) {
        return Err(format!(
            "{identifier:?} is not a model identifier: a C identifier (letters, digits, _, not starting with a digit) names the library and the FMU"
        ));
    }
    let package = package_name(identifier);
    let dir = workspace.join("fmu").join(&package);
    if dir.exists() {
        return Err(format!("{} exists: choose another name", dir.display()));
    }
    let fill = |t: &str| {
        t.replace("@NAME@", identifier)
            .replace("@PACKAGE@", &package)
    };
    let files = [
        ("Cargo.toml", fill(CARGO_TOML)),
        ("src/lib.rs", fill(LIB_RS)),
        ("documentation.html", fill(DOCUMENTATION)),
    ];
    for (name, text) in files {
        let path = dir.join(name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)
                .map_err(|e| format!("creating {}: {e}", parent.display()))?;
        }
        std::fs::write(&path, text).map_err(|e| format!("writing {}: {e}", path.display()))?;
    }
    // Formatted as `cargo fmt` would (the name's length decides where lines
    // break); without rustfmt the crate still builds.
    let _ = std::process::Command::new("rustfmt")
        .args(["--edition", "2021"])
        .arg(dir.join("src/lib.rs"))
        .status();
    Ok(dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn package_names_are_kebab_case() {
        for (id, package) in [
            ("Dahlquist", "dahlquist"),
            ("BouncingBall", "bouncing-ball"),
            ("VanDerPol", "van-der-pol"),
            ("MyFMU2", "my-fmu2"),
            ("HTTPServer", "http-server"),
            ("snake_case", "snake-case"),
        ] {
            assert_eq!(package_name(id), package, "{id}");
        }
    }

    #[test]
    fn a_name_that_is_no_identifier_or_exists_is_refused() {
        let dir = std::env::temp_dir().join(format!("build-fmu-scaffold-{}", std::process::id()));
        let e = new_model(&dir, "my-model").unwrap_err();
        assert!(e.contains("not a model identifier"), "{e}");
        let made = new_model(&dir, "Lag").unwrap();
        assert!(made.join("src/lib.rs").is_file() && made.join("Cargo.toml").is_file());
        let text = std::fs::read_to_string(made.join("src/lib.rs")).unwrap();
        assert!(text.contains("pub struct Lag;") && !text.contains("@NAME@"));
        let e = new_model(&dir, "Lag").unwrap_err();
        assert!(e.contains("exists"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
