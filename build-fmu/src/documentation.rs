//! `documentation/index.html`: what the model is, its equations, every
//! variable (from the variable table), reference values computed by the model
//! core at packaging time, and its limits.

use std::fmt::Write;

use beam::{exact_frequencies, AssumedModesModel, FidelityReport, Parameters};
use fmi2::{ModelInfo, Value};

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn start_text(v: &fmi2::Variable) -> String {
    match v.start {
        Some(Value::Real(x)) => format!("{x}"),
        Some(Value::Integer(x)) => format!("{x}"),
        Some(Value::Boolean(x)) => format!("{x}"),
        None => "(calculated)".into(),
    }
}

fn frequencies_row(label: &str, values: &[f64]) -> String {
    let cells: String = values.iter().map(|w| format!("<td>{w:.5}</td>")).collect();
    format!("<tr><th>{label}</th>{cells}</tr>\n")
}

/// The page, as UTF-8 HTML.
pub fn index_html(info: &ModelInfo) -> Result<String, String> {
    let e = |err: beam::ModelError| err.to_string();
    let defaults = Parameters::default();
    let exact = exact_frequencies(&defaults, 4).map_err(e)?;
    let n2 = AssumedModesModel::new(&defaults).map_err(e)?;
    let n8 = AssumedModesModel::new(&Parameters {
        n_modes: 8,
        ..defaults
    })
    .map_err(e)?;
    let payload = Parameters {
        tip_mass: 0.5,
        hub_inertia: 2.0,
        ..defaults
    };
    let payload_exact = exact_frequencies(&payload, 4).map_err(e)?;
    let payload_report = FidelityReport::new(
        &AssumedModesModel::new(&Parameters {
            n_modes: 8,
            ..payload
        })
        .map_err(e)?,
    )
    .map_err(e)?;

    let mut vars = String::new();
    for v in &info.variables {
        let _ = writeln!(
            vars,
            "<tr><td><code>{}</code></td><td>{}</td><td>{:?}</td><td>{:?}</td><td>{:?}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&v.name),
            v.value_reference,
            v.causality,
            v.variability,
            v.scalar_type,
            escape(v.unit.as_deref().unwrap_or("")),
            start_text(v),
            escape(&v.description)
        );
    }
    let exp = info
        .default_experiment
        .ok_or("the model has no default experiment")?;
    let mut fidelity = String::new();
    for r in &payload_report.rows {
        let _ = writeln!(
            fidelity,
            "<tr><td>{}</td><td>{:.5}</td><td>{:.5}</td><td>{:.2e}</td></tr>",
            r.mode, r.assumed, r.exact, r.relative_error
        );
    }

    Ok(format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{name}: flexible slewing beam (FMI 2.0 Co-Simulation)</title>
<style>
body {{ font-family: sans-serif; max-width: 60em; margin: 2em auto; line-height: 1.4; }}
table {{ border-collapse: collapse; margin: 1em 0; }}
td, th {{ border: 1px solid #aaa; padding: 0.2em 0.5em; text-align: left; }}
code, pre {{ background: #f4f4f4; }}
</style>
</head>
<body>
<h1>{name}</h1>
<p>{description}. FMI 2.0 Co-Simulation, version {version}, GUID <code>{guid}</code>.</p>

<h2>The model</h2>
<p>A uniform Euler-Bernoulli beam (length <code>L</code>, bending stiffness <code>EI</code>,
mass per length <code>rho</code>) clamped to a hub that rotates in a horizontal plane, with a
point mass <code>tip_mass</code> at its free end and hub inertia <code>hub_inertia</code>.
The elastic deflection in the rotating frame is expanded in <code>n_modes</code> = N
clamped-free beam shapes, u(&eta;, t) = &Sigma; &phi;<sub>i</sub>(&eta;) q<sub>i</sub>(t); the hub
angle is &theta; = q<sub>N+1</sub>. Lagrange's equations give</p>
<pre>M q'' + C q' + K q = e_(N+1) tau
m_ij = rho L delta_ij + tip_mass phi_i(L) phi_j(L)          (i, j &lt;= N)
m_i,N+1 = 2 rho / beta_i^2 + tip_mass L phi_i(L)
m_N+1,N+1 = rho L^3/3 + tip_mass L^2 + hub_inertia
k_ij = EI beta_i^4 L delta_ij,   k_i,N+1 = 0
C = M V diag(2 zeta omega_k) V^T M   (modal damping, rigid mode undamped)</pre>
<p>Outputs: <code>tip_position</code> = L &theta; + u(L, t), <code>tip_deflection</code> = u(L, t),
<code>theta</code>, <code>theta_dot</code>, the applied torque <code>tau</code>, and
<code>rigid_tip_position</code> = L &theta;<sub>r</sub> with
(rho L&sup3;/3 + tip_mass L&sup2; + hub_inertia) &theta;<sub>r</sub>'' = &tau;, the tip of a rigid link
under the same torque.</p>

<h2>Control</h2>
<p>With <code>control_enabled</code>, full state feedback &tau; = <code>tau_in</code> &minus; K x places
the closed-loop poles: every flexible mode keeps its natural frequency &omega;<sub>k</sub> and gets damping
<code>zeta_c</code>; the rigid-body pair goes to natural frequency <code>omega_r</code> with damping
<code>zeta_c</code>. The gains are computed in modal coordinates (well conditioned up to N = 20);
<code>tau_in</code> is then the reference input.</p>

<h2>A step</h2>
<p><code>fmi2DoStep(t, h)</code> holds <code>tau_in</code> constant over [t, t + h] and advances the state
by the exact state transition of the linear system over h (matrix exponential), with the feedback acting
continuously inside the step. Results at communication points do not depend on the step size; variable
step sizes are allowed. The FMU starts at rest.</p>

<h2>Variables</h2>
<table>
<tr><th>name</th><th>value reference</th><th>causality</th><th>variability</th><th>type</th><th>unit</th><th>default</th><th>meaning</th></tr>
{vars}</table>
<p>Default experiment: start {start} s, stop {stop:.4} s (two periods of the first flexible mode), step {step} s.</p>

<h2>Reference values (thesis beam, computed by this build)</h2>
<p>L = 5 m, rho = 0.27126 kg/m, EI = 14.7917 N&middot;m&sup2;, no tip mass, no hub inertia.
Flexible natural frequencies (rad/s):</p>
<table>
<tr><th></th><th>mode 1</th><th>mode 2</th><th>mode 3</th><th>mode 4</th></tr>
{row_exact}{row_n2}{row_n8}</table>
<p>With tip_mass = 0.5 kg and hub_inertia = 2 kg&middot;m&sup2; the exact frequencies are
{p0:.5}, {p1:.5}, {p2:.5}, {p3:.5} rad/s; the assumed-modes model with N = 8 gives:</p>
<table><tr><th>mode</th><th>assumed modes</th><th>exact</th><th>relative error</th></tr>
{fidelity}</table>

<h2>Limits</h2>
<ul>
<li>Linear, small-deflection, planar model: no gravity, torsion, shear or rotary inertia (thesis assumptions a&ndash;e).</li>
<li><code>n_modes</code> from 1 to 20. Assumed-modes frequencies are upper bounds of the exact ones; without a tip
mass they converge fast (about N<sup>&minus;7</sup>), with a tip mass only about as N<sup>&minus;3</sup>
(clamped-free shapes carry no tip shear). The highest modes of any N are far off (see the table above).</li>
<li>The feedback uses the full state, which a real arm does not measure (no observer yet).
For N above about 12 the closed loop is strongly non-normal (large gains on weakly controllable high
modes): results stay exact to about 1e-10 relative rather than 1e-13.</li>
<li>Parameters are <code>fixed</code>: they are set before <code>fmi2ExitInitializationMode</code>.</li>
<li>Provided: variable communication step sizes, FMU state get/set and serialization (a checksummed
byte format carrying its version and the GUID; bytes that are truncated, corrupt, of another FMU or of
another version are refused), directional derivatives of the outputs with respect to the input.
Not provided (the functions exist and return fmi2Error with a message): input interpolation, output
derivatives, asynchronous steps (fmi2CancelStep is out of sequence in every state).</li>
<li><code>omega[k]</code> of a mode the configured model does not have (k &gt; <code>n_modes</code>) reads 0.</li>
</ul>

<h2>Errors and recovery</h2>
<p>Every call that does not succeed logs why (naming the function and what was wrong) under the log
category of its status, and leaves the instance as this table says:</p>
<table>
<tr><th>what</th><th>status</th><th>state afterwards</th></tr>
<tr><td>a call the FMI 2.0 calling sequence does not allow in the current state</td><td>fmi2Error</td><td>unchanged</td></tr>
<tr><td>a bad argument: an unknown value reference or one of another type, NULL arrays, a non-finite input,
a Boolean other than 0 or 1, a step size that is not finite and positive, a communication point that is not
the FMU's time, a variable that cannot be set in the current state</td><td>fmi2Error</td><td>unchanged (the call had no effect)</td></tr>
<tr><td>a step the model cannot compute: the largest entry of A&middot;h above 1e19 (about 1e16 s), or a
state that would overflow</td><td>fmi2Discard</td><td>stepFailed: nothing was computed, fmi2LastSuccessfulTime
is the step's start; fmi2SetFMUstate, fmi2Terminate or fmi2Reset lead on</td></tr>
<tr><td>a step past the stop time given to fmi2SetupExperiment (1e-9 relative)</td><td>fmi2Error</td><td>error</td></tr>
<tr><td>a parameter outside its range (named with its value and the allowed range), when the model is built:
at the first get of an output or calculated parameter, or at fmi2ExitInitializationMode</td><td>fmi2Error</td><td>error</td></tr>
<tr><td>status the FMU cannot give (fmi2GetStatus, fmi2GetIntegerStatus, fmi2GetStringStatus, kinds other than
fmi2LastSuccessfulTime and fmi2Terminated)</td><td>fmi2Discard</td><td>unchanged</td></tr>
</table>
<p>From the error state, <code>fmi2SetFMUstate</code> with a state taken before, or <code>fmi2Reset</code>, lead on
(FMI 2.0 section 2.1.3); values read there are for debugging (outputs read NaN when the parameters did not build).
Log categories: <code>logStatusError</code>, <code>logStatusWarning</code> and <code>logStatusDiscard</code> are on
unless switched off with <code>fmi2SetDebugLogging</code>; <code>logCalls</code> (every call and its status) is on
with <code>loggingOn</code> or when enabled.</p>
</body>
</html>
"#,
        name = escape(&info.model_name),
        description = escape(&info.description),
        version = escape(&info.version),
        guid = info.guid(),
        vars = vars,
        start = exp.start_time,
        stop = exp.stop_time,
        step = exp.step_size,
        row_exact = frequencies_row("exact (continuous beam)", &exact),
        row_n2 = frequencies_row("assumed modes, N = 2", n2.frequencies()),
        row_n8 = frequencies_row("assumed modes, N = 8", &n8.frequencies()[..4]),
        p0 = payload_exact[0],
        p1 = payload_exact[1],
        p2 = payload_exact[2],
        p3 = payload_exact[3],
        fidelity = fidelity,
    ))
}
