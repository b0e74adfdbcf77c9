//! BeamController's documentation: what the controller does, its timing,
//! the set-point profile and shapers, the collocated design and its limit,
//! the pole-placement design and how well its poles are placed, where each
//! is robust (computed by the `beam` crate at packaging time), and its
//! limits.

use std::fmt::Write;

use beam::control::closed_loop;
use beam::control::margins::Margins;
use beam::control::robustness;
use beam::{BeamSystem, ControllerDesign, ControllerParameters, DesignMethod, Parameters, Shaper};
use nalgebra::Complex;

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

/// The defaults with another law, hub inertia or shaper.
fn with(method: DesignMethod, hub_inertia: f64, shaper: Shaper) -> ControllerParameters {
    let d = ControllerParameters::DEFAULT;
    ControllerParameters {
        method,
        shaper,
        design: Parameters {
            hub_inertia,
            ..d.design
        },
        ..d
    }
}

/// The collocated design for several hub inertias.
fn collocated_table() -> Result<String, String> {
    let mut rows = String::new();
    for hub_inertia in [0.0, 0.1, 0.2, 0.5, 1.0, 2.0] {
        let c = ControllerDesign::new(&with(DesignMethod::Collocated, hub_inertia, Shaper::None))
            .map_err(|e| e.to_string())?;
        let d = c.collocated().ok_or("the collocated design has no gains")?;
        let _ = writeln!(
            rows,
            "<tr><td>{hub_inertia}</td><td>{:.4}</td><td>{:.4}</td><td>{}</td><td>{:.3}</td><td>{:.4}</td></tr>",
            d.gains.kp,
            d.gains.kd,
            d.gains
                .rate_filter
                .map_or("none".into(), |w| format!("{w:.4}")),
            d.first_mode.omega,
            d.first_mode.zeta,
        );
    }
    Ok(rows)
}

/// The pole-placement poles of the default design model and how well they
/// are placed for 1 to 10 modes.
fn pole_placement_tables() -> Result<(String, String, String), String> {
    let e = |err: beam::ModelError| err.to_string();
    let defaults = with(DesignMethod::PolePlacement, 0.0, Shaper::None);
    let t = defaults.sample_period;
    let design = ControllerDesign::new(&defaults).map_err(e)?;
    let o = design.observer().ok_or("pole placement has no observer")?;
    let mut poles = String::new();
    let continuous = beam::control::pole_placement::design_poles(
        design.system().model(),
        defaults.flexible_damping,
    );
    for ((s, z), w) in continuous
        .iter()
        .zip(o.feedback_poles())
        .zip(o.observer_poles())
        .step_by(2)
    {
        let _ = writeln!(
            poles,
            "<tr><td>{}</td><td>{}</td><td>{}</td></tr>",
            pole(s),
            pole(z),
            pole(w)
        );
    }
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
        let o = c.observer().ok_or("pole placement has no observer")?;
        let (phi, gamma) = o.sampled_plant();
        let fb = placed(&(phi - gamma * o.feedback_gain()), o.feedback_poles());
        let ob = placed(
            &(phi - o.observer_gain() * o.sensor_rows() * phi),
            o.observer_poles(),
        );
        let highest = beam::control::pole_placement::design_poles(
            c.system().model(),
            defaults.flexible_damping,
        )
        .iter()
        .map(|s| s.im.abs())
        .fold(0.0, f64::max);
        let angle = defaults.observer_factor * highest * t;
        let past = angle > std::f64::consts::PI;
        if past && nyquist_first.is_none() {
            nyquist_first = Some(n);
        }
        let _ = writeln!(
            accuracy,
            "<tr><td>{n}</td><td>{fb:.1e}</td><td>{ob:.1e}</td><td>{angle:.2}{}</td></tr>",
            if past { " (past Nyquist)" } else { "" }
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
    Ok((poles, accuracy, nyquist))
}

/// The design loops' margins at the plant's input, both laws at both hub
/// inertias: what `gain_margin`, `gain_reduction_margin`, `phase_margin`
/// and `zeta_1` report.
fn margins_table() -> Result<String, String> {
    let mut rows = String::new();
    for params in robustness::controllers(&ControllerParameters::DEFAULT, &[0.0, 0.5]) {
        let c = ControllerDesign::new(&params).map_err(|e| e.to_string())?;
        let m = Margins::new(&c, c.system()).map_err(|e| e.to_string())?;
        let down = if m.gain_down == 0.0 {
            "none".to_string()
        } else {
            format!("{:.3}", m.gain_down)
        };
        let _ = writeln!(
            rows,
            "<tr><td><code>{}</code></td><td>{}</td><td>{:.4}</td><td>{:.3}</td><td>{down}</td><td>{:.1}&deg;</td><td>{:.3} rad/s</td></tr>",
            params.method.name(),
            params.design.hub_inertia,
            m.first_mode.zeta,
            m.gain_up,
            m.phase,
            m.rigid.omega
        );
    }
    Ok(rows)
}

/// The robustness study: both laws at both hub inertias.
fn robustness_table() -> Result<String, String> {
    let controllers = robustness::controllers(&ControllerParameters::DEFAULT, &[0.0, 0.5]);
    let study = robustness::study(&controllers).map_err(|e| e.to_string())?;
    let mut rows = String::from("<tr><th>design</th><th>hub_inertia (kg&middot;m&sup2;)</th>");
    for m in robustness::CONVERGED_PAYLOADS {
        let _ = write!(rows, "<th>n_modes 20, +{m} kg</th>");
    }
    rows.push_str("<th>worst over the robustness set</th></tr>\n");
    let verdict = |r: f64| if r < 1.0 { "stable" } else { "<b>unstable</b>" };
    for row in &study.rows {
        let _ = write!(
            rows,
            "<tr><td><code>{}</code></td><td>{}</td>",
            row.params.method.name(),
            row.params.design.hub_inertia
        );
        for &r in &row.converged {
            let _ = write!(rows, "<td>{r:.6} {}</td>", verdict(r));
        }
        let _ = writeln!(
            rows,
            "<td>{:.6} {} ({})</td></tr>",
            row.worst.0,
            verdict(row.worst.0),
            fmi_core::escape_html(&row.worst.1)
        );
    }
    Ok(rows)
}

/// How long after the set-point's rest the positioning error is read: 5 s
/// on a hub, 10 s on the direct drive, where the position loop is slower.
fn settle_allowance(hub_inertia: f64) -> f64 {
    if hub_inertia > 0.0 {
        5.0
    } else {
        10.0
    }
}

/// The residual vibration of the default 0.5 rad slew per shaper, on the
/// converged plant and with a payload the design does not know, on one
/// window for the three (from the latest set-point rest among them), with
/// the tip's positioning error beside it.
fn shaper_table() -> Result<String, String> {
    let e = |err: beam::ModelError| err.to_string();
    let mut rows = String::new();
    for hub_inertia in [0.5, 0.0] {
        for payload in [0.0, 0.2] {
            let mut runs = Vec::new();
            for shaper in Shaper::ALL {
                let p = with(DesignMethod::Collocated, hub_inertia, shaper);
                let c = ControllerDesign::new(&p).map_err(e)?;
                let plant = BeamSystem::new(&Parameters {
                    n_modes: beam::MAX_MODES,
                    tip_mass: p.design.tip_mass + payload,
                    ..p.design
                })
                .map_err(e)?;
                let samples = (30.0 / p.sample_period) as usize;
                let rows =
                    closed_loop::run(&plant, &c, samples, 0.0, |_| 0.5, |_| 0.0).map_err(e)?;
                runs.push((c, rows));
            }
            let from = runs
                .iter()
                .map(|(c, _)| closed_loop::rest_time(c))
                .fold(0.0, f64::max);
            let at = from + settle_allowance(hub_inertia);
            let mut cells = Vec::new();
            for (c, rows) in &runs {
                let r =
                    closed_loop::residual_vibration(rows, from, closed_loop::first_mode_period(c));
                let tip = closed_loop::positioning(rows, 0.5, c.params().design.length, at)
                    .map_or(f64::NAN, |p| p.worst_tip_error);
                cells.push(format!("{:.2} mm; {:.1} mm", 1e3 * r, 1e3 * tip));
            }
            let _ = writeln!(
                rows,
                "<tr><td>{hub_inertia}</td><td>+{payload} kg</td><td>{from:.2} s</td><td>{}</td></tr>",
                cells.join("</td><td>")
            );
        }
    }
    Ok(rows)
}

/// The model's own sections of its `documentation/index.html`.
pub fn sections() -> Result<String, String> {
    let d = ControllerParameters::DEFAULT;
    let t = d.sample_period;
    let collocated = collocated_table()?;
    let (poles, accuracy, nyquist) = pole_placement_tables()?;
    let robust = robustness_table()?;
    let margins = margins_table()?;
    let shapers = shaper_table()?;
    Ok(format!(
        r#"
<h2>What it does</h2>
<p>A digital controller for the flexible slewing beam (<code>FlexibleBeam.fmu</code>) that sees only what a rig
measures: the hub angle <code>theta</code> and rate <code>theta_dot</code> and, for <code>pole_placement</code> and
<code>structured</code>, the bending moment <code>gauge_moment</code> of a strain gauge at <code>gauge_position</code> (inputs of the plant's output
names). It is designed on a design model given by its own parameters (<code>L</code>, <code>EI</code>,
<code>rho</code>, <code>tip_mass</code>, <code>hub_inertia</code>, <code>n_modes</code>, <code>basis</code>,
<code>zeta</code>, <code>gauge_position</code>: the plant's by default, but they need not match), and puts out the
torque command <code>tau</code>, clipped to &plusmn;<code>torque_limit</code> (a limit the interface declares: never
refused), an estimate <code>tip_deflection_est</code> of the tip deflection u(L, t), the set-point it follows,
<code>theta_set</code>, and the payload and hub friction it has identified, <code>payload_est</code> (kg beyond the
design model's <code>tip_mass</code>) and <code>friction_est</code> (N&middot;m). The gains it derived are calculated
parameters: <code>kp</code>, <code>kd</code>, <code>rate_filter</code>, <code>ki</code>, the structured law's
<code>lead_zero</code>, <code>lead_pole</code>, <code>ppf_gain</code>, <code>ppf_frequency</code>,
<code>ppf_damping</code>, the design model's <code>gauge_feedthrough</code>, <code>set_point_gain</code>, the design loop's first flexible mode
<code>omega_1</code>, <code>zeta_1</code> (the shaper's tuning), and the design loop's margins at the plant's input:
<code>gain_margin</code> and <code>gain_reduction_margin</code>, the factors on the loop gain above and below 1 at which it
goes unstable (with a gain k between the command and the plant the loop is affine in k), and
<code>phase_margin</code>, the phase lag (degrees) at which it does (the complex gain e<sup>&minus;i&phi;</sup> at that
point: the Nyquist locus rotated by &phi;). A spectral radius below 1 is stability, not a margin.</p>
<p><code>design</code> chooses the law: <code>collocated</code> (the default), hub-angle and hub-rate feedback whose
gains are derived from the design model and which holds on every plant of the robustness study below;
<code>pole_placement</code>, the thesis's pole choice through a sampled observer, which holds on its design model
only; or <code>structured</code>, the direct drive's law (below), for a design model in the <code>system</code>
basis.</p>

<h2>Timing</h2>
<p>The controller samples its inputs at t<sub>k</sub> = t<sub>0</sub> + k T (T = <code>sample_period</code>, default
{t} s, the thesis's) and puts out the command computed from those samples from t<sub>k+1</sub> on: one sample of
computation delay. No output depends on an input set at the same communication point (<code>ModelStructure</code>
lists no such dependency), so Jacobi and Gauss-Seidel masters give the same result. Any communication step h &gt; 0
is taken: the controller takes every sample t<sub>k</sub> inside [t, t + h) with the inputs held as the master set
them at t, and puts out the command in effect at t + h; so the commands at the sample points do not depend on h
(a master that shortens its last step, as fmpy does, or steps a fraction of T, is served as one that steps T).
The gauge moment sees the torque directly (it is the moment of the beam's inertial loads); it is taken as sampled
just before the command changes at t<sub>k</sub>, which is what a master that reads every output before setting
the inputs (libcosim, Ecos, fmpy's <code>simulate_ssp</code>) hands over.</p>

<h2>Set-point: profile, feedforward, shaper</h2>
<p>A change of <code>theta_ref</code> sampled at t<sub>k</sub> is reached from t<sub>k+1</sub> along a rest-to-rest
cycloid of duration <code>slew_time</code> (default {slew} s), c(s) = s &minus; sin(2&pi;s)/(2&pi;): at rest, with
zero acceleration, at both ends; its peak rate is 2&Delta;/T<sub>s</sub> and its peak acceleration
2&pi;&Delta;/T<sub>s</sub>&sup2;. The feedforward is the rigid-body torque, the rigid inertia times the
set-point's mean acceleration over the hold of each command, plus the hub friction in the direction of the motion:
with the design model's inertia and no friction until a slew has been identified, then with the identified ones
(below); <code>slew_time</code> = 0 makes the set-point a step, without feedforward. The collocated and structured
laws compare the sensors with what the slew makes of them: the hub angle and rate with the set-point's plus the
hub's quasi-static lead over the beam, and the gauge with its quasi-static moment, both of the beam bent as a
clamped Euler&ndash;Bernoulli cantilever by the inertial load of the feedforward's acceleration (closed forms: the
lead c(m)/J&sup2; per unit torque, c(m) = (11&rho;<sup>2</sup>L<sup>7</sup>/420 + 11&rho;mL<sup>6</sup>/60 +
m<sup>2</sup>L<sup>5</sup>/3)/EI; the moment at x<sub>g</sub> (&rho;(L&sup3;/3 &minus; x<sub>g</sub>L&sup2;/2 +
x<sub>g</sub>&sup3;/6) + mL(L &minus; x<sub>g</sub>))/J per unit torque). Without it the loop fights the bending the
feedforward must cause: on the direct drive the hub leads the set-point by 40 to 60 mrad during the default slew, and
the hub was still 32 mrad off 10 s after rest; with it, 0.04 mrad. <code>shaper</code> convolves the set-point with an input shaper tuned to the design
loop's first flexible mode (<code>omega_1</code>, <code>zeta_1</code>): <code>zv</code> two impulses half a damped
period apart, <code>zvd</code> three over a period, robust to an error of the mode's frequency (Singer and Seering,
1990). On the thesis beam a 0.5 rad slew over 10 s has a peak acceleration of 0.031 rad/s&sup2;: it bends the
5 m strip by about 5.25 m per rad/s&sup2; (11 &rho; L<sup>5</sup> / (120 EI)), 0.17 m, 3.5 % of its length, turns
the hub at 0.086 rad/s (the validity limit is 0.26) and needs 0.37 N&middot;m.</p>
<p>Residual vibration of that slew on the converged plant (20 modes), on the design model's beam and with a payload
the design does not know: the amplitude of the tip deflection's oscillation about its slow motion (the largest
|u(L) &minus; &#363;| with &#363; its moving average over one damped period of the design loop's first flexible mode),
on one window for the three shapers, from the latest set-point rest among them to 30 s; beside it the tip's
positioning error, the largest |tip_position &minus; L &theta;<sub>ref</sub>| from 5 s (hub) or 10 s (direct drive)
after that rest to 30 s:</p>
<table><tr><th>hub_inertia (kg&middot;m&sup2;)</th><th>plant</th><th>window from</th><th><code>none</code>: residual; tip error</th><th><code>zv</code></th><th><code>zvd</code></th></tr>
{shapers}</table>
<p>A shaper helps where the loop damps the first flexible mode lightly: on the direct drive it takes out most of
what the profile excites, ZVD tolerating the payload's frequency error better than ZV. Where the loop already damps
mode 1 (on the hub, to <code>zeta_c</code>) there is nothing left for it to take out: what remains after the rest is
the slow motion, the quasi-static deflection decaying and, with an unknown payload, the hub's slow return past the
target, which the positioning error shows and no shaper changes.</p>

<h2>Structured design (the direct drive)</h2>
<p>On the direct drive every mode of the pinned-free beam has the same hub-rate admittance peak, up to and past the
Nyquist frequency, and hub-rate feedback alone trades the first mode's damping against the margins. The
<code>structured</code> law takes the first mode's damping from the strain gauge instead: u = &minus;k<sub>p</sub>
(1 + s/z)/(1 + s/p) e<sub>&theta;</sub> &minus; k<sub>d</sub> &omega;<sub>f</sub>/(s + &omega;<sub>f</sub>)
e<sub>&theta;&#775;</sub> + g &omega;<sub>g</sub>&sup2;/(s&sup2; + 2&zeta;<sub>g</sub>&omega;<sub>g</sub>s +
&omega;<sub>g</sub>&sup2;) (M<sub>g</sub> &minus; M<sub>ref</sub> &minus; D<sub>g</sub> u<sub>k&minus;1</sub>): a lead on the
hub angle's error, a low-passed hub rate, and a positive-position filter on the gauge without the command's
feedthrough (the command the gauge's sample carries, u<sub>k&minus;1</sub>), sampled exactly with its inputs held.
Its eight numbers were tuned by Nelder&ndash;Mead over the physical robustness set at <code>hub_inertia</code> 0 (the
<code>system</code> basis from N = 4 to 20 and the converged <code>clamped_payload</code> plant, payloads 0 to
0.5 kg), with the integral action in the loop (<code>cargo run --release -p beam --example direct_drive</code>):
on all of it stable with the loop gain doubled and halved and with 30&deg; of extra lag, the least first-mode
damping 0.073 against the collocated default's 0.027 (the issue's target, 0.10, is not reached), no other flexible
mode below &zeta; = 0.005, the rigid pair at 0.136 rad/s or faster. For another design model the numbers are carried
by similarity: frequencies with &omega;<sub>1</sub>, k<sub>d</sub> with J&omega;<sub>1</sub>, k<sub>p</sub> with
J&omega;<sub>1</sub>&sup2;; the calculated margins say how that holds.</p>

<h2>Positioning: integral action and identification</h2>
<p>The collocated and structured laws add k<sub>i</sub> &int;e<sub>&theta;</sub>: the integral's zero at
<code>integral_factor</code> (default 0.05) of the design loop's rigid pair, k<sub>i</sub> = k<sub>p</sub> times it
(<code>ki</code>); a sample whose command is clipped at <code>torque_limit</code> does not integrate an error that
would clip it further (anti-windup). With <code>identify</code> (default true) each slew identifies the tip mass and
the hub's Coulomb friction from the angular momentum balance of the whole beam about the hub, exact in the linear
model: J(m) &Delta;&theta; &minus; c(m)/J(m) u + F &#8748;s = &#8748;u over the slew's samples (J(m) = J<sub>0</sub> + mL&sup2;,
the second term the quasi-static bending's share, s the set-point's direction), least squares in (m, F) over every
slew so far (m searched where c(m)/J(m) grows with m), with the design model's tip mass and no friction as a prior
of the weight of one second of samples. The estimate is taken when the slew ends and used from then on:
<code>payload_est</code> and <code>friction_est</code> are 0 during the first slew. Early in a slew the hub's
motion is mostly the beam's bending, which depends little on the payload, so the estimate is not ready before about
a third of the default slew, too late to correct it; the slew that identifies a payload is positioned by the
feedback alone, the slews after it with the identified feedforward
(<code>cargo run --release -p beam --example positioning</code> prints both).</p>

<h2>Collocated design</h2>
<p>At the sample t<sub>k</sub>, with e = &theta;<sub>set</sub> &minus; &theta; and &edot; = &theta;&#775;<sub>set</sub>
&minus; &theta;&#775;, u<sub>k+1</sub> = r + u<sub>ff</sub> + kp e<sub>k</sub> + kd w<sub>k</sub>, w the rate error,
through a first-order low-pass of corner <code>rate_filter</code> when the design needs one. The gains follow
from the design model, without tuning:</p>
<ol>
<li>kp = kd&sup2; / (4 &zeta;<sub>c</sub>&sup2; J), J the design model's rigid inertia: the rigid-body pair has
damping <code>zeta_c</code>.</li>
<li>kd: the smallest rate gain that gives the design loop's first flexible mode (the closed-loop pole whose
eigenvector lies most in that mode) the damping <code>zeta_c</code>; where none does, the gain of its largest
damping.</li>
<li>Margins: on every plant of the physical robustness set of the design model (the <code>system</code> basis from
the design's N to 20 and the converged <code>clamped_payload</code> plant, payloads 0 to 0.5 kg it does not know),
the loop with its integral action, broken at the plant's input, must stay stable with its gain doubled and halved
and with 30&deg; of extra lag. Where it does not, kd is the largest that does (from kd down by halves, then by
bisection to 0.3 %), the rate as sampled or through a low-pass at the design model's first flexible frequency,
whichever damps the design loop's first mode more.</li>
</ol>
<p>The design for the thesis beam (T = {t} s, <code>zeta_c</code> = 0.5) against the hub inertia:</p>
<table><tr><th>hub_inertia (kg&middot;m&sup2;)</th><th>kp (N&middot;m/rad)</th><th>kd (N&middot;m&middot;s/rad)</th><th>rate_filter (rad/s)</th><th>omega_1 (rad/s)</th><th>zeta_1</th></tr>
{collocated}</table>
<p>What limits it. Continuous collocated feedback is passive and stable on any beam; sampled with one sample of
delay it is not. Each flexible mode k shows in the hub's admittance &theta;&#775;/&tau; as
r<sub>k</sub>s/(s&sup2; + 2&zeta;&omega;<sub>k</sub>s + &omega;<sub>k</sub>&sup2;), with a resonance peak
r<sub>k</sub>/(2&zeta;&omega;<sub>k</sub>); the delay and the hold turn the phase by about 1.5 &omega;T, past
90&deg; from about 350 rad/s, where the rate feedback feeds the mode instead of damping it. With a hub of
0.1 kg&middot;m&sup2; or more the high modes barely move the hub (small r<sub>k</sub>) and nothing binds: the first
flexible mode gets <code>zeta_c</code> from 0.5 kg&middot;m&sup2; on; below, the first two modes' root loci interact
and 0.27 is the most a PD gives it at 0.1 kg&middot;m&sup2;. Without a hub (the thesis's direct drive) every mode of
the pinned-free beam has the same peak, r<sub>k</sub> &asymp; 2&omega;<sub>k</sub>/(L&radic;(&rho; EI)), so
r<sub>k</sub>/(2&zeta;&omega;<sub>k</sub>) &asymp; 10 rad/(N&middot;m&middot;s), up to and past the Nyquist frequency,
and the highest mode of a truncated model has up to 25 times that: the rate gain there must stay below about 0.1,
which a low-pass reaches only with so little gain at &omega;<sub>1</sub> that the first mode's damping rises from
the structural 0.01 to about 0.02, and the hub's position loop is slow (about 0.03 rad/s). There the vibration
must be kept out by the set-point: the profile and a shaper.</p>
<p>The estimate of the deflection needs no observer: the deflection relative to the hub obeys the flexible rows
of the model, M<sub>ff</sub> q&#776; + C<sub>ff</sub> q&#775; + K<sub>ff</sub> q = &minus;m<sub>f&theta;</sub>
&theta;&#776; (the beam clamped to a hub whose motion is measured), driven by the measured hub rate with a
first-order hold between samples and predicted one sample ahead. It needs no torque, no hub inertia, no
payload: only the beam.</p>

<h2>Pole-placement design</h2>
<p>The design model is sampled exactly (&Phi; = e<sup>AT</sup>, &Gamma; = &int;e<sup>As</sup>ds B). The state feedback K
places eig(&Phi; &minus; &Gamma;K) at z = exp(s<sub>i</sub> T) for the 2N+2 continuous design poles s<sub>i</sub> (the rigid
pair at <code>omega_r</code> with damping <code>zeta_c</code>; each flexible mode at its own &omega;<sub>k</sub> with damping
<code>zeta_flex</code>, by default <code>zeta_c</code>: the thesis's choice), by partial fractions in the modal blocks of
&Phi; (well conditioned for any number of modes). The command is u<sub>k+1</sub> = r + u<sub>ff</sub> +
K (x<sub>set</sub>(t<sub>k+1</sub>) &minus; (&Phi; x&#772;<sub>k</sub> + &Gamma; u<sub>k</sub>)): the prediction of the state
at t<sub>k+1</sub>, when the command takes effect, against the beam at rest and undeflected at the set-point
(<code>set_point_gain</code> is K x<sub>set</sub> per radian). So the sampled loop of plant and delay has exactly
those eigenvalues and one more at z = 0.</p>
<p>The observer is full order, in current-estimate form, on <code>theta</code>, <code>theta_dot</code> and
<code>gauge_moment</code> (the root moment is &tau; &minus; J<sub>h</sub>&theta;&#776;: with no hub it is the torque, which
the controller knows, so it carries no information): the sample y<sub>k</sub> = C x<sub>k</sub> + D u<sub>k&minus;1</sub>
corrects the prediction, x&#772;<sub>k</sub> = x&#770;<sub>k</sub> + L (y<sub>k</sub> &minus; C x&#770;<sub>k</sub> &minus;
D u<sub>k&minus;1</sub>), and x&#770;<sub>k+1</sub> = &Phi;x&#772;<sub>k</sub> + &Gamma;u<sub>k</sub>. Its error obeys
e<sub>k+1</sub> = (&Phi; &minus; LC&Phi;) e<sub>k</sub>, with poles exp(f s<sub>i</sub> T), f = <code>observer_factor</code>.
Full order rather than the thesis's reduced observer: the sensors are combinations of every modal coordinate, not
states, so a reduced observer needs a change of coordinates that grows ill-conditioned with the number of modes
and passes the sensors' noise straight into the command. With three sensors L is not unique: it is chosen by
robust pole placement (Kautsky, Nichols and Van Dooren, with Tits and Yang's update of complex pairs).</p>
<p>The poles of the default design model (n_modes = 2, T = {t} s, observer_factor = {f}), one of each conjugate pair:</p>
<table><tr><th>continuous design pole s</th><th>feedback z = exp(sT)</th><th>observer z = exp(f s T)</th></tr>
{poles}</table>
<p>Worst relative error of the computed eigenvalues of &Phi; &minus; &Gamma;K and &Phi; &minus; LC&Phi; against the requested
ones, for each n_modes, and the angle f &middot; max|Im s| &middot; T of the highest observer pole:</p>
<table><tr><th>n_modes</th><th>feedback</th><th>observer</th><th>highest observer angle (rad)</th></tr>
{accuracy}</table>
<p>{nyquist}</p>

<h2>Robustness: plants that are not the design model</h2>
<p>The spectral radius of the sampled loop (plant, delay, feedback, observer; no clipping) of each design on the
default design model (n_modes 2, no payload) at each hub inertia, against the converged plant (20 modes, the
payload basis) with the payload the design does not know, and the worst over the robustness set: every
<code>n_modes</code> from the design's to 20, both bases, payloads 0 to 0.5 kg. Below 1 the loop is stable; above 1
it grows until the torque limit.</p>
<table>
{robust}</table>
<p>The thesis's pole choice through an observer holds on its design model and on no converged plant: the modes it
does not model, fed by an observer that believes in two, destabilise it. The collocated law holds everywhere; what
it pays is the damping a hub allows. That is the thesis's conclusion 2, "flexibility limits the system performance
achieved by feedback control", made quantitative.</p>
<p>A spectral radius below 1 is stability, not a margin: the collocated loop's radius near 1 is its slow rigid pair.
The margins of each default design loop at the plant's input (the calculated parameters <code>zeta_1</code>,
<code>gain_margin</code>, <code>gain_reduction_margin</code>, <code>phase_margin</code>; the loop with a gain k between
the command and the plant, and the phase lag at which the complex gain e<sup>&minus;i&phi;</sup> there destabilises
it), with its rigid pair's frequency:</p>
<table><tr><th>design</th><th>hub_inertia (kg&middot;m&sup2;)</th><th>zeta_1</th><th>gain margin</th><th>gain reduction margin</th><th>phase margin</th><th>rigid pair</th></tr>
{margins}</table>
<p>Over the physical robustness set (the <code>system</code> basis from the design's N to 20 and the converged
clamped-payload plant, payloads 0 to 0.5 kg) <code>cargo run --release -p beam --example margins</code> gives the worst
of each: the collocated law, which meets the margins by construction, keeps a gain margin of 2.0 and 34.7&deg; on the
direct drive, but its first mode's damping (0.027) and its rigid pair (0.024 rad/s) are far from what a positioning
loop needs; on the 0.5 kg&middot;m&sup2; hub it keeps &zeta;<sub>1</sub> &ge; 0.44, a gain margin of 42.4 and 32.6&deg;.</p>

<h2>Limits</h2>
<ul>
<li>Linear design model: the limits of <code>FlexibleBeam.fmu</code> apply to it, and the default slew is sized to
stay in its range.</li>
<li>A spectral radius near 1 (0.9995 to 0.99998 where the loop is stable) is its slow rigid pair, not a thin margin:
the margins are the table's above. What is thin is the damping on the direct drive: &zeta;<sub>1</sub> 0.028 and a rigid
pair at 0.035 rad/s (a position loop of some 30 s) on the design loop.</li>
<li>The feedforward is the rigid body's: the flexible beam leaves the hub about 0.02 rad past the target of the
default slew, which the position loop takes back.</li>
<li>The clipping is a saturation of the command; the design does not account for it (the controller has no
integrator, but a loop that saturates is no longer the designed one).</li>
<li>The set-point keeps every change of <code>theta_ref</code> of the last <code>slew_time</code> plus the shaper's
length (<code>slew_time</code> at most 1000 s): a <code>theta_ref</code> that changes at every sample costs one
term per sample of that window.</li>
<li>Parameters are <code>fixed</code>: they are set before <code>fmi2ExitInitializationMode</code>.</li>
</ul>
"#,
        f = d.observer_factor,
        slew = d.slew_time,
    ))
}
