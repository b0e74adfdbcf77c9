//! FlexibleBeam's documentation: what the model is, its equations, its
//! outputs and control, reference values computed by the model core at
//! packaging time, and its limits.

use std::fmt::Write;

use beam::{exact_frequencies, AssumedModesModel, Basis, FidelityReport, Parameters};

/// Each basis against the exact roots, N = 1 … 10: the relative errors of
/// omega[1], of omega[N] and the worst hub residue.
fn fidelity_table(hub_inertia: f64, tip_mass: f64) -> Result<String, beam::ModelError> {
    let mut out = format!(
        "<p>hub_inertia = {hub_inertia} kg&middot;m&sup2;, tip_mass = {tip_mass} kg:</p>\n<table><tr><th rowspan=\"2\">N</th>"
    );
    for basis in Basis::ALL {
        let _ = write!(out, "<th colspan=\"3\"><code>{}</code></th>", basis.name());
    }
    out.push_str("</tr>\n<tr>");
    for _ in Basis::ALL {
        out.push_str("<th>omega[1]</th><th>omega[N]</th><th>residue</th>");
    }
    out.push_str("</tr>\n");
    for n_modes in 1..=10 {
        let _ = write!(out, "<tr><td>{n_modes}</td>");
        for basis in Basis::ALL {
            let [first, top, residue] =
                FidelityReport::of_default_beam(n_modes, basis, hub_inertia, tip_mass)?.errors();
            let _ = write!(
                out,
                "<td>{first:.1e}</td><td>{top:.1e}</td><td>{residue:.1e}</td>"
            );
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</table>\n");
    Ok(out)
}

fn frequencies_row(label: &str, values: &[f64]) -> String {
    let cells: String = values.iter().map(|w| format!("<td>{w:.5}</td>")).collect();
    format!("<tr><th>{label}</th>{cells}</tr>\n")
}

/// The model's own sections of its `documentation/index.html`.
pub fn sections() -> Result<String, String> {
    let e = |err: beam::ModelError| err.to_string();
    let defaults = Parameters::default();
    let exact = exact_frequencies(&defaults, 4).map_err(e)?;
    let n2 = AssumedModesModel::new(&defaults).map_err(e)?;
    let n8 = AssumedModesModel::new(&Parameters {
        n_modes: 8,
        ..defaults
    })
    .map_err(e)?;
    let envelope = beam::Envelope::new(&defaults);
    let fidelity = [0.0, 0.5]
        .iter()
        .map(|&hub_inertia| fidelity_table(hub_inertia, 0.3))
        .collect::<Result<String, _>>()
        .map_err(e)?;

    Ok(format!(
        r#"<h2>The model</h2>
<p>A uniform Euler-Bernoulli beam (length <code>L</code>, bending stiffness <code>EI</code>,
mass per length <code>rho</code>) clamped to a hub that rotates in a horizontal plane, with a
point mass <code>tip_mass</code> at its free end and hub inertia <code>hub_inertia</code>.
The elastic deflection in the rotating frame is expanded in <code>n_modes</code> = N
assumed shapes, u(&eta;, t) = &Sigma; &phi;<sub>i</sub>(&eta;) q<sub>i</sub>(t); the hub
angle is &theta; = q<sub>N+1</sub>. Lagrange's equations give</p>
<pre>M q'' + C q' + K q = e_(N+1) tau
m_ij = rho int phi_i phi_j + tip_mass phi_i(L) phi_j(L)     (i, j &lt;= N)
m_i,N+1 = rho int eta phi_i + tip_mass L phi_i(L)
m_N+1,N+1 = rho L^3/3 + tip_mass L^2 + hub_inertia
k_ij = EI int phi_i'' phi_j'',   k_i,N+1 = 0
C = M V diag(2 zeta omega_k) V^T M   (modal damping, rigid mode undamped)
    + hub_damping e_(N+1) e_(N+1)^T   (the hub bearing's viscous friction)</pre>
<p>The hub's bearing has the viscous friction <code>hub_damping</code> (N&middot;m&middot;s/rad, default 0): a torque
&minus;hub_damping &theta;' on the hub, which the hub passes on to the beam less (the root moment is
&tau; &minus; hub_damping &theta;' &minus; hub_inertia &theta;''); <code>tau</code> stays the drive's torque. It couples the
modes, so the open loop is stepped with the dense exact transition then (with 0 the block-by-block one, bit for bit).
With <code>control_enabled</code> the pole placement is designed on the beam without it.</p>
<p>The bearing's Coulomb friction <code>hub_friction</code> (N&middot;m, default 0) resists with a torque f,
|f| &le; hub_friction: while the hub turns (direction s) f = &minus;s hub_friction, and the step is the plant's exact step
under that constant torque; while it is at rest f holds it there, and the step is the exact step of the plant under the
feedback that keeps &theta;'' = 0. The hub sticks when &theta;' reaches 0 with the holding torque within the friction, and
breaks away when the holding torque reaches it; both transitions are located inside the step, on the exact
transitions, to the resolution of the time; in Model Exchange the phase is a discrete state and <code>stick_slip</code>
the event indicator (s &theta;'/rate_limit turning, 1 &minus; |holding torque|/hub_friction held), at whose events the
hub stops or breaks away. The rotating beam refuses hub_friction &gt; 0 for now. With 0 the FMU is the frictionless one,
bit for bit.</p>
<p>The shapes (parameter <code>basis</code>, an Enumeration): by default (<code>system</code>) the natural modes of
hub, beam and tip mass together (below), whose every retained frequency is exact; or the modes of the beam clamped
at the hub: <code>clamped_free</code>, the thesis's, with &phi;<sub>i</sub>(L) = &plusmn;2, &int;&phi;<sub>i</sub>&phi;<sub>j</sub> =
L &delta;<sub>ij</sub>, &int;&eta;&phi;<sub>i</sub> = 2/&beta;<sub>i</sub><sup>2</sup>, &int;&phi;<sub>i</sub>''&phi;<sub>j</sub>'' =
&beta;<sub>i</sub><sup>4</sup>L &delta;<sub>ij</sub> with cos &beta;L cosh &beta;L = &minus;1; or <code>clamped_payload</code>,
those of the clamped beam carrying the tip mass, &beta;<sub>i</sub>L the roots of
1 + cos &lambda; cosh &lambda; + &mu; &lambda; (cos &lambda; sinh &lambda; &minus; sin &lambda; cosh &lambda;) = 0,
&mu; = tip_mass/(rho L), orthogonal with the mass of beam and tip together (M's flexible block and K are
diagonal), their integrals in closed form. Without a tip mass both are the same shapes, bit for bit (the thesis's
figures ask for <code>clamped_free</code>); with one, the payload basis converges far faster (see below). Or <code>system</code>:
the natural modes Y<sub>k</sub> of the whole free system &mdash; the hub's inertia at the beam's pinned end, the beam,
the tip mass: Y(0) = 0, EI Y''(0) + hub_inertia &omega;&sup2; Y'(0) = 0, Y''(L) = 0,
EI Y'''(L) + tip_mass &omega;&sup2; Y(L) = 0 &mdash; seen from the hub, &phi;<sub>k</sub>(&eta;) = Y<sub>k</sub>(&eta;) &minus;
&eta; Y<sub>k</sub>'(0). With &theta; they span the rigid mode and the first N exact modes, so every retained frequency
and hub residue is the exact one at any N: truncation drops modes and never moves the ones kept (in the clamped bases
the top mode of every N is an artefact, see below). Their roots come from a boundary determinant in which no term grows
with &lambda;, their integrals in closed form (the mass matrix from the modes' orthogonality with the system's mass:
diag(m<sub>k</sub>) + J s s<sup>T</sup>, s<sub>k</sub> = Y<sub>k</sub>'(0), J the rigid inertia).</p>
<p>Outputs: <code>tip_position</code> = L &theta; + u(L, t), <code>tip_deflection</code> = u(L, t),
<code>theta</code>, <code>theta_dot</code>, the applied torque <code>tau</code>,
<code>rigid_tip_position</code> = L &theta;<sub>r</sub> with
(rho L&sup3;/3 + tip_mass L&sup2; + hub_inertia) &theta;<sub>r</sub>'' = &tau;, the tip of a rigid link
under the same torque, and the sensors a rig has: the bending moments <code>root_moment</code> at the clamped root
and <code>gauge_moment</code> at <code>gauge_position</code> (m from the root, default 0.1 L), what strain gauges
read, and <code>tip_acceleration</code>, what a tip accelerometer reads: the tip's tangential acceleration
a = d&sup2;/dt&sup2; (L &theta; + u(L, t)) through a second-order Butterworth low-pass of cut-off
<code>accelerometer_bandwidth</code> (default 20 Hz), a<sub>m</sub>'' + &radic;2 &omega;<sub>a</sub> a<sub>m</sub>' +
&omega;<sub>a</sub>&sup2; a<sub>m</sub> = &omega;<sub>a</sub>&sup2; a, &omega;<sub>a</sub> = 2&pi; &times; bandwidth, whose
two states (<code>tip_acceleration</code> and <code>der(tip_acceleration)</code>, at rest at the start) follow the
plant's. The acceleration itself does not converge in N at the direct drive (every mode's hub residue is alike:
against a 200-element FEM under the thesis step it errs by 1.5 m/s&sup2; RMS at N = 16, of a 27 m/s&sup2; peak); through
the filter mode k weighs (&omega;<sub>a</sub>/&omega;<sub>k</sub>)&sup2; and the reading converges (7.0e-3 m/s&sup2; at
N = 16 in the <code>system</code> basis, of a 1.9 m/s&sup2; peak).</p>
<p>The moments are computed by force summation (the mode-acceleration method): the moment about the section of the
inertial loads of the beam beyond it and of the payload,
M(&eta;) = &int;<sub>&eta;</sub><sup>L</sup> &rho; (&xi; &minus; &eta;) a(&xi;) d&xi; + tip_mass (L &minus; &eta;) a(L),
a(&xi;) = &xi; &theta;'' + &Sigma; &phi;<sub>i</sub>(&xi;) q<sub>i</sub>'', with the weights of the accelerations in closed
form (&int;<sub>&eta;</sub><sup>L</sup>(&xi; &minus; &eta;)&phi;(&xi;)d&xi; = ((L &minus; &eta;)&phi;'''(L) + &phi;''(&eta;))/&beta;<sup>4</sup>).
At the root this is exactly &tau; &minus; <code>hub_inertia</code> &theta;'' at any N (moment equilibrium of the hub;
with the thesis's hub_inertia = 0 the root moment is the torque), and under a steady angular acceleration it is the
exact load at every section. The mode-displacement sum EI &Sigma; &phi;<sub>i</sub>''(&eta;) q<sub>i</sub>, the curvature
of the truncated expansion, converges slowly (a second derivative of the assumed shapes: at the root 4.6e-3 off at
N = 2, 2.4e-5 at N = 12 under a steady torque) and is not used. The moments (like &tau;)
depend on <code>tau_in</code> directly, as <code>ModelStructure</code> says, the accelerometer's reading through its
filter only; every value is exact at communication
points.</p>

<h2>Where the linear model holds</h2>
<p>Without <code>stiffening</code> the model is linear: it has no geometric (centrifugal) stiffening and assumes small deflections. Against a
consistent first-order rotating-beam model its natural frequencies err, for the thesis beam, by (own study,
<code>shared/spec/system.md</code>):</p>
<table><tr><th>&theta;' (rad/s)</th><th>0.1</th><th>0.25</th><th>0.5</th><th>1</th><th>2</th></tr>
<tr><td>hub locked</td><td>&minus;0.09 %</td><td>&minus;0.55 %</td><td>&minus;2.1 %</td><td>&minus;7.5 %</td><td>&minus;20 %</td></tr>
<tr><td>free hub</td><td>&minus;0.13 %</td><td>&minus;0.8 %</td><td>&minus;3.1 %</td><td>&minus;10.9 %</td><td>&minus;30 %</td></tr></table>
<p>The envelope, for the configured beam and payload: |&theta;'<sub>r</sub>| &le; &omega;<sub>c1</sub>/4, a quarter of
the hub-locked first frequency (the first mode of the beam clamped at the hub with its tip mass; {w_c:.4} rad/s for
the thesis beam, so {rate:.4} rad/s: the frequencies then err by about 1 %), and |u(L)| &le; &psi;<sub>1</sub> L / r(&mu;)
({defl:.4} m), held to the same 1 %: the model's kinematics take the slope &psi; = u' as small (sin &psi; &asymp; tan &psi;
&asymp; &psi;, cos &psi; &asymp; 1, the curvature u''), and the largest term they drop, the curvature's factor
(1 + &psi;&sup2;)<sup>&minus;3/2</sup> &asymp; 1 &minus; 3&psi;&sup2;/2, reaches 1 % at &psi;<sub>1</sub> = 0.0820 rad. The tip's slope is
the largest along the beam; in the quasi-static shape a hub acceleration bends it into &psi;(L) = r(&mu;) u(L)/L, with
r = (1/8 + &mu;/2)/(11/120 + &mu;/3), &mu; = tip_mass/(rho L) (1.364 for the bare beam: 0.060 L). The output
<code>envelope</code> is the larger of |&theta;'<sub>r</sub>| / <code>rate_limit</code> and |u(L)| / <code>deflection_limit</code>
(with <code>stiffening</code> the second alone): above 1 the run is outside. The
rate is the beam's, &theta;'<sub>r</sub> = (M q')<sub>&theta;</sub> / m<sub>&theta;&theta;</sub>, its angular momentum over its
rigid inertia (the rate of <code>rigid_tip_position</code> / L): in a steady spin it is the hub rate, but in a transient
the hub rate rings at the high modes' frequencies, the more the lighter the hub (with no hub inertia the thesis
step's &theta;' peaks at 0.1 rad/s with 2 modes, 0.34 with 8, 0.85 with 20, while &theta;'<sub>r</sub> rises smoothly to
0.024 rad/s at any N). The step during
which the model first leaves it returns <code>fmi2Warning</code> (<code>fmi3Warning</code>) and logs, under
<code>logStatusWarning</code>, which quantity, its value, the limit and the step's end; once per run (an FMU state
taken before restores the check, so a master that rolls back is told again). The step is taken, and the numbers are
those of the linear model. In Co-Simulation the envelope is checked at the end of every step and, in a step longer
than a twentieth of the first flexible period, at points that far apart inside it; in Model Exchange at
<code>fmi2CompletedIntegratorStep</code> (<code>fmi3CompletedIntegratorStep</code>), when the importer calls it. The
thesis experiment (0.1 N&middot;m for 2.76 s) never leaves it. The quasi-static tip deflection
of the thesis beam is 0.465 m per N&middot;m of hub torque (11 &rho; L<sup>5</sup> / (120 EI) = 5.25 m per rad/s&sup2; of
hub acceleration): torques and slews are sized by that.</p>

<h2>Rotation effects: <code>stiffening</code> and <code>drive</code></h2>
<p>With <code>stiffening</code> = true the equations are the consistent first-order rotating-beam model
(derived in the <code>beam</code> crate's <code>rotating</code> module from Lagrange's equations with the axial
foreshortening of the inextensible beam):</p>
<pre>M_qq q'' + m theta'' + C_qq q' + (K - theta'^2 D) q = 0
(J_r + q^T D q) theta'' + m^T q'' + 2 theta' q^T D q' = tau,      D = M_qq - K_G
K_G,ij = int N(eta) phi_i' phi_j',   N(eta) = rho (L^2 - eta^2)/2 + tip_mass L</pre>
<p>the centrifugal tension N &theta;'&sup2; stiffens the beam (K<sub>G</sub>, in closed form), the transverse
centrifugal force softens it (&minus;&theta;'&sup2; M<sub>qq</sub>), the hub's inertia depends on the deflection and
feels a Coriolis torque; every term to first order in the deflection. Without K<sub>G</sub> (the "conventional"
model) the beam diverges once &theta;' passes the hub-locked first frequency; that model is not offered.
With <code>drive</code> = <code>motion</code> the hub follows <code>theta_ddot_in</code> (held over each step;
&theta;' and &theta; integrate it) and <code>tau</code> puts out the torque that motion needs; the state feedback
of <code>control_enabled</code> needs <code>drive</code> = <code>torque</code>. Either setting makes Co-Simulation
integrate the equations with the 3-stage Radau IIA method (order 5, L-stable: the high modes of a truncated
model are stiff and need not be resolved), simplified Newton on the exact Jacobian and step doubling to
<code>rel_tol</code> per internal step (global errors measured 3 to 30 times it); a communication step
longer than a twentieth of the first period is cut there for the envelope's check. Model Exchange serves
the same derivative, and <code>fmi2GetDirectionalDerivative</code> (FMI 3.0: directional and adjoint) the
exact Jacobian at the current state and input. The sensors follow the same equations: the root moment is
still &tau; &minus; <code>hub_inertia</code> &theta;'', and the gauge's moment adds the centrifugal loads'
moment, &theta;'&sup2; [&rho; (&eta; &int;<sub>&eta;</sub><sup>L</sup> u &minus; u(&eta;)(L&sup2; &minus; &eta;&sup2;)/2)
+ tip_mass (&eta; u(L) &minus; L u(&eta;))].</p>
<p>Verified against an independent, geometrically exact chain of rigid links (<code>tests/python/rotating_reference.py</code>):
Kane, Ryan and Banerjee's spin-up (L = 10 m, EI = 1.4e4 N&middot;m&sup2;, &rho; = 1.2 kg/m, spun up to &omega;<sub>s</sub>
over 15 s) puts out the largest tip deflection</p>
<table><tr><th>&omega;<sub>s</sub></th><th>exact beam</th><th><code>stiffening</code> (error)</th><th>linear (error)</th></tr>
<tr><td>4 rad/s</td><td>0.4001 m</td><td>0.4003 m (2.1e-4 m)</td><td>0.4194 m (0.041 m)</td></tr>
<tr><td>10 rad/s</td><td>0.8579 m</td><td>0.8595 m (1.7e-3 m)</td><td>1.0486 m (0.35 m)</td></tr></table>
<p>and a mid-span gauge within 0.13 % of the exact moment (the linear model: 20 % and 82 %). A rest-to-rest slew
of the thesis beam on a 0.5 kg&middot;m&sup2; hub to 1 rad/s errs by 0.26 % of the tip's deflection (the linear
model 9 %). Where the linear model holds the two agree (the thesis step on that hub: 8e-4 of the peak).</p>
<p>Where the first-order model holds: |u(L)| &le; <code>deflection_limit</code> (its neglected terms are of (u/L)&sup2;,
0.4 % there), at any rate; the validity warning then watches the
deflection alone. Its torque-driven hub needs an inertia of its own: the hub's share of the inertia (the
Schur complement of the mass matrix; it tends to <code>hub_inertia</code> as N grows) must be at least 10 times
what a deflection of <code>deflection_limit</code> takes from it (&minus;q<sup>T</sup>Dq: the foreshortening pulls mass inwards), or
<code>fmi2ExitInitializationMode</code> refuses the configuration, saying how much hub it needs. The thesis's
massless hub fails this (with it the model's mass matrix loses definiteness from N = 10 in the thesis step);
the system's 0.5 kg&middot;m&sup2; passes at any N, and the motion drive has no such limit. A step the integrator
cannot take to <code>rel_tol</code>, or that needs more than 10<sup>5</sup> internal steps (an undamped beam
held for days of simulated time), is not taken: fmi2Discard with the reason, the state as before. The cost: a thesis step (3 ms) takes
12 &micro;s at N = 2, 22 at N = 4, 660 at N = 20, 700 to 6 700 times the exact linear step
(<code>cargo bench -p beam</code>).</p>

<h2>Control</h2>
<p>With <code>control_enabled</code>, full state feedback &tau; = <code>tau_in</code> &minus; K x places
the closed-loop poles: every flexible mode keeps its natural frequency &omega;<sub>k</sub> and gets damping
<code>zeta_c</code>; the rigid-body pair goes to natural frequency <code>omega_r</code> with damping
<code>zeta_c</code>. The gains are computed in modal coordinates (well conditioned up to N = 20);
<code>tau_in</code> is then the reference input.</p>

<h2>A step</h2>
<p><code>fmi2DoStep(t, h)</code> holds <code>tau_in</code> constant over [t, t + h] and advances the state
by the exact state transition of the linear system over h (matrix exponential), with the feedback acting
continuously inside the step (with <code>stiffening</code> or the motion drive: the Radau integrator to
<code>rel_tol</code>, above). Results at communication points do not depend on the step size; variable
step sizes are allowed. The FMU starts at rest. A step it cannot compute (the largest entry of A&middot;h above
1e19, about 1e16 s, or a state that would overflow under a huge input) is not taken: fmi2Discard.</p>

<h2>Model Exchange</h2>
<p>The same FMU (same binary, same <code>modelIdentifier</code>) is a Model Exchange FMU for tools that
integrate the model themselves. Its continuous states are the physical coordinates, in this order (the
order of <code>ModelStructure/Derivatives</code>):</p>
<table>
<tr><th>state</th><th>derivative</th><th>meaning</th></tr>
<tr><td><code>theta</code></td><td><code>theta_dot</code></td><td>hub angle (rad)</td></tr>
<tr><td><code>q[1]</code> &hellip; <code>q[20]</code></td><td><code>q_dot[k]</code></td><td>amplitude of assumed mode k (m; &phi;<sub>k</sub>(L) = &plusmn;2)</td></tr>
<tr><td><code>q_dot[1]</code> &hellip; <code>q_dot[20]</code></td><td><code>der(q_dot[k])</code></td><td>its rate (m/s)</td></tr>
<tr><td><code>theta_dot</code></td><td><code>der(theta_dot)</code></td><td>hub rate (rad/s)</td></tr>
</table>
<p>The derivative is M q'' + C q' + K q = e<sub>N+1</sub> &tau; in first-order form, assembled from M, C and K
(with the feedback in closed loop), so that q' = q_dot and &theta;' = &theta;_dot are exact copies. The rigid
reference link is not a separate state: its momentum is the beam's, so from rest &theta;<sub>r</sub> = &theta; +
&Sigma; m<sub>k,N+1</sub> q<sub>k</sub> / m<sub>N+1,N+1</sub>, and <code>rigid_tip_position</code> is that
function of the state.</p>
<p>The number of states is fixed at 42, the state vector of the largest model (<code>n_modes</code> = 20),
while <code>n_modes</code> is a parameter. The entries of modes beyond <code>n_modes</code> are inert: their
derivative is 0, they act on nothing, and they keep what a solver sets (they start and stay at 0). The cost:
a derivative evaluation is a dense product with the (2N+2)&times;(2N+2) matrix of the configured model
(the inert entries cost nothing), but a solver carries 42 states and, with a dense linear solver,
factors 42&times;42 matrices whatever N is.</p>
<p>Nominal values (<code>nominal</code> in the model description for the default parameters, and
<code>fmi2GetNominalsOfContinuousStates</code> for the configured ones): q<sub>k</sub> is scaled by its
quasi-static amplitude while the hub accelerates at 1 rad/s&sup2;, |m<sub>k,N+1</sub>| / k<sub>kk</sub>, and
q_dot<sub>k</sub> by that amplitude times &radic;(k<sub>kk</sub> / m<sub>kk</sub>); angles 1 rad, rates 1 rad/s.
The model has no event indicators and no time events; its numbers do not need a completed integrator step
(<code>completedIntegratorStepNotNeeded</code>), which only checks the validity envelope.</p>
<p><code>fmi2GetDirectionalDerivative</code> answers, in both interfaces, for the input <code>tau_in</code>
and the states as knowns and the derivatives and outputs as unknowns: the entries of the model's A, B, C, D
in these coordinates (A &minus; B K and C &minus; D K in closed loop), exact. <code>ModelStructure</code> lists
the dependencies of the largest closed-loop model (every one of them is a non-zero there); a smaller model or
the open loop has fewer non-zeros, never more. In Co-Simulation the states and derivatives can be read too:
they are computed from the modal state of the exact step.</p>

<h2>Reference values (thesis beam, computed by this build)</h2>
<p>L = 5 m, rho = 0.27126 kg/m, EI = 14.7917 N&middot;m&sup2;, no tip mass, no hub inertia.
Flexible natural frequencies (rad/s):</p>
<table>
<tr><th></th><th>mode 1</th><th>mode 2</th><th>mode 3</th><th>mode 4</th></tr>
{row_exact}{row_n2}{row_n8}</table>
<p>Each basis against the free system's exact roots, with a 0.3 kg tip mass, on the thesis's direct drive
and on a 0.5 kg&middot;m&sup2; hub: per N, the relative error of omega[1], of the highest retained frequency
omega[N], and the largest relative error of a hub residue (the weight V<sub>&theta;k</sub>&sup2; of mode k in
&theta;/&tau;: how strongly the torque drives the mode and the hub sees it). A clamped basis's top mode is an artefact
(without a hub 33 to 71 % too high for N = 1 to 10, its residue 3 to 33 times the physical one); the <code>system</code> basis
is exact at every N to rounding. <code>cargo run --release -p beam --example bases</code> prints the table to N = 20.</p>
{fidelity}

<h2>Limits</h2>
<ul>
<li>Small-deflection, planar model: no gravity, torsion, shear or rotary inertia (thesis assumptions a&ndash;e);
linear without <code>stiffening</code>; a step that leaves the envelope above is reported with a warning.</li>
<li><code>n_modes</code> from 1 to 20. Assumed-modes frequencies are upper bounds of the exact ones; without a tip
mass they converge fast (about N<sup>&minus;7</sup>). With a tip mass the clamped-free shapes converge only about
as N<sup>&minus;3</sup> (they carry no tip shear); the payload basis converges as fast as without one
(four modes give omega[1] to 1.3e-6). The hub inertia is in neither clamped basis (it acts through &theta;), and their
highest modes of any N are far off; the <code>system</code> basis carries hub and payload and is exact at every N.</li>
<li>Open loop, a step costs O(N): the system is block diagonal in its modal coordinates and each rigid or flexible
pair is stepped by its own exact 2&times;2 transition (about 90 ns at N = 20 against 420 ns for the dense
step). The closed loop couples every mode and keeps the dense exact step.</li>
<li>The feedback uses the full state, which a real arm does not measure; <code>BeamController.fmu</code>
is the sampled controller that sees only <code>theta</code>, <code>theta_dot</code> and
<code>gauge_moment</code>. For N above about 12 the closed loop is strongly non-normal (large gains on weakly controllable high
modes): results stay exact to about 1e-10 relative rather than 1e-13.</li>
<li>Parameters are <code>fixed</code>: they are set before <code>fmi2ExitInitializationMode</code>.</li>
<li>Provided: variable communication step sizes, FMU state get/set and serialization (a checksummed
byte format carrying its version and the GUID; bytes that are truncated, corrupt, of another FMU or of
another version are refused), directional derivatives (the model's A, B, C, D, see above), Model
Exchange.
Not provided (the functions exist and return fmi2Error with a message): input interpolation, output
derivatives, asynchronous steps (fmi2CancelStep is out of sequence in every state).</li>
<li><code>omega[k]</code> of a mode the configured model does not have (k &gt; <code>n_modes</code>) reads 0.</li>
</ul>

"#,
        row_exact = frequencies_row("exact (continuous beam)", &exact),
        row_n2 = frequencies_row("assumed modes, N = 2", n2.frequencies()),
        row_n8 = frequencies_row("assumed modes, N = 8", &n8.frequencies()[..4]),
        fidelity = fidelity,
        w_c = envelope.hub_locked_frequency,
        rate = envelope.rate_limit,
        defl = envelope.deflection_limit,
    ))
}
