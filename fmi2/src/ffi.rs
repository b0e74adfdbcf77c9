//! The FMI 2.0 C ABI: the only `unsafe` code and the only `extern "C"` of the
//! project. Each function checks its pointers, converts its arguments, catches
//! any panic, and hands over to the safe [`Instance`].
//!
//! Every entry point's C signature is written once, in
//! [`fmi2_functions!`](crate::fmi2_functions):
//! [`export_fmi2!`](crate::export_fmi2) expands it into a model's exported
//! `extern "C"` functions (thin wrappers around the generic functions
//! here), an importer (the tests) into the table of function pointers it
//! loads.

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::calling_sequence::{Function, Interface};
use crate::instance::{EventInfo, Instance, Snapshot};
use fmi_core::logging::{panic_text, to_cstring};
use fmi_core::{FmuStates, LogSink, Model, Status, ValueReference};

/// fmi2Component.
pub type Component = *mut c_void;
/// fmi2ComponentEnvironment.
pub type ComponentEnvironment = *mut c_void;
/// fmi2FMUstate.
pub type FmuState = *mut c_void;
/// fmi2String.
pub type FmiString = *const c_char;

/// fmi2CallbackLogger: `(env, instanceName, status, category, message, ...)`.
pub type CallbackLogger =
    unsafe extern "C" fn(ComponentEnvironment, FmiString, c_int, FmiString, FmiString, ...);

/// fmi2CallbackFunctions, as the importer passes it.
#[repr(C)]
pub struct CallbackFunctions {
    /// Logger (required).
    pub logger: Option<CallbackLogger>,
    /// allocateMemory (unused: Rust allocates).
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// freeMemory (unused).
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// stepFinished (unused: steps are synchronous).
    pub step_finished: Option<unsafe extern "C" fn(ComponentEnvironment, c_int)>,
    /// Passed back to the logger.
    pub component_environment: ComponentEnvironment,
}

/// fmi2EventInfo, as the importer passes it to fmi2NewDiscreteStates.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CEventInfo {
    /// newDiscreteStatesNeeded.
    pub new_discrete_states_needed: c_int,
    /// terminateSimulation.
    pub terminate_simulation: c_int,
    /// nominalsOfContinuousStatesChanged.
    pub nominals_of_continuous_states_changed: c_int,
    /// valuesOfContinuousStatesChanged.
    pub values_of_continuous_states_changed: c_int,
    /// nextEventTimeDefined.
    pub next_event_time_defined: c_int,
    /// nextEventTime.
    pub next_event_time: f64,
}

/// Marks a live instance; cleared on free, so a stale or foreign pointer is
/// (usually) recognised instead of used.
const MAGIC: u64 = 0x4649_4d32_494e_5354; // "FIM2INST"

/// The first bytes of every instance, read by value before anything else.
#[repr(C)]
#[derive(Clone, Copy)]
struct Header {
    magic: u64,
    /// Which model (and which loaded library) the instance belongs to:
    /// [`TableCell::tag`](crate::table::TableCell::tag) of its model.
    tag: usize,
}

/// What an fmi2Component points to.
#[repr(C)]
struct Slot<M: Model> {
    header: Header,
    instance: Instance<M>,
    /// The FMU states this instance handed out and has not freed: a state
    /// pointer is used only when it is one of these, and they are freed with
    /// the instance.
    states: FmuStates<Snapshot<M>>,
    /// The strings the last fmi2GetString returned (FMI 2.0 section 2.1.7:
    /// valid until the next call).
    strings: Vec<CString>,
}

/// The importer's logger, with its environment and our copy of the instance name.
struct ImporterLogger {
    logger: CallbackLogger,
    env: ComponentEnvironment,
    name: CString,
}

// SAFETY: the environment pointer is only passed back to the importer's own
// logger, which FMI requires to accept it from the thread that calls the FMU.
unsafe impl Send for ImporterLogger {}

impl ImporterLogger {
    fn log(&self, status: Status, category: &str, message: &str) {
        let category = to_cstring(category);
        let message = to_cstring(message);
        // SAFETY: a logger given by the importer; the message goes through "%s".
        unsafe {
            (self.logger)(
                self.env,
                self.name.as_ptr(),
                status as c_int,
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            );
        }
    }
}

/// The instance behind `c`, if `c` is a live instance of this model.
///
/// The header is read by value first, and a reference is formed only when it
/// carries this model's tag: a pointer of another FMU built on this layer,
/// or a freed instance (its magic is cleared), is refused.
///
/// # Safety
/// `c` is NULL or points to readable memory of at least a [`Header`].
unsafe fn slot<'a, M: Model>(c: Component) -> Option<&'a mut Slot<M>> {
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

/// Runs `f` on the instance behind `c` and its FMU states, catching panics.
///
/// # Safety
/// `c` is NULL or an instance returned by [`instantiate`] and not yet freed.
unsafe fn with_states<M: Model>(
    c: Component,
    function: Function,
    f: impl FnOnce(&mut Instance<M>, &mut FmuStates<Snapshot<M>>) -> Status,
) -> c_int {
    with_slot::<M>(c, function, |slot| f(&mut slot.instance, &mut slot.states))
}

/// Runs `f` on the instance behind `c`, catching panics.
///
/// # Safety
/// `c` is NULL or an instance returned by [`instantiate`] and not yet freed.
#[inline]
unsafe fn with<M: Model>(
    c: Component,
    function: Function,
    f: impl FnOnce(&mut Instance<M>) -> Status,
) -> c_int {
    with_states::<M>(c, function, |inst, _| f(inst))
}

/// Runs `f` on the whole slot behind `c` (the instance and its buffers),
/// catching panics.
///
/// # Safety
/// `c` is NULL or an instance returned by [`instantiate`] and not yet freed.
#[inline]
unsafe fn with_slot<M: Model>(
    c: Component,
    function: Function,
    f: impl FnOnce(&mut Slot<M>) -> Status,
) -> c_int {
    let Some(s) = slot::<M>(c) else {
        return Status::Error as c_int;
    };
    let slot: *mut Slot<M> = s;
    match catch_unwind(AssertUnwindSafe(|| {
        let slot = &mut *slot;
        let status = f(slot);
        slot.instance.trace_return(function, status);
        status
    })) {
        Ok(status) => status as c_int,
        Err(payload) => {
            let text = panic_text(payload.as_ref());
            let _ = catch_unwind(AssertUnwindSafe(|| {
                (*slot).instance.panicked(function, &text)
            }));
            Status::Error as c_int
        }
    }
}

/// The folder of fmi2Instantiate's fmuResourceLocation: a `file:` URI
/// (`file:///path`, `file:/path`, `file://localhost/path`), percent-escapes
/// decoded; None for anything else (the model says so if it needs one).
pub fn resource_folder(uri: &str) -> Option<std::path::PathBuf> {
    let rest = uri.strip_prefix("file:")?;
    let path = if let Some(authority) = rest.strip_prefix("//") {
        // file://host/path: only the local host.
        let slash = authority.find('/')?;
        let (host, path) = authority.split_at(slash);
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return None;
        }
        path
    } else {
        rest
    };
    let bytes = path.as_bytes();
    let mut decoded = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            decoded.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            decoded.push(bytes[i]);
            i += 1;
        }
    }
    let text = String::from_utf8(decoded).ok()?;
    // A Windows path comes as file:///C:/dir.
    let text = match text.as_bytes() {
        [b'/', drive, b':', ..] if drive.is_ascii_alphabetic() && cfg!(windows) => {
            text[1..].to_owned()
        }
        _ => text,
    };
    Some(std::path::PathBuf::from(text))
}

/// A slice from a C array, or an error when it is NULL with n > 0.
///
/// # Safety
/// A non-NULL `p` points to `n` valid elements.
unsafe fn input_slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts(p, n))
    }
}

/// As [`input_slice`], mutable.
///
/// # Safety
/// A non-NULL `p` points to `n` valid, writable elements.
unsafe fn output_slice<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts_mut(p, n))
    }
}

/// fmi2GetTypesPlatform.
pub fn get_types_platform<M: Model>() -> FmiString {
    c"default".as_ptr()
}

/// fmi2GetVersion.
pub fn get_version<M: Model>() -> FmiString {
    c"2.0".as_ptr()
}

/// fmi2Instantiate: NULL (after logging why) for a wrong GUID, type or name.
///
/// # Safety
/// The arguments are as FMI 2.0 defines them (strings NUL-terminated or NULL).
pub unsafe fn instantiate<M: Model>(
    instance_name: FmiString,
    fmu_type: c_int,
    guid: FmiString,
    resource_location: FmiString,
    functions: *const CallbackFunctions,
    _visible: c_int,
    logging_on: c_int,
) -> Component {
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    let functions = &*functions;
    let Some(logger) = functions.logger else {
        return std::ptr::null_mut();
    };
    let name = if instance_name.is_null() {
        None
    } else {
        Some(CStr::from_ptr(instance_name).to_owned())
    };
    let sink = ImporterLogger {
        logger,
        env: functions.component_environment,
        name: name.clone().unwrap_or_default(),
    };
    let result = catch_unwind(AssertUnwindSafe(|| -> Result<Component, String> {
        let table = M::table();
        let name = match &name {
            Some(n) if !n.is_empty() => n.to_string_lossy().into_owned(),
            _ => return Err("instanceName is NULL or empty".into()),
        };
        let interface = match Interface::from_raw(fmu_type) {
            Some(Interface::ModelExchange) if !table.info().capabilities.model_exchange => {
                return Err(format!(
                    "fmuType = {fmu_type} (fmi2ModelExchange): {} is a Co-Simulation FMU (fmi2CoSimulation = 1) only",
                    table.info().model_identifier
                ))
            }
            Some(i) => i,
            None => {
                return Err(format!(
                    "fmuType = {fmu_type} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"
                ))
            }
        };
        if guid.is_null() {
            return Err(format!("fmuGUID is NULL; expected {}", table.guid()));
        }
        let given = CStr::from_ptr(guid).to_string_lossy();
        if given != table.guid() {
            return Err(format!(
                "fmuGUID {given} does not match this FMU's {} (the modelDescription.xml belongs to another build)",
                table.guid()
            ));
        }
        let resources = if resource_location.is_null() {
            None
        } else {
            resource_folder(&CStr::from_ptr(resource_location).to_string_lossy())
        };
        let importer = ImporterLogger {
            logger: sink.logger,
            env: sink.env,
            name: sink.name.clone(),
        };
        let log: LogSink = Box::new(move |s, c, m| importer.log(s, c, m));
        let slot = Box::new(Slot {
            header: Header {
                magic: MAGIC,
                tag: M::cell().tag(),
            },
            instance: Instance::<M>::new(&name, table, log, logging_on != 0, interface, resources),
            states: FmuStates::new(),
            strings: Vec::new(),
        });
        Ok(Box::into_raw(slot) as Component)
    }));
    let refused = |status: Status, message: &str| {
        // The importer asked for logging or not; a refused instantiation is
        // an error it must hear about, and there is no instance to configure.
        sink.log(
            status,
            "logStatusError",
            &format!("fmi2Instantiate: {message}"),
        );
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

/// fmi2FreeInstance: frees the instance and the FMU states it handed out.
///
/// # Safety
/// `c` is NULL or returned by [`instantiate`] and not yet freed.
pub unsafe fn free_instance<M: Model>(c: Component) {
    let Some(s) = slot::<M>(c) else { return };
    if s.instance.enter(Function::FreeInstance).is_err() {
        return;
    }
    s.header.magic = 0;
    let boxed = Box::from_raw(c as *mut Slot<M>);
    let _ = catch_unwind(AssertUnwindSafe(move || {
        // Its FMU states with it.
        drop(boxed);
        M::cell().release_unused();
    }));
}

/// fmi2SetDebugLogging.
///
/// # Safety
/// As FMI 2.0: `categories` points to `n` strings when n > 0.
pub unsafe fn set_debug_logging<M: Model>(
    c: Component,
    on: c_int,
    n: usize,
    categories: *const FmiString,
) -> c_int {
    const F: Function = Function::SetDebugLogging;
    with::<M>(c, F, |inst| {
        if let Err(s) = inst.enter(F) {
            return s;
        }
        let Some(raw) = input_slice(categories, n) else {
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
        inst.set_debug_logging(on != 0, &names)
    })
}

/// fmi2SetupExperiment.
///
/// # Safety
/// `c` is NULL or an instance returned by [`instantiate`] and not yet freed.
pub unsafe fn setup_experiment<M: Model>(
    c: Component,
    tolerance_defined: c_int,
    tolerance: f64,
    start: f64,
    stop_defined: c_int,
    stop: f64,
) -> c_int {
    with::<M>(c, Function::SetupExperiment, |inst| {
        inst.setup_experiment(
            (tolerance_defined != 0).then_some(tolerance),
            start,
            (stop_defined != 0).then_some(stop),
        )
    })
}

/// fmi2EnterInitializationMode.
///
/// # Safety
/// `c` is NULL or an instance returned by [`instantiate`] and not yet freed.
pub unsafe fn enter_initialization_mode<M: Model>(c: Component) -> c_int {
    with::<M>(c, Function::EnterInitializationMode, |i| {
        i.enter_initialization_mode()
    })
}

/// fmi2ExitInitializationMode.
///
/// # Safety
/// `c` is NULL or an instance returned by [`instantiate`] and not yet freed.
pub unsafe fn exit_initialization_mode<M: Model>(c: Component) -> c_int {
    with::<M>(c, Function::ExitInitializationMode, |i| {
        i.exit_initialization_mode()
    })
}

/// fmi2Terminate.
///
/// # Safety
/// `c` is NULL or an instance returned by [`instantiate`] and not yet freed.
pub unsafe fn terminate<M: Model>(c: Component) -> c_int {
    with::<M>(c, Function::Terminate, |i| i.terminate())
}

/// fmi2Reset.
///
/// # Safety
/// `c` is NULL or an instance returned by [`instantiate`] and not yet freed.
pub unsafe fn reset<M: Model>(c: Component) -> c_int {
    with::<M>(c, Function::Reset, |i| i.reset())
}

/// The getters: checks the arrays, then hands over.
///
/// # Safety
/// `vr` and `value` point to `n` elements when n > 0.
#[inline]
unsafe fn get_values<M: Model, T: Copy + Default>(
    c: Component,
    function: Function,
    vr: *const ValueReference,
    n: usize,
    value: *mut T,
    get: impl FnOnce(&mut Instance<M>, &[ValueReference], &mut [T]) -> Status,
) -> c_int {
    with::<M>(c, function, |inst| {
        if let Err(s) = inst.enter(function) {
            return s;
        }
        let (Some(vrs), Some(out)) = (input_slice(vr, n), output_slice(value, n)) else {
            return inst.refuse(function, &format!("vr or value is NULL with nvr = {n}"));
        };
        get(inst, vrs, out)
    })
}

/// fmi2GetReal.
///
/// # Safety
/// `vr` and `value` point to `n` elements when n > 0.
pub unsafe fn get_real<M: Model>(
    c: Component,
    vr: *const ValueReference,
    n: usize,
    value: *mut f64,
) -> c_int {
    get_values::<M, f64>(c, Function::GetReal, vr, n, value, |i, v, o| {
        i.get_entered(Function::GetReal, v, o)
    })
}

/// fmi2GetInteger.
///
/// # Safety
/// `vr` and `value` point to `n` elements when n > 0.
pub unsafe fn get_integer<M: Model>(
    c: Component,
    vr: *const ValueReference,
    n: usize,
    value: *mut c_int,
) -> c_int {
    get_values::<M, c_int>(c, Function::GetInteger, vr, n, value, |i, v, o| {
        i.get_entered(Function::GetInteger, v, o)
    })
}

/// fmi2GetBoolean.
///
/// # Safety
/// `vr` and `value` point to `n` elements when n > 0.
pub unsafe fn get_boolean<M: Model>(
    c: Component,
    vr: *const ValueReference,
    n: usize,
    value: *mut c_int,
) -> c_int {
    get_values::<M, c_int>(c, Function::GetBoolean, vr, n, value, |inst, vrs, out| {
        let mut b = vec![false; vrs.len()];
        let s = inst.get_boolean(vrs, &mut b);
        if s == Status::Ok {
            for (o, x) in out.iter_mut().zip(b) {
                *o = c_int::from(x);
            }
        }
        s
    })
}

/// fmi2GetString: the strings stay valid until the next call on the
/// instance that returns strings (FMI 2.0 section 2.1.7).
///
/// # Safety
/// `vr` and `value` point to `n` elements when n > 0.
pub unsafe fn get_string<M: Model>(
    c: Component,
    vr: *const ValueReference,
    n: usize,
    value: *mut FmiString,
) -> c_int {
    const F: Function = Function::GetString;
    with_slot::<M>(c, F, |slot| {
        let inst = &mut slot.instance;
        if let Err(s) = inst.enter(F) {
            return s;
        }
        let (Some(vrs), Some(out)) = (input_slice(vr, n), output_slice(value, n)) else {
            return inst.refuse(F, &format!("vr or value is NULL with nvr = {n}"));
        };
        let mut strings = vec![String::new(); n];
        let status = inst.get_string(vrs, &mut strings);
        if status != Status::Ok {
            return status;
        }
        slot.strings = strings.into_iter().map(|s| to_cstring(&s)).collect();
        for (o, s) in out.iter_mut().zip(&slot.strings) {
            *o = s.as_ptr();
        }
        Status::Ok
    })
}

/// The setters: checks the arrays, then hands over.
///
/// # Safety
/// `vr` and `value` point to `n` elements when n > 0.
#[inline]
unsafe fn set_values<M: Model, T>(
    c: Component,
    function: Function,
    vr: *const ValueReference,
    n: usize,
    value: *const T,
    set: impl FnOnce(&mut Instance<M>, &[ValueReference], &[T]) -> Status,
) -> c_int {
    with::<M>(c, function, |inst| {
        if let Err(s) = inst.enter(function) {
            return s;
        }
        let (Some(vrs), Some(vals)) = (input_slice(vr, n), input_slice(value, n)) else {
            return inst.refuse(function, &format!("vr or value is NULL with nvr = {n}"));
        };
        set(inst, vrs, vals)
    })
}

/// fmi2SetReal.
///
/// # Safety
/// `vr` and `value` point to `n` elements when n > 0.
pub unsafe fn set_real<M: Model>(
    c: Component,
    vr: *const ValueReference,
    n: usize,
    value: *const f64,
) -> c_int {
    set_values::<M, f64>(c, Function::SetReal, vr, n, value, |i, v, x| {
        i.set_real(v, x)
    })
}

/// fmi2SetInteger.
///
/// # Safety
/// `vr` and `value` point to `n` elements when n > 0.
pub unsafe fn set_integer<M: Model>(
    c: Component,
    vr: *const ValueReference,
    n: usize,
    value: *const c_int,
) -> c_int {
    set_values::<M, c_int>(c, Function::SetInteger, vr, n, value, |i, v, x| {
        i.set_integer(v, x)
    })
}

/// fmi2SetBoolean.
///
/// # Safety
/// `vr` and `value` point to `n` elements when n > 0.
pub unsafe fn set_boolean<M: Model>(
    c: Component,
    vr: *const ValueReference,
    n: usize,
    value: *const c_int,
) -> c_int {
    set_values::<M, c_int>(c, Function::SetBoolean, vr, n, value, |i, v, x| {
        i.set_boolean(v, x)
    })
}

/// fmi2SetString: each string NUL-terminated UTF-8.
///
/// # Safety
/// `vr` and `value` point to `n` elements when n > 0; each string is NULL
/// or NUL-terminated.
pub unsafe fn set_string<M: Model>(
    c: Component,
    vr: *const ValueReference,
    n: usize,
    value: *const FmiString,
) -> c_int {
    const F: Function = Function::SetString;
    set_values::<M, FmiString>(c, F, vr, n, value, |inst, vrs, raw| {
        let mut strings = Vec::with_capacity(raw.len());
        for (i, &p) in raw.iter().enumerate() {
            if p.is_null() {
                return inst.refuse(F, &format!("value[{i}] is NULL"));
            }
            match CStr::from_ptr(p).to_str() {
                Ok(s) => strings.push(s.to_owned()),
                Err(_) => return inst.refuse(F, &format!("value[{i}] is not UTF-8")),
            }
        }
        inst.set_string(vrs, &strings)
    })
}

/// An optional function this FMU does not provide: fmi2Error with a message.
///
/// # Safety
/// `c` is NULL or an instance returned by [`instantiate`] and not yet freed.
pub unsafe fn unsupported<M: Model>(
    c: Component,
    function: Function,
    capability: &'static str,
) -> c_int {
    with::<M>(c, function, |i| i.unsupported(function, capability))
}

/// Stores `snapshot` in `*target`: a new state when `*target` is NULL, else
/// overwriting that state of this instance (as fmi2GetFMUstate and
/// fmi2DeSerializeFMUstate do).
///
/// # Safety
/// `target` is writable.
unsafe fn store_state<M: Model>(
    inst: &Instance<M>,
    states: &mut FmuStates<Snapshot<M>>,
    function: Function,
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
            function,
            "*FMUstate is neither NULL nor an FMU state of this instance",
        )
    }
}

const NOT_OURS: &str = "FMUstate is NULL or not an FMU state of this instance";

/// fmi2GetFMUstate.
///
/// # Safety
/// `state` is NULL or writable.
pub unsafe fn get_fmu_state<M: Model>(c: Component, state: *mut FmuState) -> c_int {
    const F: Function = Function::GetFMUstate;
    with_states::<M>(c, F, |inst, states| {
        if let Err(s) = inst.enter(F) {
            return s;
        }
        if state.is_null() {
            return inst.refuse(F, "FMUstate is NULL");
        }
        if !(*state).is_null() {
            // Overwrite in place, reusing the state's buffers.
            return match states.get_mut(*state as usize) {
                Some(existing) => inst.snapshot_into(existing),
                None => inst.refuse(
                    F,
                    "*FMUstate is neither NULL nor an FMU state of this instance",
                ),
            };
        }
        match inst.snapshot() {
            Ok(snapshot) => store_state(inst, states, F, state, snapshot),
            Err(s) => s,
        }
    })
}

/// fmi2SetFMUstate.
///
/// # Safety
/// `c` is NULL or an instance returned by [`instantiate`] and not yet freed.
pub unsafe fn set_fmu_state<M: Model>(c: Component, state: FmuState) -> c_int {
    const F: Function = Function::SetFMUstate;
    with_states::<M>(c, F, |inst, states| {
        if let Err(s) = inst.enter(F) {
            return s;
        }
        match states.get_mut(state as usize) {
            Some(snapshot) => inst.restore(snapshot),
            None => inst.refuse(F, NOT_OURS),
        }
    })
}

/// fmi2FreeFMUstate: frees `*state` and sets it to NULL (NULL: nothing to do).
///
/// # Safety
/// `state` is NULL or writable.
pub unsafe fn free_fmu_state<M: Model>(c: Component, state: *mut FmuState) -> c_int {
    const F: Function = Function::FreeFMUstate;
    with_states::<M>(c, F, |inst, states| {
        if let Err(s) = inst.enter(F) {
            return s;
        }
        if state.is_null() {
            return inst.refuse(F, "FMUstate is NULL");
        }
        if (*state).is_null() {
            return Status::Ok;
        }
        if !states.remove(*state as usize) {
            return inst.refuse(F, "*FMUstate is not an FMU state of this instance");
        }
        *state = std::ptr::null_mut();
        Status::Ok
    })
}

/// fmi2SerializedFMUstateSize.
///
/// # Safety
/// `size` is NULL or writable.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: Component,
    state: FmuState,
    size: *mut usize,
) -> c_int {
    const F: Function = Function::SerializedFMUstateSize;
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

/// fmi2SerializeFMUstate.
///
/// # Safety
/// `bytes` is NULL or has `size` writable bytes.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: Component,
    state: FmuState,
    bytes: *mut c_char,
    size: usize,
) -> c_int {
    const F: Function = Function::SerializeFMUstate;
    with_states::<M>(c, F, |inst, states| {
        if let Err(s) = inst.enter(F) {
            return s;
        }
        let Some(snapshot) = states.get_mut(state as usize) else {
            return inst.refuse(F, NOT_OURS);
        };
        let data = snapshot.serialize(inst.table());
        let Some(out) = output_slice(bytes as *mut u8, size) else {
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

/// fmi2DeSerializeFMUstate: bytes that are truncated, corrupt, of another
/// FMU or of another format version are refused with the reason.
///
/// # Safety
/// `bytes` is NULL or has `size` readable bytes; `state` is NULL or writable.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: Component,
    bytes: *const c_char,
    size: usize,
    state: *mut FmuState,
) -> c_int {
    const F: Function = Function::DeSerializeFMUstate;
    with_states::<M>(c, F, |inst, states| {
        if let Err(s) = inst.enter(F) {
            return s;
        }
        if state.is_null() {
            return inst.refuse(F, "FMUstate is NULL");
        }
        let Some(data) = input_slice(bytes as *const u8, size) else {
            return inst.refuse(F, &format!("serializedState is NULL with size = {size}"));
        };
        match inst.deserialize(data) {
            Ok(snapshot) => store_state(inst, states, F, state, snapshot),
            Err(s) => s,
        }
    })
}

/// fmi2GetDirectionalDerivative.
///
/// # Safety
/// The arrays have `n_unknown` and `n_known` elements when those are > 0.
pub unsafe fn get_directional_derivative<M: Model>(
    c: Component,
    unknown: *const ValueReference,
    n_unknown: usize,
    known: *const ValueReference,
    n_known: usize,
    dv_known: *const f64,
    dv_unknown: *mut f64,
) -> c_int {
    const F: Function = Function::GetDirectionalDerivative;
    with::<M>(c, F, |inst| {
        if let Err(s) = inst.enter(F) {
            return s;
        }
        let (Some(u), Some(k), Some(dk), Some(du)) = (
            input_slice(unknown, n_unknown),
            input_slice(known, n_known),
            input_slice(dv_known, n_known),
            output_slice(dv_unknown, n_unknown),
        ) else {
            return inst.refuse(
                F,
                &format!("an array is NULL (nUnknown = {n_unknown}, nKnown = {n_known})"),
            );
        };
        inst.directional_derivative(u, k, dk, du)
    })
}

/// fmi2DoStep.
///
/// # Safety
/// `c` is NULL or an instance returned by [`instantiate`] and not yet freed.
pub unsafe fn do_step<M: Model>(c: Component, t: f64, h: f64, _no_set_state_prior: c_int) -> c_int {
    with::<M>(c, Function::DoStep, |i| i.do_step(t, h))
}

/// fmi2GetStatus.
///
/// # Safety
/// `c` is NULL or an instance returned by [`instantiate`] and not yet freed.
pub unsafe fn get_status<M: Model>(c: Component, kind: c_int, _value: *mut c_int) -> c_int {
    with::<M>(c, Function::GetStatus, |i| i.get_status(kind))
}

/// fmi2GetRealStatus.
///
/// # Safety
/// `value` is NULL or writable.
pub unsafe fn get_real_status<M: Model>(c: Component, kind: c_int, value: *mut f64) -> c_int {
    const F: Function = Function::GetRealStatus;
    with::<M>(c, F, |i| {
        if let Err(s) = i.enter(F) {
            return s;
        }
        if value.is_null() {
            return i.refuse(F, "value is NULL");
        }
        match i.get_real_status(kind) {
            Ok(t) => {
                *value = t;
                Status::Ok
            }
            Err(s) => s,
        }
    })
}

/// fmi2GetBooleanStatus.
///
/// # Safety
/// `value` is NULL or writable.
pub unsafe fn get_boolean_status<M: Model>(c: Component, kind: c_int, value: *mut c_int) -> c_int {
    const F: Function = Function::GetBooleanStatus;
    with::<M>(c, F, |i| {
        if let Err(s) = i.enter(F) {
            return s;
        }
        if value.is_null() {
            return i.refuse(F, "value is NULL");
        }
        match i.get_boolean_status(kind) {
            Ok(b) => {
                *value = c_int::from(b);
                Status::Ok
            }
            Err(s) => s,
        }
    })
}

/// fmi2GetIntegerStatus and fmi2GetStringStatus.
///
/// # Safety
/// `c` is NULL or an instance returned by [`instantiate`] and not yet freed.
pub unsafe fn no_status<M: Model>(c: Component, function: Function, kind: c_int) -> c_int {
    with::<M>(c, function, |i| i.no_status(function, kind))
}

/// fmi2EnterEventMode.
///
/// # Safety
/// `c` is NULL or an instance returned by [`instantiate`] and not yet freed.
pub unsafe fn enter_event_mode<M: Model>(c: Component) -> c_int {
    with::<M>(c, Function::EnterEventMode, |i| i.enter_event_mode())
}

/// fmi2NewDiscreteStates.
///
/// # Safety
/// `info` is NULL or writable.
pub unsafe fn new_discrete_states<M: Model>(c: Component, info: *mut CEventInfo) -> c_int {
    const F: Function = Function::NewDiscreteStates;
    with::<M>(c, F, |inst| {
        if let Err(s) = inst.enter(F) {
            return s;
        }
        if info.is_null() {
            return inst.refuse(F, "fmi2EventInfo is NULL");
        }
        match inst.new_discrete_states() {
            Ok(EventInfo {
                discrete_states_need_update: new_discrete_states_needed,
                terminate_simulation,
                nominals_of_continuous_states_changed,
                values_of_continuous_states_changed,
                next_event_time,
            }) => {
                *info = CEventInfo {
                    new_discrete_states_needed: c_int::from(new_discrete_states_needed),
                    terminate_simulation: c_int::from(terminate_simulation),
                    nominals_of_continuous_states_changed: c_int::from(
                        nominals_of_continuous_states_changed,
                    ),
                    values_of_continuous_states_changed: c_int::from(
                        values_of_continuous_states_changed,
                    ),
                    next_event_time_defined: c_int::from(next_event_time.is_some()),
                    next_event_time: next_event_time.unwrap_or(0.0),
                };
                Status::Ok
            }
            Err(s) => s,
        }
    })
}

/// fmi2EnterContinuousTimeMode.
///
/// # Safety
/// `c` is NULL or an instance returned by [`instantiate`] and not yet freed.
pub unsafe fn enter_continuous_time_mode<M: Model>(c: Component) -> c_int {
    with::<M>(c, Function::EnterContinuousTimeMode, |i| {
        i.enter_continuous_time_mode()
    })
}

/// fmi2CompletedIntegratorStep.
///
/// # Safety
/// `enter_event_mode` and `terminate` are NULL or writable.
pub unsafe fn completed_integrator_step<M: Model>(
    c: Component,
    _no_set_state_prior: c_int,
    enter_event_mode: *mut c_int,
    terminate: *mut c_int,
) -> c_int {
    const F: Function = Function::CompletedIntegratorStep;
    with::<M>(c, F, |inst| {
        if let Err(s) = inst.enter(F) {
            return s;
        }
        if enter_event_mode.is_null() || terminate.is_null() {
            return inst.refuse(F, "enterEventMode or terminateSimulation is NULL");
        }
        match inst.completed_integrator_step() {
            Ok((event, stop, status)) => {
                *enter_event_mode = c_int::from(event);
                *terminate = c_int::from(stop);
                status
            }
            Err(s) => s,
        }
    })
}

/// fmi2SetTime.
///
/// # Safety
/// `c` is NULL or an instance returned by [`instantiate`] and not yet freed.
pub unsafe fn set_time<M: Model>(c: Component, time: f64) -> c_int {
    with::<M>(c, Function::SetTime, |i| i.set_time(time))
}

/// fmi2SetContinuousStates.
///
/// # Safety
/// `x` points to `nx` values when nx > 0.
pub unsafe fn set_continuous_states<M: Model>(c: Component, x: *const f64, nx: usize) -> c_int {
    const F: Function = Function::SetContinuousStates;
    with::<M>(c, F, |inst| {
        if let Err(s) = inst.enter(F) {
            return s;
        }
        match input_slice(x, nx) {
            Some(x) => inst.set_continuous_states_entered(x),
            None => inst.refuse(F, &format!("x is NULL with nx = {nx}")),
        }
    })
}

/// The Model Exchange getters of a vector: checks the array, then hands over.
///
/// # Safety
/// `out` points to `n` writable values when n > 0.
unsafe fn get_vector<M: Model>(
    c: Component,
    function: Function,
    out: *mut f64,
    n: usize,
    get: impl FnOnce(&mut Instance<M>, &mut [f64]) -> Status,
) -> c_int {
    with::<M>(c, function, |inst| {
        if let Err(s) = inst.enter(function) {
            return s;
        }
        match output_slice(out, n) {
            Some(out) => get(inst, out),
            None => inst.refuse(function, &format!("the array is NULL with n = {n}")),
        }
    })
}

/// fmi2GetDerivatives.
///
/// # Safety
/// `dx` points to `nx` writable values when nx > 0.
pub unsafe fn get_derivatives<M: Model>(c: Component, dx: *mut f64, nx: usize) -> c_int {
    get_vector::<M>(c, Function::GetDerivatives, dx, nx, |i, o| {
        i.get_derivatives_entered(o)
    })
}

/// fmi2GetEventIndicators.
///
/// # Safety
/// `z` points to `ni` writable values when ni > 0.
pub unsafe fn get_event_indicators<M: Model>(c: Component, z: *mut f64, ni: usize) -> c_int {
    get_vector::<M>(c, Function::GetEventIndicators, z, ni, |i, o| {
        i.get_event_indicators(o)
    })
}

/// fmi2GetContinuousStates.
///
/// # Safety
/// `x` points to `nx` writable values when nx > 0.
pub unsafe fn get_continuous_states<M: Model>(c: Component, x: *mut f64, nx: usize) -> c_int {
    get_vector::<M>(c, Function::GetContinuousStates, x, nx, |i, o| {
        i.get_continuous_states(o)
    })
}

/// fmi2GetNominalsOfContinuousStates.
///
/// # Safety
/// `x` points to `nx` writable values when nx > 0.
pub unsafe fn get_nominals_of_continuous_states<M: Model>(
    c: Component,
    x: *mut f64,
    nx: usize,
) -> c_int {
    get_vector::<M>(c, Function::GetNominalsOfContinuousStates, x, nx, |i, o| {
        i.get_nominals(o)
    })
}

/// fmi2SetRealInputDerivatives: not provided.
///
/// # Safety
/// `c` is NULL or an instance returned by [`instantiate`] and not yet freed.
pub unsafe fn set_real_input_derivatives<M: Model>(
    c: Component,
    _vr: *const ValueReference,
    _n: usize,
    _order: *const c_int,
    _value: *const f64,
) -> c_int {
    unsupported::<M>(
        c,
        Function::SetRealInputDerivatives,
        "canInterpolateInputs=\"false\"",
    )
}

/// fmi2GetRealOutputDerivatives: not provided.
///
/// # Safety
/// `c` is NULL or an instance returned by [`instantiate`] and not yet freed.
pub unsafe fn get_real_output_derivatives<M: Model>(
    c: Component,
    _vr: *const ValueReference,
    _n: usize,
    _order: *const c_int,
    _value: *mut f64,
) -> c_int {
    unsupported::<M>(
        c,
        Function::GetRealOutputDerivatives,
        "maxOutputDerivativeOrder=\"0\"",
    )
}

/// fmi2CancelStep: steps are synchronous.
///
/// # Safety
/// `c` is NULL or an instance returned by [`instantiate`] and not yet freed.
pub unsafe fn cancel_step<M: Model>(c: Component) -> c_int {
    unsupported::<M>(
        c,
        Function::CancelStep,
        "canRunAsynchronuously=\"false\" (fmi2DoStep never returns fmi2Pending)",
    )
}

/// fmi2GetIntegerStatus: the standard defines no Integer status.
///
/// # Safety
/// `c` is NULL or an instance returned by [`instantiate`] and not yet freed.
pub unsafe fn get_integer_status<M: Model>(c: Component, kind: c_int, _value: *mut c_int) -> c_int {
    no_status::<M>(c, Function::GetIntegerStatus, kind)
}

/// fmi2GetStringStatus: fmi2PendingStatus exists only for asynchronous steps.
///
/// # Safety
/// `c` is NULL or an instance returned by [`instantiate`] and not yet freed.
pub unsafe fn get_string_status<M: Model>(
    c: Component,
    kind: c_int,
    _value: *mut FmiString,
) -> c_int {
    no_status::<M>(c, Function::GetStringStatus, kind)
}

/// Every FMI 2.0 entry point (the 34 of Co-Simulation, the 10 of Model
/// Exchange), each signature once, as `fn name(args) -> ret = generic;`
/// where `generic` is the function of this module that implements it.
/// Calls `$apply!` with `$arg` and the list. The types `Component`,
/// `FmiString`, `FmuState`, `CallbackFunctions`, `EventInfo` and `c_int`
/// are named as the expansion site has them: the export uses this crate's
/// ([`CallbackFunctions`], [`CEventInfo`]); an importer may bring its own
/// `#[repr(C)]` structs.
#[macro_export]
macro_rules! fmi2_functions {
    ($apply:ident ! ($($arg:tt)*)) => {
        $crate::$apply! { ($($arg)*)
            fn fmi2GetTypesPlatform() -> FmiString = get_types_platform;
            fn fmi2GetVersion() -> FmiString = get_version;
            fn fmi2SetDebugLogging(c: Component, on: c_int, n: usize, categories: *const FmiString) -> c_int = set_debug_logging;
            fn fmi2Instantiate(name: FmiString, fmu_type: c_int, guid: FmiString, resources: FmiString, functions: *const CallbackFunctions, visible: c_int, logging_on: c_int) -> Component = instantiate;
            fn fmi2FreeInstance(c: Component) -> () = free_instance;
            fn fmi2SetupExperiment(c: Component, tolerance_defined: c_int, tolerance: f64, start: f64, stop_defined: c_int, stop: f64) -> c_int = setup_experiment;
            fn fmi2EnterInitializationMode(c: Component) -> c_int = enter_initialization_mode;
            fn fmi2ExitInitializationMode(c: Component) -> c_int = exit_initialization_mode;
            fn fmi2Terminate(c: Component) -> c_int = terminate;
            fn fmi2Reset(c: Component) -> c_int = reset;
            fn fmi2GetReal(c: Component, vr: *const u32, n: usize, value: *mut f64) -> c_int = get_real;
            fn fmi2GetInteger(c: Component, vr: *const u32, n: usize, value: *mut c_int) -> c_int = get_integer;
            fn fmi2GetBoolean(c: Component, vr: *const u32, n: usize, value: *mut c_int) -> c_int = get_boolean;
            fn fmi2GetString(c: Component, vr: *const u32, n: usize, value: *mut FmiString) -> c_int = get_string;
            fn fmi2SetReal(c: Component, vr: *const u32, n: usize, value: *const f64) -> c_int = set_real;
            fn fmi2SetInteger(c: Component, vr: *const u32, n: usize, value: *const c_int) -> c_int = set_integer;
            fn fmi2SetBoolean(c: Component, vr: *const u32, n: usize, value: *const c_int) -> c_int = set_boolean;
            fn fmi2SetString(c: Component, vr: *const u32, n: usize, value: *const FmiString) -> c_int = set_string;
            fn fmi2GetFMUstate(c: Component, state: *mut FmuState) -> c_int = get_fmu_state;
            fn fmi2SetFMUstate(c: Component, state: FmuState) -> c_int = set_fmu_state;
            fn fmi2FreeFMUstate(c: Component, state: *mut FmuState) -> c_int = free_fmu_state;
            fn fmi2SerializedFMUstateSize(c: Component, state: FmuState, size: *mut usize) -> c_int = serialized_fmu_state_size;
            fn fmi2SerializeFMUstate(c: Component, state: FmuState, bytes: *mut ::std::ffi::c_char, size: usize) -> c_int = serialize_fmu_state;
            fn fmi2DeSerializeFMUstate(c: Component, bytes: *const ::std::ffi::c_char, size: usize, state: *mut FmuState) -> c_int = deserialize_fmu_state;
            fn fmi2GetDirectionalDerivative(c: Component, unknown: *const u32, n_unknown: usize, known: *const u32, n_known: usize, dv_known: *const f64, dv_unknown: *mut f64) -> c_int = get_directional_derivative;
            fn fmi2SetRealInputDerivatives(c: Component, vr: *const u32, n: usize, order: *const c_int, value: *const f64) -> c_int = set_real_input_derivatives;
            fn fmi2GetRealOutputDerivatives(c: Component, vr: *const u32, n: usize, order: *const c_int, value: *mut f64) -> c_int = get_real_output_derivatives;
            fn fmi2DoStep(c: Component, t: f64, h: f64, no_set_prior: c_int) -> c_int = do_step;
            fn fmi2CancelStep(c: Component) -> c_int = cancel_step;
            fn fmi2GetStatus(c: Component, kind: c_int, value: *mut c_int) -> c_int = get_status;
            fn fmi2GetRealStatus(c: Component, kind: c_int, value: *mut f64) -> c_int = get_real_status;
            fn fmi2GetIntegerStatus(c: Component, kind: c_int, value: *mut c_int) -> c_int = get_integer_status;
            fn fmi2GetBooleanStatus(c: Component, kind: c_int, value: *mut c_int) -> c_int = get_boolean_status;
            fn fmi2GetStringStatus(c: Component, kind: c_int, value: *mut FmiString) -> c_int = get_string_status;
            fn fmi2EnterEventMode(c: Component) -> c_int = enter_event_mode;
            fn fmi2NewDiscreteStates(c: Component, info: *mut EventInfo) -> c_int = new_discrete_states;
            fn fmi2EnterContinuousTimeMode(c: Component) -> c_int = enter_continuous_time_mode;
            fn fmi2CompletedIntegratorStep(c: Component, no_set_prior: c_int, enter_event_mode: *mut c_int, terminate: *mut c_int) -> c_int = completed_integrator_step;
            fn fmi2SetTime(c: Component, time: f64) -> c_int = set_time;
            fn fmi2SetContinuousStates(c: Component, x: *const f64, nx: usize) -> c_int = set_continuous_states;
            fn fmi2GetEventIndicators(c: Component, z: *mut f64, ni: usize) -> c_int = get_event_indicators;
            fn fmi2GetContinuousStates(c: Component, x: *mut f64, nx: usize) -> c_int = get_continuous_states;
            fn fmi2GetDerivatives(c: Component, dx: *mut f64, nx: usize) -> c_int = get_derivatives;
            fn fmi2GetNominalsOfContinuousStates(c: Component, x: *mut f64, nx: usize) -> c_int = get_nominals_of_continuous_states;
        }
    };
}

/// Exports the 44 FMI 2.0 entry points for a [`Model`] type (one line in
/// the model's `cdylib` crate: `fmi2::export_fmi2!(MyModel);`).
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        $crate::fmi2_functions!(__export_fmi2_functions!($model));
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __export_fmi2_functions {
    (($model:ty) $(fn $name:ident($($a:ident : $t:ty),*) -> $r:ty = $f:ident;)*) => {
        #[allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
        mod fmi2_entry_points {
            use super::*;
            use ::std::ffi::c_int;
            use $crate::ffi::{CallbackFunctions, CEventInfo as EventInfo, Component, FmiString, FmuState};
            $(
                #[no_mangle]
                pub unsafe extern "C" fn $name($($a: $t),*) -> $r {
                    $crate::ffi::$f::<$model>($($a),*)
                }
            )*
        }
    };
}

/// The table of every FMI 2.0 entry point, loaded from a shared library by
/// `libloading` (in the crate that expands it, where `Component`,
/// `FmiString`, `FmuState`, `CallbackFunctions`, `EventInfo` and `c_int`
/// are in scope): `fmi2::fmi2_functions!(fmi2_importer!(Api))` defines
/// `struct Api` with a field per function, `Api::load(&library)` and
/// `Api::NAMES`.
#[macro_export]
macro_rules! fmi2_importer {
    (($api:ident) $(fn $name:ident($($a:ident : $t:ty),*) -> $r:ty = $f:ident;)*) => {
        /// The FMI 2.0 entry points of a loaded library.
        #[allow(non_snake_case, dead_code)]
        pub struct $api {
            $(
                #[doc = stringify!($name)]
                pub $name: unsafe extern "C" fn($($t),*) -> $r,
            )*
        }

        impl $api {
            /// The names of the entry points, in the list's order.
            pub const NAMES: &'static [&'static str] = &[$(stringify!($name)),*];

            /// Resolves every entry point of `library`.
            ///
            /// # Safety
            /// `library` is an FMI 2.0 binary whose symbols have these signatures.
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
