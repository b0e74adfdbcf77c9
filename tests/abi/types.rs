//! Every variable type through the C ABI, on the Reference-FMUs'
//! Feedthrough written with fmi-export (each output is its input): FMI 2.0's
//! fmi2GetString/fmi2SetString (section 2.1.7: the strings stay valid until
//! the next call; NULL and non-UTF-8 refused) and its refusal of the types
//! it does not have; FMI 3.0's getters and setters of Float32, Int8 to
//! UInt64, Boolean, String and Binary (section 2.2.6), Enumerations through
//! Int64 with their items only; a value that does not fit its type is
//! refused; strings and binaries travel in serialized FMU states.

use std::ffi::{c_char, CStr, CString};

use fmu_tests::harness3::{Instance3, Kind, Library3};
use fmu_tests::{Library, ERROR, FEEDTHROUGH, OK};

#[test]
fn fmi2_strings_are_set_read_and_kept_valid_until_the_next_call() {
    let lib = Library::load_model(&FEEDTHROUGH);
    let (inst, log) = lib.instantiate("strings");
    let (input, output) = ([lib.vr("String_input")], [lib.vr("String_output")]);
    assert_eq!(inst.initialize(), OK);
    let get = |vr: &[u32]| -> (i32, Vec<String>) {
        let mut out = vec![std::ptr::null::<c_char>(); vr.len()];
        // SAFETY: arrays of their sizes; the strings are read before the next call.
        unsafe {
            let s = (inst.api().fmi2GetString)(inst.c, vr.as_ptr(), vr.len(), out.as_mut_ptr());
            let texts = out
                .iter()
                .map(|&p| {
                    if p.is_null() {
                        String::new()
                    } else {
                        CStr::from_ptr(p).to_string_lossy().into_owned()
                    }
                })
                .collect();
            (s, texts)
        }
    };
    assert_eq!(
        get(&output),
        (OK, vec!["Set me!".to_owned()]),
        "the start value, through"
    );
    let text = CString::new("grüße, 世界").unwrap();
    // SAFETY: arrays of their sizes, NUL-terminated strings.
    unsafe {
        assert_eq!(
            (inst.api().fmi2SetString)(inst.c, input.as_ptr(), 1, &text.as_ptr()),
            OK
        );
    }
    assert_eq!(
        get(&[input[0], output[0]]),
        (OK, vec![text.to_str().unwrap().to_owned(); 2])
    );
    // SAFETY: as above; a NULL string and invalid UTF-8 are refused.
    unsafe {
        let null = std::ptr::null::<c_char>();
        assert_eq!(
            (inst.api().fmi2SetString)(inst.c, input.as_ptr(), 1, &null),
            ERROR
        );
        assert!(log.last().unwrap().message.contains("value[0] is NULL"));
        let bad = [0xffu8, 0xfe, 0];
        let p = bad.as_ptr() as *const c_char;
        assert_eq!(
            (inst.api().fmi2SetString)(inst.c, input.as_ptr(), 1, &p),
            ERROR
        );
        assert!(log.last().unwrap().message.contains("not UTF-8"));
    }
    // A String is not a Real, and FMI 2.0 has no Int8: refused, named.
    assert_eq!(inst.get_real(&input).0, ERROR);
    assert!(log
        .last()
        .unwrap()
        .message
        .contains("String_input of type String, not Real"));
    assert_eq!(inst.get_integer(&[lib.vr("Int8_input")]).0, ERROR);
    let m = log.last().unwrap().message;
    assert!(
        m.contains("Int8_input of type Int8, which FMI 2.0 does not have"),
        "{m}"
    );
    // The string travels in a serialized FMU state.
    let (_, state) = inst.get_state();
    let bytes = inst.serialize(state.ptr).unwrap();
    let (b, _lb) = lib.instantiate("restored");
    let (s, restored) = b.deserialize(&bytes);
    assert_eq!(s, OK);
    assert_eq!(b.set_state(restored.ptr), OK);
    let mut out = [std::ptr::null::<c_char>()];
    // SAFETY: arrays of their sizes.
    let back = unsafe {
        assert_eq!(
            (b.api().fmi2GetString)(b.c, output.as_ptr(), 1, out.as_mut_ptr()),
            OK
        );
        CStr::from_ptr(out[0]).to_str().unwrap().to_owned()
    };
    assert_eq!(back, text.to_str().unwrap());
}

macro_rules! round_trip {
    ($inst:expr, $lib:expr, $set:ident, $get:ident, $t:ty, $input:literal, $output:literal, $value:expr) => {{
        let (input, output) = ([$lib.vr($input)], [$lib.vr($output)]);
        let value: $t = $value;
        let mut back: [$t; 1] = [Default::default()];
        // SAFETY: arrays of their sizes.
        unsafe {
            assert_eq!(
                ($inst.api().$set)($inst.c, input.as_ptr(), 1, [value].as_ptr(), 1),
                OK,
                $input
            );
            assert_eq!(
                ($inst.api().$get)($inst.c, output.as_ptr(), 1, back.as_mut_ptr(), 1),
                OK,
                $output
            );
        }
        assert_eq!(back[0], value, $output);
    }};
}

#[test]
fn fmi3_every_type_goes_through() {
    let lib = Library3::load(&FEEDTHROUGH);
    let (inst, log) = lib.instantiate(Kind::CoSimulation);
    assert_eq!(inst.initialize(), OK);
    round_trip!(
        inst,
        lib,
        fmi3SetFloat32,
        fmi3GetFloat32,
        f32,
        "Float32_continuous_input",
        "Float32_continuous_output",
        1.5e-7
    );
    round_trip!(
        inst,
        lib,
        fmi3SetFloat64,
        fmi3GetFloat64,
        f64,
        "Float64_continuous_input",
        "Float64_continuous_output",
        -2.25
    );
    round_trip!(
        inst,
        lib,
        fmi3SetInt8,
        fmi3GetInt8,
        i8,
        "Int8_input",
        "Int8_output",
        i8::MIN
    );
    round_trip!(
        inst,
        lib,
        fmi3SetUInt8,
        fmi3GetUInt8,
        u8,
        "UInt8_input",
        "UInt8_output",
        u8::MAX
    );
    round_trip!(
        inst,
        lib,
        fmi3SetInt16,
        fmi3GetInt16,
        i16,
        "Int16_input",
        "Int16_output",
        -12345
    );
    round_trip!(
        inst,
        lib,
        fmi3SetUInt16,
        fmi3GetUInt16,
        u16,
        "UInt16_input",
        "UInt16_output",
        65535
    );
    round_trip!(
        inst,
        lib,
        fmi3SetInt32,
        fmi3GetInt32,
        i32,
        "Int32_input",
        "Int32_output",
        i32::MIN
    );
    round_trip!(
        inst,
        lib,
        fmi3SetUInt32,
        fmi3GetUInt32,
        u32,
        "UInt32_input",
        "UInt32_output",
        u32::MAX
    );
    round_trip!(
        inst,
        lib,
        fmi3SetInt64,
        fmi3GetInt64,
        i64,
        "Int64_input",
        "Int64_output",
        i64::MIN + 1
    );
    round_trip!(
        inst,
        lib,
        fmi3SetUInt64,
        fmi3GetUInt64,
        u64,
        "UInt64_input",
        "UInt64_output",
        u64::MAX
    );
    round_trip!(
        inst,
        lib,
        fmi3SetInt64,
        fmi3GetInt64,
        i64,
        "Enumeration_input",
        "Enumeration_output",
        2
    );
    let (bin_in, bin_out) = ([lib.vr("Binary_input")], [lib.vr("Binary_output")]);
    let bytes: Vec<u8> = (0..=255).collect();
    // SAFETY: arrays of their sizes; the returned bytes are read before the next call.
    unsafe {
        assert_eq!(binary(&inst, bin_out[0]), b"foo", "the start value");
        assert_eq!(
            (inst.api().fmi3SetBinary)(
                inst.c,
                bin_in.as_ptr(),
                1,
                [bytes.len()].as_ptr(),
                [bytes.as_ptr()].as_ptr(),
                1
            ),
            OK
        );
        assert_eq!(binary(&inst, bin_out[0]), bytes);
        let (s_in, s_out) = ([lib.vr("String_input")], [lib.vr("String_output")]);
        let text = CString::new("Résultat").unwrap();
        assert_eq!(
            (inst.api().fmi3SetString)(inst.c, s_in.as_ptr(), 1, &text.as_ptr(), 1),
            OK
        );
        let mut out = [std::ptr::null::<c_char>()];
        assert_eq!(
            (inst.api().fmi3GetString)(inst.c, s_out.as_ptr(), 1, out.as_mut_ptr(), 1),
            OK
        );
        assert_eq!(CStr::from_ptr(out[0]), text.as_c_str());
        // A Boolean byte other than 0 or 1.
        let b = [lib.vr("Boolean_input")];
        assert_eq!(
            (inst.api().fmi3SetBoolean)(inst.c, b.as_ptr(), 1, [2u8].as_ptr(), 1),
            ERROR
        );
    }
    assert!(
        log.contains("byte 2 is not fmi3True"),
        "{:?}",
        log.records()
    );
    // Everything above travels in a serialized FMU state: a fresh instance
    // restored from it reads the same binary.
    let (inst, _log2) = lib.instantiate(Kind::CoSimulation);
    assert_eq!(inst.initialize(), OK);
    // SAFETY: arrays of their sizes.
    unsafe {
        assert_eq!(
            (inst.api().fmi3SetBinary)(
                inst.c,
                bin_in.as_ptr(),
                1,
                [3].as_ptr(),
                [b"xyz".as_ptr()].as_ptr(),
                1
            ),
            OK
        );
    }
    let bytes = inst.serialized();
    let (fresh, _log3) = lib.instantiate(Kind::CoSimulation);
    let mut state = std::ptr::null_mut();
    // SAFETY: a live instance, its own state.
    unsafe {
        assert_eq!(
            (fresh.api().fmi3DeserializeFMUState)(fresh.c, bytes.as_ptr(), bytes.len(), &mut state),
            OK
        );
        assert_eq!((fresh.api().fmi3SetFMUState)(fresh.c, state), OK);
        assert_eq!(binary(&fresh, bin_out[0]), b"xyz");
        assert_eq!((fresh.api().fmi3FreeFMUState)(fresh.c, &mut state), OK);
    }
}

#[test]
fn fmi3_a_value_that_does_not_fit_or_is_of_another_type_is_refused() {
    let lib = Library3::load(&FEEDTHROUGH);
    let e = [lib.vr("Enumeration_input")];
    let refused = |set: &dyn Fn(&fmu_tests::harness3::Instance3<'_>) -> i32, why: &str| {
        let (inst, log) = lib.instantiate(Kind::CoSimulation);
        assert_eq!(inst.initialize(), OK);
        assert_eq!(set(&inst), ERROR, "{why}");
        assert!(log.contains(why), "{why}: {:?}", log.records());
    };
    // SAFETY (each closure): arrays of their sizes.
    refused(
        &|i| unsafe { (i.api().fmi3SetInt64)(i.c, e.as_ptr(), 1, [3i64].as_ptr(), 1) },
        "3 is not an item of Option",
    );
    refused(
        &|i| unsafe { (i.api().fmi3SetInt64)(i.c, e.as_ptr(), 1, [1i64 << 40].as_ptr(), 1) },
        "outside the items' range",
    );
    let i8_input = [lib.vr("Int8_input")];
    refused(
        &|i| unsafe { (i.api().fmi3SetInt16)(i.c, i8_input.as_ptr(), 1, [1i16].as_ptr(), 1) },
        "Int8_input of type Int8, not Int16",
    );
    let f32_input = [lib.vr("Float32_continuous_input")];
    refused(
        &|i| unsafe {
            (i.api().fmi3SetFloat32)(i.c, f32_input.as_ptr(), 1, [f32::NAN].as_ptr(), 1)
        },
        "NaN is invalid",
    );
    // The fixed parameter is not tunable: refused in Step Mode; the tunable one is not.
    let (fixed, tunable) = (
        [lib.vr("Float64_fixed_parameter")],
        [lib.vr("Float64_tunable_parameter")],
    );
    let (inst, log) = lib.instantiate(Kind::CoSimulation);
    assert_eq!(inst.initialize(), OK);
    assert_eq!(inst.set_f64(&tunable, &[3.5]), OK);
    assert_eq!(inst.get_f64(&tunable, 1), (OK, vec![3.5]));
    assert_eq!(inst.set_f64(&fixed, &[3.5]), ERROR);
    assert!(
        log.contains("cannot be set in state Step Mode"),
        "{:?}",
        log.records()
    );
}

/// The Binary variable `vr` of `inst`, read with fmi3GetBinary (which must
/// return fmi3OK) and copied before the next call.
fn binary(inst: &Instance3, vr: u32) -> Vec<u8> {
    let mut sizes = [0usize];
    let mut values = [std::ptr::null::<u8>()];
    // SAFETY: arrays of one element, as nValueReferences and nValues say;
    // the bytes are valid until the next call on the instance.
    unsafe {
        assert_eq!(
            (inst.api().fmi3GetBinary)(
                inst.c,
                [vr].as_ptr(),
                1,
                sizes.as_mut_ptr(),
                values.as_mut_ptr(),
                1
            ),
            OK
        );
        std::slice::from_raw_parts(values[0], sizes[0]).to_vec()
    }
}
