//! BeamController's documentation: what the controller does, its timing,
//! its poles, how well they are placed, where it is robust and where not
//! (computed by the `beam` crate at packaging time), and its limits.

use std::fmt::Write;

use beam::robustness;
use beam::{ControllerDesign, ControllerParameters, Parameters};
use nalgebra::Complex;

use super::escape;

/// BeamController's page.
pub fn index_html(table: &fmi2::ModelTable) -> Result<String, String> {
    super::page(
        table,
        "digital controller of the flexible beam",
        &sections()?,
    )
}

fn pole(z: &Complex<f64>) -> String {
    format!(
        "{:.6} {} {:.6}i",
        z.re,
        if z.im < 0.0 { "&minus;" } else { "+" },
        z.im.abs()
    )
}

/// Worst relative distance of the eigenvalues of `m` to `wanted`.
fn placed(m: &nalgebra::DMatrix<f64>, wanted: &[Complex<f64>]) -> f64 {
    let computed: Vec<Complex<f64>> = m.complex_eigenvalues().iter().copied().collect();
    let mut used = vec![false; computed.len()];
    let mut worst = 0.0f64;
    for w in wanted {
        if let Some((i, e)) = computed
            .iter()
            .enumerate()
            .filter(|(i, _)| !used[*i])
            .map(|(i, c)| (i, (c - w).norm() / w.norm().max(1e-3)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
        {
            used[i] = true;
            worst = worst.max(e);
        }
    }
    worst
}

fn sections() -> Result<String, String> {
    let e = |err: beam::ModelError| err.to_string();
    let defaults = ControllerParameters::DEFAULT;
    let design = ControllerDesign::new(&defaults).map_err(e)?;
    let t = defaults.sample_period;

    let mut poles = String::new();
    let continuous =
        beam::control::design_poles(design.system().model(), defaults.flexible_damping);
    for ((s, z), o) in continuous
        .iter()
        .zip(design.feedback_poles())
        .zip(design.observer_poles())
        .step_by(2)
    {
        let _ = writeln!(
            poles,
            "<tr><td>{}</td><td>{}</td><td>{}</td></tr>",
            pole(s),
            pole(z),
            pole(o)
        );
    }

    // How well the poles are placed, and where the observer outruns the sampling.
    let mut accuracy = String::new();
    let mut nyquist_first = None;
    for n in 1..=10 {
        let c = ControllerDesign::new(&ControllerParameters {
            design: Parameters {
                n_modes: n,
                ..defaults.design
            },
            ..defaults
        })
        .map_err(e)?;
        let (phi, gamma) = c.sampled_plant();
        let fb = placed(&(phi - gamma * c.feedback_gain()), c.feedback_poles());
        let ob = placed(
            &(phi - c.observer_gain() * c.sensor_rows() * phi),
            c.observer_poles(),
        );
        let highest = beam::control::design_poles(c.system().model(), defaults.flexible_damping)
            .iter()
            .map(|s| s.im.abs())
            .fold(0.0, f64::max);
        let angle = defaults.observer_factor * highest * t;
        if angle > std::f64::consts::PI && nyquist_first.is_none() {
            nyquist_first = Some(n);
        }
        let _ = writeln!(
            accuracy,
            "<tr><td>{n}</td><td>{fb:.1e}</td><td>{ob:.1e}</td><td>{angle:.2}{}</td></tr>",
            if angle > std::f64::consts::PI {
                " (past Nyquist)"
            } else {
                ""
            }
        );
    }
    let nyquist = match nyquist_first {
        Some(n) => format!(
            "From n_modes = {n} on, the highest observer poles lie past the Nyquist frequency
(observer_factor &middot; |Im s| &middot; T &gt; &pi;) and fold onto the others: the sampling is too slow for that
observer speed, and the observer's poles are placed only coarsely. A smaller <code>observer_factor</code> or a
shorter <code>sample_period</code> moves the limit."
        ),
        None => "Up to n_modes = 10 every observer pole lies below the Nyquist frequency.".into(),
    };

    let study = robustness::study(&defaults).map_err(e)?;
    let mut robust = String::from("<tr><th>controller</th>");
    for c in &study.cases {
        let _ = write!(robust, "<th>{}</th>", escape(&c.label));
    }
    robust.push_str("</tr>\n");
    for (choice, row) in study.choices.iter().zip(&study.radius) {
        let _ = write!(robust, "<tr><td>{}</td>", escape(choice.label));
        for r in row {
            let _ = write!(
                robust,
                "<td>{r:.5} {}</td>",
                if *r < 1.0 {
                    "stable"
                } else {
                    "<b>unstable</b>"
                }
            );
        }
        robust.push_str("</tr>\n");
    }

    Ok(format!(
        r#"
<h2>What it does</h2>
<p>A digital controller for the flexible slewing beam (<code>FlexibleBeam.fmu</code>) that sees only what a rig
measures: the hub angle <code>theta</code>, the hub rate <code>theta_dot</code> and the root bending moment
<code>root_moment</code> (a strain gauge at the hub). It is designed on a design model given by its own parameters
(<code>L</code>, <code>EI</code>, <code>rho</code>, <code>tip_mass</code>, <code>hub_inertia</code>, <code>n_modes</code>,
<code>zeta</code>: the plant's by default, but they need not match) and puts out the torque command <code>tau</code>,
clipped to &plusmn;<code>torque_limit</code> (never refused), and <code>tip_deflection_est</code>, the observer's
estimate of the tip deflection u(L, t).</p>
<p>The command is u<sub>k+1</sub> = r + N &theta;<sub>ref</sub> &minus; K (&Phi; x&#772;<sub>k</sub> + &Gamma; u<sub>k</sub>):
<code>r</code> is the thesis's reference input (&tau; = r &minus; K x, as in FlexibleBeam with <code>control_enabled</code>),
<code>theta_ref</code> a hub-angle set-point with the static gain N (<code>set_point_gain</code>) that makes &theta;
settle at <code>theta_ref</code> when the design model is the plant.</p>

<h2>Timing</h2>
<p>The controller samples its inputs at t<sub>k</sub> = t<sub>0</sub> + k T (T = <code>sample_period</code>, default
{t} s, the thesis's) and puts out the command computed from those samples from t<sub>k+1</sub> on: one sample of
computation delay. No output depends on an input set at the same communication point (<code>ModelStructure</code>
lists no such dependency), so Jacobi and Gauss-Seidel masters give the same result. A communication step must be
a whole number of sample periods (1e-9 relative; otherwise it is refused, naming the step and the period); a
step of m periods runs m samples with the inputs held, as FMI prescribes.</p>

<h2>Design</h2>
<p>The design model is sampled exactly (&Phi; = e<sup>AT</sup>, &Gamma; = &int;e<sup>As</sup>ds B). The state feedback K
places eig(&Phi; &minus; &Gamma;K) at z = exp(s<sub>i</sub> T) for the 2N+2 continuous design poles s<sub>i</sub> (the rigid
pair at <code>omega_r</code> with damping <code>zeta_c</code>; each flexible mode at its own &omega;<sub>k</sub> with damping
<code>zeta_flex</code>, by default <code>zeta_c</code>: the thesis's choice), by partial fractions in the modal blocks of
&Phi; (well conditioned for any number of modes). Feeding back the prediction &Phi;x&#772;<sub>k</sub> + &Gamma;u<sub>k</sub>
of the state at t<sub>k+1</sub> compensates the delay: the sampled loop of plant and delay has exactly those
eigenvalues and one more at z = 0.</p>
<p>The observer is full order, in current-estimate form: the sample y<sub>k</sub> corrects the prediction,
x&#772;<sub>k</sub> = x&#770;<sub>k</sub> + L (y<sub>k</sub> &minus; C x&#770;<sub>k</sub>), and x&#770;<sub>k+1</sub> =
&Phi;x&#772;<sub>k</sub> + &Gamma;u<sub>k</sub>. Its error obeys e<sub>k+1</sub> = (&Phi; &minus; LC&Phi;) e<sub>k</sub>, with poles
exp(f s<sub>i</sub> T), f = <code>observer_factor</code>. Full order rather than the thesis's reduced observer: the
sensors are combinations of every modal coordinate, not states, so a reduced observer needs a change of coordinates
that grows ill-conditioned with the number of modes and passes the sensors' noise straight into the command; the
full-order estimate filters every sensor, and its cost (a (2N+2)&sup2; product per sample) is nothing at 3 ms. With
three sensors L is not unique: it is chosen by robust pole placement (Kautsky, Nichols and Van Dooren, with Tits and
Yang's update of complex pairs), which makes the closed-loop eigenvectors as nearly orthogonal as the model allows.
With <code>use_root_moment</code> false the observer reads only the collocated <code>theta</code> and
<code>theta_dot</code>.</p>
<p>The poles of the default design (n_modes = 2, T = {t} s, observer_factor = {f}), one of each conjugate pair:</p>
<table><tr><th>continuous design pole s</th><th>feedback z = exp(sT)</th><th>observer z = exp(f s T)</th></tr>
{poles}</table>
<p>With the design model as plant, the sampled loop of plant, delay, observer and feedback has exactly these
eigenvalues, their conjugates, and z = 0.</p>

<h2>How well the poles are placed</h2>
<p>Worst relative error of the computed eigenvalues of &Phi; &minus; &Gamma;K and &Phi; &minus; LC&Phi; against the requested
ones, for the default parameters and each n_modes, and the angle f &middot; max|Im s| &middot; T of the highest observer pole:</p>
<table><tr><th>n_modes</th><th>feedback</th><th>observer</th><th>highest observer angle (rad)</th></tr>
{accuracy}</table>
<p>{nyquist}</p>

<h2>Robustness: a plant that is not the design model</h2>
<p>The spectral radius of the sampled loop (plant, delay, observer, feedback; no clipping) for a design on the
default model (n_modes = 2, no payload) against plants with more modes (spill-over) and with a payload the design
does not know. Below 1 the loop is stable; above 1 it grows until the torque limit.</p>
<table>
{robust}</table>
<p>The thesis's pole choice (every flexible mode to &zeta;<sub>c</sub> = 0.5) with a fast observer that reads every
sensor is destabilised by the first mode it does not model and by a 0.05 kg payload. Reading only the collocated
sensors, with a slow observer (<code>observer_factor</code> 0.25) and little active damping of the flexible modes
(<code>zeta_flex</code> 0.1), the loop stays stable against every unmodelled mode of the study and the 0.05 kg
payload, but not the 0.2 kg payload; a slow observer on every sensor tolerates both payloads (the plant modelled
in its own payload-aware basis) but no unmodelled mode. No choice is stable in every case. That is the thesis's
conclusion 2, "flexibility limits the system performance achieved by feedback control", made quantitative:
robustness is bought with performance, and each choice trades one model error against another.</p>

<h2>Limits</h2>
<ul>
<li>Linear design model: the limits of <code>FlexibleBeam.fmu</code> apply to it.</li>
<li>The margins are thin even where the loop is stable (spectral radius 0.9993 to 0.9997): the lightly damped
flexible modes stay close to the unit circle.</li>
<li>The clipping is a saturation of the command; the design does not account for it (no anti-windup is needed:
the controller has no integrator, but a loop that saturates is no longer the designed one).</li>
<li>The observer's poles are placed to the accuracy of the table above: where the sampling is too slow for the
observer speed, they are placed only coarsely.</li>
<li>Parameters are <code>fixed</code>: they are set before <code>fmi2ExitInitializationMode</code>.</li>
</ul>
"#,
        f = defaults.observer_factor,
    ))
}
