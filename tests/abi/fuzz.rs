//! Random call sequences with random arguments against the C ABI, from a
//! seeded generator (FUZZ_SEED, FUZZ_ITERATIONS). Pointers are NULL or valid
//! (a freed pointer cannot be passed without undefined behaviour in the
//! caller); everything else is arbitrary: value references, values (NaN,
//! infinities, extremes), array lengths, step sizes, communication points,
//! log categories, and serialized states mutated or made up.
//!
//! Checked after every call: the status is fmi2OK, fmi2Discard or fmi2Error;
//! an fmi2Error or fmi2Discard on a live instance logged a message (unless
//! the fuzzer switched that log category off); every value an accepted
//! getter returns is finite. FMU states are mostly used by the instance that
//! made them, sometimes by another (which must refuse them). Under
//! tests/valgrind.sh it also runs with memcheck. Two models: FlexibleBeam
//! (arrays, a structural parameter, its own exact step) and the
//! Reference-FMUs' BouncingBall written with fmi-export (a state event, a
//! tunable parameter, the default step with its events).

use std::ffi::{c_int, c_void};
use std::ops::RangeInclusive;

use flexible_beam::variables::Var;
use fmu_tests::{
    Instance, Library, LogStore, BOUNCING_BALL, CO_SIMULATION, DISCARD, ERROR, OK, WARNING,
};

/// What the fuzzer knows of the model under test.
struct Target {
    guid: String,
    /// One past the largest value reference.
    vr_count: u32,
    /// The value references below this one are chosen more often.
    frequent: u32,
    /// The computed Real variables (finite whenever a getter succeeds, but
    /// in the error state).
    computed: RangeInclusive<u32>,
    /// The length of the state vector.
    nx: usize,
}

impl Target {
    fn flexible_beam() -> Self {
        Target {
            guid: flexible_beam::variables::table().guid().to_owned(),
            vr_count: Var::VR_COUNT as u32,
            // The parameters, input and outputs more often than the arrays.
            frequent: Var::Omega.vr(),
            computed: Var::TipPosition.vr()..=Var::DerThetaDot.vr(),
            nx: 2 * beam::MAX_MODES + 4,
        }
    }

    fn bouncing_ball(lib: &Library) -> Self {
        Target {
            guid: lib.table.guid().to_owned(),
            vr_count: lib.table.vr_count() as u32,
            frequent: lib.table.vr_count() as u32,
            // h, der(h), v, der(v): states and derivatives.
            computed: lib.vr("h")..=lib.vr("der(v)"),
            nx: 2,
        }
    }
}

fn env(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

const SPECIAL: [f64; 12] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.003,
    0.1,
    1e-300,
    1e300,
    f64::MAX,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
];

/// A live instance as the fuzzer knows it.
struct Live<'a> {
    inst: Instance<'a>,
    log: Box<LogStore>,
    /// Its time, when known.
    time: f64,
    /// The FMU states it handed out and has not freed.
    states: Vec<*mut c_void>,
    /// Whether refusals (logStatusError), discards (logStatusDiscard) and
    /// warnings (logStatusWarning) are logged.
    errors_logged: bool,
    discards_logged: bool,
    warnings_logged: bool,
}

struct Fuzzer<'a> {
    lib: &'a Library,
    target: &'a Target,
    rng: fastrand::Rng,
    live: Vec<Live<'a>>,
    blobs: Vec<Vec<u8>>,
    seed: u64,
    step: u64,
}

impl<'a> Fuzzer<'a> {
    fn real(&mut self) -> f64 {
        match self.rng.u8(0..4) {
            0 => SPECIAL[self.rng.usize(..SPECIAL.len())],
            1 => self.rng.f64() * 10.0 - 5.0,
            2 => f64::from_bits(self.rng.u64(..)),
            _ => self.rng.f64(),
        }
    }

    fn vr(&mut self) -> u32 {
        let count = self.target.vr_count;
        match self.rng.u8(0..10) {
            0 => self.rng.u32(..),
            1 => self.rng.u32(count..count + 40),
            2..=5 => self.rng.u32(0..self.target.frequent),
            _ => self.rng.u32(0..count),
        }
    }

    fn vrs(&mut self) -> Vec<u32> {
        let n = self.rng.usize(0..5);
        (0..n).map(|_| self.vr()).collect()
    }

    /// A state-vector length: mostly the model's.
    fn nx(&mut self) -> usize {
        match self.rng.u8(0..8) {
            0 => self.rng.usize(0..50),
            _ => self.target.nx,
        }
    }

    fn context(&self) -> String {
        format!("seed {} call {}", self.seed, self.step)
    }

    /// Checks a status returned by a call on `inst` (index into `live`).
    fn check(&self, status: c_int, logged_before: usize, inst: usize, what: &str) {
        assert!(
            status == OK || status == WARNING || status == DISCARD || status == ERROR,
            "{}: {what} returned {status}",
            self.context()
        );
        let live = &self.live[inst];
        let logged = match status {
            ERROR => live.errors_logged,
            DISCARD => live.discards_logged,
            WARNING => live.warnings_logged,
            _ => false,
        };
        if logged {
            assert!(
                live.log.records().len() > logged_before,
                "{}: {what} returned {status} without a message",
                self.context()
            );
        }
    }

    /// An FMU state to pass: mostly one of instance `k`'s, sometimes another
    /// instance's (which `k` must refuse), or NULL.
    fn some_state(&mut self, k: usize) -> *mut c_void {
        let other = self.rng.usize(..self.live.len());
        let from = if self.rng.u8(0..8) == 0 { other } else { k };
        let states = &self.live[from].states;
        if states.is_empty() {
            std::ptr::null_mut()
        } else {
            states[self.rng.usize(..states.len())]
        }
    }

    fn instantiate(&mut self) {
        if self.live.len() >= 4 {
            return;
        }
        let guid = self.target.guid.clone();
        let (name, ty, g) = match self.rng.u8(0..10) {
            0 => (None, CO_SIMULATION, Some(guid.as_str())),
            // Model Exchange.
            1 | 5 | 6 => (Some("me"), 0, Some(guid.as_str())),
            7 => (Some("x"), 2, Some(guid.as_str())),
            2 => (Some("x"), CO_SIMULATION, Some("{bad}")),
            3 => (Some("x"), CO_SIMULATION, None),
            _ => (Some("fuzz"), CO_SIMULATION, Some(guid.as_str())),
        };
        let (inst, log) = self.lib.instantiate_with(name, ty, g);
        match inst {
            Some(inst) => self.live.push(Live {
                inst,
                log,
                time: 0.0,
                states: Vec::new(),
                errors_logged: true,
                discards_logged: true,
                warnings_logged: true,
            }),
            None => assert!(
                log.last().is_some(),
                "{}: a refused instantiation is logged",
                self.context()
            ),
        }
    }

    fn one_call(&mut self) {
        self.step += 1;
        let op = self.rng.u8(0..52);
        if op == 0 || self.live.is_empty() {
            return self.instantiate();
        }
        if op == 1 {
            let i = self.rng.usize(..self.live.len());
            // fmi2FreeInstance on drop, which frees the instance's states.
            self.live.swap_remove(i);
            return;
        }
        let k = self.rng.usize(..self.live.len());
        let before = self.live[k].log.records().len();
        let c = self.live[k].inst.c;
        let lib = self.lib;
        let api = &lib.api;
        let status = unsafe {
            match op {
                2..=4 => {
                    let vrs = self.vrs();
                    let vals: Vec<f64> = (0..vrs.len()).map(|_| self.real()).collect();
                    if self.rng.u8(0..10) == 0 && !vrs.is_empty() {
                        (api.fmi2SetReal)(c, vrs.as_ptr(), vrs.len(), std::ptr::null())
                    } else {
                        (api.fmi2SetReal)(c, vrs.as_ptr(), vrs.len(), vals.as_ptr())
                    }
                }
                5 | 6 => {
                    let vrs = self.vrs();
                    let mut out = vec![0.0; vrs.len()];
                    let s = (api.fmi2GetReal)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr());
                    if s == OK {
                        // Parameters and inputs read back as set (a bad parameter is
                        // refused when it takes effect); computed values are finite,
                        // except NaN in the error state after parameters that did
                        // not build (values for debugging only). fmi2GetRealStatus
                        // is out of sequence there, which tells that state.
                        let computed = self.target.computed.clone();
                        let in_error = || (api.fmi2GetRealStatus)(c, 2, &mut 0.0) == ERROR;
                        for (vr, v) in vrs.iter().zip(&out) {
                            assert!(
                                !computed.contains(vr)
                                    || v.is_finite()
                                    || (v.is_nan() && in_error()),
                                "{}: GetReal of {vr} gave {v}",
                                self.context()
                            );
                        }
                    }
                    s
                }
                7 => {
                    let vrs = self.vrs();
                    let vals: Vec<c_int> = (0..vrs.len())
                        .map(|_| {
                            if self.rng.bool() {
                                self.rng.i32(0..25)
                            } else {
                                self.rng.i32(..)
                            }
                        })
                        .collect();
                    (api.fmi2SetInteger)(c, vrs.as_ptr(), vrs.len(), vals.as_ptr())
                }
                8 => {
                    let vrs = self.vrs();
                    let vals: Vec<c_int> = (0..vrs.len()).map(|_| self.rng.i32(-1..3)).collect();
                    (api.fmi2SetBoolean)(c, vrs.as_ptr(), vrs.len(), vals.as_ptr())
                }
                9 => {
                    let vrs = self.vrs();
                    let mut out = vec![0; vrs.len()];
                    if self.rng.bool() {
                        (api.fmi2GetInteger)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
                    } else {
                        (api.fmi2GetBoolean)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
                    }
                }
                10 => {
                    let vrs = self.vrs();
                    let mut out = vec![std::ptr::null(); vrs.len()];
                    (api.fmi2GetString)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
                }
                11 => (api.fmi2SetupExperiment)(
                    c,
                    self.rng.i32(0..2),
                    self.real(),
                    if self.rng.bool() { 0.0 } else { self.real() },
                    self.rng.i32(0..2),
                    self.real(),
                ),
                12..=14 => (api.fmi2EnterInitializationMode)(c),
                15..=17 => (api.fmi2ExitInitializationMode)(c),
                18..=24 => {
                    let t = if self.rng.u8(0..8) == 0 {
                        self.real()
                    } else {
                        self.live[k].time
                    };
                    let h = match self.rng.u8(0..10) {
                        0 => self.real(),
                        1 => 0.1,
                        _ => 0.003,
                    };
                    let s = (api.fmi2DoStep)(c, t, h, 0);
                    if s == OK {
                        self.live[k].time = t + h;
                    }
                    s
                }
                25 => (api.fmi2Terminate)(c),
                26 => {
                    self.live[k].time = 0.0;
                    (api.fmi2Reset)(c)
                }
                27 => {
                    let mut p = if self.rng.u8(0..4) == 0 {
                        self.some_state(k)
                    } else {
                        std::ptr::null_mut()
                    };
                    let fresh = p.is_null();
                    let s = (api.fmi2GetFMUstate)(c, &mut p);
                    if s == OK && fresh {
                        self.live[k].states.push(p);
                    }
                    s
                }
                28 => {
                    let p = self.some_state(k);
                    let s = (api.fmi2SetFMUstate)(c, p);
                    if s == OK {
                        assert!(self.live[k].states.contains(&p), "{}", self.context());
                        // The restored time is unknown here; the fuzzer
                        // learns it from fmi2GetRealStatus when it can.
                        let mut t = 0.0;
                        if (api.fmi2GetRealStatus)(c, 2, &mut t) == OK {
                            self.live[k].time = t;
                        }
                    }
                    s
                }
                29 => {
                    let mut p = self.some_state(k);
                    let was = p;
                    let s = (api.fmi2FreeFMUstate)(c, &mut p);
                    if s == OK && !was.is_null() {
                        assert!(p.is_null());
                        let context = self.context();
                        let states = &mut self.live[k].states;
                        let i = states.iter().position(|&q| q == was);
                        let i = i.unwrap_or_else(|| panic!("{context}: freed a foreign state"));
                        states.swap_remove(i);
                    }
                    s
                }
                30 | 31 => {
                    let p = self.some_state(k);
                    let mut size = 0usize;
                    let s = (api.fmi2SerializedFMUstateSize)(c, p, &mut size);
                    if s == OK {
                        let mut buf = vec![0u8; size + self.rng.usize(0..3)];
                        let short = if self.rng.u8(0..5) == 0 {
                            size / 2
                        } else {
                            buf.len()
                        };
                        let s2 = (api.fmi2SerializeFMUstate)(c, p, buf.as_mut_ptr().cast(), short);
                        if s2 == OK {
                            buf.truncate(size);
                            self.blobs.push(buf);
                            if self.blobs.len() > 8 {
                                self.blobs.remove(0);
                            }
                        }
                        self.check(s2, before, k, "fmi2SerializeFMUstate");
                    }
                    s
                }
                32 | 33 => {
                    let mut bytes = match self.blobs.len() {
                        0 => Vec::new(),
                        n => self.blobs[self.rng.usize(..n)].clone(),
                    };
                    match self.rng.u8(0..5) {
                        0 if !bytes.is_empty() => {
                            let i = self.rng.usize(..bytes.len());
                            bytes[i] ^= 1 << self.rng.u8(0..8);
                        }
                        1 => bytes.truncate(self.rng.usize(0..bytes.len() + 1)),
                        2 => {
                            bytes = (0..self.rng.usize(0..300))
                                .map(|_| self.rng.u8(..))
                                .collect()
                        }
                        _ => {}
                    }
                    let mut p = std::ptr::null_mut();
                    let s = (api.fmi2DeSerializeFMUstate)(
                        c,
                        bytes.as_ptr().cast(),
                        bytes.len(),
                        &mut p,
                    );
                    if s == OK {
                        self.live[k].states.push(p);
                    }
                    s
                }
                34 => {
                    let (u, kn) = (self.vrs(), self.vrs());
                    let seed: Vec<f64> = (0..kn.len()).map(|_| self.real()).collect();
                    let mut out = vec![0.0; u.len()];
                    let s = (api.fmi2GetDirectionalDerivative)(
                        c,
                        u.as_ptr(),
                        u.len(),
                        kn.as_ptr(),
                        kn.len(),
                        seed.as_ptr(),
                        out.as_mut_ptr(),
                    );
                    if s == OK {
                        let in_error = || (api.fmi2GetRealStatus)(c, 2, &mut 0.0) == ERROR;
                        assert!(
                            out.iter().all(|v| v.is_finite()) || in_error(),
                            "{}",
                            self.context()
                        );
                    }
                    s
                }
                35 => {
                    let kind = self.rng.i32(-1..5);
                    match self.rng.u8(0..5) {
                        0 => (api.fmi2GetStatus)(c, kind, &mut 0),
                        1 => (api.fmi2GetRealStatus)(c, kind, &mut 0.0),
                        2 => (api.fmi2GetIntegerStatus)(c, kind, &mut 0),
                        3 => (api.fmi2GetBooleanStatus)(c, kind, &mut 0),
                        _ => (api.fmi2GetStringStatus)(c, kind, &mut std::ptr::null()),
                    }
                }
                36 => {
                    let cats = [
                        c"logCalls",
                        c"logStatusError",
                        c"logStatusDiscard",
                        c"logStatusWarning",
                        c"bogus",
                    ];
                    let n = self.rng.usize(0..4);
                    let chosen: Vec<&std::ffi::CStr> =
                        (0..n).map(|_| cats[self.rng.usize(..cats.len())]).collect();
                    let ptrs: Vec<_> = chosen.iter().map(|c| c.as_ptr()).collect();
                    let on = self.rng.i32(0..2);
                    let s = (api.fmi2SetDebugLogging)(c, on, n, ptrs.as_ptr());
                    if s == OK {
                        let live = &mut self.live[k];
                        let named =
                            |name: &str| n == 0 || chosen.iter().any(|c| c.to_str() == Ok(name));
                        if named("logStatusError") {
                            live.errors_logged = on == 1;
                        }
                        if named("logStatusDiscard") {
                            live.discards_logged = on == 1;
                        }
                        if named("logStatusWarning") {
                            live.warnings_logged = on == 1;
                        }
                    }
                    s
                }
                37 => (api.fmi2CancelStep)(c),
                38 => (api.fmi2SetRealInputDerivatives)(
                    c,
                    [10u32].as_ptr(),
                    1,
                    [1].as_ptr(),
                    [0.0].as_ptr(),
                ),
                39 => (api.fmi2GetRealOutputDerivatives)(
                    c,
                    [11u32].as_ptr(),
                    1,
                    [1].as_ptr(),
                    [0.0].as_mut_ptr(),
                ),
                // Model Exchange (refused in every state of a Co-Simulation instance).
                40 => (api.fmi2EnterEventMode)(c),
                41 => (api.fmi2NewDiscreteStates)(c, &mut fmu_tests::EventInfo::default()),
                42 => (api.fmi2EnterContinuousTimeMode)(c),
                43 => (api.fmi2CompletedIntegratorStep)(c, self.rng.i32(0..2), &mut 0, &mut 0),
                44 => {
                    let t = self.real();
                    (api.fmi2SetTime)(c, t)
                }
                45 | 46 => {
                    let n = self.nx();
                    let x: Vec<f64> = (0..n)
                        .map(|_| {
                            if self.rng.u8(0..20) == 0 {
                                self.real()
                            } else {
                                self.rng.f64() - 0.5
                            }
                        })
                        .collect();
                    (api.fmi2SetContinuousStates)(c, x.as_ptr(), n)
                }
                47 => {
                    let n = self.rng.usize(0..3);
                    (api.fmi2GetEventIndicators)(c, vec![0.0; n].as_mut_ptr(), n)
                }
                _ => {
                    let n = self.nx();
                    let mut out = vec![0.0; n];
                    let s = match op {
                        48 => (api.fmi2GetContinuousStates)(c, out.as_mut_ptr(), n),
                        49 => (api.fmi2GetNominalsOfContinuousStates)(c, out.as_mut_ptr(), n),
                        _ => (api.fmi2GetDerivatives)(c, out.as_mut_ptr(), n),
                    };
                    if s == OK {
                        let in_error = || (api.fmi2GetRealStatus)(c, 2, &mut 0.0) == ERROR;
                        assert!(
                            out.iter().all(|v| v.is_finite()) || in_error(),
                            "{}: op {op} gave {out:?}",
                            self.context()
                        );
                    }
                    s
                }
            }
        };
        self.check(status, before, k, &format!("operation {op}"));
    }
}

impl Drop for Fuzzer<'_> {
    fn drop(&mut self) {
        // Free some of the remaining states explicitly; the others go with
        // their instances (fmi2FreeInstance frees them).
        for live in &mut self.live {
            for mut p in live.states.drain(..).step_by(2) {
                unsafe { (live.inst.api().fmi2FreeFMUstate)(live.inst.c, &mut p) };
            }
        }
    }
}

fn fuzz(lib: &Library, target: &Target) {
    let first = env("FUZZ_SEED", 1);
    let seeds = env("FUZZ_SEEDS", 4);
    let iterations = env("FUZZ_ITERATIONS", 3000);
    for seed in first..first + seeds {
        let mut f = Fuzzer {
            lib,
            target,
            rng: fastrand::Rng::with_seed(seed),
            live: Vec::new(),
            blobs: Vec::new(),
            seed,
            step: 0,
        };
        for _ in 0..iterations {
            f.one_call();
        }
    }
}

#[test]
fn random_call_sequences() {
    let lib = Library::load();
    fuzz(&lib, &Target::flexible_beam());
}

#[test]
fn random_call_sequences_on_a_model_with_events() {
    let lib = Library::load_model(&BOUNCING_BALL);
    let target = Target::bouncing_ball(&lib);
    fuzz(&lib, &target);
}
