//! Exact stepping over a held input: x(t + h) = Φ(h) x(t) + Γ(h) u, with
//! [[Φ, Γ], [0, 1]] = exp([[A, B], [0, 0]] h).
//!
//! A system whose A is block diagonal in 2×2 blocks (the open loop in modal
//! coordinates: the rigid-body pair and N independent damped oscillators)
//! is stepped block by block, each with its own 2×2 transition and forced
//! response: O(N) per step instead of the dense O(N²) product, equal to it
//! to rounding. So is one with a downstream tail of two states (a sensor's
//! filter, [`crate::plant::accelerometer`]): each block adds its share to
//! the tail's transition.

use std::sync::Arc;

use nalgebra::{Const, DMatrix, DVector, DimMin, Matrix3, Matrix5, SMatrix};

use crate::plant::state_space::{Output, StateSpace};
use crate::ModelError;

/// How many step sizes a [`Simulator`] keeps transitions for (a fixed-step run
/// with a shorter last step, or a master alternating two sizes, pays once each).
const CACHE_SIZE: usize = 4;

/// Largest entry of A h accepted for one exact step.
pub const MAX_SCALED_NORM: f64 = 1e19;

/// The exact state transition of a system over one step size.
#[derive(Debug, Clone)]
pub struct Discretization {
    /// The step size h (s).
    pub h: f64,
    /// Φ = e^{A h}.
    pub phi: DMatrix<f64>,
    /// Γ = ∫₀ʰ e^{A s} ds B.
    pub gamma: DVector<f64>,
}

impl Discretization {
    /// Exponential of the augmented matrix (Padé approximant with scaling and squaring).
    pub fn new(system: &StateSpace, h: f64) -> Result<Self, ModelError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(ModelError::InvalidStep(h));
        }
        let n = system.order();
        let mut aug = DMatrix::zeros(n + 1, n + 1);
        aug.view_mut((0, 0), (n, n)).copy_from(&(&system.a * h));
        aug.view_mut((0, n), (n, 1)).copy_from(&(&system.b * h));
        // A step so long that A h overflows would make the scaling-and-squaring
        // loop unbounded: refuse it.
        if aug.iter().any(|v| !v.is_finite()) {
            return Err(ModelError::InvalidStep(h));
        }
        // Scaling and squaring takes about log2(‖A h‖) squarings and loses
        // about that many bits; bound it (‖A h‖ ≤ 1e19 allows steps of ~1e16 s
        // even at N = 20, far beyond any use).
        if aug.amax() > MAX_SCALED_NORM {
            return Err(ModelError::InvalidStep(h));
        }
        // exp(D⁻¹ M D) = D⁻¹ exp(M) D. The closed loop A − B K is badly scaled
        // (‖A − BK‖ ≈ 10³ ‖A‖ at N = 20); balancing first keeps the number of
        // squarings, and so the round-off, that of the open loop.
        let d = balance(&mut aug);
        let mut e = aug.exp();
        for j in 0..=n {
            for i in 0..=n {
                e[(i, j)] *= d[i] / d[j];
            }
        }
        if e.iter().any(|v| !v.is_finite()) {
            return Err(ModelError::Numerical(format!(
                "state transition over h = {h} s is not finite"
            )));
        }
        Ok(Discretization {
            h,
            phi: e.view((0, 0), (n, n)).clone_owned(),
            gamma: e.view((0, n), (n, 1)).column(0).clone_owned(),
        })
    }
}

/// The exact transition of a system whose A is block diagonal in 2×2
/// blocks: per block k (states 2k, 2k + 1), Φ_k (row-major) and Γ_k; and
/// of a downstream tail of two states ([`StateSpace::downstream_tail`]),
/// when there is one.
#[derive(Debug, Clone)]
pub struct BlockDiscretization {
    /// The step size h (s).
    pub h: f64,
    /// Φ_k = e^{A_k h}, row-major [φ₀₀, φ₀₁, φ₁₀, φ₁₁].
    pub phi: Vec<[f64; 4]>,
    /// Γ_k = ∫₀ʰ e^{A_k s} ds B_k.
    pub gamma: Vec<[f64; 2]>,
    /// The tail's transition, when the system has one.
    pub tail: Option<TailDiscretization>,
}

/// The exact transition of a downstream tail y (two states) driven by the
/// blocks x_k: y(t + h) = Φ_y y + Σ_k E_k x_k + Γ_y u.
#[derive(Debug, Clone)]
pub struct TailDiscretization {
    /// Φ_y = e^{A_y h}, row-major.
    pub phi: [f64; 4],
    /// Per block, E_k (row-major): the tail's part of e^{[[A_k, 0], [T_k, A_y]] h}.
    pub coupling: Vec<[f64; 4]>,
    /// Γ_y: the input's effect, directly and through every block.
    pub gamma: [f64; 2],
}

impl BlockDiscretization {
    /// Exponential of each block's 3×3 augmented matrix (and for a tail,
    /// of the 5×5 one of each block with it: the tail is linear in what
    /// drives it, so its response is the sum of the blocks'). The system
    /// must be block diagonal, or so with a tail
    /// ([`StateSpace::downstream_tail`]).
    pub fn new(system: &StateSpace, h: f64) -> Result<Self, ModelError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(ModelError::InvalidStep(h));
        }
        let tail = system.downstream_tail().ok_or_else(|| {
            ModelError::Numerical("the system is not block diagonal: step it densely".into())
        })?;
        let blocks = (system.order() - tail) / 2;
        let (a, b) = (&system.a, &system.b);
        let (mut phi, mut gamma) = (Vec::with_capacity(blocks), Vec::with_capacity(blocks));
        for k in 0..blocks {
            let (i, j) = (2 * k, 2 * k + 1);
            let aug = Matrix3::new(
                a[(i, i)] * h,
                a[(i, j)] * h,
                b[i] * h,
                a[(j, i)] * h,
                a[(j, j)] * h,
                b[j] * h,
                0.0,
                0.0,
                0.0,
            );
            let e = exponential(aug, h)?;
            phi.push([e[(0, 0)], e[(0, 1)], e[(1, 0)], e[(1, 1)]]);
            gamma.push([e[(0, 2)], e[(1, 2)]]);
        }
        let tail = (tail == 2)
            .then(|| {
                let y = 2 * blocks;
                let own = Matrix3::new(
                    a[(y, y)] * h,
                    a[(y, y + 1)] * h,
                    b[y] * h,
                    a[(y + 1, y)] * h,
                    a[(y + 1, y + 1)] * h,
                    b[y + 1] * h,
                    0.0,
                    0.0,
                    0.0,
                );
                let e = exponential(own, h)?;
                let mut tail = TailDiscretization {
                    phi: [e[(0, 0)], e[(0, 1)], e[(1, 0)], e[(1, 1)]],
                    coupling: Vec::with_capacity(blocks),
                    gamma: [e[(0, 2)], e[(1, 2)]],
                };
                for k in 0..blocks {
                    // States (x_k, y) and the input: the block drives the
                    // tail; the tail's own input is counted once, above.
                    let rows = [2 * k, 2 * k + 1, y, y + 1];
                    let mut m = Matrix5::zeros();
                    for (r, &i) in rows.iter().enumerate() {
                        for (c, &j) in rows.iter().enumerate() {
                            m[(r, c)] = a[(i, j)] * h;
                        }
                    }
                    m[(0, 4)] = b[2 * k] * h;
                    m[(1, 4)] = b[2 * k + 1] * h;
                    // A fast mode beside a fast filter couples through
                    // entries far apart in size: balanced first, as the
                    // dense step is (unbalanced, 2e-11 of the state is lost
                    // at N = 20, 2 kHz and h = 0.3 s; balanced 1e-13).
                    let e = balanced_exponential(m, h)?;
                    tail.coupling
                        .push([e[(2, 0)], e[(2, 1)], e[(3, 0)], e[(3, 1)]]);
                    tail.gamma[0] += e[(2, 4)];
                    tail.gamma[1] += e[(3, 4)];
                }
                Ok::<_, ModelError>(tail)
            })
            .transpose()?;
        Ok(BlockDiscretization {
            h,
            phi,
            gamma,
            tail,
        })
    }
}

/// [`exponential`] of D⁻¹ M D ([`balance`]), transformed back.
fn balanced_exponential<const D: usize>(
    m: SMatrix<f64, D, D>,
    h: f64,
) -> Result<SMatrix<f64, D, D>, ModelError>
where
    Const<D>: DimMin<Const<D>, Output = Const<D>>,
{
    let mut dense = DMatrix::from_column_slice(D, D, m.as_slice());
    let d = balance(&mut dense);
    let mut e = exponential(SMatrix::<f64, D, D>::from_column_slice(dense.as_slice()), h)?;
    for j in 0..D {
        for i in 0..D {
            e[(i, j)] *= d[i] / d[j];
        }
    }
    Ok(e)
}

/// e^M of a small scaled block M = A h, refusing what overflows or would
/// need an unbounded number of squarings (as the dense step does).
fn exponential<const D: usize>(
    m: SMatrix<f64, D, D>,
    h: f64,
) -> Result<SMatrix<f64, D, D>, ModelError>
where
    Const<D>: DimMin<Const<D>, Output = Const<D>>,
{
    if m.iter().any(|v| !v.is_finite()) || m.amax() > MAX_SCALED_NORM {
        return Err(ModelError::InvalidStep(h));
    }
    let e = m.exp();
    if e.iter().any(|v| !v.is_finite()) {
        return Err(ModelError::Numerical(format!(
            "state transition over h = {h} s is not finite"
        )));
    }
    Ok(e)
}

/// A cached transition: dense, or per 2×2 block.
#[derive(Debug)]
enum Transition {
    Dense(Discretization),
    Blocks(BlockDiscretization),
}

impl Transition {
    fn h(&self) -> f64 {
        match self {
            Transition::Dense(d) => d.h,
            Transition::Blocks(d) => d.h,
        }
    }
}

/// Parlett–Reinsch balancing: replaces `a` by D⁻¹ a D, with D diagonal (powers
/// of two, so exact) chosen so that each row and column have comparable norms.
/// Returns the diagonal of D.
fn balance(a: &mut DMatrix<f64>) -> DVector<f64> {
    const RADIX: f64 = 2.0;
    let n = a.nrows();
    let mut d = DVector::from_element(n, 1.0);
    for _sweep in 0..100 {
        let mut changed = false;
        for i in 0..n {
            let col: f64 = (0..n).filter(|&j| j != i).map(|j| a[(j, i)].abs()).sum();
            let row: f64 = (0..n).filter(|&j| j != i).map(|j| a[(i, j)].abs()).sum();
            if col == 0.0 || row == 0.0 {
                continue;
            }
            let (mut c, mut r, mut f) = (col, row, 1.0);
            while c < r / RADIX {
                c *= RADIX;
                r /= RADIX;
                f *= RADIX;
            }
            while c >= r * RADIX {
                c /= RADIX;
                r *= RADIX;
                f /= RADIX;
            }
            if c + r < 0.95 * (col + row) {
                changed = true;
                d[i] *= f;
                for j in 0..n {
                    a[(j, i)] *= f;
                    a[(i, j)] /= f;
                }
            }
        }
        if !changed {
            break;
        }
    }
    d
}

/// A system, its state and time, stepped exactly: block by block when A is
/// block diagonal in 2×2 blocks, else with the dense transition.
///
/// The system and the cached transitions are shared between clones, so a
/// clone (an FMU state) costs a copy of the state vector, and `clone_from`
/// into a simulator of the same system allocates nothing.
#[derive(Debug)]
pub struct Simulator {
    system: Arc<StateSpace>,
    /// Whether steps go block by block.
    blocks: bool,
    state: DVector<f64>,
    scratch: DVector<f64>,
    time: f64,
    cache: Vec<Arc<Transition>>,
}

impl Clone for Simulator {
    fn clone(&self) -> Self {
        Simulator {
            system: Arc::clone(&self.system),
            blocks: self.blocks,
            state: self.state.clone(),
            scratch: self.scratch.clone(),
            time: self.time,
            cache: self.cache.clone(),
        }
    }

    fn clone_from(&mut self, source: &Self) {
        self.system.clone_from(&source.system);
        self.blocks = source.blocks;
        if self.state.len() == source.state.len() {
            // The scratch vector's content does not matter.
            self.state.copy_from(&source.state);
        } else {
            self.state = source.state.clone();
            self.scratch = source.scratch.clone();
        }
        self.time = source.time;
        self.cache.clone_from(&source.cache);
    }
}

impl Simulator {
    /// At rest (x = 0) at t = 0; stepped block by block when the system is
    /// block diagonal, with or without a downstream tail
    /// ([`StateSpace::downstream_tail`]).
    pub fn new(system: impl Into<Arc<StateSpace>>) -> Self {
        let system = system.into();
        let blocks = system.downstream_tail().is_some();
        Self::with_steps(system, blocks)
    }

    /// At rest at t = 0, always stepped with the dense transition (the
    /// reference the block steps are measured against).
    pub fn dense(system: impl Into<Arc<StateSpace>>) -> Self {
        Self::with_steps(system.into(), false)
    }

    fn with_steps(system: Arc<StateSpace>, blocks: bool) -> Self {
        let n = system.order();
        Simulator {
            system,
            blocks,
            state: DVector::zeros(n),
            scratch: DVector::zeros(n),
            time: 0.0,
            cache: Vec::with_capacity(CACHE_SIZE),
        }
    }

    /// The system being simulated.
    pub fn system(&self) -> &StateSpace {
        &self.system
    }

    /// Current state (coordinates of [`StateSpace`]).
    pub fn state(&self) -> &DVector<f64> {
        &self.state
    }

    /// Current time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Sets time and state (for restoring a snapshot).
    pub fn set(&mut self, time: f64, state: &DVector<f64>) -> Result<(), ModelError> {
        if state.len() != self.state.len() {
            return Err(ModelError::Numerical(format!(
                "state has {} entries, the system {}",
                state.len(),
                self.state.len()
            )));
        }
        self.time = time;
        self.state.copy_from(state);
        Ok(())
    }

    /// Advances by `h` with the input held at `u`.
    pub fn step(&mut self, u: f64, h: f64) -> Result<(), ModelError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(ModelError::InvalidStep(h));
        }
        if !u.is_finite() {
            return Err(ModelError::InvalidInput(u));
        }
        // A transition computed for this step joins the cache only when the
        // step is taken: a refused step leaves the simulator as it was.
        let hit = self.cached(h);
        let fresh = match hit {
            Some(_) => None,
            None => Some(Arc::new(self.transition(h)?)),
        };
        let transition: &Transition = match (&fresh, hit) {
            (Some(t), _) => t,
            (None, Some(i)) => &self.cache[i],
            (None, None) => unreachable!("computed above"),
        };
        match transition {
            Transition::Dense(d) => {
                self.scratch.gemv(1.0, &d.phi, &self.state, 0.0);
                self.scratch.axpy(u, &d.gamma, 1.0);
            }
            Transition::Blocks(d) => {
                let x = self.state.as_slice();
                let next = self.scratch.as_mut_slice();
                for (((next, x), phi), gamma) in next
                    .chunks_exact_mut(2)
                    .zip(x.chunks_exact(2))
                    .zip(&d.phi)
                    .zip(&d.gamma)
                {
                    next[0] = phi[0] * x[0] + phi[1] * x[1] + gamma[0] * u;
                    next[1] = phi[2] * x[0] + phi[3] * x[1] + gamma[1] * u;
                }
                if let Some(tail) = &d.tail {
                    let y = 2 * d.phi.len();
                    let (phi, gamma) = (&tail.phi, &tail.gamma);
                    let mut y0 = phi[0] * x[y] + phi[1] * x[y + 1] + gamma[0] * u;
                    let mut y1 = phi[2] * x[y] + phi[3] * x[y + 1] + gamma[1] * u;
                    for (e, x) in tail.coupling.iter().zip(x.chunks_exact(2)) {
                        y0 += e[0] * x[0] + e[1] * x[1];
                        y1 += e[2] * x[0] + e[3] * x[1];
                    }
                    next[y] = y0;
                    next[y + 1] = y1;
                }
            }
        }
        // A huge (finite) input can overflow the state; refuse the step rather
        // than continue with infinities.
        if !self.scratch.iter().all(|v| v.is_finite()) {
            return Err(ModelError::Numerical(format!(
                "the state would overflow in this step (input tau_in = {u}, h = {h} s); the step was not taken"
            )));
        }
        if let Some(t) = fresh {
            if self.cache.len() == CACHE_SIZE {
                self.cache.pop();
            }
            self.cache.insert(0, t);
        }
        std::mem::swap(&mut self.scratch, &mut self.state);
        self.time += h;
        Ok(())
    }

    /// Index of the cached transition for `h`, if one is cached (most recent first).
    ///
    /// A master computes h = t_{k+1} − t_k from its time points, so a fixed
    /// step arrives with a last-bits jitter of ~ulp(t). A cached h within
    /// 4 ε (|t| + h) is reused: the difference is below the resolution of the
    /// time points themselves (its effect on the state, ~ω_max·4ε|t|, is at
    /// round-off level), and a fixed-step run pays for one transition.
    fn cached(&self, h: f64) -> Option<usize> {
        let tolerance = 4.0 * f64::EPSILON * (self.time.abs() + h.abs());
        self.cache
            .iter()
            .position(|d| (d.h() - h).abs() <= tolerance)
    }

    fn transition(&self, h: f64) -> Result<Transition, ModelError> {
        Ok(if self.blocks {
            Transition::Blocks(BlockDiscretization::new(&self.system, h)?)
        } else {
            Transition::Dense(Discretization::new(&self.system, h)?)
        })
    }

    /// The step sizes of the cached transitions, most recent first.
    ///
    /// Which transition a step of a jittered h reuses depends on them, so
    /// they are part of what makes a continuation bit-identical.
    pub fn cached_step_sizes(&self) -> Vec<f64> {
        self.cache.iter().map(|d| d.h()).collect()
    }

    /// Replaces the cache by the transitions for `step_sizes` (most recent
    /// first, as [`Simulator::cached_step_sizes`] gives them): those cached
    /// already for the same h are kept, the others recomputed. The
    /// exponential is deterministic, so the cache is the one that was
    /// exported, bit for bit.
    pub fn restore_cache(&mut self, step_sizes: &[f64]) -> Result<(), ModelError> {
        if step_sizes.len() > CACHE_SIZE {
            return Err(ModelError::Numerical(format!(
                "{} cached step sizes; the cache holds at most {CACHE_SIZE}",
                step_sizes.len()
            )));
        }
        let cache = step_sizes
            .iter()
            .map(
                |&h| match self.cache.iter().find(|d| d.h().to_bits() == h.to_bits()) {
                    Some(d) => Ok(Arc::clone(d)),
                    None => self.transition(h).map(Arc::new),
                },
            )
            .collect::<Result<Vec<_>, _>>()?;
        self.cache = cache;
        Ok(())
    }

    /// An output at the current state under input `u`.
    pub fn output(&self, which: Output, u: f64) -> f64 {
        self.system.output(which, &self.state, u)
    }

    /// The states a step of `h` with the input held at `u` passes through
    /// at h j / `parts` (j = 1 … parts − 1, with their offsets from the
    /// step's start), each exact, without taking the step or touching the
    /// cache: for what must be watched inside a long step.
    pub fn interior_states(
        &self,
        u: f64,
        h: f64,
        parts: usize,
    ) -> Result<Vec<(f64, DVector<f64>)>, ModelError> {
        if parts < 2 {
            return Ok(Vec::new());
        }
        let part = h / parts as f64;
        let d = Discretization::new(&self.system, part)?;
        let mut x = self.state.clone();
        let mut out = Vec::with_capacity(parts - 1);
        for j in 1..parts {
            x = &d.phi * &x + &d.gamma * u;
            out.push((part * j as f64, x.clone()));
        }
        Ok(out)
    }
}
