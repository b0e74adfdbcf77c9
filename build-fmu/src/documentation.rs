//! `documentation/index.html` of each FMU: a generic page (identity, every
//! variable from the table, the default experiment, what the FMUs offer and
//! how calls fail and how to recover, the same for every model of the layer
//! and written from its table) around the model's own sections (from its
//! library's description).

use std::fmt::Write;

use fmi_core::{escape_html as escape, EnumerationType, ModelTable, Value, Variable};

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
pub fn page(table: &ModelTable, sections: &str) -> Result<String, String> {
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
            None if v.scalar_type.fmi2_name().is_none() => {
                format!("{} (FMI 3.0 only)", v.scalar_type.name())
            }
            None => v.scalar_type.name().to_owned(),
        };
        let _ = writeln!(
            vars,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{:?}</td><td>{:?}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&name),
            vr,
            fmi_core::fmi3_view::value_reference(position),
            v.causality,
            v.variability,
            escape(&type_text),
            escape(v.unit.as_deref().unwrap_or("")),
            start_text(v, info.enumeration_of(v)),
            escape(&v.description)
        );
    }
    let experiment = match info.default_experiment {
        Some(e) => format!(
            "<p>Default experiment: start {} s, stop {:.4} s{}.</p>",
            e.start_time,
            e.stop_time,
            e.step_size
                .map_or_else(String::new, |h| format!(", step {h} s"))
        ),
        None => "<p>The model has no default experiment.</p>".to_owned(),
    };
    let interfaces = if info.capabilities.model_exchange {
        "FMI 2.0 and FMI 3.0, Co-Simulation and Model Exchange"
    } else {
        "FMI 2.0 and FMI 3.0 Co-Simulation"
    };
    let structural: Vec<String> = (0..info.variables.len())
        .filter(|&p| fmi_core::fmi3_view::is_structural(table, p))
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
    let fmi3_only: Vec<String> = info
        .variables
        .iter()
        .filter(|v| v.scalar_type.fmi2_name().is_none())
        .map(|v| format!("<code>{}</code>", escape(&v.name)))
        .collect();
    let fmi3_only = if fmi3_only.is_empty() {
        String::new()
    } else {
        format!(
            " FMI 2.0 has no {}: {} are served by the FMI 3.0 FMU only (the FMI 2.0 model description leaves them out, their value references unused).",
            "Float32, Int8 to UInt64 or Binary types",
            fmi3_only.join(", ")
        )
    };
    let derivatives = if info.capabilities.directional_derivative {
        "Directional and adjoint derivatives are provided."
    } else {
        "Directional and adjoint derivatives are not provided."
    };
    let tunable: Vec<String> = info
        .variables
        .iter()
        .filter(|v| v.variability == fmi_core::Variability::Tunable)
        .map(|v| format!("<code>{}</code>", escape(&v.name)))
        .collect();
    let tunable = if tunable.is_empty() {
        String::new()
    } else {
        format!(
            " Tunable parameters ({}) may also be set in Event Mode and between Co-Simulation steps.",
            tunable.join(", ")
        )
    };
    let indicators = info.event_indicator_count();
    let co_simulation = match info.fixed_internal_step {
        Some(h) => format!(
            "Co-Simulation integrates the model with forward Euler at a fixed internal step of {h} s (the last step of \
a communication step shortened to end on it), meets time events exactly, and handles a state event at the \
internal step where an event indicator changes sign; events are handled inside the step. A model that asks to \
terminate ends the step there: FMI 2.0 returns fmi2Discard with <code>fmi2Terminated</code> true, FMI 3.0 \
<code>terminateSimulation</code>.{}",
            if info.capabilities.event_mode && info.capabilities.early_return {
                " In FMI 3.0 a master may ask for more: with <code>eventModeUsed</code> an event where the step ends \
(at the communication point, or at any event when it may return early) is left to its Event Mode \
(<code>eventHandlingNeeded</code>); with <code>earlyReturnAllowed</code> the step returns at the first event \
(<code>earlyReturn</code>, <code>lastSuccessfulTime</code> the event's time); its intermediate-update callback is \
called after each internal step, and may ask the step to return early."
            } else {
                ""
            }
        ),
        None => "Co-Simulation takes the model's own step (no Event Mode, no early return, no intermediate update).".to_owned(),
    };
    let events = format!(
        "The model has {indicators} event indicator{} (<code>numberOfEventIndicators</code>; FMI 3.0 \
<code>&lt;EventIndicator&gt;</code>). {co_simulation}",
        if indicators == 1 { "" } else { "s" }
    );
    Ok(format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{name} ({interfaces})</title>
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
{experiment}

<h2>FMI 2.0 and FMI 3.0</h2>
<p>The FMI 2.0 FMU (<code>target/fmu/</code>) and the FMI 3.0 FMU (<code>target/fmu/fmi3/</code>) are built
from the same variable table and the same binary; they have the same names, units, defaults and numbers. Through
FMI 3.0 an array is one variable (its elements in order), the independent variable <code>time</code> has value
reference 0 and every variable its own value reference (the column above), Enumerations are read and written
with <code>fmi3GetInt64</code>/<code>fmi3SetInt64</code>.{fmi3_only} {structural} {derivatives}{tunable}
{events} There are no clocks and no per-element dependencies (the FMI 3.0 <code>ModelStructure</code> lists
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
<tr><td>Model Exchange: a state vector or event-indicator vector of another size than the model's, a non-finite
state</td><td>fmi2Error</td><td>unchanged</td></tr>
<tr><td>an event the model cannot handle, a derivative that is not finite inside a Co-Simulation step</td>
<td>fmi2Error</td><td>error</td></tr>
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
        interfaces = interfaces,
        structural = structural,
    ))
}
