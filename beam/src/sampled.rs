//! The digital controller of `shared/spec/system.md`: the beam sampled every
//! T with one sample of computation delay, a delay-aware state feedback
//! whose sampled closed loop has exactly the poles z = exp(s_i T) of the
//! continuous design (and z = 0 for the delay), a full-order observer that
//! estimates the modal state from the sensors, and a set-point gain.
//!
//! Timing. At t_k the controller samples y_k = C x_k and puts out the
//! command u_{k+1} computed from it from t_{k+1} on; over [t_k, t_{k+1}] the
//! plant sees u_k, computed one sample before. With the sampled plant
//! x_{k+1} = Φ x_k + Γ u_k (exact for a held input), the state of the loop
//! is z_k = (x_k, u_k), and the law
//!
//! ```text
//! u_{k+1} = r + N θ_ref − K (Φ x̄_k + Γ u_k)
//! ```
//!
//! feeds back the prediction of the state at t_{k+1}, when the command takes
//! effect: with K the gain that places eig(Φ − Γ K) at exp(s_i T), the loop
//! matrix [[Φ, Γ], [−KΦ, −KΓ]] = [I; −K] [Φ Γ] has the eigenvalues of
//! [Φ Γ][I; −K] = Φ − Γ K and one more at 0.
//!
//! Observer (full order, current estimate). x̂_k is the prediction of x_k
//! from the samples up to t_{k−1}; the sample y_k corrects it,
//! x̄_k = x̂_k + L (y_k − C x̂_k), and x̂_{k+1} = Φ x̄_k + Γ u_k. The error
//! obeys e_{k+1} = (Φ − L C Φ) e_k, whose eigenvalues are placed at
//! exp(f s_i T) (f = `observer_factor`). Full order rather than the
//! thesis's reduced observer: the sensors (θ, θ̇, EI u''(0)) are
//! combinations of every modal coordinate, not states, so a reduced observer
//! needs a change of coordinates that grows ill-conditioned with the number
//! of modes, and it passes the sensors' noise straight into the command;
//! the full-order estimate filters every sensor and its poles are the
//! design's, scaled, as the spec states them. Its cost, a (2N+2)² product
//! per sample, is nothing at 3 ms.
//!
//! The gains: K by partial fractions in the modal blocks of Φ (exactly as
//! the continuous design in [`crate::control`]: well conditioned for any
//! number of modes); L by robust placement ([`crate::placement`]) on the
//! dual, since with several sensors it is not unique.

use nalgebra::{Complex, DMatrix, DVector, RowDVector};

use crate::control::{design_poles, open_loop_poles};
use crate::params::{ParameterError, Parameters};
use crate::placement::robust_place;
use crate::simulation::Discretization;
use crate::state_space::{Output, StateSpace};
use crate::{BeamSystem, ModelError};

type C64 = Complex<f64>;

/// Which sensors the observer uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sensors {
    /// Hub angle, hub rate and root bending moment.
    All,
    /// The collocated sensors only: hub angle and hub rate.
    Collocated,
}

impl Sensors {
    /// The plant outputs the observer reads, in order.
    pub fn outputs(self) -> &'static [Output] {
        match self {
            Sensors::All => &[Output::Theta, Output::ThetaDot, Output::RootMoment],
            Sensors::Collocated => &[Output::Theta, Output::ThetaDot],
        }
    }
}

/// Everything that defines one digital controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerParameters {
    /// The design model and the continuous pole choice (`zeta_c`, `omega_r`);
    /// `control_enabled` is not used.
    pub design: Parameters,
    /// T (s), > 0.
    pub sample_period: f64,
    /// The observer's poles are exp(f s_i T) for the design poles s_i; f > 0.
    pub observer_factor: f64,
    /// The command is clipped to ±torque_limit (N·m), > 0.
    pub torque_limit: f64,
    /// The sensors the observer uses.
    pub sensors: Sensors,
    /// The damping the feedback gives every flexible mode (the thesis's
    /// choice, and the default: `zeta_c`); the structural `zeta` leaves the
    /// flexible poles where they are.
    pub flexible_damping: f64,
}

impl ControllerParameters {
    /// The defaults of `shared/spec/system.md`.
    pub const DEFAULT: ControllerParameters = ControllerParameters {
        design: Parameters::DEFAULT,
        sample_period: 0.003,
        observer_factor: 4.0,
        torque_limit: 10.0,
        sensors: Sensors::All,
        flexible_damping: Parameters::DEFAULT.zeta_c,
    };

    /// Checks every parameter; the first violation is returned.
    pub fn validate(&self) -> Result<(), ParameterError> {
        self.design.validate()?;
        let positive = |name: &'static str, x: f64| {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err(ParameterError {
                    name,
                    value: format!("{x}"),
                    allowed: "finite and > 0",
                })
            }
        };
        positive("sample_period", self.sample_period)?;
        positive("observer_factor", self.observer_factor)?;
        positive("torque_limit", self.torque_limit)?;
        let z = self.flexible_damping;
        if !(z.is_finite() && z > 0.0 && z < 1.0) {
            return Err(ParameterError {
                name: "zeta_flex",
                value: format!("{z}"),
                allowed: "0 < value < 1",
            });
        }
        Ok(())
    }
}

impl Default for ControllerParameters {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The controller designed from its parameters: sampled design model,
/// gains, observer.
#[derive(Debug, Clone)]
pub struct ControllerDesign {
    params: ControllerParameters,
    system: BeamSystem,
    phi: DMatrix<f64>,
    gamma: DVector<f64>,
    /// The sensor rows of the design model.
    c: DMatrix<f64>,
    /// The design model's tip deflection row.
    deflection: RowDVector<f64>,
    /// The design model's hub angle row.
    theta: RowDVector<f64>,
    /// K with eig(Φ − Γ K) = exp(s_i T).
    k: RowDVector<f64>,
    /// K Φ and K Γ: the feedback on (x̄_k, u_k).
    k_x: RowDVector<f64>,
    k_u: f64,
    /// The current-estimate gain.
    l: DMatrix<f64>,
    /// N: θ settles at θ_ref when the design model is the plant.
    set_point_gain: f64,
    feedback_poles: Vec<C64>,
    observer_poles: Vec<C64>,
}

impl ControllerDesign {
    /// Validates the parameters and designs the controller.
    pub fn new(params: &ControllerParameters) -> Result<Self, ModelError> {
        params.validate()?;
        let design = Parameters {
            control_enabled: false,
            ..params.design
        };
        let system = BeamSystem::new(&design)?;
        let open = system.open_loop();
        let t = params.sample_period;
        let d = Discretization::new(open, t)?;
        let (phi, gamma) = (d.phi, d.gamma);

        let continuous = design_poles(system.model(), params.flexible_damping);
        let feedback_poles: Vec<C64> = continuous.iter().map(|s| (s * t).exp()).collect();
        let observer_poles: Vec<C64> = continuous
            .iter()
            .map(|s| (s * (params.observer_factor * t)).exp())
            .collect();

        let k = place_sampled(&system, &phi, &gamma, t, &feedback_poles)?;
        let k_x = &k * &phi;
        let k_u = (&k * &gamma)[0];

        let c = sensor_rows(open, params.sensors);
        // Dual problem: eig(Φᵀ − (CΦ)ᵀ F) = eig(Φ − L C Φ) with L = Fᵀ.
        let f = robust_place(&phi.transpose(), &(&c * &phi).transpose(), &observer_poles).map_err(
            |e| {
                ModelError::Numerical(format!(
                    "observer design: {e} (observer_factor = {}, zeta_flex = {}: choose others)",
                    params.observer_factor, params.flexible_damping
                ))
            },
        )?;
        let l = f.transpose();

        let mut controller = ControllerDesign {
            params: *params,
            deflection: open.c.row(Output::TipDeflection.index()).clone_owned(),
            theta: open.c.row(Output::Theta.index()).clone_owned(),
            system,
            phi,
            gamma,
            c,
            k,
            k_x,
            k_u,
            l,
            set_point_gain: 1.0,
            feedback_poles,
            observer_poles,
        };
        controller.set_point_gain = controller.compute_set_point_gain()?;
        Ok(controller)
    }

    /// N = 1 / (θ row of (I − Φ_cl)⁻¹ Γ_v): the static gain from the
    /// command offset to θ of the sampled loop with the design model as
    /// plant (the observer error is 0 in the steady state).
    fn compute_set_point_gain(&self) -> Result<f64, ModelError> {
        let n = self.phi.nrows();
        let mut loop_ = DMatrix::zeros(n + 1, n + 1);
        loop_.view_mut((0, 0), (n, n)).copy_from(&self.phi);
        loop_.view_mut((0, n), (n, 1)).copy_from(&self.gamma);
        loop_.view_mut((n, 0), (1, n)).copy_from(&(-&self.k_x));
        loop_[(n, n)] = -self.k_u;
        let mut v = DVector::zeros(n + 1);
        v[n] = 1.0;
        let steady = (DMatrix::identity(n + 1, n + 1) - loop_)
            .lu()
            .solve(&v)
            .ok_or_else(|| ModelError::Numerical("the sampled loop has a pole at z = 1".into()))?;
        let gain = self.theta.dot(&steady.rows(0, n).transpose());
        if !(gain.is_finite() && gain.abs() > 0.0) {
            return Err(ModelError::Numerical(format!(
                "the sampled loop's static gain to theta is {gain}"
            )));
        }
        Ok(1.0 / gain)
    }

    /// The parameters it was designed from.
    pub fn params(&self) -> &ControllerParameters {
        &self.params
    }

    /// The design model.
    pub fn system(&self) -> &BeamSystem {
        &self.system
    }

    /// Φ and Γ of the sampled design model.
    pub fn sampled_plant(&self) -> (&DMatrix<f64>, &DVector<f64>) {
        (&self.phi, &self.gamma)
    }

    /// K (eig(Φ − Γ K) = exp(s_i T)).
    pub fn feedback_gain(&self) -> &RowDVector<f64> {
        &self.k
    }

    /// L (the observer's error dynamics are Φ − L C Φ).
    pub fn observer_gain(&self) -> &DMatrix<f64> {
        &self.l
    }

    /// The sensor rows C of the design model.
    pub fn sensor_rows(&self) -> &DMatrix<f64> {
        &self.c
    }

    /// N, the set-point gain of `theta_ref`.
    pub fn set_point_gain(&self) -> f64 {
        self.set_point_gain
    }

    /// exp(s_i T) of the design poles: where the feedback puts the loop.
    pub fn feedback_poles(&self) -> &[C64] {
        &self.feedback_poles
    }

    /// exp(f s_i T): where the observer error goes.
    pub fn observer_poles(&self) -> &[C64] {
        &self.observer_poles
    }

    /// Number of modal states of the design model.
    pub fn order(&self) -> usize {
        self.phi.nrows()
    }

    /// The state at rest: no estimate, no command.
    pub fn rest(&self) -> ControllerState {
        ControllerState {
            estimate: DVector::zeros(self.order()),
            command: 0.0,
        }
    }

    /// One sample at t_k: `sensors` are y_k (in [`Sensors::outputs`] order),
    /// `r` the reference input and `theta_ref` the hub-angle set-point. The
    /// state's command becomes u_{k+1}, clipped to ±torque_limit, and its
    /// estimate the prediction of x_{k+1}.
    pub fn sample(&self, state: &mut ControllerState, sensors: &[f64], r: f64, theta_ref: f64) {
        let innovation: DVector<f64> =
            DVector::from_column_slice(sensors) - &self.c * &state.estimate;
        let corrected = &state.estimate + &self.l * innovation;
        let raw = r + self.set_point_gain * theta_ref
            - self.k_x.dot(&corrected.transpose())
            - self.k_u * state.command;
        let limit = self.params.torque_limit;
        let next = raw.clamp(-limit, limit);
        state.estimate = &self.phi * corrected + &self.gamma * state.command;
        state.command = next;
    }

    /// The observer's estimate of the tip deflection u(L, t) in `state`.
    pub fn tip_deflection_estimate(&self, state: &ControllerState) -> f64 {
        self.deflection.dot(&state.estimate.transpose())
    }

    /// The sampled loop of `plant` (open loop), this controller and the
    /// delay, without clipping: w_{k+1} = G w_k for w = (x_p, u, x̂). With
    /// the design model as plant its eigenvalues are the feedback poles, 0
    /// and the observer poles.
    pub fn sampled_loop(&self, plant: &BeamSystem) -> Result<DMatrix<f64>, ModelError> {
        let open = plant.open_loop();
        let d = Discretization::new(open, self.params.sample_period)?;
        let (np, nd) = (d.phi.nrows(), self.order());
        let lcp = &self.l * sensor_rows(open, self.params.sensors); // nd × np
        let correct = DMatrix::identity(nd, nd) - &self.l * &self.c; // x̄ = correct x̂ + lcp x_p
        let size = np + 1 + nd;
        let mut g = DMatrix::zeros(size, size);
        g.view_mut((0, 0), (np, np)).copy_from(&d.phi);
        g.view_mut((0, np), (np, 1)).copy_from(&d.gamma);
        g.view_mut((np, 0), (1, np))
            .copy_from(&(-(&self.k_x * &lcp)));
        g[(np, np)] = -self.k_u;
        g.view_mut((np, np + 1), (1, nd))
            .copy_from(&(-(&self.k_x * &correct)));
        g.view_mut((np + 1, 0), (nd, np))
            .copy_from(&(&self.phi * &lcp));
        g.view_mut((np + 1, np), (nd, 1)).copy_from(&self.gamma);
        g.view_mut((np + 1, np + 1), (nd, nd))
            .copy_from(&(&self.phi * &correct));
        Ok(g)
    }

    /// The largest |z| of [`ControllerDesign::sampled_loop`]: below 1 the
    /// loop is stable.
    pub fn spectral_radius(&self, plant: &BeamSystem) -> Result<f64, ModelError> {
        let g = self.sampled_loop(plant)?;
        Ok(g.complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max))
    }
}

/// What evolves in a digital controller.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerState {
    /// x̂_k: the estimate of the design model's modal state at the current
    /// sample (predicted from the samples before it).
    pub estimate: DVector<f64>,
    /// u_k: the command applied until the next sample.
    pub command: f64,
}

/// K with eig(Φ − Γ K) = `desired` for the sampled modal system of `system`
/// (desired: the rigid pair, then each flexible pair, upper first).
///
/// Partial fractions of K (zI − Φ)⁻¹ Γ = d(z)/a(z) − 1, block by block of
/// Φ: the rigid block [[1, T], [0, 1]] (a double pole at z = 1) and each
/// flexible block, whose eigenvectors are those of its continuous block. The
/// residues are products of O(1) ratios of pole distances, as in the
/// continuous design.
fn place_sampled(
    system: &BeamSystem,
    phi: &DMatrix<f64>,
    gamma: &DVector<f64>,
    t: f64,
    desired: &[C64],
) -> Result<RowDVector<f64>, ModelError> {
    let model = system.model();
    let n_modes = model.n_modes();
    let one = C64::new(1.0, 0.0);
    // Open-loop poles z = exp(λ T) of the flexible blocks (upper ones).
    let lambda: Vec<C64> = open_loop_poles(model)
        .iter()
        .skip(2)
        .step_by(2)
        .copied()
        .collect();
    let mu: Vec<C64> = lambda.iter().map(|l| (l * t).exp()).collect();
    let nu_r = desired[0];
    let nu: Vec<C64> = (0..n_modes).map(|k| desired[2 * k + 2]).collect();
    let pair = |z: C64, p: C64| (z - p) * (z - p.conj());

    let mut k = RowDVector::zeros(phi.nrows());

    // Rigid block: f(z) = d(z) / Π_k (z − μ_k)(z − μ̄_k);
    // R₂ = f(1), R₁ = f'(1) = f(1) (Σ 1/(1 − ν) − Σ 1/(1 − μ)).
    let r2 = pair(one, nu_r)
        * (0..n_modes)
            .map(|j| pair(one, nu[j]) / pair(one, mu[j]))
            .product::<C64>();
    let inv_pair = |p: C64| one / (one - p) + one / (one - p.conj());
    let log_derivative = inv_pair(nu_r)
        + (0..n_modes)
            .map(|j| inv_pair(nu[j]) - inv_pair(mu[j]))
            .sum::<C64>();
    let r1 = r2 * log_derivative;
    let (g0, g1) = (gamma[0], gamma[1]);
    if g1.abs() <= 1e-300 {
        return Err(ModelError::Numerical(
            "the rigid mode does not see the torque".into(),
        ));
    }
    // [k0, k1] [[1/(z−1), T/(z−1)²], [0, 1/(z−1)]] [g0; g1]
    //   = k0 T g1 /(z−1)² + (k0 g0 + k1 g1)/(z−1).
    let k0 = r2.re / (t * g1);
    let k1 = (r1.re - k0 * g0) / g1;
    k[0] = k0;
    k[1] = k1;

    // Flexible block j: residue ρ of d/a at μ_j.
    let b_max = gamma.amax();
    for j in 0..n_modes {
        let m = mu[j];
        let mut rho = pair(m, nu[j]) / (m - m.conj());
        rho *= pair(m, nu_r) / ((m - one) * (m - one));
        for i in (0..n_modes).filter(|&i| i != j) {
            rho *= pair(m, nu[i]) / pair(m, mu[i]);
        }
        // Block [[0, ω], [−ω, −2ζω]]: eigenvector (ω, λ) for λ; the first
        // row of W⁻¹ is (λ̄, −ω)/(ω(λ̄ − λ)), so the modal input weight is β.
        let w = model.frequencies()[j];
        let l = lambda[j];
        let (ga, gb) = (gamma[2 * j + 2], gamma[2 * j + 3]);
        let beta = (l.conj() * ga - C64::new(w * gb, 0.0)) / (C64::new(w, 0.0) * (l.conj() - l));
        if beta.norm() <= 1e-10 * b_max {
            return Err(ModelError::Uncontrollable { mode: j + 1 });
        }
        // K_j (ω, λ) = ρ / β with K_j = (g_pos, g_vel) real.
        let kappa = rho / beta;
        let g_vel = kappa.im / l.im;
        let g_pos = (kappa.re - g_vel * l.re) / w;
        k[2 * j + 2] = g_pos;
        k[2 * j + 3] = g_vel;
    }
    Ok(k)
}

/// The open-loop state space's sensor rows, in `sensors` order.
pub fn sensor_rows(open: &StateSpace, sensors: Sensors) -> DMatrix<f64> {
    DMatrix::from_rows(
        &sensors
            .outputs()
            .iter()
            .map(|o| open.c.row(o.index()).clone_owned())
            .collect::<Vec<_>>(),
    )
}
