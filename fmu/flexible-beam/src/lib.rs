//! The FlexibleBeam FMU: the beam model of the `beam` crate as a model of the
//! version-neutral `fmi_core`, served for Co-Simulation and Model Exchange by
//! the FMI layers.
//! This crate only maps the variable table to the model; it has no unsafe
//! code, and exports no entry points (`flexible-beam-cdylib` does).
//!
//! Co-Simulation steps the scaled modal state exactly ([`beam::Simulator`]);
//! Model Exchange serves the physical state (θ, q, q̇, θ̇) of
//! [`beam::BeamSystem::physical_system`] and its derivative. The
//! state vector has the size of the largest model (`n_modes` = 20, 44
//! values): the entries of modes beyond `n_modes` are inert, with zero
//! derivative and no effect on anything else.
//!
//! With `stiffening` or `drive = motion` the equations are those of
//! [`beam::plant::rotating`] (nonlinear in θ̇ and, for the hub, in q): Co-Simulation
//! integrates them with [`beam::plant::implicit`]'s Radau IIA to `rel_tol`, Model
//! Exchange serves their derivative and their exact Jacobian at the state.

#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod documentation;
pub mod variables;

use std::cell::RefCell;
use std::sync::{Arc, OnceLock};

use beam::plant::accelerometer::Accelerometer;
use beam::plant::friction::{bracket_spacing, Bearing, FrictionSimulator, Phase};
use beam::plant::implicit::{Integrator, System};
use beam::plant::rotating::{Drive, Driven, Measured, RotatingBeam, RotationModel};
use beam::{
    BeamSystem, Envelope, Excursion, ModelError, Output, Parameters, Simulator, StateSpace,
};
use fmi_core::{
    Context, Element, EventUpdate, Interface, Model, ModelInfo, ModelTable, StepError, StepOutcome,
    TableCell, Value, ValueReference, Values,
};
use nalgebra::{DMatrix, DVector};

use variables::*;

/// The size of the state vector: every mode of the largest model, with θ
/// and θ̇, and the accelerometer's reading and its rate.
const STATE_COUNT: usize = 2 * beam::MAX_MODES + 4;

/// Inside a Co-Simulation step longer than this fraction of the first
/// flexible period, the validity envelope is also checked at points this
/// far apart (a step of 3 ms is far shorter, and is checked at its end).
const ENVELOPE_RESOLUTION: f64 = 1.0 / 20.0;

/// One configured beam with its simulator (the configuration is shared
/// between clones: an FMU state copies only what evolves).
pub struct FlexibleBeam {
    system: Arc<BeamSystem>,
    /// The system in physical coordinates, formed when first needed (always
    /// for Model Exchange; in Co-Simulation when a state, a derivative or a
    /// partial derivative by a state is asked for).
    physical: Arc<OnceLock<Physical>>,
    /// Co-Simulation: the scaled modal state, stepped exactly.
    simulator: Simulator,
    /// Model Exchange: the state vector, in the table's layout.
    x: Option<[f64; STATE_COUNT]>,
    /// C x at the current state, formed in one pass after every step (and
    /// build, restore or new states); an output is C_i x + D_i u.
    cx: [f64; Output::ALL.len()],
    /// The feedthrough D, per output (of the modal system in Co-Simulation,
    /// of the physical one in Model Exchange).
    d: [f64; Output::ALL.len()],
    /// Where the linear model holds (`shared/spec/system.md`).
    envelope: Envelope,
    /// The tip accelerometer, whose two states follow the plant's.
    accelerometer: Accelerometer,
    /// Whether the run has left the envelope (it is reported once).
    warned: bool,
    /// The rotating beam's equations, with `stiffening` or `drive = motion`.
    nonlinear: Option<Nonlinear>,
    /// Co-Simulation with `hub_friction` > 0: the stick–slip steps (the
    /// simulator then holds a copy of their state, for the outputs).
    friction: Option<FrictionSimulator>,
    /// Model Exchange with `hub_friction` > 0: the bearing on the physical
    /// system, and the stick–slip phase, a discrete state changed at events.
    bearing: Option<(Arc<Bearing>, Phase)>,
}

/// The rotating beam's equations and, in Co-Simulation, their state and
/// integrator.
#[derive(Clone)]
struct Nonlinear {
    beam: Arc<RotatingBeam>,
    drive: Drive,
    /// The tip accelerometer, integrated with the beam.
    accelerometer: Accelerometer,
    /// Whether the rotation effects are kept (else the linear equations
    /// under the motion drive).
    stiffening: bool,
    /// Co-Simulation: the physical coordinates z = (q, θ, q̇, θ̇) and the
    /// accelerometer's (a_m, ȧ_m) (Model Exchange keeps them in the state
    /// vector).
    z: Vec<f64>,
    /// Co-Simulation: the time of `z`.
    time: f64,
    /// Co-Simulation: the integrator, with the step size it found last.
    integrator: Integrator,
    /// The hub's share of the inertia undeflected (torque drive; a step
    /// the integrator cannot take reports it with the share then).
    hub_share: f64,
    /// The Jacobian at the last state and input it was asked at (the layer
    /// asks for it an entry at a time).
    linearization: RefCell<Option<Linearization>>,
}

/// ∂(ẋ, y)/∂(x, input) at one point.
#[derive(Clone)]
struct Linearization {
    /// The state z and the input it was formed at.
    at: Vec<f64>,
    a: DMatrix<f64>,
    b: DVector<f64>,
    c: DMatrix<f64>,
    d: DVector<f64>,
}

/// The unknown of a partial derivative: an output's row or a
/// derivative's physical coordinate (None for a mode beyond `n_modes`).
struct Row {
    output: Option<usize>,
    derivative: Option<Option<usize>>,
    vr: ValueReference,
}

impl Row {
    /// The entry in `column` (None: the input) of ẋ = A x + B u,
    /// y = C x + D u.
    fn entry(
        &self,
        column: Option<usize>,
        a: &DMatrix<f64>,
        b: &DVector<f64>,
        c: &DMatrix<f64>,
        d: &[f64],
    ) -> Result<f64, String> {
        if let Some(row) = self.output {
            return Ok(match column {
                None => d[row],
                Some(j) => c[(row, j)],
            });
        }
        match self.derivative {
            Some(Some(i)) => Ok(match column {
                None => b[i],
                Some(j) => a[(i, j)],
            }),
            Some(None) => Ok(0.0),
            None => Err(format!(
                "value reference {} is neither an output nor a derivative",
                self.vr
            )),
        }
    }
}

impl Nonlinear {
    /// The input of the drive: tau_in or theta_ddot_in.
    fn input(&self, values: &Values) -> f64 {
        values.real(self.input_variable().vr())
    }

    /// The variable of the drive's input.
    fn input_variable(&self) -> Var {
        match self.drive {
            Drive::Torque => Var::TauIn,
            Drive::Motion => Var::ThetaDdotIn,
        }
    }

    /// The beam and its accelerometer under the input `input`.
    fn measured(&self, input: f64) -> Measured<'_> {
        Measured {
            driven: Driven {
                beam: &self.beam,
                drive: self.drive,
                input,
            },
            accelerometer: self.accelerometer,
        }
    }

    /// The outputs at `z` under the input of `values`.
    fn outputs(&self, z: &[f64], values: &Values) -> [f64; Output::ALL.len()] {
        self.measured(self.input(values)).outputs(z)
    }

    /// ż at `z` under the input of `values`.
    fn rates(&self, z: &[f64], values: &Values) -> Vec<f64> {
        let mut dz = vec![0.0; z.len()];
        self.measured(self.input(values)).rates(z, &mut dz);
        dz
    }

    /// Calls `f` with the Jacobian at `z` under the input of `values`,
    /// formed once per point.
    fn with_linearization<T>(
        &self,
        z: &[f64],
        values: &Values,
        f: impl FnOnce(&Linearization) -> T,
    ) -> T {
        let input = self.input(values);
        let mut cache = self.linearization.borrow_mut();
        let fresh = cache
            .as_ref()
            .is_some_and(|l| l.at[..z.len()] == *z && l.at[z.len()] == input);
        if !fresh {
            let (a, b, c, d) = self.measured(input).linearization(z);
            let mut at = z.to_vec();
            at.push(input);
            *cache = Some(Linearization { at, a, b, c, d });
        }
        f(cache.as_ref().expect("formed above"))
    }

    /// The envelope's verdict at `z`.
    fn check(&self, envelope: &Envelope, z: &[f64]) -> Option<Excursion> {
        let y = self
            .beam
            .kinematic_outputs(&z[..2 * self.beam.n_modes() + 2]);
        let rate = y[Output::BeamRate.index()];
        let deflection = y[Output::TipDeflection.index()];
        if self.stiffening {
            envelope.check_rotating(deflection)
        } else {
            envelope.check(rate, deflection)
        }
    }

    /// Co-Simulation: integrates over `h` under the input of `values`,
    /// checking the envelope every `spacing` when it is not yet left; the
    /// first excursion inside. On error nothing has changed.
    fn step(
        &mut self,
        values: &Values,
        h: f64,
        envelope: Option<(&Envelope, f64)>,
    ) -> Result<Option<Excursion>, String> {
        let system = self.measured(self.input(values));
        let mut z = self.z.clone();
        let mut integrator = self.integrator.clone();
        let mut excursion = None;
        // Far more parts than a step needs would only cost: a step of
        // 10⁶ spacings is checked every 10⁻⁴ of it.
        let parts = match envelope {
            Some((_, spacing)) if h > spacing => (h / spacing).ceil().min(1e4) as usize,
            _ => 1,
        };
        // One budget of internal steps for the whole communication step.
        let budget = integrator.max_steps;
        let start = integrator.accepted + integrator.rejected;
        for part in 0..parts {
            let t0 = h * part as f64 / parts as f64;
            let t1 = h * (part + 1) as f64 / parts as f64;
            let used = integrator.accepted + integrator.rejected - start;
            integrator.max_steps = budget.saturating_sub(used).max(1);
            let advanced = integrator.advance(&system, &mut z, t1 - t0);
            integrator.max_steps = budget;
            advanced.map_err(|e| {
                let mut text = format!("{e} in the step from t = {}", self.time);
                if self.stiffening && self.drive == Drive::Torque {
                    let share = self.beam.hub_share(&z[..self.beam.n_modes()]);
                    text += &format!(
                        " (the hub's share of the inertia was {share:e} kg.m2 of {:e} undeflected: the deflection may have used it up)",
                        self.hub_share
                    );
                }
                text
            })?;
            if excursion.is_none() {
                if let Some((envelope, _)) = envelope {
                    excursion = self.check(envelope, &z);
                }
            }
        }
        self.z = z;
        self.integrator = integrator;
        self.time += h;
        Ok(excursion)
    }
}

/// The system in physical coordinates z = (q₁ … q_N, θ, q̇₁ … q̇_N, θ̇, a_m,
/// ȧ_m), the last two the accelerometer's, and where each of them is in the
/// state vector.
struct Physical {
    system: StateSpace,
    /// Per physical coordinate, its position in the state vector.
    position: Vec<usize>,
    /// Per position in the state vector, the physical coordinate (None for
    /// the entries of modes beyond `n_modes`).
    coordinate: [Option<usize>; STATE_COUNT],
}

impl Physical {
    fn new(system: &BeamSystem, accelerometer: &Accelerometer) -> Self {
        let model = system.model();
        let n = model.n_modes();
        let physical = accelerometer.instrument(&system.physical_system());
        let offset = |v: Var| state_offset(v).expect("a state");
        let mut position = vec![0; 2 * n + 4];
        for k in 0..n {
            position[k] = offset(Var::Q) + k;
            position[n + 1 + k] = offset(Var::QDot) + k;
        }
        position[n] = offset(Var::Theta);
        position[2 * n + 1] = offset(Var::ThetaDot);
        position[2 * n + 2] = offset(Var::TipAcceleration);
        position[2 * n + 3] = offset(Var::DerTipAcceleration);
        let mut coordinate = [None; STATE_COUNT];
        for (z, &p) in position.iter().enumerate() {
            coordinate[p] = Some(z);
        }
        Physical {
            system: physical,
            position,
            coordinate,
        }
    }

    /// For an element of a state, its physical coordinate (None for a mode
    /// beyond `n_modes`); None when it is not a state.
    fn state(&self, (vr, k): Element) -> Option<Option<usize>> {
        let offset = state_offset(Var::from_vr(vr)?)?;
        Some(self.coordinate[offset + k])
    }

    /// For an element of a derivative, the physical coordinate it is the
    /// derivative of (None for a mode beyond `n_modes`); None when it is
    /// not a derivative.
    fn derivative(&self, (vr, k): Element) -> Option<Option<usize>> {
        let offset = derivative_offset(Var::from_vr(vr)?)?;
        Some(self.coordinate[offset + k])
    }
}

impl Clone for FlexibleBeam {
    fn clone(&self) -> Self {
        FlexibleBeam {
            system: Arc::clone(&self.system),
            physical: Arc::clone(&self.physical),
            simulator: self.simulator.clone(),
            x: self.x,
            cx: self.cx,
            d: self.d,
            envelope: self.envelope,
            accelerometer: self.accelerometer,
            warned: self.warned,
            nonlinear: self.nonlinear.clone(),
            friction: self.friction.clone(),
            bearing: self.bearing.clone(),
        }
    }

    /// Reuses the target's buffers: restoring an FMU state allocates nothing.
    fn clone_from(&mut self, source: &Self) {
        self.system.clone_from(&source.system);
        self.physical.clone_from(&source.physical);
        self.simulator.clone_from(&source.simulator);
        self.x = source.x;
        self.cx = source.cx;
        self.d = source.d;
        self.envelope = source.envelope;
        self.accelerometer = source.accelerometer;
        self.warned = source.warned;
        self.nonlinear.clone_from(&source.nonlinear);
        self.friction.clone_from(&source.friction);
        self.bearing.clone_from(&source.bearing);
    }
}

impl FlexibleBeam {
    /// The parameters the importer set, in the model's terms.
    pub fn parameters(values: &Values) -> Result<Parameters, String> {
        let n_modes = Parameters::n_modes_from_i64(i64::from(values.integer(Var::NModes.vr())))
            .map_err(|e| e.to_string())?;
        let real = |v: Var| values.real(v.vr());
        let basis =
            beam::Basis::from_value(values.integer(Var::Basis.vr())).map_err(|e| e.to_string())?;
        Ok(Parameters {
            length: real(Var::L),
            ei: real(Var::Ei),
            rho: real(Var::Rho),
            tip_mass: real(Var::TipMass),
            hub_inertia: real(Var::HubInertia),
            hub_damping: real(Var::HubDamping),
            hub_friction: real(Var::HubFriction),
            n_modes,
            basis,
            zeta: real(Var::Zeta),
            control_enabled: values.boolean(Var::ControlEnabled.vr()),
            zeta_c: real(Var::ZetaC),
            omega_r: real(Var::OmegaR),
            gauge_position: real(Var::GaugePosition),
        })
    }
}

/// The settings of the rotation effects: `stiffening`, `drive`, `rel_tol`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rotation {
    /// The consistent first-order rotating-beam model (else the linear one).
    pub stiffening: bool,
    /// Torque or motion.
    pub drive: Drive,
    /// The integrator's relative accuracy.
    pub rel_tol: f64,
}

impl Rotation {
    /// The settings the importer made, checked: `rel_tol` in its range,
    /// the motion drive only in open loop.
    pub fn from_values(values: &Values) -> Result<Rotation, String> {
        let drive =
            Drive::from_value(values.integer(Var::Drive.vr())).map_err(|e| e.to_string())?;
        let rel_tol = values.real(Var::RelTol.vr());
        let (low, high) = REL_TOL_RANGE;
        if !(low..=high).contains(&rel_tol) {
            return Err(format!(
                "rel_tol = {rel_tol} is outside {low:e} <= rel_tol <= {high:e}"
            ));
        }
        if drive == Drive::Motion && values.boolean(Var::ControlEnabled.vr()) {
            return Err(
                "drive = motion with control_enabled = true: the state feedback commands a torque; with a prescribed motion there is none to command (set control_enabled = false, or drive = torque)"
                    .into(),
            );
        }
        Ok(Rotation {
            stiffening: values.boolean(Var::Stiffening.vr()),
            drive,
            rel_tol,
        })
    }

    /// Whether the equations are the rotating beam's (else the linear
    /// model's exact step serves).
    pub fn is_nonlinear(&self) -> bool {
        self.stiffening || self.drive == Drive::Motion
    }
}

impl FlexibleBeam {
    /// The envelope's verdict on the current state, once: the first
    /// excursion of the run (or `interior`, one inside the step), as the
    /// warning's text.
    fn check_envelope(&mut self, interior: Option<(f64, f64)>) -> StepOutcome {
        if self.warned {
            return StepOutcome::OK;
        }
        let rate = self.cx[Output::BeamRate.index()];
        let deflection = self.cx[Output::TipDeflection.index()];
        let verdict = match &self.nonlinear {
            Some(nl) => nl.check(&self.envelope, self.physical_state().as_slice()),
            None => interior
                .and_then(|(rate, defl)| self.envelope.check(rate, defl))
                .or_else(|| self.envelope.check(rate, deflection)),
        };
        self.report(verdict)
    }

    /// An excursion as the step's warning (the first of the run only).
    fn report(&mut self, excursion: Option<Excursion>) -> StepOutcome {
        match excursion {
            None => StepOutcome::OK,
            Some(e) => {
                self.warned = true;
                StepOutcome::warning(self.excursion_text(&e))
            }
        }
    }

    fn excursion_text(&self, e: &Excursion) -> String {
        match &self.x {
            None => format!(
                "{e}; in the step ending at t = {} (reported once per run)",
                match &self.nonlinear {
                    Some(nl) => nl.time,
                    None => self.simulator.time(),
                }
            ),
            Some(_) => format!("{e} (reported once per run)"),
        }
    }

    /// The first point inside a step of `h` from the current state (input
    /// `u`), at [`ENVELOPE_RESOLUTION`] of the first flexible period, where
    /// the beam's rate or the tip deflection leaves the envelope: their
    /// values there (Co-Simulation).
    fn interior_excursion(&self, u: f64, h: f64) -> Option<(f64, f64)> {
        let spacing = self.envelope_spacing();
        if self.warned || h <= spacing || self.x.is_some() || self.nonlinear.is_some() {
            return None;
        }
        // Far more parts than a step needs would only cost: a step of
        // 10⁶ spacings is checked every 10⁻⁴ of it.
        let parts = (h / spacing).ceil().min(1e4) as usize;
        let system = self.simulator.system();
        let states = self.simulator.interior_states(u, h, parts).ok()?;
        states.iter().find_map(|(_, x)| {
            let rate = system.output(Output::BeamRate, x, u);
            let defl = system.output(Output::TipDeflection, x, u);
            self.envelope.check(rate, defl).map(|_| (rate, defl))
        })
    }

    /// How far apart a long step is checked: [`ENVELOPE_RESOLUTION`] of the
    /// first flexible period.
    fn envelope_spacing(&self) -> f64 {
        let w1 = self.system.model().frequencies()[0];
        ENVELOPE_RESOLUTION * 2.0 * std::f64::consts::PI / w1
    }

    /// cx = C x, column by column (C is column-major with one row per
    /// output, so each column is contiguous and the inner loop vectorises).
    fn refresh_outputs(&mut self) {
        let mut cx = [0.0; Output::ALL.len()];
        match &self.x {
            None => {
                let c = self.simulator.system().c.as_slice();
                for (column, &x) in c
                    .chunks_exact(Output::ALL.len())
                    .zip(self.simulator.state().iter())
                {
                    for (acc, &cij) in cx.iter_mut().zip(column) {
                        *acc += cij * x;
                    }
                }
            }
            Some(x) => {
                let physical = self.physical();
                let c = physical.system.c.as_slice();
                for (column, &p) in c.chunks_exact(Output::ALL.len()).zip(&physical.position) {
                    for (acc, &cij) in cx.iter_mut().zip(column) {
                        *acc += cij * x[p];
                    }
                }
            }
        }
        self.cx = cx;
    }

    fn physical(&self) -> &Physical {
        self.physical
            .get_or_init(|| Physical::new(&self.system, &self.accelerometer))
    }

    /// The physical coordinates z at the current state.
    fn physical_state(&self) -> DVector<f64> {
        let physical = self.physical();
        match &self.x {
            Some(x) => DVector::from_iterator(
                physical.position.len(),
                physical.position.iter().map(|&p| x[p]),
            ),
            None => match &self.nonlinear {
                Some(nl) => DVector::from_column_slice(&nl.z),
                None => {
                    // The plant's modal state to (q, θ, q̇, θ̇); the
                    // accelerometer's (a_m, ȧ_m / ω_a) to (a_m, ȧ_m).
                    let x = self.simulator.state();
                    let m = x.len() - 2;
                    let plant = beam::plant::state_space::physical_from_modal(self.system.model())
                        * x.rows(0, m);
                    let mut z = DVector::zeros(m + 2);
                    z.rows_mut(0, m).copy_from(&plant);
                    z[m] = x[m];
                    z[m + 1] = x[m + 1] * self.accelerometer.omega();
                    z
                }
            },
        }
    }

    /// ż = A z + B u at the current state with input `u`, per physical
    /// coordinate: one pass over A's columns, no allocation (Model
    /// Exchange). fmi2GetDerivatives and the derivative variables both read
    /// this, so they agree to the bit.
    fn rates(&self, values: &Values) -> [f64; STATE_COUNT] {
        if let Some(nl) = &self.nonlinear {
            let mut dz = [0.0; STATE_COUNT];
            let rates = nl.rates(self.physical_state().as_slice(), values);
            dz[..rates.len()].copy_from_slice(&rates);
            return dz;
        }
        let mut u = values.real(Var::TauIn.vr());
        let physical = self.physical();
        let mut system = &physical.system;
        let n = physical.position.len();
        if let Some((bearing, _)) = &self.bearing {
            // Held, the plant under the holding feedback; turning, under
            // the friction's torque.
            let phase = self.effective_phase(values);
            u = bearing.input(phase, u);
            if phase == Phase::Stick {
                system = bearing.held();
            }
        }
        let z = match &self.x {
            Some(x) => {
                let mut z = [0.0; STATE_COUNT];
                for (zi, &p) in z.iter_mut().zip(&physical.position) {
                    *zi = x[p];
                }
                z
            }
            None => {
                let mut z = [0.0; STATE_COUNT];
                z[..n].copy_from_slice(self.physical_state().as_slice());
                z
            }
        };
        let mut dz = [0.0; STATE_COUNT];
        for (acc, &b) in dz.iter_mut().zip(system.b.iter()) {
            *acc = b * u;
        }
        for (column, &zj) in system.a.as_slice().chunks_exact(n).zip(&z) {
            for (acc, &aij) in dz[..n].iter_mut().zip(column) {
                *acc += aij * zj;
            }
        }
        dz
    }

    /// Output `vr` (C x + D u), when it is one.
    #[inline(always)]
    fn output(&self, vr: ValueReference, values: &Values) -> Option<f64> {
        let row = OUTPUT_ROW.get(vr as usize).copied().flatten()?;
        if let Some(nl) = &self.nonlinear {
            return Some(nl.outputs(self.physical_state().as_slice(), values)[row]);
        }
        let d = self.d[row];
        let feedthrough = if d == 0.0 {
            0.0
        } else {
            let u = values.real(Var::TauIn.vr());
            // The bearing's friction acts as a torque does, but it is not
            // the drive's.
            match self.friction_torque(values) {
                Some(f) if row != Output::Tau.index() => d * (u + f),
                _ => d * u,
            }
        };
        Some(self.cx[row] + feedthrough)
    }

    /// The bearing's torque at the current state under the input of
    /// `values`, when it has Coulomb friction.
    fn friction_torque(&self, values: &Values) -> Option<f64> {
        let u = values.real(Var::TauIn.vr());
        if let Some(f) = &self.friction {
            return Some(f.friction(u));
        }
        let (bearing, phase) = self.bearing.as_ref()?;
        Some(bearing.friction(*phase, &self.physical_state(), u))
    }

    /// Whether the bearing holds the hub now (stuck, the holding torque
    /// within the friction).
    fn hub_held(&self, values: &Values) -> bool {
        let u = values.real(Var::TauIn.vr());
        match (&self.friction, &self.bearing) {
            (Some(f), _) => f.holds(u),
            (None, Some((bearing, phase))) => bearing.holds(*phase, &self.physical_state(), u),
            _ => false,
        }
    }

    /// The stick–slip indicator (dimensionless): s θ̇ / rate_limit while the
    /// hub turns, 1 − |holding torque| / hub_friction while it is held; 1
    /// without Coulomb friction in Model Exchange.
    fn stick_slip(&self, values: &Values) -> f64 {
        let Some((bearing, phase)) = &self.bearing else {
            return 1.0;
        };
        let z = self.physical_state();
        let value = bearing.indicator(*phase, &z, values.real(Var::TauIn.vr()));
        match phase {
            Phase::Slip(_) => value / self.envelope.rate_limit,
            Phase::Stick => value / values.real(Var::HubFriction.vr()),
        }
    }

    /// Model Exchange: the phase the derivatives follow: the discrete one,
    /// but a hub whose holding torque has passed the friction turns
    /// already (the event that records it follows).
    fn effective_phase(&self, values: &Values) -> Phase {
        match &self.bearing {
            Some((bearing, Phase::Stick)) => {
                let z = self.physical_state();
                let u = values.real(Var::TauIn.vr());
                if bearing.holds(Phase::Stick, &z, u) {
                    Phase::Stick
                } else {
                    bearing.phase_at_rest(&z, u)
                }
            }
            Some((_, phase)) => *phase,
            None => Phase::Stick,
        }
    }

    /// The computed variables other than the outputs: the frequencies, the
    /// states and the derivatives (out of the outputs' hot path).
    #[inline(never)]
    fn compute_other(&self, (vr, k): Element, values: &Values) -> Result<Value, String> {
        let var = Var::from_vr(vr).ok_or_else(|| format!("value reference {vr} is not a row"))?;
        if var == Var::RateLimit {
            return Ok(Value::Float64(self.envelope.rate_limit));
        }
        if var == Var::DeflectionLimit {
            return Ok(Value::Float64(self.envelope.deflection_limit));
        }
        if var == Var::StickSlip {
            return Ok(Value::Float64(self.stick_slip(values)));
        }
        if var == Var::Envelope {
            let output = |v: Var| self.output(v.vr(), values).unwrap_or(f64::NAN);
            let deflection = output(Var::TipDeflection);
            return Ok(Value::Float64(match self.nonlinear {
                Some(_) => self.envelope.measure_rotating(deflection),
                None => self.envelope.measure(output(Var::BeamRate), deflection),
            }));
        }
        let physical = self.physical();
        let value = if var == Var::Omega {
            // A mode the configured model does not have (k > n_modes) reads 0.
            self.system
                .model()
                .frequencies()
                .get(k)
                .copied()
                .unwrap_or(0.0)
        } else if let Some(z) = physical.state((vr, k)) {
            match (z, &self.x) {
                (None, _) => 0.0,
                (Some(z), Some(x)) => x[physical.position[z]],
                (Some(z), None) => self.physical_state()[z],
            }
        } else if let Some(z) = physical.derivative((vr, k)) {
            match z {
                None => 0.0,
                Some(z) => self.rates(values)[z],
            }
        } else {
            return Err(format!(
                "{var:?} (value reference {vr}) is not computed by the model"
            ));
        };
        Ok(Value::Float64(value))
    }
}

impl Model for FlexibleBeam {
    fn cell() -> &'static TableCell {
        &variables::TABLE
    }

    fn build_info() -> ModelInfo {
        variables::build_info()
    }

    fn documentation(_table: &ModelTable) -> Result<String, String> {
        documentation::sections()
    }

    fn build(values: &Values, context: &Context) -> Result<Self, String> {
        let (start_time, interface) = (context.start_time, context.interface);
        let params = Self::parameters(values)?;
        let rotation = Rotation::from_values(values)?;
        let accelerometer = Accelerometer::new(values.real(Var::AccelerometerBandwidth.vr()))
            .map_err(|e| e.to_string())?;
        let system = BeamSystem::new(&params).map_err(|e| e.to_string())?;
        let nonlinear = if rotation.is_nonlinear() {
            let which = if rotation.stiffening {
                RotationModel::Consistent
            } else {
                RotationModel::Linear
            };
            let mut beam = RotatingBeam::new(system.model(), which).map_err(|e| e.to_string())?;
            if let Some(control) = system.control() {
                beam = beam.with_feedback(&control.physical_gains);
            }
            if rotation.stiffening && rotation.drive == Drive::Torque {
                beam.torque_drive_holds(
                    Envelope::new(&params).deflection_limit,
                    &system.model().tip_shape_values(),
                    params.hub_inertia,
                )
                .map_err(|e| e.to_string())?;
            }
            let n = system.model().n_modes();
            Some(Nonlinear {
                hub_share: beam.hub_share(&vec![0.0; n]),
                beam: Arc::new(beam),
                drive: rotation.drive,
                accelerometer,
                stiffening: rotation.stiffening,
                z: vec![0.0; 2 * n + 4],
                time: start_time,
                integrator: beam::plant::rotating::measured_integrator(
                    system.model(),
                    &accelerometer,
                    rotation.rel_tol,
                ),
                linearization: RefCell::new(None),
            })
        } else {
            None
        };
        let mut simulator = Simulator::new(accelerometer.instrument_scaled(system.system()));
        // On the master's clock, so that the step cache's tolerance follows
        // the resolution of the master's time points.
        let rest = DVector::zeros(simulator.state().len());
        simulator
            .set(start_time, &rest)
            .map_err(|e| e.to_string())?;
        let mut d = [0.0; Output::ALL.len()];
        d.copy_from_slice(simulator.system().d.as_slice());
        if params.hub_friction > 0.0 && nonlinear.is_some() {
            return Err(format!(
                "hub_friction = {} > 0 is served with the linear model only (the rotating beam's stick-slip is not implemented yet): use stiffening = false and drive = torque, or hub_friction = 0",
                params.hub_friction
            ));
        }
        let friction = if params.hub_friction > 0.0 && interface == Interface::CoSimulation {
            // Sub-steps bracket the transitions.
            let fastest = system
                .model()
                .frequencies()
                .iter()
                .copied()
                .fold(accelerometer.omega(), f64::max);
            let spacing = bracket_spacing(fastest);
            Some(
                FrictionSimulator::new(
                    Arc::new(simulator.system().clone()),
                    params.hub_friction,
                    spacing,
                    start_time,
                )
                .map_err(|e| e.to_string())?,
            )
        } else {
            None
        };
        let mut model = FlexibleBeam {
            cx: [0.0; Output::ALL.len()],
            d,
            system: Arc::new(system),
            physical: Arc::new(OnceLock::new()),
            simulator,
            x: match interface {
                Interface::ModelExchange => Some([0.0; STATE_COUNT]),
                Interface::CoSimulation => None,
            },
            envelope: Envelope::new(&params),
            accelerometer,
            warned: false,
            nonlinear,
            friction,
            bearing: None,
        };
        if params.hub_friction > 0.0 && interface == Interface::ModelExchange {
            let bearing = Bearing::new(&model.physical().system, params.hub_friction)
                .map_err(|e| e.to_string())?;
            model.bearing = Some((Arc::new(bearing), Phase::Stick));
        }
        if model.x.is_some() {
            // Model Exchange: outputs C z + D u of the physical system.
            let mut d = [0.0; Output::ALL.len()];
            d.copy_from_slice(model.physical().system.d.as_slice());
            model.d = d;
        }
        model.refresh_outputs();
        Ok(model)
    }

    #[inline]
    fn compute(&self, (vr, k): Element, values: &Values) -> Result<Value, String> {
        match self.output(vr, values) {
            Some(y) => Ok(Value::Float64(y)),
            None => self.compute_other((vr, k), values),
        }
    }

    /// The outputs without a detour through [`Value`] (the getters' path).
    #[inline]
    fn compute_real(&self, (vr, k): Element, values: &Values) -> Result<f64, String> {
        match self.output(vr, values) {
            Some(y) => Ok(y),
            None => match self.compute_other((vr, k), values)? {
                Value::Float64(x) => Ok(x),
                other => Err(format!("value reference {vr} is {other:?}, not a Float64")),
            },
        }
    }

    /// Whether the run has left the envelope (1 or 0), then in
    /// Co-Simulation: time, the modal state vector, then the step sizes of
    /// the cached transitions (a jittered step reuses a cached one, so the
    /// cache decides the last bits); in Model Exchange: the state vector.
    fn export_state(&self) -> Vec<f64> {
        let warned = f64::from(u8::from(self.warned));
        if let Some(x) = &self.x {
            let mut v = Vec::with_capacity(2 + STATE_COUNT);
            v.push(warned);
            v.extend(x);
            if let Some((_, phase)) = &self.bearing {
                v.push(phase.code());
            }
            return v;
        }
        if let Some(nl) = &self.nonlinear {
            let mut v = Vec::with_capacity(3 + nl.z.len());
            v.push(warned);
            v.push(nl.time);
            v.extend(&nl.z);
            v.push(nl.integrator.next_step.unwrap_or(0.0));
            return v;
        }
        if let Some(f) = &self.friction {
            let plant = f.plant();
            let mut v = Vec::with_capacity(3 + plant.state().len());
            v.extend([warned, plant.time(), f.phase().code()]);
            v.extend(plant.state().iter());
            return v;
        }
        let cached = self.simulator.cached_step_sizes();
        let mut v = Vec::with_capacity(3 + self.simulator.state().len() + cached.len());
        v.push(warned);
        v.push(self.simulator.time());
        v.extend(self.simulator.state().iter());
        v.extend(cached);
        v
    }

    fn import_state(&mut self, state: &[f64]) -> Result<(), String> {
        if let Some(bad) = state.iter().find(|x| !x.is_finite()) {
            return Err(format!("model state holds a non-finite value {bad}"));
        }
        let Some((&warned, state)) = state.split_first() else {
            return Err("model state is empty".into());
        };
        if warned != 0.0 && warned != 1.0 {
            return Err(format!(
                "model state's envelope flag is {warned}, neither 0 nor 1"
            ));
        }
        self.warned = warned == 1.0;
        if let Some(x) = &mut self.x {
            let phase = usize::from(self.bearing.is_some());
            if state.len() != STATE_COUNT + phase {
                return Err(format!(
                    "model state has {} entries; Model Exchange has {STATE_COUNT} states{}",
                    state.len() + 1,
                    if phase == 1 {
                        " and the stick-slip phase"
                    } else {
                        ""
                    }
                ));
            }
            if let Some((_, p)) = &mut self.bearing {
                *p = Phase::from_code(state[STATE_COUNT]).ok_or_else(|| {
                    format!(
                        "model state's stick-slip phase is {}, none of 0 (stick), 1 and -1 (slip)",
                        state[STATE_COUNT]
                    )
                })?;
            }
            x.copy_from_slice(&state[..STATE_COUNT]);
            self.refresh_outputs();
            return Ok(());
        }
        if let Some(nl) = &mut self.nonlinear {
            let n = nl.z.len();
            if state.len() != n + 2 {
                return Err(format!(
                    "model state has {} entries; n_modes = {} with the rotating beam's equations needs {}",
                    state.len() + 1,
                    nl.beam.n_modes(),
                    n + 3
                ));
            }
            let next = state[n + 1];
            if next < 0.0 {
                return Err(format!("the integrator's step size {next} is negative"));
            }
            nl.time = state[0];
            nl.z.copy_from_slice(&state[1..n + 1]);
            nl.integrator.next_step = (next > 0.0).then_some(next);
            return Ok(());
        }
        if let Some(f) = &mut self.friction {
            let n = f.plant().state().len();
            if state.len() != 2 + n {
                return Err(format!(
                    "model state has {} entries; n_modes = {} with hub_friction needs {}",
                    state.len() + 1,
                    self.system.model().n_modes(),
                    3 + n
                ));
            }
            let phase = Phase::from_code(state[1]).ok_or_else(|| {
                format!(
                    "model state's stick-slip phase is {}, none of 0 (stick), 1 and -1 (slip)",
                    state[1]
                )
            })?;
            let x = DVector::from_column_slice(&state[2..]);
            f.set(state[0], &x, phase).map_err(|e| e.to_string())?;
            self.simulator
                .set(state[0], &x)
                .map_err(|e| e.to_string())?;
            self.refresh_outputs();
            return Ok(());
        }
        let n = self.simulator.state().len();
        if state.len() < 1 + n {
            return Err(format!(
                "model state has {} entries; n_modes = {} needs at least {}",
                state.len() + 1,
                self.system.model().n_modes(),
                2 + n
            ));
        }
        let (time, rest) = (state[0], &state[1..]);
        let (x, cached) = rest.split_at(n);
        if let Some(h) = cached.iter().find(|h| **h <= 0.0) {
            return Err(format!("cached step size {h} is not positive"));
        }
        self.simulator
            .set(time, &DVector::from_column_slice(x))
            .map_err(|e| e.to_string())?;
        self.simulator
            .restore_cache(cached)
            .map_err(|e| e.to_string())?;
        self.refresh_outputs();
        Ok(())
    }

    /// The entries of A, B, C, D in physical coordinates (with the feedback
    /// in closed loop); 0 for the entries of modes beyond `n_modes`. With
    /// the rotating beam's equations, their exact Jacobian at the current
    /// state and input.
    fn partial_derivative(
        &self,
        unknown: Element,
        known: Element,
        values: &Values,
    ) -> Result<f64, String> {
        let physical = self.physical();
        // Model Exchange, the hub held: the held plant's derivatives (its
        // outputs are the plant's, made up for below).
        let system = match &self.bearing {
            Some((bearing, _)) if self.effective_phase(values) == Phase::Stick => bearing.held(),
            _ => &physical.system,
        };
        let input = match &self.nonlinear {
            Some(nl) => nl.input_variable(),
            None => Var::TauIn,
        };
        // The column: the input (None) or a physical coordinate; a state of
        // a mode beyond n_modes acts on nothing, nor does the input the
        // drive does not read.
        let column = if known.0 == input.vr() {
            None
        } else if known.0 == Var::TauIn.vr() || known.0 == Var::ThetaDdotIn.vr() {
            return Ok(0.0);
        } else {
            match physical.state(known) {
                Some(Some(z)) => Some(z),
                Some(None) => return Ok(0.0),
                None => {
                    return Err(format!(
                        "value reference {} is neither tau_in nor a state",
                        known.0
                    ))
                }
            }
        };
        let row = Row {
            output: OUTPUT_ROW.get(unknown.0 as usize).copied().flatten(),
            derivative: physical.derivative(unknown),
            vr: unknown.0,
        };
        match &self.nonlinear {
            Some(nl) => {
                let z = self.physical_state();
                nl.with_linearization(z.as_slice(), values, |l| {
                    row.entry(column, &l.a, &l.b, &l.c, l.d.as_slice())
                })
            }
            // The feedthrough the outputs use (the modal system's in
            // Co-Simulation; they agree to rounding).
            None => {
                let entry = row.entry(column, &system.a, &system.b, &system.c, &self.d)?;
                match row.output {
                    Some(o) if o != Output::Tau.index() && self.hub_held(values) => {
                        // The hub held: y = C z + D (u + f), f = −(aᵀ z)/b − u
                        // with θ̈ = aᵀ z + b (u + f): the input does not
                        // reach the beam, the state through the holding torque.
                        let hub = physical.position.len() - 3;
                        let gain = system.b[hub];
                        Ok(match column {
                            None => 0.0,
                            Some(j) => entry - self.d[o] * system.a[(hub, j)] / gain,
                        })
                    }
                    _ => Ok(entry),
                }
            }
        }
    }

    /// The exact step, then the validity envelope: at the step's end, and
    /// inside a long one.
    fn do_step(&mut self, values: &mut Values, h: f64) -> Result<StepOutcome, StepError> {
        if self.nonlinear.is_some() {
            let envelope = self.envelope;
            let watch = (!self.warned).then_some((&envelope, self.envelope_spacing()));
            let nl = self.nonlinear.as_mut().expect("checked above");
            // The integrator's failure leaves the state as it was.
            let excursion = nl.step(values, h, watch).map_err(StepError::Discard)?;
            return Ok(self.report(excursion));
        }
        let u = values.real(Var::TauIn.vr());
        if let Some(friction) = &mut self.friction {
            friction.step(u, h).map_err(|e| match e {
                ModelError::InvalidInput(_) => StepError::Refused(e.to_string()),
                _ => StepError::Discard(e.to_string()),
            })?;
            let plant = friction.plant();
            self.simulator
                .set(plant.time(), plant.state())
                .map_err(|e| StepError::Discard(e.to_string()))?;
            self.refresh_outputs();
            return Ok(self.check_envelope(None));
        }
        let interior = self.interior_excursion(u, h);
        self.simulator.step(u, h).map_err(|e| match e {
            // The layer passes only finite inputs and h > 0: what is left
            // is a step the model cannot compute (A h too large, a state
            // that would overflow). Nothing was changed.
            ModelError::InvalidInput(_) => StepError::Refused(e.to_string()),
            _ => StepError::Discard(e.to_string()),
        })?;
        self.refresh_outputs();
        Ok(self.check_envelope(interior))
    }

    /// Model Exchange with hub friction: what the phase keeps positive (s θ̇
    /// / rate_limit turning, 1 − |holding torque| / friction held), 1
    /// otherwise.
    fn event_indicators(&self, values: &Values, z: &mut [f64]) {
        z[0] = self.stick_slip(values);
    }

    /// At an event: a turning hub that has stopped is stopped by the
    /// bearing's impulse and sticks or turns back; a held hub whose holding
    /// torque has passed the friction breaks away.
    fn update_discrete_states(&mut self, values: &mut Values) -> Result<EventUpdate, String> {
        let Some((bearing, phase)) = self.bearing.clone() else {
            return Ok(EventUpdate::default());
        };
        let u = values.real(Var::TauIn.vr());
        let mut z = self.physical_state();
        if bearing.indicator(phase, &z, u) > 0.0 {
            return Ok(EventUpdate::default());
        }
        let next = bearing.after(phase, &mut z, u);
        let stopped = matches!(phase, Phase::Slip(_));
        if stopped {
            let physical = self.physical();
            let positions = physical.position.clone();
            let x = self.x.as_mut().expect("Model Exchange");
            for (zi, p) in z.iter().zip(positions) {
                x[p] = *zi;
            }
            self.refresh_outputs();
        }
        self.bearing = Some((bearing, next));
        Ok(EventUpdate {
            values_of_continuous_states_changed: stopped,
            ..EventUpdate::default()
        })
    }

    /// Model Exchange: the validity envelope at the integrator's step.
    fn completed_integrator_step(&mut self, _values: &Values) -> StepOutcome {
        self.check_envelope(None)
    }

    fn continuous_states(&self, _values: &Values, out: &mut [f64]) {
        match &self.x {
            Some(x) => out.copy_from_slice(x),
            None => {
                // Co-Simulation instances serve their state through getters
                // only; the layer calls this for Model Exchange.
                out.fill(0.0);
                let physical = self.physical();
                for (z, value) in self.physical_state().iter().enumerate() {
                    out[physical.position[z]] = *value;
                }
            }
        }
    }

    fn set_continuous_states(&mut self, _values: &mut Values, x: &[f64]) {
        if let Some(state) = &mut self.x {
            state.copy_from_slice(x);
            self.refresh_outputs();
        }
    }

    /// ż = A z + B u per physical coordinate; the entries of modes beyond
    /// `n_modes` have derivative 0.
    fn derivatives(&self, values: &Values, dx: &mut [f64]) {
        dx.fill(0.0);
        if self.x.is_none() {
            return;
        }
        let dz = self.rates(values);
        for (&p, &d) in self.physical().position.iter().zip(&dz) {
            dx[p] = d;
        }
    }

    /// Those of [`beam::plant::state_space::physical_scales`] for this
    /// configuration; the model description's for modes beyond `n_modes`.
    fn nominals(&self, out: &mut [f64]) {
        let physical = self.physical();
        let mut scales = beam::plant::state_space::physical_scales(self.system.model());
        // The reading's: 1 m/s², and its rate at the filter's frequency.
        scales.extend([1.0, self.accelerometer.omega()]);
        for (z, &p) in physical.position.iter().enumerate() {
            out[p] = scales[z];
        }
    }
}
