//! The FMI 3.0 C ABI: the only `unsafe` code and the only `extern "C"` of
//! the FMI 3.0 layer. Each function checks its pointers, converts its
//! arguments, catches any panic, and hands over to the safe [`Instance`].
//!
//! Every entry point's C signature is written once, in [`fmi3_functions!`](crate::fmi3_functions):
//! [`export_fmi3!`](crate::export_fmi3) expands it into the exported
//! `extern "C"` functions of a model, and an importer (the tests) into the
//! table of function pointers it loads.

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::marker::PhantomData;
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::calling_sequence::{Function, Interface};
use crate::instance::{Boolean, Call, FmiType, Instance, Snapshot};
use fmi_core::logging::{panic_text, to_cstring};
use fmi_core::{FmuStates, IntermediatePoint, LogSink, Model, Status, StepControl, ValueReference};

/// fmi3Instance.
pub type InstancePtr = *mut c_void;
/// fmi3InstanceEnvironment.
pub type Environment = *mut c_void;
/// fmi3FMUState.
pub type FmuState = *mut c_void;
/// fmi3String.
pub type FmiString = *const c_char;
/// fmi3Boolean passed by value (C `bool`; any non-zero byte is true).
pub type Flag = u8;
/// fmi3Status.
pub type StatusCode = c_int;
/// fmi3LogMessageCallback.
pub type LogMessage = Option<unsafe extern "C" fn(Environment, StatusCode, FmiString, FmiString)>;
/// A callback this layer never calls (clock update, preemption locks).
pub type UnusedCallback = Option<unsafe extern "C" fn()>;
/// fmi3IntermediateUpdateCallback.
pub type IntermediateUpdateCallback =
    Option<unsafe extern "C" fn(Environment, f64, Flag, Flag, Flag, Flag, *mut u8, *mut f64)>;

/// Every FMI 3.0 entry point, each signature once, as `fn name(args) -> ret
/// = generic;` where `generic` is the function of this module that
/// implements it (generic over the model). Calls `$apply!` with `$arg` and
/// the list.
#[macro_export]
macro_rules! fmi3_functions {
    ($apply:ident ! ($($arg:tt)*)) => {
        $crate::$apply! { ($($arg)*)
            fn fmi3GetVersion() -> $crate::ffi::FmiString = get_version;
            fn fmi3SetDebugLogging(c: $crate::ffi::InstancePtr, on: $crate::ffi::Flag, n: usize, categories: *const $crate::ffi::FmiString) -> $crate::ffi::StatusCode = set_debug_logging;
            fn fmi3InstantiateModelExchange(name: $crate::ffi::FmiString, token: $crate::ffi::FmiString, resources: $crate::ffi::FmiString, visible: $crate::ffi::Flag, logging_on: $crate::ffi::Flag, env: $crate::ffi::Environment, log: $crate::ffi::LogMessage) -> $crate::ffi::InstancePtr = instantiate_model_exchange;
            fn fmi3InstantiateCoSimulation(name: $crate::ffi::FmiString, token: $crate::ffi::FmiString, resources: $crate::ffi::FmiString, visible: $crate::ffi::Flag, logging_on: $crate::ffi::Flag, event_mode_used: $crate::ffi::Flag, early_return_allowed: $crate::ffi::Flag, required: *const u32, n_required: usize, env: $crate::ffi::Environment, log: $crate::ffi::LogMessage, update: $crate::ffi::IntermediateUpdateCallback) -> $crate::ffi::InstancePtr = instantiate_co_simulation;
            fn fmi3InstantiateScheduledExecution(name: $crate::ffi::FmiString, token: $crate::ffi::FmiString, resources: $crate::ffi::FmiString, visible: $crate::ffi::Flag, logging_on: $crate::ffi::Flag, env: $crate::ffi::Environment, log: $crate::ffi::LogMessage, clock: $crate::ffi::UnusedCallback, lock: $crate::ffi::UnusedCallback, unlock: $crate::ffi::UnusedCallback) -> $crate::ffi::InstancePtr = instantiate_scheduled_execution;
            fn fmi3FreeInstance(c: $crate::ffi::InstancePtr) -> () = free_instance;
            fn fmi3EnterInitializationMode(c: $crate::ffi::InstancePtr, tolerance_defined: $crate::ffi::Flag, tolerance: f64, start: f64, stop_defined: $crate::ffi::Flag, stop: f64) -> $crate::ffi::StatusCode = enter_initialization_mode;
            fn fmi3ExitInitializationMode(c: $crate::ffi::InstancePtr) -> $crate::ffi::StatusCode = exit_initialization_mode;
            fn fmi3EnterEventMode(c: $crate::ffi::InstancePtr) -> $crate::ffi::StatusCode = enter_event_mode;
            fn fmi3Terminate(c: $crate::ffi::InstancePtr) -> $crate::ffi::StatusCode = terminate;
            fn fmi3Reset(c: $crate::ffi::InstancePtr) -> $crate::ffi::StatusCode = reset;
            fn fmi3GetFloat32(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *mut f32, n: usize) -> $crate::ffi::StatusCode = get_float32;
            fn fmi3GetFloat64(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *mut f64, n: usize) -> $crate::ffi::StatusCode = get_float64;
            fn fmi3GetInt8(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *mut i8, n: usize) -> $crate::ffi::StatusCode = get_int8;
            fn fmi3GetUInt8(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *mut u8, n: usize) -> $crate::ffi::StatusCode = get_uint8;
            fn fmi3GetInt16(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *mut i16, n: usize) -> $crate::ffi::StatusCode = get_int16;
            fn fmi3GetUInt16(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *mut u16, n: usize) -> $crate::ffi::StatusCode = get_uint16;
            fn fmi3GetInt32(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *mut i32, n: usize) -> $crate::ffi::StatusCode = get_int32;
            fn fmi3GetUInt32(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *mut u32, n: usize) -> $crate::ffi::StatusCode = get_uint32;
            fn fmi3GetInt64(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *mut i64, n: usize) -> $crate::ffi::StatusCode = get_int64;
            fn fmi3GetUInt64(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *mut u64, n: usize) -> $crate::ffi::StatusCode = get_uint64;
            fn fmi3GetBoolean(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *mut u8, n: usize) -> $crate::ffi::StatusCode = get_boolean;
            fn fmi3GetString(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *mut $crate::ffi::FmiString, n: usize) -> $crate::ffi::StatusCode = get_string;
            fn fmi3GetBinary(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, sizes: *mut usize, values: *mut *const u8, n: usize) -> $crate::ffi::StatusCode = get_binary;
            fn fmi3GetClock(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *mut u8) -> $crate::ffi::StatusCode = get_clock;
            fn fmi3SetFloat32(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *const f32, n: usize) -> $crate::ffi::StatusCode = set_float32;
            fn fmi3SetFloat64(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *const f64, n: usize) -> $crate::ffi::StatusCode = set_float64;
            fn fmi3SetInt8(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *const i8, n: usize) -> $crate::ffi::StatusCode = set_int8;
            fn fmi3SetUInt8(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *const u8, n: usize) -> $crate::ffi::StatusCode = set_uint8;
            fn fmi3SetInt16(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *const i16, n: usize) -> $crate::ffi::StatusCode = set_int16;
            fn fmi3SetUInt16(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *const u16, n: usize) -> $crate::ffi::StatusCode = set_uint16;
            fn fmi3SetInt32(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *const i32, n: usize) -> $crate::ffi::StatusCode = set_int32;
            fn fmi3SetUInt32(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *const u32, n: usize) -> $crate::ffi::StatusCode = set_uint32;
            fn fmi3SetInt64(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *const i64, n: usize) -> $crate::ffi::StatusCode = set_int64;
            fn fmi3SetUInt64(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *const u64, n: usize) -> $crate::ffi::StatusCode = set_uint64;
            fn fmi3SetBoolean(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *const u8, n: usize) -> $crate::ffi::StatusCode = set_boolean;
            fn fmi3SetString(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *const $crate::ffi::FmiString, n: usize) -> $crate::ffi::StatusCode = set_string;
            fn fmi3SetBinary(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, sizes: *const usize, values: *const *const u8, n: usize) -> $crate::ffi::StatusCode = set_binary;
            fn fmi3SetClock(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, values: *const u8) -> $crate::ffi::StatusCode = set_clock;
            fn fmi3GetNumberOfVariableDependencies(c: $crate::ffi::InstancePtr, vr: u32, n: *mut usize) -> $crate::ffi::StatusCode = get_number_of_variable_dependencies;
            fn fmi3GetVariableDependencies(c: $crate::ffi::InstancePtr, dependent: u32, element_of_dependent: *mut usize, independents: *mut u32, element_of_independents: *mut usize, kinds: *mut ::std::ffi::c_int, n: usize) -> $crate::ffi::StatusCode = get_variable_dependencies;
            fn fmi3GetFMUState(c: $crate::ffi::InstancePtr, state: *mut $crate::ffi::FmuState) -> $crate::ffi::StatusCode = get_fmu_state;
            fn fmi3SetFMUState(c: $crate::ffi::InstancePtr, state: $crate::ffi::FmuState) -> $crate::ffi::StatusCode = set_fmu_state;
            fn fmi3FreeFMUState(c: $crate::ffi::InstancePtr, state: *mut $crate::ffi::FmuState) -> $crate::ffi::StatusCode = free_fmu_state;
            fn fmi3SerializedFMUStateSize(c: $crate::ffi::InstancePtr, state: $crate::ffi::FmuState, size: *mut usize) -> $crate::ffi::StatusCode = serialized_fmu_state_size;
            fn fmi3SerializeFMUState(c: $crate::ffi::InstancePtr, state: $crate::ffi::FmuState, bytes: *mut u8, size: usize) -> $crate::ffi::StatusCode = serialize_fmu_state;
            fn fmi3DeserializeFMUState(c: $crate::ffi::InstancePtr, bytes: *const u8, size: usize, state: *mut $crate::ffi::FmuState) -> $crate::ffi::StatusCode = deserialize_fmu_state;
            fn fmi3GetDirectionalDerivative(c: $crate::ffi::InstancePtr, unknowns: *const u32, n_unknowns: usize, knowns: *const u32, n_knowns: usize, seed: *const f64, n_seed: usize, sensitivity: *mut f64, n_sensitivity: usize) -> $crate::ffi::StatusCode = get_directional_derivative;
            fn fmi3GetAdjointDerivative(c: $crate::ffi::InstancePtr, unknowns: *const u32, n_unknowns: usize, knowns: *const u32, n_knowns: usize, seed: *const f64, n_seed: usize, sensitivity: *mut f64, n_sensitivity: usize) -> $crate::ffi::StatusCode = get_adjoint_derivative;
            fn fmi3EnterConfigurationMode(c: $crate::ffi::InstancePtr) -> $crate::ffi::StatusCode = enter_configuration_mode;
            fn fmi3ExitConfigurationMode(c: $crate::ffi::InstancePtr) -> $crate::ffi::StatusCode = exit_configuration_mode;
            fn fmi3GetIntervalDecimal(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, intervals: *mut f64, qualifiers: *mut ::std::ffi::c_int) -> $crate::ffi::StatusCode = get_interval_decimal;
            fn fmi3GetIntervalFraction(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, counters: *mut u64, resolutions: *mut u64, qualifiers: *mut ::std::ffi::c_int) -> $crate::ffi::StatusCode = get_interval_fraction;
            fn fmi3GetShiftDecimal(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, shifts: *mut f64) -> $crate::ffi::StatusCode = get_shift_decimal;
            fn fmi3GetShiftFraction(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, counters: *mut u64, resolutions: *mut u64) -> $crate::ffi::StatusCode = get_shift_fraction;
            fn fmi3SetIntervalDecimal(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, intervals: *const f64) -> $crate::ffi::StatusCode = set_interval_decimal;
            fn fmi3SetIntervalFraction(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, counters: *const u64, resolutions: *const u64) -> $crate::ffi::StatusCode = set_interval_fraction;
            fn fmi3SetShiftDecimal(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, shifts: *const f64) -> $crate::ffi::StatusCode = set_shift_decimal;
            fn fmi3SetShiftFraction(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, counters: *const u64, resolutions: *const u64) -> $crate::ffi::StatusCode = set_shift_fraction;
            fn fmi3EvaluateDiscreteStates(c: $crate::ffi::InstancePtr) -> $crate::ffi::StatusCode = evaluate_discrete_states;
            fn fmi3UpdateDiscreteStates(c: $crate::ffi::InstancePtr, need_update: *mut u8, terminate: *mut u8, nominals_changed: *mut u8, values_changed: *mut u8, next_defined: *mut u8, next: *mut f64) -> $crate::ffi::StatusCode = update_discrete_states;
            fn fmi3EnterContinuousTimeMode(c: $crate::ffi::InstancePtr) -> $crate::ffi::StatusCode = enter_continuous_time_mode;
            fn fmi3CompletedIntegratorStep(c: $crate::ffi::InstancePtr, no_set_prior: $crate::ffi::Flag, enter_event: *mut u8, terminate: *mut u8) -> $crate::ffi::StatusCode = completed_integrator_step;
            fn fmi3SetTime(c: $crate::ffi::InstancePtr, time: f64) -> $crate::ffi::StatusCode = set_time;
            fn fmi3SetContinuousStates(c: $crate::ffi::InstancePtr, x: *const f64, nx: usize) -> $crate::ffi::StatusCode = set_continuous_states;
            fn fmi3GetContinuousStateDerivatives(c: $crate::ffi::InstancePtr, dx: *mut f64, nx: usize) -> $crate::ffi::StatusCode = get_continuous_state_derivatives;
            fn fmi3GetEventIndicators(c: $crate::ffi::InstancePtr, z: *mut f64, nz: usize) -> $crate::ffi::StatusCode = get_event_indicators;
            fn fmi3GetContinuousStates(c: $crate::ffi::InstancePtr, x: *mut f64, nx: usize) -> $crate::ffi::StatusCode = get_continuous_states;
            fn fmi3GetNominalsOfContinuousStates(c: $crate::ffi::InstancePtr, x: *mut f64, nx: usize) -> $crate::ffi::StatusCode = get_nominals_of_continuous_states;
            fn fmi3GetNumberOfEventIndicators(c: $crate::ffi::InstancePtr, n: *mut usize) -> $crate::ffi::StatusCode = get_number_of_event_indicators;
            fn fmi3GetNumberOfContinuousStates(c: $crate::ffi::InstancePtr, n: *mut usize) -> $crate::ffi::StatusCode = get_number_of_continuous_states;
            fn fmi3EnterStepMode(c: $crate::ffi::InstancePtr) -> $crate::ffi::StatusCode = enter_step_mode;
            fn fmi3GetOutputDerivatives(c: $crate::ffi::InstancePtr, vr: *const u32, nvr: usize, orders: *const i32, values: *mut f64, n: usize) -> $crate::ffi::StatusCode = get_output_derivatives;
            fn fmi3DoStep(c: $crate::ffi::InstancePtr, t: f64, h: f64, no_set_prior: $crate::ffi::Flag, event_needed: *mut u8, terminate: *mut u8, early_return: *mut u8, last_time: *mut f64) -> $crate::ffi::StatusCode = do_step;
            fn fmi3ActivateModelPartition(c: $crate::ffi::InstancePtr, clock: u32, time: f64) -> $crate::ffi::StatusCode = activate_model_partition;
        }
    };
}

/// Exports the FMI 3.0 entry points of a model type (one line in the
/// model's `cdylib` crate: `fmi3::export_fmi3!(MyModel);`).
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        $crate::fmi3_functions!(__export_fmi3_functions!($model));
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __export_fmi3_functions {
    (($model:ty) $(fn $name:ident($($a:ident : $t:ty),*) -> $r:ty = $f:ident;)*) => {
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        mod fmi3_entry_points {
            use super::*;
            $(
                #[no_mangle]
                pub unsafe extern "C" fn $name($($a: $t),*) -> $r {
                    $crate::ffi::$f::<$model>($($a),*)
                }
            )*
        }
    };
}

/// The table of every FMI 3.0 entry point, loaded from a shared library by
/// `libloading` (in the crate that expands it): `fmi3::fmi3_functions!(
/// fmi3_importer!(Api))` defines `struct Api` with a field per function and
/// `Api::load(&library)`.
#[macro_export]
macro_rules! fmi3_importer {
    (($api:ident) $(fn $name:ident($($a:ident : $t:ty),*) -> $r:ty = $f:ident;)*) => {
        /// The FMI 3.0 entry points of a loaded library.
        #[allow(non_snake_case, dead_code)]
        pub struct $api {
            $(
                #[doc = stringify!($name)]
                pub $name: unsafe extern "C" fn($($t),*) -> $r,
            )*
        }

        impl $api {
            /// Resolves every entry point of `library`.
            ///
            /// # Safety
            /// `library` is an FMI 3.0 binary whose symbols have these signatures.
            pub unsafe fn load(library: &::libloading::Library) -> Result<Self, ::libloading::Error> {
                Ok($api {
                    $(
                        $name: *library.get::<unsafe extern "C" fn($($t),*) -> $r>(
                            concat!(stringify!($name), "\0").as_bytes(),
                        )?,
                    )*
                })
            }
        }
    };
}

/// Marks a live instance; cleared on free.
const MAGIC: u64 = 0x4649_4d33_494e_5354; // "FIM3INST"

/// The first bytes of every instance, read by value before anything else.
#[repr(C)]
#[derive(Clone, Copy)]
struct Header {
    magic: u64,
    /// Which model (and loaded library) the instance belongs to.
    tag: usize,
}

/// What an fmi3Instance points to.
#[repr(C)]
struct Slot<M: Model> {
    header: Header,
    instance: Instance<M>,
    /// The FMU states this instance handed out and has not freed.
    states: FmuStates<Snapshot<M>>,
    /// What the last fmi3GetString and fmi3GetBinary returned (section
    /// 2.2.6.1: valid until the next call of the instance).
    strings: Vec<CString>,
    binaries: Vec<Vec<u8>>,
}

/// The importer's logger with its environment.
struct ImporterLogger {
    log: unsafe extern "C" fn(Environment, StatusCode, FmiString, FmiString),
    env: Environment,
}

// SAFETY: the environment pointer is only passed back to the importer's
// own callback, which FMI requires to accept it from the calling thread.
unsafe impl Send for ImporterLogger {}

/// The importer's intermediate-update callback with its environment.
#[derive(Clone, Copy)]
struct ImporterUpdate {
    update: unsafe extern "C" fn(Environment, f64, Flag, Flag, Flag, Flag, *mut u8, *mut f64),
    env: Environment,
}

// SAFETY: as for the logger: the environment only goes back to the
// importer's callback, called from the thread that called fmi3DoStep.
unsafe impl Send for ImporterUpdate {}
unsafe impl Sync for ImporterUpdate {}

impl ImporterUpdate {
    /// Intermediate Update Mode after a finished internal step: no
    /// intermediate variable to set or get (none is declared); the early
    /// return the importer asks for, when it may ask.
    fn call(&self, point: IntermediatePoint) -> Option<f64> {
        let (mut requested, mut at) = (0u8, point.time);
        // SAFETY: a callback given by the importer, with pointers to locals.
        unsafe {
            (self.update)(
                self.env,
                point.time,
                0,
                0,
                1,
                u8::from(point.can_return_early),
                &mut requested,
                &mut at,
            );
        }
        (point.can_return_early && requested != 0).then_some(at)
    }
}

impl ImporterLogger {
    fn log(&self, status: Status, category: &str, message: &str) {
        let category = to_cstring(category);
        let message = to_cstring(message);
        // SAFETY: a callback given by the importer, with NUL-terminated strings.
        unsafe {
            (self.log)(
                self.env,
                status as StatusCode,
                category.as_ptr(),
                message.as_ptr(),
            )
        };
    }
}

/// The instance behind `c`, if it is a live instance of this model (the
/// header is read by value before a reference is formed).
///
/// # Safety
/// `c` is NULL or points to readable memory of at least a [`Header`].
unsafe fn slot<'a, M: Model>(c: InstancePtr) -> Option<&'a mut Slot<M>> {
    if c.is_null() || !(c as usize).is_multiple_of(std::mem::align_of::<Slot<M>>()) {
        return None;
    }
    let header = std::ptr::read(c as *const Header);
    if header.magic == MAGIC && header.tag == M::cell().tag() {
        Some(&mut *(c as *mut Slot<M>))
    } else {
        None
    }
}

/// Runs `f` on the whole slot behind `c` (the instance, its FMU states and
/// buffers), catching panics.
///
/// # Safety
/// `c` is NULL or an instance of this layer not yet freed.
unsafe fn with_slot<M: Model>(
    c: InstancePtr,
    call: Call,
    f: impl FnOnce(&mut Slot<M>) -> Status,
) -> StatusCode {
    let Some(s) = slot::<M>(c) else {
        return Status::Error as StatusCode;
    };
    let slot: *mut Slot<M> = s;
    match catch_unwind(AssertUnwindSafe(|| {
        let slot = &mut *slot;
        let status = f(slot);
        slot.instance.trace_return(call, status);
        status
    })) {
        Ok(status) => status as StatusCode,
        Err(payload) => {
            let text = panic_text(payload.as_ref());
            let _ = catch_unwind(AssertUnwindSafe(|| (*slot).instance.panicked(call, &text)));
            Status::Error as StatusCode
        }
    }
}

/// Runs `f` on the instance behind `c` and its FMU states, catching panics.
///
/// # Safety
/// `c` is NULL or an instance of this layer not yet freed.
unsafe fn with_states<M: Model>(
    c: InstancePtr,
    call: Call,
    f: impl FnOnce(&mut Instance<M>, &mut FmuStates<Snapshot<M>>) -> Status,
) -> StatusCode {
    with_slot::<M>(c, call, |slot| f(&mut slot.instance, &mut slot.states))
}

/// As [`with_states`], for calls that do not touch FMU states (the
/// instance's method checks the calling sequence).
///
/// # Safety
/// As [`with_states`].
unsafe fn with<M: Model>(
    c: InstancePtr,
    call: Call,
    f: impl FnOnce(&mut Instance<M>) -> Status,
) -> StatusCode {
    with_states::<M>(c, call, |inst, _| f(inst))
}

/// A slice from a C array; None when it is NULL with n > 0.
///
/// # Safety
/// A non-NULL `p` points to `n` valid elements.
unsafe fn input<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts(p, n))
    }
}

/// As [`input`], writable.
///
/// # Safety
/// A non-NULL `p` points to `n` valid, writable elements.
unsafe fn output<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts_mut(p, n))
    }
}

/// Writes `value` through `p` when it is not NULL.
///
/// # Safety
/// A non-NULL `p` is writable.
unsafe fn put<T>(p: *mut T, value: T) {
    if !p.is_null() {
        *p = value;
    }
}

/// fmi3GetVersion.
pub fn get_version<M: Model>() -> FmiString {
    let _ = PhantomData::<M>;
    c"3.0".as_ptr()
}

/// The arguments common to the three instantiation functions.
struct Instantiation {
    name: FmiString,
    token: FmiString,
    resources: FmiString,
    logging_on: Flag,
    env: Environment,
    log: LogMessage,
}

/// The folder of an instantiation's resourcePath: an absolute path (FMI
/// 3.0 section 2.3.1: "the absolute file path, with a trailing file
/// separator"); None when NULL or not UTF-8 (the model says so if it needs
/// one).
///
/// # Safety
/// `path` is NULL or NUL-terminated.
unsafe fn resource_folder(path: FmiString) -> Option<std::path::PathBuf> {
    if path.is_null() {
        return None;
    }
    let text = CStr::from_ptr(path).to_str().ok()?;
    (!text.is_empty()).then(|| std::path::PathBuf::from(text))
}

/// Creates an instance, or NULL after logging why (when a logger is given).
///
/// # Safety
/// The strings are NUL-terminated or NULL.
unsafe fn instantiate<M: Model>(
    args: Instantiation,
    interface: Result<Interface, String>,
    control: StepControl,
    function: &str,
) -> InstancePtr {
    let logger = args.log.map(|log| ImporterLogger { log, env: args.env });
    let result = catch_unwind(AssertUnwindSafe(|| -> Result<InstancePtr, String> {
        let table = M::table();
        let interface = interface?;
        let capabilities = table.info().capabilities;
        if interface == Interface::ModelExchange && !capabilities.model_exchange {
            return Err(format!(
                "{} is a Co-Simulation FMU only",
                table.info().model_identifier
            ));
        }
        if control.event_mode_used && !capabilities.event_mode {
            return Err(format!(
                "eventModeUsed = fmi3True: {} has no Event Mode in Co-Simulation (hasEventMode = false); its events are handled inside fmi3DoStep",
                table.info().model_identifier
            ));
        }
        if args.name.is_null() || CStr::from_ptr(args.name).to_bytes().is_empty() {
            return Err("instanceName is NULL or empty".into());
        }
        if args.token.is_null() {
            return Err(format!(
                "instantiationToken is NULL; expected {}",
                table.guid()
            ));
        }
        let given = CStr::from_ptr(args.token).to_string_lossy();
        if given != table.guid() {
            return Err(format!(
                "instantiationToken {given} does not match this FMU's {} (the modelDescription.xml belongs to another build)",
                table.guid()
            ));
        }
        let sink: Option<LogSink> = args.log.map(|log| {
            let importer = ImporterLogger { log, env: args.env };
            Box::new(move |s: Status, c: &str, m: &str| importer.log(s, c, m)) as LogSink
        });
        let slot = Box::new(Slot {
            header: Header {
                magic: MAGIC,
                tag: M::cell().tag(),
            },
            instance: Instance::<M>::new(
                table,
                sink,
                args.logging_on != 0,
                interface,
                resource_folder(args.resources),
            )
            .with_step_control(control),
            states: FmuStates::new(),
            strings: Vec::new(),
            binaries: Vec::new(),
        });
        Ok(Box::into_raw(slot) as InstancePtr)
    }));
    let refused = |status: Status, message: &str| {
        // A refused instantiation is logged when logging is on (section
        // 2.3: with loggingOn = false the callback must not be called).
        if let (Some(l), true) = (&logger, args.logging_on != 0) {
            l.log(status, "logStatusError", &format!("{function}: {message}"));
        }
        M::cell().release_unused();
        std::ptr::null_mut()
    };
    match result {
        Ok(Ok(c)) => c,
        Ok(Err(message)) => refused(Status::Error, &message),
        Err(payload) => refused(
            Status::Fatal,
            &format!("internal error (panic): {}", panic_text(payload.as_ref())),
        ),
    }
}

/// fmi3InstantiateModelExchange.
///
/// # Safety
/// The strings are NUL-terminated or NULL.
pub unsafe fn instantiate_model_exchange<M: Model>(
    name: FmiString,
    token: FmiString,
    resources: FmiString,
    _visible: Flag,
    logging_on: Flag,
    env: Environment,
    log: LogMessage,
) -> InstancePtr {
    let args = Instantiation {
        name,
        token,
        resources,
        logging_on,
        env,
        log,
    };
    instantiate::<M>(
        args,
        Ok(Interface::ModelExchange),
        StepControl::default(),
        "fmi3InstantiateModelExchange",
    )
}

/// fmi3InstantiateCoSimulation: eventModeUsed is refused by a model
/// without Event Mode (`hasEventMode = false`); earlyReturnAllowed and the
/// intermediate-update callback are used by a model that provides them
/// (`mightReturnEarlyFromDoStep`), ignored otherwise (they allow, they do
/// not require).
///
/// # Safety
/// The strings are NUL-terminated or NULL.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<M: Model>(
    name: FmiString,
    token: FmiString,
    resources: FmiString,
    _visible: Flag,
    logging_on: Flag,
    event_mode_used: Flag,
    early_return_allowed: Flag,
    _required: *const u32,
    n_required: usize,
    env: Environment,
    log: LogMessage,
    update: IntermediateUpdateCallback,
) -> InstancePtr {
    let interface = if n_required != 0 {
        Err(format!("nRequiredIntermediateVariables = {n_required}: the FMU has no intermediate variable (intermediateUpdate = true)"))
    } else {
        Ok(Interface::CoSimulation)
    };
    let capabilities = M::table().info().capabilities;
    let control = StepControl {
        event_mode_used: event_mode_used != 0,
        early_return_allowed: early_return_allowed != 0 && capabilities.early_return,
        // Called only by a model that provides the intermediate update.
        intermediate_update: update.filter(|_| capabilities.early_return).map(|update| {
            let importer = ImporterUpdate { update, env };
            std::sync::Arc::new(move |p: IntermediatePoint| importer.call(p))
                as fmi_core::IntermediateUpdate
        }),
        // Set from the start time at each step.
        grid_origin: 0.0,
    };
    let args = Instantiation {
        name,
        token,
        resources,
        logging_on,
        env,
        log,
    };
    instantiate::<M>(args, interface, control, "fmi3InstantiateCoSimulation")
}

/// fmi3InstantiateScheduledExecution: not provided, NULL.
///
/// # Safety
/// The strings are NUL-terminated or NULL.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_scheduled_execution<M: Model>(
    name: FmiString,
    token: FmiString,
    resources: FmiString,
    _visible: Flag,
    logging_on: Flag,
    env: Environment,
    log: LogMessage,
    _clock: UnusedCallback,
    _lock: UnusedCallback,
    _unlock: UnusedCallback,
) -> InstancePtr {
    let args = Instantiation {
        name,
        token,
        resources,
        logging_on,
        env,
        log,
    };
    instantiate::<M>(
        args,
        Err("the FMU does not provide Scheduled Execution".to_owned()),
        StepControl::default(),
        "fmi3InstantiateScheduledExecution",
    )
}

/// fmi3FreeInstance: frees the instance and the FMU states it handed out.
///
/// # Safety
/// `c` is NULL or an instance of this layer not yet freed.
pub unsafe fn free_instance<M: Model>(c: InstancePtr) {
    let Some(s) = slot::<M>(c) else { return };
    s.header.magic = 0;
    let boxed = Box::from_raw(c as *mut Slot<M>);
    let _ = catch_unwind(AssertUnwindSafe(move || {
        // Its FMU states with it.
        drop(boxed);
        M::cell().release_unused();
    }));
}

/// fmi3SetDebugLogging.
///
/// # Safety
/// `categories` points to `n` strings when n > 0.
pub unsafe fn set_debug_logging<M: Model>(
    c: InstancePtr,
    on: Flag,
    n: usize,
    categories: *const FmiString,
) -> StatusCode {
    const F: Call = Call::new(Function::SetDebugLogging, "fmi3SetDebugLogging");
    with::<M>(c, F, |inst| {
        let Some(raw) = input(categories, n) else {
            return inst.refuse(F, &format!("categories is NULL with nCategories = {n}"));
        };
        let mut names = Vec::with_capacity(n);
        for (i, &p) in raw.iter().enumerate() {
            if p.is_null() {
                return inst.refuse(F, &format!("categories[{i}] is NULL"));
            }
            match CStr::from_ptr(p).to_str() {
                Ok(s) => names.push(s),
                Err(_) => return inst.refuse(F, &format!("categories[{i}] is not UTF-8")),
            }
        }
        inst.set_debug_logging(F, on != 0, &names)
    })
}

macro_rules! simple {
    ($(#[$doc:meta])* $fn:ident, $function:ident, $name:literal, $method:ident) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// `c` is NULL or an instance of this layer not yet freed.
        pub unsafe fn $fn<M: Model>(c: InstancePtr) -> StatusCode {
            const F: Call = Call::new(Function::$function, $name);
            with::<M>(c, F, |inst| inst.$method(F))
        }
    };
}

simple!(/// fmi3ExitInitializationMode.
    exit_initialization_mode, ExitInitializationMode, "fmi3ExitInitializationMode", exit_initialization_mode);
simple!(/// fmi3EnterEventMode.
    enter_event_mode, EnterEventMode, "fmi3EnterEventMode", enter_event_mode);
simple!(/// fmi3Terminate.
    terminate, Terminate, "fmi3Terminate", terminate);
simple!(/// fmi3Reset.
    reset, Reset, "fmi3Reset", reset);
simple!(/// fmi3EnterConfigurationMode.
    enter_configuration_mode, EnterConfigurationMode, "fmi3EnterConfigurationMode", enter_configuration_mode);
simple!(/// fmi3ExitConfigurationMode.
    exit_configuration_mode, ExitConfigurationMode, "fmi3ExitConfigurationMode", exit_configuration_mode);
simple!(/// fmi3EvaluateDiscreteStates.
    evaluate_discrete_states, DiscreteStates, "fmi3EvaluateDiscreteStates", evaluate_discrete_states);
simple!(/// fmi3EnterContinuousTimeMode.
    enter_continuous_time_mode, EnterContinuousTimeMode, "fmi3EnterContinuousTimeMode", enter_continuous_time_mode);

/// fmi3EnterStepMode: from Event Mode in Co-Simulation (eventModeUsed).
///
/// # Safety
/// `c` is NULL or an instance of this layer not yet freed.
pub unsafe fn enter_step_mode<M: Model>(c: InstancePtr) -> StatusCode {
    const F: Call = Call::new(Function::EnterStepMode, "fmi3EnterStepMode");
    with::<M>(c, F, |inst| inst.enter_step_mode(F))
}

/// fmi3EnterInitializationMode.
///
/// # Safety
/// `c` is NULL or an instance of this layer not yet freed.
pub unsafe fn enter_initialization_mode<M: Model>(
    c: InstancePtr,
    tolerance_defined: Flag,
    tolerance: f64,
    start: f64,
    stop_defined: Flag,
    stop: f64,
) -> StatusCode {
    const F: Call = Call::new(
        Function::EnterInitializationMode,
        "fmi3EnterInitializationMode",
    );
    with::<M>(c, F, |inst| {
        inst.enter_initialization_mode(
            F,
            (tolerance_defined != 0).then_some(tolerance),
            start,
            (stop_defined != 0).then_some(stop),
        )
    })
}

/// A getter of a type some variables have.
///
/// # Safety
/// `vr` points to `nvr` and `values` to `n` elements when non-zero.
unsafe fn get<M: Model, T: FmiType>(
    c: InstancePtr,
    call: Call,
    vr: *const ValueReference,
    nvr: usize,
    values: *mut T,
    n: usize,
) -> StatusCode {
    with::<M>(c, call, |inst| match (input(vr, nvr), output(values, n)) {
        (Some(vrs), Some(out)) => inst.get(call, vrs, out),
        _ => inst.refuse(
            call,
            &format!("valueReferences or values is NULL (nValueReferences = {nvr}, nValues = {n})"),
        ),
    })
}

/// A setter of a type some variables have.
///
/// # Safety
/// `vr` points to `nvr` and `values` to `n` elements when non-zero.
unsafe fn set<M: Model, T: FmiType>(
    c: InstancePtr,
    call: Call,
    vr: *const ValueReference,
    nvr: usize,
    values: *const T,
    n: usize,
) -> StatusCode {
    with::<M>(c, call, |inst| match (input(vr, nvr), input(values, n)) {
        (Some(vrs), Some(vals)) => inst.set(call, vrs, vals),
        _ => inst.refuse(
            call,
            &format!("valueReferences or values is NULL (nValueReferences = {nvr}, nValues = {n})"),
        ),
    })
}

macro_rules! typed {
    ($get:ident, $set:ident, $t:ty, $type_name:literal, $get_name:literal, $set_name:literal) => {
        /// fmi3Get of this type.
        ///
        /// # Safety
        /// `vr` points to `nvr` and `values` to `n` elements when non-zero.
        pub unsafe fn $get<M: Model>(
            c: InstancePtr,
            vr: *const u32,
            nvr: usize,
            values: *mut $t,
            n: usize,
        ) -> StatusCode {
            get::<M, $t>(c, Call::new(Function::Get, $get_name), vr, nvr, values, n)
        }
        /// fmi3Set of this type.
        ///
        /// # Safety
        /// `vr` points to `nvr` and `values` to `n` elements when non-zero.
        pub unsafe fn $set<M: Model>(
            c: InstancePtr,
            vr: *const u32,
            nvr: usize,
            values: *const $t,
            n: usize,
        ) -> StatusCode {
            set::<M, $t>(c, Call::new(Function::Set, $set_name), vr, nvr, values, n)
        }
    };
}

typed!(
    get_float64,
    set_float64,
    f64,
    "Float64",
    "fmi3GetFloat64",
    "fmi3SetFloat64"
);
typed!(
    get_int32,
    set_int32,
    i32,
    "Int32",
    "fmi3GetInt32",
    "fmi3SetInt32"
);
typed!(
    get_int64,
    set_int64,
    i64,
    "Int64",
    "fmi3GetInt64",
    "fmi3SetInt64"
);
typed!(
    get_uint64,
    set_uint64,
    u64,
    "UInt64",
    "fmi3GetUInt64",
    "fmi3SetUInt64"
);

/// fmi3GetBoolean.
///
/// # Safety
/// `vr` points to `nvr` and `values` to `n` bytes when non-zero.
pub unsafe fn get_boolean<M: Model>(
    c: InstancePtr,
    vr: *const u32,
    nvr: usize,
    values: *mut u8,
    n: usize,
) -> StatusCode {
    get::<M, Boolean>(
        c,
        Call::new(Function::Get, "fmi3GetBoolean"),
        vr,
        nvr,
        values as *mut Boolean,
        n,
    )
}

/// fmi3SetBoolean: bytes other than 0 and 1 are refused.
///
/// # Safety
/// `vr` points to `nvr` and `values` to `n` bytes when non-zero.
pub unsafe fn set_boolean<M: Model>(
    c: InstancePtr,
    vr: *const u32,
    nvr: usize,
    values: *const u8,
    n: usize,
) -> StatusCode {
    set::<M, Boolean>(
        c,
        Call::new(Function::Set, "fmi3SetBoolean"),
        vr,
        nvr,
        values as *const Boolean,
        n,
    )
}

typed!(
    get_float32,
    set_float32,
    f32,
    "Float32",
    "fmi3GetFloat32",
    "fmi3SetFloat32"
);
typed!(get_int8, set_int8, i8, "Int8", "fmi3GetInt8", "fmi3SetInt8");
typed!(
    get_uint8,
    set_uint8,
    u8,
    "UInt8",
    "fmi3GetUInt8",
    "fmi3SetUInt8"
);
typed!(
    get_int16,
    set_int16,
    i16,
    "Int16",
    "fmi3GetInt16",
    "fmi3SetInt16"
);
typed!(
    get_uint16,
    set_uint16,
    u16,
    "UInt16",
    "fmi3GetUInt16",
    "fmi3SetUInt16"
);
typed!(
    get_uint32,
    set_uint32,
    u32,
    "UInt32",
    "fmi3GetUInt32",
    "fmi3SetUInt32"
);

/// fmi3GetString: the strings stay valid until the next call of the
/// instance that returns strings.
///
/// # Safety
/// `vr` points to `nvr` and `values` to `n` elements when non-zero.
pub unsafe fn get_string<M: Model>(
    c: InstancePtr,
    vr: *const u32,
    nvr: usize,
    values: *mut FmiString,
    n: usize,
) -> StatusCode {
    const F: Call = Call::new(Function::Get, "fmi3GetString");
    with_slot::<M>(c, F, |slot| match (input(vr, nvr), output(values, n)) {
        (Some(vrs), Some(out)) => {
            let mut strings = vec![String::new(); n];
            let status = slot.instance.get(F, vrs, &mut strings);
            if status == Status::Ok {
                slot.strings = strings.iter().map(|s| to_cstring(s)).collect();
                for (o, s) in out.iter_mut().zip(&slot.strings) {
                    *o = s.as_ptr();
                }
            }
            status
        }
        _ => slot.instance.refuse(
            F,
            &format!("valueReferences or values is NULL (nValueReferences = {nvr}, nValues = {n})"),
        ),
    })
}

/// fmi3SetString: each string NUL-terminated UTF-8.
///
/// # Safety
/// `vr` points to `nvr` and `values` to `n` elements when non-zero; each
/// string is NULL or NUL-terminated.
pub unsafe fn set_string<M: Model>(
    c: InstancePtr,
    vr: *const u32,
    nvr: usize,
    values: *const FmiString,
    n: usize,
) -> StatusCode {
    const F: Call = Call::new(Function::Set, "fmi3SetString");
    with::<M>(c, F, |inst| match (input(vr, nvr), input(values, n)) {
        (Some(vrs), Some(raw)) => {
            let mut strings = Vec::with_capacity(n);
            for (i, &p) in raw.iter().enumerate() {
                if p.is_null() {
                    return inst.refuse(F, &format!("values[{i}] is NULL"));
                }
                match CStr::from_ptr(p).to_str() {
                    Ok(s) => strings.push(s.to_owned()),
                    Err(_) => return inst.refuse(F, &format!("values[{i}] is not UTF-8")),
                }
            }
            inst.set(F, vrs, &strings)
        }
        _ => inst.refuse(
            F,
            &format!("valueReferences or values is NULL (nValueReferences = {nvr}, nValues = {n})"),
        ),
    })
}

/// fmi3GetBinary: the bytes stay valid until the next call of the
/// instance that returns binaries.
///
/// # Safety
/// `vr` points to `nvr`, `sizes` and `values` to `n` elements when non-zero.
pub unsafe fn get_binary<M: Model>(
    c: InstancePtr,
    vr: *const u32,
    nvr: usize,
    sizes: *mut usize,
    values: *mut *const u8,
    n: usize,
) -> StatusCode {
    const F: Call = Call::new(Function::Get, "fmi3GetBinary");
    with_slot::<M>(c, F, |slot| {
        match (input(vr, nvr), output(sizes, n), output(values, n)) {
            (Some(vrs), Some(sizes), Some(out)) => {
                let mut binaries = vec![Vec::new(); n];
                let status = slot.instance.get(F, vrs, &mut binaries);
                if status == Status::Ok {
                    slot.binaries = binaries;
                    for ((o, size), b) in out.iter_mut().zip(sizes).zip(&slot.binaries) {
                        *o = b.as_ptr();
                        *size = b.len();
                    }
                }
                status
            }
            _ => slot.instance.refuse(
                F,
                &format!("valueReferences, valueSizes or values is NULL (nValueReferences = {nvr}, nValues = {n})"),
            ),
        }
    })
}

/// fmi3SetBinary.
///
/// # Safety
/// `vr` points to `nvr`, `sizes` and `values` to `n` elements when
/// non-zero; each value points to its size in bytes (or is NULL with size 0).
pub unsafe fn set_binary<M: Model>(
    c: InstancePtr,
    vr: *const u32,
    nvr: usize,
    sizes: *const usize,
    values: *const *const u8,
    n: usize,
) -> StatusCode {
    const F: Call = Call::new(Function::Set, "fmi3SetBinary");
    with::<M>(c, F, |inst| {
        match (input(vr, nvr), input(sizes, n), input(values, n)) {
            (Some(vrs), Some(sizes), Some(raw)) => {
                let mut binaries = Vec::with_capacity(n);
                for (i, (&p, &size)) in raw.iter().zip(sizes).enumerate() {
                    match input(p, size) {
                        Some(bytes) => binaries.push(bytes.to_vec()),
                        None => {
                            return inst.refuse(F, &format!("values[{i}] is NULL with size {size}"))
                        }
                    }
                }
                inst.set(F, vrs, &binaries)
            }
            _ => inst.refuse(
                F,
                &format!("valueReferences, valueSizes or values is NULL (nValueReferences = {nvr}, nValues = {n})"),
            ),
        }
    })
}

/// A function of a capability the model description does not declare.
///
/// # Safety
/// `c` is NULL or an instance of this layer not yet freed.
unsafe fn unsupported<M: Model>(c: InstancePtr, call: Call, reason: &'static str) -> StatusCode {
    with_states::<M>(c, call, |inst, _| inst.unsupported(call, reason))
}

const NO_CLOCKS: &str = "the model has no clocks";

macro_rules! clock_functions {
    ($($group:ident $fn:ident($($a:ident : $t:ty),*) $name:literal;)*) => {
        $(
            #[doc = concat!(stringify!($fn), ": the model has no clocks.")]
            ///
            /// # Safety
            /// `c` is NULL or an instance of this layer not yet freed.
            pub unsafe fn $fn<M: Model>(c: InstancePtr, $(_: $t),*) -> StatusCode {
                unsupported::<M>(c, Call::new(Function::$group, $name), NO_CLOCKS)
            }
        )*
    };
}

clock_functions! {
    Clocks get_clock(vr: *const u32, nvr: usize, values: *mut u8) "fmi3GetClock";
    Clocks set_clock(vr: *const u32, nvr: usize, values: *const u8) "fmi3SetClock";
    IntervalsAndShifts get_interval_decimal(vr: *const u32, nvr: usize, i: *mut f64, q: *mut c_int) "fmi3GetIntervalDecimal";
    IntervalsAndShifts get_interval_fraction(vr: *const u32, nvr: usize, c: *mut u64, r: *mut u64, q: *mut c_int) "fmi3GetIntervalFraction";
    IntervalsAndShifts get_shift_decimal(vr: *const u32, nvr: usize, s: *mut f64) "fmi3GetShiftDecimal";
    IntervalsAndShifts get_shift_fraction(vr: *const u32, nvr: usize, c: *mut u64, r: *mut u64) "fmi3GetShiftFraction";
    IntervalsAndShifts set_interval_decimal(vr: *const u32, nvr: usize, i: *const f64) "fmi3SetIntervalDecimal";
    IntervalsAndShifts set_interval_fraction(vr: *const u32, nvr: usize, c: *const u64, r: *const u64) "fmi3SetIntervalFraction";
    IntervalsAndShifts set_shift_decimal(vr: *const u32, nvr: usize, s: *const f64) "fmi3SetShiftDecimal";
    IntervalsAndShifts set_shift_fraction(vr: *const u32, nvr: usize, c: *const u64, r: *const u64) "fmi3SetShiftFraction";
}

const NO_PER_ELEMENT: &str =
    "providesPerElementDependencies = false: the dependencies are those of the ModelStructure";

/// fmi3GetNumberOfVariableDependencies: not provided.
///
/// # Safety
/// `c` is NULL or an instance of this layer not yet freed.
pub unsafe fn get_number_of_variable_dependencies<M: Model>(
    c: InstancePtr,
    _vr: u32,
    _n: *mut usize,
) -> StatusCode {
    unsupported::<M>(
        c,
        Call::new(
            Function::Dependencies,
            "fmi3GetNumberOfVariableDependencies",
        ),
        NO_PER_ELEMENT,
    )
}

/// fmi3GetVariableDependencies: not provided.
///
/// # Safety
/// `c` is NULL or an instance of this layer not yet freed.
pub unsafe fn get_variable_dependencies<M: Model>(
    c: InstancePtr,
    _dependent: u32,
    _element_of_dependent: *mut usize,
    _independents: *mut u32,
    _element_of_independents: *mut usize,
    _kinds: *mut c_int,
    _n: usize,
) -> StatusCode {
    unsupported::<M>(
        c,
        Call::new(Function::Dependencies, "fmi3GetVariableDependencies"),
        NO_PER_ELEMENT,
    )
}

/// fmi3GetOutputDerivatives: not provided (maxOutputDerivativeOrder = 0).
///
/// # Safety
/// `c` is NULL or an instance of this layer not yet freed.
pub unsafe fn get_output_derivatives<M: Model>(
    c: InstancePtr,
    _vr: *const u32,
    _nvr: usize,
    _orders: *const i32,
    _values: *mut f64,
    _n: usize,
) -> StatusCode {
    unsupported::<M>(
        c,
        Call::new(Function::GetOutputDerivatives, "fmi3GetOutputDerivatives"),
        "maxOutputDerivativeOrder = 0",
    )
}

/// fmi3ActivateModelPartition: Scheduled Execution is not provided.
///
/// # Safety
/// `c` is NULL or an instance of this layer not yet freed.
pub unsafe fn activate_model_partition<M: Model>(
    c: InstancePtr,
    _clock: u32,
    _time: f64,
) -> StatusCode {
    unsupported::<M>(
        c,
        Call::new(
            Function::ActivateModelPartition,
            "fmi3ActivateModelPartition",
        ),
        "the FMU does not provide Scheduled Execution",
    )
}

/// Stores `snapshot` in `*target`: a new state when it is NULL, else
/// overwriting that state of this instance.
///
/// # Safety
/// `target` is writable.
unsafe fn store_state<M: Model>(
    inst: &mut Instance<M>,
    states: &mut FmuStates<Snapshot<M>>,
    call: Call,
    target: *mut FmuState,
    snapshot: Snapshot<M>,
) -> Status {
    if (*target).is_null() {
        *target = states.insert(snapshot) as FmuState;
        Status::Ok
    } else if let Some(existing) = states.get_mut(*target as usize) {
        *existing = snapshot;
        Status::Ok
    } else {
        inst.refuse(
            call,
            "*FMUState is neither NULL nor an FMU state of this instance",
        )
    }
}

const NOT_OURS: &str = "FMUState is NULL or not an FMU state of this instance";

/// fmi3GetFMUState.
///
/// # Safety
/// `state` is NULL or writable.
pub unsafe fn get_fmu_state<M: Model>(c: InstancePtr, state: *mut FmuState) -> StatusCode {
    const F: Call = Call::new(Function::FmuState, "fmi3GetFMUState");
    with_states::<M>(c, F, |inst, states| {
        if state.is_null() {
            return inst.refuse(F, "FMUState is NULL");
        }
        if !(*state).is_null() {
            return match states.get_mut(*state as usize) {
                Some(existing) => inst.snapshot_into(F, existing),
                None => inst.refuse(
                    F,
                    "*FMUState is neither NULL nor an FMU state of this instance",
                ),
            };
        }
        match inst.snapshot(F) {
            Ok(snapshot) => store_state(inst, states, F, state, snapshot),
            Err(s) => s,
        }
    })
}

/// fmi3SetFMUState.
///
/// # Safety
/// `state` is any pointer; only this instance's states are used.
pub unsafe fn set_fmu_state<M: Model>(c: InstancePtr, state: FmuState) -> StatusCode {
    const F: Call = Call::new(Function::FmuState, "fmi3SetFMUState");
    with_states::<M>(c, F, |inst, states| match states.get_mut(state as usize) {
        Some(snapshot) => inst.restore(F, snapshot),
        None => inst.refuse(F, NOT_OURS),
    })
}

/// fmi3FreeFMUState: frees `*state` and sets it to NULL.
///
/// # Safety
/// `state` is NULL or writable.
pub unsafe fn free_fmu_state<M: Model>(c: InstancePtr, state: *mut FmuState) -> StatusCode {
    const F: Call = Call::new(Function::FmuState, "fmi3FreeFMUState");
    with_states::<M>(c, F, |inst, states| {
        if let Err(s) = inst.enter(F) {
            return s;
        }
        if state.is_null() {
            return inst.refuse(F, "FMUState is NULL");
        }
        if (*state).is_null() {
            return Status::Ok;
        }
        if !states.remove(*state as usize) {
            return inst.refuse(F, "*FMUState is not an FMU state of this instance");
        }
        *state = std::ptr::null_mut();
        Status::Ok
    })
}

/// fmi3SerializedFMUStateSize.
///
/// # Safety
/// `size` is NULL or writable.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: InstancePtr,
    state: FmuState,
    size: *mut usize,
) -> StatusCode {
    const F: Call = Call::new(Function::FmuState, "fmi3SerializedFMUStateSize");
    with_states::<M>(c, F, |inst, states| {
        if let Err(s) = inst.enter(F) {
            return s;
        }
        let Some(snapshot) = states.get_mut(state as usize) else {
            return inst.refuse(F, NOT_OURS);
        };
        if size.is_null() {
            return inst.refuse(F, "size is NULL");
        }
        *size = snapshot.serialize(inst.table()).len();
        Status::Ok
    })
}

/// fmi3SerializeFMUState.
///
/// # Safety
/// `bytes` points to `size` writable bytes when size > 0.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: InstancePtr,
    state: FmuState,
    bytes: *mut u8,
    size: usize,
) -> StatusCode {
    const F: Call = Call::new(Function::FmuState, "fmi3SerializeFMUState");
    with_states::<M>(c, F, |inst, states| {
        if let Err(s) = inst.enter(F) {
            return s;
        }
        let Some(snapshot) = states.get_mut(state as usize) else {
            return inst.refuse(F, NOT_OURS);
        };
        let data = snapshot.serialize(inst.table());
        let Some(out) = output(bytes, size) else {
            return inst.refuse(F, &format!("serializedState is NULL with size = {size}"));
        };
        if out.len() < data.len() {
            return inst.refuse(
                F,
                &format!("buffer of {size} bytes, the state needs {}", data.len()),
            );
        }
        out[..data.len()].copy_from_slice(&data);
        Status::Ok
    })
}

/// fmi3DeserializeFMUState.
///
/// # Safety
/// `bytes` points to `size` bytes when size > 0; `state` is NULL or writable.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: InstancePtr,
    bytes: *const u8,
    size: usize,
    state: *mut FmuState,
) -> StatusCode {
    const F: Call = Call::new(Function::FmuState, "fmi3DeserializeFMUState");
    with_states::<M>(c, F, |inst, states| {
        if state.is_null() {
            return inst.refuse(F, "FMUState is NULL");
        }
        let Some(data) = input(bytes, size) else {
            return inst.refuse(F, &format!("serializedState is NULL with size = {size}"));
        };
        match inst.deserialize(F, data) {
            Ok(snapshot) => store_state(inst, states, F, state, snapshot),
            Err(s) => s,
        }
    })
}

/// The two derivative functions.
///
/// # Safety
/// Each array points to its count of elements when the count is non-zero.
#[allow(clippy::too_many_arguments)]
unsafe fn derivative<M: Model>(
    c: InstancePtr,
    call: Call,
    adjoint: bool,
    unknowns: *const u32,
    n_unknowns: usize,
    knowns: *const u32,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sensitivity: *mut f64,
    n_sensitivity: usize,
) -> StatusCode {
    with::<M>(c, call, |inst| {
        match (input(unknowns, n_unknowns), input(knowns, n_knowns), input(seed, n_seed), output(sensitivity, n_sensitivity)) {
            (Some(u), Some(k), Some(s), Some(out)) => inst.derivative(call, adjoint, u, k, s, out),
            _ => inst.refuse(call, &format!("an array is NULL (nUnknowns = {n_unknowns}, nKnowns = {n_knowns}, nSeed = {n_seed}, nSensitivity = {n_sensitivity})")),
        }
    })
}

/// fmi3GetDirectionalDerivative: sensitivity = J seed.
///
/// # Safety
/// Each array points to its count of elements when the count is non-zero.
#[allow(clippy::too_many_arguments)]
pub unsafe fn get_directional_derivative<M: Model>(
    c: InstancePtr,
    unknowns: *const u32,
    n_unknowns: usize,
    knowns: *const u32,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sensitivity: *mut f64,
    n_sensitivity: usize,
) -> StatusCode {
    const F: Call = Call::new(Function::Derivatives, "fmi3GetDirectionalDerivative");
    derivative::<M>(
        c,
        F,
        false,
        unknowns,
        n_unknowns,
        knowns,
        n_knowns,
        seed,
        n_seed,
        sensitivity,
        n_sensitivity,
    )
}

/// fmi3GetAdjointDerivative: sensitivity = seedᵀ J.
///
/// # Safety
/// Each array points to its count of elements when the count is non-zero.
#[allow(clippy::too_many_arguments)]
pub unsafe fn get_adjoint_derivative<M: Model>(
    c: InstancePtr,
    unknowns: *const u32,
    n_unknowns: usize,
    knowns: *const u32,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sensitivity: *mut f64,
    n_sensitivity: usize,
) -> StatusCode {
    const F: Call = Call::new(Function::Derivatives, "fmi3GetAdjointDerivative");
    derivative::<M>(
        c,
        F,
        true,
        unknowns,
        n_unknowns,
        knowns,
        n_knowns,
        seed,
        n_seed,
        sensitivity,
        n_sensitivity,
    )
}

/// fmi3UpdateDiscreteStates.
///
/// # Safety
/// The flag pointers are NULL or writable.
pub unsafe fn update_discrete_states<M: Model>(
    c: InstancePtr,
    need_update: *mut u8,
    terminate: *mut u8,
    nominals_changed: *mut u8,
    values_changed: *mut u8,
    next_defined: *mut u8,
    next: *mut f64,
) -> StatusCode {
    const F: Call = Call::new(Function::DiscreteStates, "fmi3UpdateDiscreteStates");
    with::<M>(c, F, |inst| match inst.update_discrete_states(F) {
        Ok(u) => {
            put(need_update, u8::from(u.discrete_states_need_update));
            put(terminate, u8::from(u.terminate_simulation));
            put(
                nominals_changed,
                u8::from(u.nominals_of_continuous_states_changed),
            );
            put(
                values_changed,
                u8::from(u.values_of_continuous_states_changed),
            );
            put(next_defined, u8::from(u.next_event_time.is_some()));
            put(next, u.next_event_time.unwrap_or(0.0));
            Status::Ok
        }
        Err(s) => s,
    })
}

/// fmi3CompletedIntegratorStep.
///
/// # Safety
/// The flag pointers are NULL or writable.
pub unsafe fn completed_integrator_step<M: Model>(
    c: InstancePtr,
    _no_set_prior: Flag,
    enter_event: *mut u8,
    terminate: *mut u8,
) -> StatusCode {
    const F: Call = Call::new(Function::Integrate, "fmi3CompletedIntegratorStep");
    with::<M>(c, F, |inst| {
        if enter_event.is_null() || terminate.is_null() {
            return inst.refuse(F, "enterEventMode or terminateSimulation is NULL");
        }
        match inst.completed_integrator_step(F) {
            Ok((event, stop, status)) => {
                *enter_event = u8::from(event);
                *terminate = u8::from(stop);
                status
            }
            Err(s) => s,
        }
    })
}

/// fmi3SetTime.
///
/// # Safety
/// `c` is NULL or an instance of this layer not yet freed.
pub unsafe fn set_time<M: Model>(c: InstancePtr, time: f64) -> StatusCode {
    const F: Call = Call::new(Function::Integrate, "fmi3SetTime");
    with::<M>(c, F, |inst| inst.set_time(F, time))
}

/// fmi3SetContinuousStates.
///
/// # Safety
/// `x` points to `nx` values when nx > 0.
pub unsafe fn set_continuous_states<M: Model>(
    c: InstancePtr,
    x: *const f64,
    nx: usize,
) -> StatusCode {
    const F: Call = Call::new(Function::Integrate, "fmi3SetContinuousStates");
    with::<M>(c, F, |inst| match input(x, nx) {
        Some(x) => inst.set_continuous_states(F, x),
        None => inst.refuse(
            F,
            &format!("continuousStates is NULL with nContinuousStates = {nx}"),
        ),
    })
}

/// A getter of a state-sized vector.
///
/// # Safety
/// `out` points to `n` writable values when n > 0.
unsafe fn vector<M: Model>(
    c: InstancePtr,
    call: Call,
    out: *mut f64,
    n: usize,
    get: impl FnOnce(&mut Instance<M>, Call, &mut [f64]) -> Status,
) -> StatusCode {
    with::<M>(c, call, |inst| match output(out, n) {
        Some(out) => get(inst, call, out),
        None => inst.refuse(call, &format!("the array is NULL with n = {n}")),
    })
}

/// fmi3GetContinuousStateDerivatives.
///
/// # Safety
/// `dx` points to `nx` writable values when nx > 0.
pub unsafe fn get_continuous_state_derivatives<M: Model>(
    c: InstancePtr,
    dx: *mut f64,
    nx: usize,
) -> StatusCode {
    const F: Call = Call::new(Function::GetStates, "fmi3GetContinuousStateDerivatives");
    vector::<M>(c, F, dx, nx, |i, f, o| i.get_derivatives(f, o))
}

/// fmi3GetEventIndicators.
///
/// # Safety
/// `z` points to `nz` writable values when nz > 0.
pub unsafe fn get_event_indicators<M: Model>(c: InstancePtr, z: *mut f64, nz: usize) -> StatusCode {
    const F: Call = Call::new(Function::GetStates, "fmi3GetEventIndicators");
    vector::<M>(c, F, z, nz, |i, f, o| i.get_event_indicators(f, o))
}

/// fmi3GetContinuousStates.
///
/// # Safety
/// `x` points to `nx` writable values when nx > 0.
pub unsafe fn get_continuous_states<M: Model>(
    c: InstancePtr,
    x: *mut f64,
    nx: usize,
) -> StatusCode {
    const F: Call = Call::new(Function::GetStates, "fmi3GetContinuousStates");
    vector::<M>(c, F, x, nx, |i, f, o| i.get_continuous_states(f, o))
}

/// fmi3GetNominalsOfContinuousStates.
///
/// # Safety
/// `x` points to `nx` writable values when nx > 0.
pub unsafe fn get_nominals_of_continuous_states<M: Model>(
    c: InstancePtr,
    x: *mut f64,
    nx: usize,
) -> StatusCode {
    const F: Call = Call::new(Function::GetNominals, "fmi3GetNominalsOfContinuousStates");
    vector::<M>(c, F, x, nx, |i, f, o| i.get_nominals(f, o))
}

/// A getter of a count.
///
/// # Safety
/// `n` is NULL or writable.
unsafe fn count<M: Model>(
    c: InstancePtr,
    call: Call,
    n: *mut usize,
    get: impl FnOnce(&mut Instance<M>, Call) -> Result<usize, Status>,
) -> StatusCode {
    with::<M>(c, call, |inst| {
        if n.is_null() {
            return inst.refuse(call, "the count pointer is NULL");
        }
        match get(inst, call) {
            Ok(k) => {
                *n = k;
                Status::Ok
            }
            Err(s) => s,
        }
    })
}

/// fmi3GetNumberOfEventIndicators.
///
/// # Safety
/// `n` is NULL or writable.
pub unsafe fn get_number_of_event_indicators<M: Model>(
    c: InstancePtr,
    n: *mut usize,
) -> StatusCode {
    const F: Call = Call::new(Function::GetNumberOf, "fmi3GetNumberOfEventIndicators");
    count::<M>(c, F, n, |i, f| i.number_of_event_indicators(f))
}

/// fmi3GetNumberOfContinuousStates.
///
/// # Safety
/// `n` is NULL or writable.
pub unsafe fn get_number_of_continuous_states<M: Model>(
    c: InstancePtr,
    n: *mut usize,
) -> StatusCode {
    const F: Call = Call::new(Function::GetNumberOf, "fmi3GetNumberOfContinuousStates");
    count::<M>(c, F, n, |i, f| i.number_of_continuous_states(f))
}

/// fmi3DoStep: never an early return, an event or a request to terminate.
///
/// # Safety
/// The output pointers are NULL or writable.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: Model>(
    c: InstancePtr,
    t: f64,
    h: f64,
    _no_set_prior: Flag,
    event_needed: *mut u8,
    terminate: *mut u8,
    early_return: *mut u8,
    last_time: *mut f64,
) -> StatusCode {
    const F: Call = Call::new(Function::DoStep, "fmi3DoStep");
    with::<M>(c, F, |inst| {
        if event_needed.is_null()
            || terminate.is_null()
            || early_return.is_null()
            || last_time.is_null()
        {
            return inst.refuse(F, "eventHandlingNeeded, terminateSimulation, earlyReturn or lastSuccessfulTime is NULL");
        }
        let (status, r) = match inst.do_step(F, t, h) {
            Ok(r) => (r.status, r),
            Err(s) => (
                s,
                crate::instance::StepResult {
                    last_successful_time: inst.last_successful_time(),
                    ..Default::default()
                },
            ),
        };
        *event_needed = u8::from(r.event_handling_needed);
        *terminate = u8::from(r.terminate_simulation);
        *early_return = u8::from(r.early_return);
        *last_time = r.last_successful_time;
        status
    })
}
