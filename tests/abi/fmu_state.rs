//! FMU state through the C ABI: roll-back, serialization into another
//! instance, refusal of bad bytes and pointers; directional derivatives.

use flexible_beam::variables::*;
use fmu_tests::{Instance, Library, ERROR, OK};

/// Every output, in the order of `beam::Output::ALL`.
const OUTPUTS: [u32; beam::Output::ALL.len()] = outputs();
const H: f64 = 0.003;

/// Steps from step index `from` to `to` with a varying input, returning
/// every output, as a master that may roll back
/// (noSetFMUStatePriorToCurrentPoint = false).
fn run(inst: &Instance, from: u32, to: u32) -> Vec<f64> {
    let mut out = Vec::new();
    for k in from..to {
        let t = f64::from(k) * H;
        assert_eq!(
            inst.set_real(&[Var::TauIn.vr()], &[0.1 * (t * 2.0).cos()]),
            OK
        );
        assert_eq!(
            inst.do_step_keeping_states(t, H),
            OK,
            "{:?}",
            inst.last_log()
        );
        out.extend(inst.get_real(&OUTPUTS).1);
    }
    out
}

/// As [`run`], but with the communication points of a master that adds up
/// its time: t_k = t_{k-1} + H, so h = t_k − t_{k−1} jitters in the last bits
/// (fmpy computes its points as start + k · H, which jitters as well).
fn run_jittered(inst: &Instance, t0: f64, steps: u32) -> (f64, Vec<f64>) {
    let mut out = Vec::new();
    let mut t = t0;
    for k in 0..steps {
        let next = (t0 + f64::from(k + 1) * H) * (1.0 + 1e-15 * f64::from(k % 3));
        assert_eq!(
            inst.set_real(&[Var::TauIn.vr()], &[0.1 * (t * 2.0).cos()]),
            OK
        );
        assert_eq!(
            inst.do_step_keeping_states(t, next - t),
            OK,
            "{:?}",
            inst.last_log()
        );
        out.extend(inst.get_real(&OUTPUTS).1);
        t = next;
    }
    (t, out)
}

fn configured(
    lib: &Library,
    n_modes: i32,
    control: bool,
) -> (Instance<'_>, Box<fmu_tests::LogStore>) {
    let (inst, log) = lib.instantiate("state");
    assert_eq!(inst.set_integer(&[Var::NModes.vr()], &[n_modes]), OK);
    assert_eq!(
        inst.set_boolean(&[Var::ControlEnabled.vr()], &[i32::from(control)]),
        OK
    );
    assert_eq!(inst.set_real(&[Var::TipMass.vr()], &[0.2]), OK);
    assert_eq!(inst.initialize(), OK);
    (inst, log)
}

#[test]
fn roll_back_reproduces_the_continued_run_bit_for_bit() {
    let lib = Library::load();
    for control in [false, true] {
        let (inst, _log) = configured(&lib, 5, control);
        run(&inst, 0, 100);
        let (s, state) = inst.get_state();
        assert_eq!(s, OK);
        let first = run(&inst, 100, 300);
        assert_eq!(inst.set_state(state.ptr), OK);
        let again = run(&inst, 100, 300);
        assert_eq!(first, again, "control {control}");
        // A second roll-back, after overwriting the state in place.
        let mut ptr = state.ptr;
        assert_eq!(
            unsafe { (inst.api().fmi2GetFMUstate)(inst.c, &mut ptr) },
            OK
        );
        assert_eq!(ptr, state.ptr, "an existing state is overwritten in place");
        let third = run(&inst, 300, 350);
        assert_eq!(inst.set_state(state.ptr), OK);
        assert_eq!(third, run(&inst, 300, 350));
    }
}

#[test]
fn a_serialized_state_continues_identically_in_a_fresh_instance() {
    let lib = Library::load();
    let (a, _la) = configured(&lib, 6, true);
    run(&a, 0, 150);
    let (_, state) = a.get_state();
    let bytes = a.serialize(state.ptr).unwrap();
    let continued = run(&a, 150, 400);

    // A fresh instance with default parameters, never initialized.
    let (b, _lb) = lib.instantiate("fresh");
    let (s, restored) = b.deserialize(&bytes);
    assert_eq!(s, OK, "{:?}", b.last_log());
    assert_eq!(b.set_state(restored.ptr), OK);
    assert_eq!(
        b.get_integer(&[Var::NModes.vr()]),
        (OK, vec![6]),
        "parameters travel with the state"
    );
    assert_eq!(run(&b, 150, 400), continued);
    // The serialized form is a function of the state alone.
    let (_, again) = b.deserialize(&bytes);
    assert_eq!(b.serialize(again.ptr).unwrap(), bytes);
}

#[test]
fn the_state_machine_mode_travels_with_the_state() {
    let lib = Library::load();
    let (inst, log) = lib.instantiate("mode");
    unsafe {
        assert_eq!(
            (inst.api().fmi2SetupExperiment)(inst.c, 0, 0.0, 0.0, 0, 0.0),
            OK
        );
        assert_eq!((inst.api().fmi2EnterInitializationMode)(inst.c), OK);
    }
    let (_, in_init) = inst.get_state();
    unsafe { assert_eq!((inst.api().fmi2ExitInitializationMode)(inst.c), OK) };
    assert_eq!(inst.do_step(0.0, 0.1), OK);
    assert_eq!(inst.set_state(in_init.ptr), OK);
    // Back in initialization mode: a parameter can be set again, stepping cannot.
    assert_eq!(inst.set_real(&[Var::L.vr()], &[4.0]), OK);
    assert_eq!(inst.do_step(0.0, 0.1), ERROR);
    assert!(log.last().unwrap().message.contains("initializationMode"));
}

#[test]
fn bad_bytes_are_refused_with_a_reason() {
    let lib = Library::load();
    let (inst, log) = configured(&lib, 3, false);
    run(&inst, 0, 10);
    let (_, state) = inst.get_state();
    let bytes = inst.serialize(state.ptr).unwrap();
    let refused = |b: &[u8], why: &str| {
        let (s, st) = inst.deserialize(b);
        assert_eq!(s, ERROR);
        assert!(st.ptr.is_null());
        let m = log.last().unwrap().message;
        assert!(
            m.contains("fmi2DeSerializeFMUstate") && m.contains(why),
            "{m}"
        );
    };
    // Every truncation.
    for len in 0..bytes.len() {
        let (s, st) = inst.deserialize(&bytes[..len]);
        assert_eq!(s, ERROR, "truncated to {len}");
        assert!(st.ptr.is_null());
    }
    // Every single-bit corruption is caught by the checksum (CRC-32 detects all).
    for i in 0..bytes.len() {
        for bit in [0u8, 3, 7] {
            let mut b = bytes.clone();
            b[i] ^= 1 << bit;
            let (s, _) = inst.deserialize(&b);
            assert_eq!(s, ERROR, "byte {i} bit {bit}");
        }
    }
    refused(&bytes[..bytes.len() - 1], "checksum");
    // Well-formed bytes of another version or another FMU: re-checksummed, still refused.
    let resealed = |mut b: Vec<u8>| {
        let n = b.len() - 4;
        let crc = crc32fast::hash(&b[..n]);
        b[n..].copy_from_slice(&crc.to_le_bytes());
        b
    };
    let mut v4 = bytes.clone();
    v4[8..12].copy_from_slice(&4u32.to_le_bytes());
    refused(&resealed(v4), "format version 4");
    let mut other = bytes.clone();
    other[17] ^= 0x01; // a character of the GUID
    refused(&resealed(other), "not of this FMU");
    // A value of the wrong type (n_modes stored as a Float64).
    let guid_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    // Header, interface, mode, three times, the stop time, the termination
    // flag, the next time event, the event indicator (stick_slip), the
    // value count.
    let mut at = 16 + guid_len + 1 + 1 + 24 + 9 + 1 + 9 + (4 + 8) + 4;
    // Each value: a tag (0 none, else 1 + the type's index in ScalarType's
    // order: Float64 is 1, Int32 7) and 8 bytes (no String or Binary here).
    for _ in 0..Var::NModes.vr() {
        at += if bytes[at] == 0 { 1 } else { 9 };
    }
    assert_eq!(bytes[at], 7, "n_modes is an Int32");
    let mut wrong = bytes.clone();
    wrong[at] = 1;
    refused(&resealed(wrong), "n_modes");
    refused(b"not a state at all", "not a serialized FMU state");
    // A buffer that is too small for fmi2SerializeFMUstate.
    let mut small = vec![0u8; 8];
    assert_eq!(
        unsafe {
            (inst.api().fmi2SerializeFMUstate)(inst.c, state.ptr, small.as_mut_ptr().cast(), 8)
        },
        ERROR
    );
    assert!(log.last().unwrap().message.contains("needs"));
    // The instance was not touched by any of it.
    run(&inst, 10, 20);
}

#[test]
fn bad_state_pointers_are_refused() {
    let lib = Library::load();
    let (inst, log) = configured(&lib, 2, false);
    assert_eq!(inst.set_state(std::ptr::null_mut()), ERROR);
    // Memory that is not a state (zeroed, large enough to read the header).
    let mut fake = vec![0u64; 64];
    assert_eq!(inst.set_state(fake.as_mut_ptr().cast()), ERROR);
    assert!(log.last().unwrap().message.contains("not an FMU state"));
    unsafe {
        assert_eq!(
            (inst.api().fmi2GetFMUstate)(inst.c, std::ptr::null_mut()),
            ERROR
        );
        let mut null = std::ptr::null_mut();
        assert_eq!(
            (inst.api().fmi2FreeFMUstate)(inst.c, &mut null),
            OK,
            "freeing NULL is a no-op"
        );
        let mut foreign: *mut std::ffi::c_void = fake.as_mut_ptr().cast();
        assert_eq!(
            (inst.api().fmi2GetFMUstate)(inst.c, &mut foreign),
            ERROR,
            "not overwritten"
        );
        let (_, mut st) = inst.get_state();
        assert_eq!((inst.api().fmi2FreeFMUstate)(inst.c, &mut st.ptr), OK);
        assert!(st.ptr.is_null(), "freed and set to NULL");
    }
}

#[test]
fn a_state_restarts_an_instance_in_the_error_state() {
    // FMI 2.0 section 2.1.3: after fmi2Error "it can be tried to restart the
    // simulation from a formerly stored FMU state by calling fmi2SetFMUstate".
    let lib = Library::load();
    let (good, _l) = configured(&lib, 2, false);
    run(&good, 0, 50);
    let (_, state) = good.get_state();
    let bytes = good.serialize(state.ptr).unwrap();
    let continued = run(&good, 50, 100);
    let (bad, log) = lib.instantiate("bad");
    assert_eq!(bad.set_real(&[Var::L.vr()], &[-1.0]), OK);
    assert_eq!(bad.initialize(), ERROR);
    let (s, restored) = bad.deserialize(&bytes);
    assert_eq!(s, OK, "{:?}", log.last());
    assert_eq!(bad.set_state(restored.ptr), OK, "{:?}", log.last());
    assert_eq!(run(&bad, 50, 100), continued);
}

#[test]
fn a_deserialized_state_continues_bit_identically_under_jittered_steps() {
    // A master's h jitters in the last bits; the FMU reuses a cached
    // transition for an h within rounding of a cached one, so which
    // transitions are cached decides the last bits of the result. They
    // travel with the state.
    let lib = Library::load();
    for control in [false, true] {
        let (a, _la) = configured(&lib, 6, control);
        let (t, _) = run_jittered(&a, 0.0, 200);
        let (_, state) = a.get_state();
        let bytes = a.serialize(state.ptr).unwrap();
        let (_, continued) = run_jittered(&a, t, 300);
        let (b, lb) = lib.instantiate("fresh");
        let (s, restored) = b.deserialize(&bytes);
        assert_eq!(s, OK, "{:?}", lb.last());
        assert_eq!(b.set_state(restored.ptr), OK);
        assert_eq!(run_jittered(&b, t, 300).1, continued, "control {control}");
        // And in place, after other step sizes have displaced the cache.
        let mut t_other = t + 300.0 * H;
        for h in [0.01, 0.02, 0.05, 0.07, 0.11] {
            assert_eq!(a.do_step_keeping_states(t_other, h), OK);
            t_other += h;
        }
        assert_eq!(a.set_state(state.ptr), OK);
        let (mut t_other, again) = run_jittered(&a, t, 300);
        assert_eq!(again, continued);
        // Deserialized into the instance that made it (same parameters: the
        // model is cloned rather than rebuilt, the cached transitions kept or
        // recomputed), after the cache has been displaced again.
        for h in [0.013, 0.017, 0.019, 0.023, 0.029] {
            assert_eq!(a.do_step_keeping_states(t_other, h), OK);
            t_other += h;
        }
        let (s, again) = a.deserialize(&bytes);
        assert_eq!(s, OK);
        assert_eq!(a.set_state(again.ptr), OK);
        assert_eq!(run_jittered(&a, t, 300).1, continued);
    }
}

#[test]
fn a_state_belongs_to_the_instance_that_made_it() {
    let lib = Library::load();
    let (a, _la) = configured(&lib, 2, false);
    let (b, lb) = configured(&lib, 2, false);
    let (s, state) = a.get_state();
    assert_eq!(s, OK);
    assert_eq!(b.set_state(state.ptr), ERROR);
    assert!(lb
        .last()
        .unwrap()
        .message
        .contains("not an FMU state of this instance"));
    assert!(b.serialize(state.ptr).is_err());
    let mut ptr = state.ptr;
    assert_eq!(unsafe { (b.api().fmi2FreeFMUstate)(b.c, &mut ptr) }, ERROR);
    assert_eq!(ptr, state.ptr, "not freed by b");
    // States left unfreed are freed with their instance (tests/valgrind.sh
    // runs the cycles that check it).
    let mut leftover = std::ptr::null_mut();
    assert_eq!(unsafe { (a.api().fmi2GetFMUstate)(a.c, &mut leftover) }, OK);
    assert!(!leftover.is_null());
}

#[test]
fn directional_derivatives_are_the_exact_feedthrough() {
    let lib = Library::load();
    for control in [false, true] {
        let (inst, log) = configured(&lib, 4, control);
        run(&inst, 0, 20);
        let (s, d) = inst.directional_derivative(&OUTPUTS, &[Var::TauIn.vr()], &[1.0]);
        assert_eq!(s, OK);
        // tau = tau_in − K x: ∂tau/∂tau_in = 1; the moments (force
        // summation: the beam's inertial loads) see the torque through
        // wᵀ M⁻¹ e_θ (their feedthrough in the model core; the root
        // moment's is 1 without hub inertia); the tip acceleration does
        // too, but the accelerometer's reading sees it through its filter
        // only; every position and rate responds only through the state,
        // so their partials at a communication point are 0.
        let core = beam::BeamSystem::new(&beam::Parameters {
            n_modes: 4,
            tip_mass: 0.2,
            control_enabled: control,
            ..beam::Parameters::RECOMMENDED
        })
        .unwrap();
        let feedthrough = |o: beam::Output| core.system().d[o.index()];
        let accel = feedthrough(beam::Output::TipAcceleration);
        assert!(accel > 0.0);
        assert!((feedthrough(beam::Output::RootMoment) - 1.0).abs() < 1e-14);
        let mut want = vec![0.0; OUTPUTS.len()];
        for o in [
            beam::Output::Tau,
            beam::Output::RootMoment,
            beam::Output::GaugeMoment,
        ] {
            want[o.index()] = feedthrough(o);
        }
        assert_eq!(d, want);
        let (_, d2) = inst.directional_derivative(&[Var::Tau.vr()], &[Var::TauIn.vr()], &[2.5]);
        assert_eq!(d2, vec![2.5]);
        // It agrees with a finite difference of the output itself.
        let (_, y0) = inst.get_real(&OUTPUTS);
        // run() left tau_in at its value for the last step, k = 19.
        assert_eq!(
            inst.set_real(&[Var::TauIn.vr()], &[0.1 * (19.0 * H * 2.0).cos() + 1e-3]),
            OK
        );
        let (_, y1) = inst.get_real(&OUTPUTS);
        for (i, di) in d.iter().enumerate() {
            assert!(((y1[i] - y0[i]) / 1e-3 - di).abs() < 1e-9, "output {i}");
        }
        for (unknown, known, seed, why) in [
            (
                vec![Var::L.vr()],
                vec![Var::TauIn.vr()],
                vec![1.0],
                "L (value reference 0) cannot be unknown",
            ),
            (
                vec![Var::TipPosition.vr()],
                vec![Var::L.vr()],
                vec![1.0],
                "L (value reference 0) cannot be known",
            ),
            (
                vec![Var::TipPosition.vr()],
                vec![Var::TauIn.vr()],
                vec![f64::NAN],
                "not finite",
            ),
            (
                vec![999],
                vec![Var::TauIn.vr()],
                vec![1.0],
                "unknown value reference 999",
            ),
        ] {
            assert_eq!(
                inst.directional_derivative(&unknown, &known, &seed).0,
                ERROR
            );
            let m = log.last().unwrap().message;
            assert!(m.contains(why), "{m}");
        }
    }
}
