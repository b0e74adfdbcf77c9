//! FMU state through the C ABI: roll-back, serialization into another
//! instance, refusal of bad bytes and pointers; directional derivatives.

use flexible_beam::variables::*;
use fmu_tests::{Instance, Library, ERROR, OK};

const OUTPUTS: [u32; 6] = [11, 12, 13, 14, 15, 16];
const H: f64 = 0.003;

/// Steps from step index `from` to `to` with a varying input, returning every output.
fn run(inst: &Instance, from: u32, to: u32) -> Vec<f64> {
    let mut out = Vec::new();
    for k in from..to {
        let t = f64::from(k) * H;
        assert_eq!(inst.set_real(&[TAU_IN], &[0.1 * (t * 2.0).cos()]), OK);
        assert_eq!(inst.do_step(t, H), OK, "{:?}", inst.last_log());
        out.extend(inst.get_real(&OUTPUTS).1);
    }
    out
}

fn configured(
    lib: &Library,
    n_modes: i32,
    control: bool,
) -> (Instance<'_>, Box<fmu_tests::LogStore>) {
    let (inst, log) = lib.instantiate("state");
    assert_eq!(inst.set_integer(&[N_MODES], &[n_modes]), OK);
    assert_eq!(
        inst.set_boolean(&[CONTROL_ENABLED], &[i32::from(control)]),
        OK
    );
    assert_eq!(inst.set_real(&[TIP_MASS], &[0.2]), OK);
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
        b.get_integer(&[N_MODES]),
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
    assert_eq!(inst.set_real(&[L], &[4.0]), OK);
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
    let mut v2 = bytes.clone();
    v2[8..12].copy_from_slice(&2u32.to_le_bytes());
    refused(&resealed(v2), "format version 2");
    let mut other = bytes.clone();
    other[17] ^= 0x01; // a character of the GUID
    refused(&resealed(other), "not of this FMU");
    // A value of the wrong kind (n_modes stored as Real).
    let guid_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let values_at = 16 + guid_len + 1 + 24 + 4;
    let mut wrong = bytes.clone();
    wrong[values_at + 9 * N_MODES as usize] = 1;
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
fn a_state_cannot_be_restored_into_an_instance_in_error() {
    let lib = Library::load();
    let (good, _l) = configured(&lib, 2, false);
    let (_, state) = good.get_state();
    let bytes = good.serialize(state.ptr).unwrap();
    let (bad, log) = lib.instantiate("bad");
    assert_eq!(bad.set_real(&[L], &[-1.0]), OK);
    assert_eq!(bad.initialize(), ERROR);
    let (s, restored) = bad.deserialize(&bytes);
    assert_eq!(s, OK, "deserializing does not touch the instance");
    assert_eq!(bad.set_state(restored.ptr), ERROR);
    assert!(log.last().unwrap().message.contains("state error"));
}

#[test]
fn directional_derivatives_are_the_exact_feedthrough() {
    let lib = Library::load();
    for control in [false, true] {
        let (inst, log) = configured(&lib, 4, control);
        run(&inst, 0, 20);
        let (s, d) = inst.directional_derivative(&OUTPUTS, &[TAU_IN], &[1.0]);
        assert_eq!(s, OK);
        // tau = tau_in − K x: ∂tau/∂tau_in = 1; every position and rate responds
        // only through the state, so its partial at a communication point is 0.
        assert_eq!(d, vec![0.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
        let (_, d2) = inst.directional_derivative(&[FIRST_OUTPUT + 4], &[TAU_IN], &[2.5]);
        assert_eq!(d2, vec![2.5]);
        // It agrees with a finite difference of the output itself.
        let (_, y0) = inst.get_real(&OUTPUTS);
        // run() left tau_in at its value for the last step, k = 19.
        assert_eq!(
            inst.set_real(&[TAU_IN], &[0.1 * (19.0 * H * 2.0).cos() + 1e-3]),
            OK
        );
        let (_, y1) = inst.get_real(&OUTPUTS);
        for (i, di) in d.iter().enumerate() {
            assert!(((y1[i] - y0[i]) / 1e-3 - di).abs() < 1e-9, "output {i}");
        }
        for (unknown, known, seed, why) in [
            (
                vec![L],
                vec![TAU_IN],
                vec![1.0],
                "L (value reference 0) cannot be unknown",
            ),
            (
                vec![FIRST_OUTPUT],
                vec![L],
                vec![1.0],
                "L (value reference 0) cannot be known",
            ),
            (
                vec![FIRST_OUTPUT],
                vec![TAU_IN],
                vec![f64::NAN],
                "not finite",
            ),
            (
                vec![999],
                vec![TAU_IN],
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
