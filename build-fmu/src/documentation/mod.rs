//! `documentation/index.html` of each FMU: a generic page (identity, every
//! variable from the table, the default experiment, how calls fail and how
//! to recover, all the same for every model of the layer) around the
//! model's own sections.
pub mod beam_controller;
pub mod flexible_beam;

use std::fmt::Write;

use fmi2::{EnumerationType, ModelTable, Value, Variable};

/// Escapes text for HTML.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn start_text(v: &Variable, enumeration: Option<&EnumerationType>) -> String {
    match &v.start {
        Some(Value::Int32(x)) => match enumeration.and_then(|e| e.item(*x)) {
            Some(item) => format!("{x} ({})", item.name),
            None => format!("{x}"),
        },
        Some(Value::String(s)) => format!("\"{s}\""),
        Some(other) => other.to_text(),
        None => "(calculated)".into(),
    }
}

/// The page of `table`'s model, with the model's own `sections` (HTML,
/// starting at an `<h2>`) after its identity.
pub fn page(table: &ModelTable, title: &str, sections: &str) -> Result<String, String> {
    let info = table.info();
    let mut vars = String::new();
    for (position, v) in info.variables.iter().enumerate() {
        // An array row: its elements and their consecutive value references.
        let (name, vr) = match v.size() {
            1 => (v.name.clone(), v.value_reference.to_string()),
            n => (
                format!("{} … {}", v.element_name(0), v.element_name(n - 1)),
                format!(
                    "{} … {}",
                    v.value_reference,
                    v.value_reference as usize + n - 1
                ),
            ),
        };
        // An Enumeration: its type and items.
        let type_text = match info.enumeration_of(v) {
            Some(e) => format!("Enumeration {}: {}", e.name, e.items_text()),
            None => format!("{:?}", v.scalar_type),
        };
        let _ = writeln!(
            vars,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{:?}</td><td>{:?}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&name),
            vr,
            fmi3::view::value_reference(position),
            v.causality,
            v.variability,
            escape(&type_text),
            escape(v.unit.as_deref().unwrap_or("")),
            start_text(v, info.enumeration_of(v)),
            escape(&v.description)
        );
    }
    let exp = info
        .default_experiment
        .ok_or("the model has no default experiment")?;
    let interfaces = if info.capabilities.model_exchange {
        "FMI 2.0 and FMI 3.0, Co-Simulation and Model Exchange"
    } else {
        "FMI 2.0 and FMI 3.0 Co-Simulation"
    };
    let structural: Vec<String> = (0..info.variables.len())
        .filter(|&p| fmi3::view::is_structural(table, p))
        .map(|p| format!("<code>{}</code>", escape(&info.variables[p].name)))
        .collect();
    let structural = if structural.is_empty() {
        "The model has no structural parameter (fmi3EnterConfigurationMode is refused, as section 2.3 requires).".to_owned()
    } else {
        format!(
            "{} is a structural parameter (<code>UInt64</code>): it is set in Configuration Mode \
(<code>fmi3EnterConfigurationMode</code> from Instantiated, then <code>fmi3ExitConfigurationMode</code>), \
within its min and max, and sizes the arrays whose <code>&lt;Dimension&gt;</code> refers to it; Model Exchange \
then has exactly as many continuous states as the configured model (<code>fmi3GetNumberOfContinuousStates</code>).",
            structural.join(", ")
        )
    };
    Ok(format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{name}: {title} ({interfaces})</title>
<style>
body {{ font-family: sans-serif; max-width: 60em; margin: 2em auto; line-height: 1.4; }}
table {{ border-collapse: collapse; margin: 1em 0; }}
td, th {{ border: 1px solid #aaa; padding: 0.2em 0.5em; text-align: left; }}
code, pre {{ background: #f4f4f4; }}
</style>
</head>
<body>
<h1>{name}</h1>
<p>{description}. {interfaces}, version {version}, GUID <code>{guid}</code>.</p>
{sections}
<h2>Variables</h2>
<table>
<tr><th>name</th><th>value reference (FMI 2.0)</th><th>value reference (FMI 3.0)</th><th>causality</th><th>variability</th><th>type</th><th>unit</th><th>default</th><th>meaning</th></tr>
{vars}</table>
<p>Default experiment: start {start} s, stop {stop:.4} s, step {step} s.</p>

<h2>FMI 2.0 and FMI 3.0</h2>
<p>The FMI 2.0 FMU (<code>target/fmu/</code>) and the FMI 3.0 FMU (<code>target/fmu/fmi3/</code>) are built
from the same variable table and the same binary; they have the same names, units, defaults and numbers. Through
FMI 3.0 an array is one variable (its elements in order), the independent variable <code>time</code> has value
reference 0 and every variable its own value reference (the column above), Enumerations are read and written
with <code>fmi3GetInt64</code>/<code>fmi3SetInt64</code>. {structural} Directional and adjoint derivatives
are provided; Co-Simulation has no Event Mode (<code>eventModeUsed</code> must be false), no early return, no
intermediate update; there are no clocks and no per-element dependencies (the <code>ModelStructure</code> lists
them per variable). In FMI 3.0 every call that returns fmi3Error moves the instance to Terminated (section 2.3);
<code>fmi3SetFMUState</code> or <code>fmi3Reset</code> lead on, as from the FMI 2.0 error state below; a discarded
step leaves the instance as it was. With <code>loggingOn = false</code> nothing is logged (section 2.3).</p>

<h2>Errors and recovery</h2>
<p>Every call that does not succeed logs why (naming the function and what was wrong) under the log
category of its status, and leaves the instance as this table says:</p>
<table>
<tr><th>what</th><th>status</th><th>state afterwards</th></tr>
<tr><td>a call the FMI 2.0 calling sequence does not allow in the current state (a function of the other
interface in every state)</td><td>fmi2Error</td><td>unchanged</td></tr>
<tr><td>a bad argument: an unknown value reference or one of another type, NULL arrays, a non-finite input,
a Boolean other than 0 or 1, a step size that is not finite and positive (or that the model refuses, as
its sections above say), a communication point that is not the FMU's time, a variable that cannot be set
in the current state</td><td>fmi2Error</td><td>unchanged (the call had no effect)</td></tr>
<tr><td>a step the model takes but reports on (as its sections above say)</td><td>fmi2Warning, logged under
<code>logStatusWarning</code></td><td>stepComplete: the step is taken</td></tr>
<tr><td>a step the model cannot compute (as its sections above say)</td><td>fmi2Discard</td><td>stepFailed: nothing was
computed, fmi2LastSuccessfulTime is the step's start; fmi2SetFMUstate, fmi2Terminate or fmi2Reset lead on</td></tr>
<tr><td>a step past the stop time given to fmi2SetupExperiment (1e-9 relative); in Model Exchange, a time
past it given to fmi2SetTime</td><td>fmi2Error</td><td>error</td></tr>
<tr><td>Model Exchange: a state vector of another size than the model's, a non-finite state, event indicators
asked for (the model has none)</td><td>fmi2Error</td><td>unchanged</td></tr>
<tr><td>a computed value that overflows: an output or derivative under a huge input, or (Model Exchange) at a state
set too large</td><td>fmi2Discard</td><td>unchanged (in Model Exchange the integrator reduces its step)</td></tr>
<tr><td>a parameter outside its range (named with its value and the allowed range), when the model is built:
at the first get of an output or calculated parameter, or at fmi2ExitInitializationMode</td><td>fmi2Error</td><td>error</td></tr>
<tr><td>status the FMU cannot give (fmi2GetStatus, fmi2GetIntegerStatus, fmi2GetStringStatus, kinds other than
fmi2LastSuccessfulTime and fmi2Terminated)</td><td>fmi2Discard</td><td>unchanged</td></tr>
</table>
<p>From the error state, <code>fmi2SetFMUstate</code> with a state taken before, or <code>fmi2Reset</code>, lead on
(FMI 2.0 section 2.1.3); values read there are for debugging (computed values read NaN when the parameters did
not build). FMU state: get, set and serialization (a checksummed byte format carrying its version and the GUID;
bytes that are truncated, corrupt, of another FMU or of another version are refused). Log categories:
<code>logStatusError</code>, <code>logStatusWarning</code> and <code>logStatusDiscard</code> are on unless switched
off with <code>fmi2SetDebugLogging</code>; <code>logCalls</code> (every call and its status) is on with
<code>loggingOn</code> or when enabled.</p>
</body>
</html>
"#,
        name = escape(&info.model_name),
        description = escape(&info.description),
        version = escape(&info.version),
        guid = table.guid(),
        start = exp.start_time,
        stop = exp.stop_time,
        step = exp.step_size,
        interfaces = interfaces,
        structural = structural,
    ))
}
