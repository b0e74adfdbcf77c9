//! Random call sequences with random arguments against the C ABI, from a
//! seeded generator (FUZZ_SEED, FUZZ_ITERATIONS). Pointers are NULL or valid
//! (a freed pointer cannot be passed without undefined behaviour in the
//! caller); everything else is arbitrary: value references, values (NaN,
//! infinities, extremes), array lengths, step sizes, communication points,
//! log categories, and serialized states mutated or made up.
//!
//! Checked after every call: the status is fmi2OK or fmi2Error, an fmi2Error
//! on a live instance logged a message, and every value an accepted getter
//! returns is finite. Under tests/valgrind.sh it also runs with memcheck.

use std::ffi::{c_int, c_void};

use fmu_tests::{Instance, Library, LogStore, CO_SIMULATION, ERROR, OK};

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

struct Fuzzer<'a> {
    lib: &'a Library,
    rng: fastrand::Rng,
    live: Vec<(Instance<'a>, Box<LogStore>, f64)>,
    states: Vec<*mut c_void>,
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
        match self.rng.u8(0..10) {
            0 => self.rng.u32(..),
            1 => self.rng.u32(19..64),
            _ => self.rng.u32(0..19),
        }
    }

    fn vrs(&mut self) -> Vec<u32> {
        let n = self.rng.usize(0..5);
        (0..n).map(|_| self.vr()).collect()
    }

    fn context(&self) -> String {
        format!("seed {} call {}", self.seed, self.step)
    }

    /// Checks a status returned by a call on `inst` (index into `live`).
    fn check(&self, status: c_int, logged_before: usize, inst: usize, what: &str) {
        assert!(
            status == OK || status == ERROR,
            "{}: {what} returned {status}",
            self.context()
        );
        if status == ERROR {
            let log = &self.live[inst].1;
            assert!(
                log.records().len() > logged_before,
                "{}: {what} refused without a message",
                self.context()
            );
        }
    }

    fn instantiate(&mut self) {
        if self.live.len() >= 4 {
            return;
        }
        let guid = flexible_beam::variables::info().guid();
        let (name, ty, g) = match self.rng.u8(0..10) {
            0 => (None, CO_SIMULATION, Some(guid.as_str())),
            1 => (Some("x"), 0, Some(guid.as_str())),
            2 => (Some("x"), CO_SIMULATION, Some("{bad}")),
            3 => (Some("x"), CO_SIMULATION, None),
            _ => (Some("fuzz"), CO_SIMULATION, Some(guid.as_str())),
        };
        let (inst, log) = self.lib.instantiate_with(name, ty, g);
        match inst {
            Some(i) => self.live.push((i, log, 0.0)),
            None => assert!(
                log.last().is_some(),
                "{}: a refused instantiation is logged",
                self.context()
            ),
        }
    }

    fn one_call(&mut self) {
        self.step += 1;
        let op = self.rng.u8(0..40);
        if op == 0 || self.live.is_empty() {
            return self.instantiate();
        }
        if op == 1 {
            let i = self.rng.usize(..self.live.len());
            self.live.swap_remove(i); // fmi2FreeInstance on drop
            return;
        }
        let k = self.rng.usize(..self.live.len());
        let before = self.live[k].1.records().len();
        let c = self.live[k].0.c;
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
                        // refused when it takes effect); computed values must be finite.
                        let computed = flexible_beam::variables::FIRST_OUTPUT
                            ..=flexible_beam::variables::FIRST_OMEGA + 1;
                        for (vr, v) in vrs.iter().zip(&out) {
                            assert!(
                                !computed.contains(vr) || v.is_finite(),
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
                        self.live[k].2
                    };
                    let h = match self.rng.u8(0..10) {
                        0 => self.real(),
                        1 => 0.1,
                        _ => 0.003,
                    };
                    let s = (api.fmi2DoStep)(c, t, h, 0);
                    if s == OK {
                        self.live[k].2 = t + h;
                    }
                    s
                }
                25 => (api.fmi2Terminate)(c),
                26 => {
                    self.live[k].2 = 0.0;
                    (api.fmi2Reset)(c)
                }
                27 => {
                    let mut p = std::ptr::null_mut();
                    let s = (api.fmi2GetFMUstate)(c, &mut p);
                    if s == OK {
                        self.states.push(p);
                    }
                    s
                }
                28 => match self.states.len() {
                    0 => (api.fmi2SetFMUstate)(c, std::ptr::null_mut()),
                    n => {
                        let s = (api.fmi2SetFMUstate)(c, self.states[self.rng.usize(..n)]);
                        if s == OK {
                            // The restored time is unknown here; the fuzzer
                            // learns it from fmi2GetRealStatus when it can.
                            let mut t = 0.0;
                            if (api.fmi2GetRealStatus)(c, 2, &mut t) == OK {
                                self.live[k].2 = t;
                            }
                        }
                        s
                    }
                },
                29 => {
                    if self.states.is_empty() {
                        let mut p = std::ptr::null_mut();
                        (api.fmi2FreeFMUstate)(c, &mut p)
                    } else {
                        let i = self.rng.usize(..self.states.len());
                        let mut p = self.states[i];
                        let s = (api.fmi2FreeFMUstate)(c, &mut p);
                        if s == OK {
                            assert!(p.is_null());
                            self.states.swap_remove(i);
                        }
                        s
                    }
                }
                30 | 31 => {
                    let p = if self.states.is_empty() {
                        std::ptr::null_mut()
                    } else {
                        self.states[self.rng.usize(..self.states.len())]
                    };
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
                        self.states.push(p);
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
                        assert!(out.iter().all(|v| v.is_finite()), "{}", self.context());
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
                        c"logCalls".as_ptr(),
                        c"logStatusError".as_ptr(),
                        c"bogus".as_ptr(),
                    ];
                    let n = self.rng.usize(0..4);
                    let chosen: Vec<_> = (0..n).map(|_| cats[self.rng.usize(..3)]).collect();
                    (api.fmi2SetDebugLogging)(c, self.rng.i32(0..2), n, chosen.as_ptr())
                }
                37 => (api.fmi2CancelStep)(c),
                38 => (api.fmi2SetRealInputDerivatives)(
                    c,
                    [10u32].as_ptr(),
                    1,
                    [1].as_ptr(),
                    [0.0].as_ptr(),
                ),
                _ => (api.fmi2GetRealOutputDerivatives)(
                    c,
                    [11u32].as_ptr(),
                    1,
                    [1].as_ptr(),
                    [0.0].as_mut_ptr(),
                ),
            }
        };
        self.check(status, before, k, &format!("operation {op}"));
    }
}

impl Drop for Fuzzer<'_> {
    fn drop(&mut self) {
        // Free the remaining states through a live instance (or a fresh one).
        if self.live.is_empty() {
            let (i, l) = self.lib.instantiate("cleanup");
            self.live.push((i, l, 0.0));
        }
        let inst = &self.live[0].0;
        for mut p in self.states.drain(..) {
            unsafe { (inst.api().fmi2FreeFMUstate)(inst.c, &mut p) };
        }
    }
}

#[test]
fn random_call_sequences() {
    let lib = Library::load();
    let first = env("FUZZ_SEED", 1);
    let seeds = env("FUZZ_SEEDS", 4);
    let iterations = env("FUZZ_ITERATIONS", 3000);
    for seed in first..first + seeds {
        let mut f = Fuzzer {
            lib: &lib,
            rng: fastrand::Rng::with_seed(seed),
            live: Vec::new(),
            states: Vec::new(),
            blobs: Vec::new(),
            seed,
            step: 0,
        };
        for _ in 0..iterations {
            f.one_call();
        }
    }
}
