//! A minimal FMI 2.0 importer (Co-Simulation and Model Exchange) over libloading, for the tests and
//! the benchmark: it loads a model's built library ([`Model`]) and calls its
//! C ABI exactly as an importer does, collecting everything the FMU logs.

#![allow(clippy::missing_safety_doc)]

pub mod harness3;

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use fmi_core::ModelTable;

/// fmi2Status values.
pub const OK: c_int = 0;
/// fmi2Warning.
pub const WARNING: c_int = 1;
/// fmi2Discard.
pub const DISCARD: c_int = 2;
/// fmi2Error.
pub const ERROR: c_int = 3;
/// fmi2ModelExchange.
pub const MODEL_EXCHANGE: c_int = 0;
/// fmi2CoSimulation.
pub const CO_SIMULATION: c_int = 1;

/// One call of the logger.
#[derive(Debug, Clone, PartialEq)]
pub struct LogRecord {
    /// The componentEnvironment pointer passed back, as an address.
    pub env: usize,
    /// instanceName as passed.
    pub instance: String,
    /// fmi2Status.
    pub status: c_int,
    /// Category.
    pub category: String,
    /// The format string as passed (the FMU passes "%s").
    pub format: String,
    /// The message, formatted by vsnprintf from the format and its arguments.
    pub message: String,
}

/// What the logger writes into: componentEnvironment points here. The first
/// field is read by the C logger (`abi/logger.c`), which formats the message
/// and calls it back.
#[repr(C)]
pub struct LogStore {
    record: RecordFn,
    records: Mutex<Vec<LogRecord>>,
}

type RecordFn = unsafe extern "C" fn(
    *mut c_void,
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const c_char,
);

impl Default for LogStore {
    fn default() -> Self {
        LogStore {
            record,
            records: Mutex::new(Vec::new()),
        }
    }
}

/// fmi2CallbackLogger: variadic, as in fmi2FunctionTypes.h.
pub type LoggerFn =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);

extern "C" {
    /// The C logger of `abi/logger.c`.
    fn fmu_tests_logger(
        env: *mut c_void,
        instance: *const c_char,
        status: c_int,
        category: *const c_char,
        format: *const c_char,
        ...
    );
}

/// The importer's logger to pass in fmi2CallbackFunctions.
pub fn logger() -> LoggerFn {
    fmu_tests_logger
}

/// Called back by the C logger with the format and the formatted message.
unsafe extern "C" fn record(
    env: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    format: *const c_char,
    message: *const c_char,
) {
    let text = |p: *const c_char| {
        if p.is_null() {
            String::from("<NULL>")
        } else {
            CStr::from_ptr(p).to_string_lossy().into_owned()
        }
    };
    let record = LogRecord {
        env: env as usize,
        instance: text(instance),
        status,
        category: text(category),
        format: text(format),
        message: text(message),
    };
    if let Some(store) = (env as *const LogStore).as_ref() {
        store.records.lock().unwrap().push(record);
    }
}

/// fmi2CallbackFunctions.
#[repr(C)]
pub struct CallbackFunctions {
    /// Logger.
    pub logger: Option<LoggerFn>,
    /// allocateMemory.
    pub allocate: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// freeMemory.
    pub free: Option<unsafe extern "C" fn(*mut c_void)>,
    /// stepFinished.
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    /// componentEnvironment.
    pub env: *mut c_void,
}

unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    extern "C" {
        fn calloc(n: usize, size: usize) -> *mut c_void;
    }
    calloc(n, size)
}

unsafe extern "C" fn free(p: *mut c_void) {
    extern "C" {
        #[link_name = "free"]
        fn c_free(p: *mut c_void);
    }
    c_free(p)
}

/// Every entry point, resolved once: the table is expanded from the same
/// signatures the libraries export (`fmi2::fmi2_functions!`), with the
/// importer's own names for the C types (and its own `CallbackFunctions`
/// and `EventInfo`).
mod c_api {
    use super::{CallbackFunctions, EventInfo};
    use std::ffi::{c_char, c_int, c_void};
    type Component = *mut c_void;
    type FmiString = *const c_char;
    type FmuState = *mut c_void;
    fmi2::fmi2_functions!(fmi2_importer!(Api));
}
pub use c_api::Api;

/// fmi2EventInfo, as in fmi2FunctionTypes.h.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventInfo {
    /// newDiscreteStatesNeeded.
    pub new_discrete_states_needed: c_int,
    /// terminateSimulation.
    pub terminate_simulation: c_int,
    /// nominalsOfContinuousStatesChanged.
    pub nominals_changed: c_int,
    /// valuesOfContinuousStatesChanged.
    pub values_changed: c_int,
    /// nextEventTimeDefined.
    pub next_event_time_defined: c_int,
    /// nextEventTime.
    pub next_event_time: f64,
}

impl Default for EventInfo {
    /// Every flag set and a time, so that a test sees what the FMU wrote.
    fn default() -> Self {
        EventInfo {
            new_discrete_states_needed: 7,
            terminate_simulation: 7,
            nominals_changed: 7,
            values_changed: 7,
            next_event_time_defined: 7,
            next_event_time: f64::NAN,
        }
    }
}

/// The names of all 44 entry points: the common ones, Co-Simulation's, then
/// Model Exchange's.
pub const ENTRY_POINTS: [&str; 44] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetNominalsOfContinuousStates",
];

/// A model's shared library as the tests find it.
pub struct Model {
    /// The cdylib's file stem (`lib<stem>.so`).
    pub stem: &'static str,
    /// An environment variable that overrides the path (for example the
    /// binary unpacked from the `.fmu`).
    pub env: &'static str,
    /// The model's table: its GUID and variables.
    pub table: fn() -> Arc<ModelTable>,
}

/// FlexibleBeam.
pub const FLEXIBLE_BEAM: Model = Model {
    stem: "flexible_beam_cdylib",
    env: "FLEXIBLE_BEAM_LIB",
    table: flexible_beam::variables::table,
};

/// BeamController.
pub const BEAM_CONTROLLER: Model = Model {
    stem: "beam_controller_cdylib",
    env: "BEAM_CONTROLLER_LIB",
    table: beam_controller::variables::table,
};

/// A table read from a model library's own description (the models written
/// with fmi-export alone are not linked into the tests: their libraries
/// export the FMI symbols too).
fn described(model: &Model) -> Arc<ModelTable> {
    let description = fmi_export::description::describe_library(&library_path(model))
        .unwrap_or_else(|e| panic!("{e}"));
    Arc::new(description.table().unwrap_or_else(|e| panic!("{e}")))
}

macro_rules! reference_model {
    ($(#[$doc:meta])* $name:ident, $table:ident, $stem:literal, $env:literal) => {
        fn $table() -> Arc<ModelTable> {
            static TABLE: std::sync::OnceLock<Arc<ModelTable>> = std::sync::OnceLock::new();
            Arc::clone(TABLE.get_or_init(|| described(&$name)))
        }

        $(#[$doc])*
        pub const $name: Model = Model {
            stem: $stem,
            env: $env,
            table: $table,
        };
    };
}

reference_model!(
    /// The Reference-FMUs' BouncingBall, written with fmi-export: a state event.
    BOUNCING_BALL, bouncing_ball_table, "bouncing_ball", "BOUNCING_BALL_LIB"
);
reference_model!(
    /// The Reference-FMUs' Stair: time events, terminateSimulation.
    STAIR, stair_table, "stair", "STAIR_LIB"
);
reference_model!(
    /// The Reference-FMUs' Feedthrough: every type.
    FEEDTHROUGH, feedthrough_table, "feedthrough", "FEEDTHROUGH_LIB"
);
reference_model!(
    /// The Reference-FMUs' Dahlquist.
    DAHLQUIST, dahlquist_table, "dahlquist", "DAHLQUIST_LIB"
);
reference_model!(
    /// The Reference-FMUs' VanDerPol.
    VAN_DER_POL, van_der_pol_table, "van_der_pol", "VAN_DER_POL_LIB"
);

impl Library {
    /// The value reference of the variable named `name`.
    pub fn vr(&self, name: &str) -> u32 {
        let info = self.table.info();
        let i = info
            .index_of(name)
            .unwrap_or_else(|| panic!("no variable {name}"));
        info.variables[i].value_reference
    }
}

/// A loaded model library.
pub struct Library {
    /// Keeps the library mapped while the function pointers are used.
    pub lib: libloading::Library,
    /// The entry points.
    pub api: Api,
    /// The model's table (for its GUID).
    pub table: Arc<ModelTable>,
}

/// Where the library of `model` is: `$<model.env>` when set, else in the
/// target directory beside the test executable, where cargo puts the cdylib
/// of the model's `-cdylib` dependency.
pub fn library_path(model: &Model) -> PathBuf {
    if let Some(p) = std::env::var_os(model.env) {
        return PathBuf::from(p);
    }
    let exe = std::env::current_exe().expect("test executable path");
    let dir = exe.parent().expect("executable directory");
    let file = format!("lib{}.so", model.stem);
    for candidate in [dir.join(&file), dir.join("deps").join(&file)] {
        if candidate.exists() {
            return candidate;
        }
    }
    if let Some(parent) = dir.parent() {
        let candidate = parent.join(&file);
        if candidate.exists() {
            return candidate;
        }
    }
    panic!(
        "{file} not found beside {} (build it with cargo build, or set {})",
        exe.display(),
        model.env
    );
}

impl Library {
    /// Loads FlexibleBeam's library and resolves all 44 entry points.
    pub fn load() -> Library {
        Self::load_model(&FLEXIBLE_BEAM)
    }

    /// Loads `model`'s library and resolves all 44 entry points.
    pub fn load_model(model: &Model) -> Library {
        Self::load_path(&library_path(model), (model.table)())
    }

    /// Loads the FMI 2.0 library at `path` (another exporter's, say) with
    /// `table` for the GUID the instantiations pass.
    pub fn load_path(path: &std::path::Path, table: Arc<ModelTable>) -> Library {
        // SAFETY: loading our own FMU library; its initialisers are Rust's.
        unsafe {
            let lib = libloading::Library::new(path)
                .unwrap_or_else(|e| panic!("loading {}: {e}", path.display()));
            let api = Api::load(&lib).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            Library { lib, api, table }
        }
    }

    /// fmi2Instantiate with our logger; `None` when the FMU returns NULL.
    /// The log store outlives the attempt either way.
    pub fn instantiate_with(
        &self,
        name: Option<&str>,
        fmu_type: c_int,
        guid: Option<&str>,
    ) -> (Option<Instance<'_>>, Box<LogStore>) {
        self.instantiate_full(name, fmu_type, guid, false)
    }

    /// fmi2Instantiate with our logger and `loggingOn`.
    pub fn instantiate_full(
        &self,
        name: Option<&str>,
        fmu_type: c_int,
        guid: Option<&str>,
        logging_on: bool,
    ) -> (Option<Instance<'_>>, Box<LogStore>) {
        let store = Box::<LogStore>::default();
        let callbacks = Box::new(CallbackFunctions {
            logger: Some(logger()),
            allocate: Some(allocate),
            free: Some(free),
            step_finished: None,
            env: &*store as *const LogStore as *mut c_void,
        });
        let name_c = name.map(|n| CString::new(n).unwrap());
        let guid_c = guid.map(|g| CString::new(g).unwrap());
        let ptr = |s: &Option<CString>| s.as_ref().map_or(std::ptr::null(), |c| c.as_ptr());
        // SAFETY: valid strings or NULL, a callbacks struct that outlives the instance.
        let c = unsafe {
            (self.api.fmi2Instantiate)(
                ptr(&name_c),
                fmu_type,
                ptr(&guid_c),
                c"file:///nonexistent".as_ptr(),
                &*callbacks,
                0,
                c_int::from(logging_on),
            )
        };
        if c.is_null() {
            (None, store)
        } else {
            let log = &*store as *const LogStore;
            (
                Some(Instance {
                    lib: self,
                    c,
                    _callbacks: callbacks,
                    log,
                }),
                store,
            )
        }
    }

    /// A co-simulation instance with the right GUID.
    pub fn instantiate(&self, name: &str) -> (Instance<'_>, Box<LogStore>) {
        self.instantiate_as(name, false)
    }

    /// A co-simulation instance with the right GUID and loggingOn = true.
    pub fn instantiate_logging(&self, name: &str) -> (Instance<'_>, Box<LogStore>) {
        self.instantiate_as(name, true)
    }

    /// A Model Exchange instance with the right GUID.
    pub fn instantiate_me(&self, name: &str) -> (Instance<'_>, Box<LogStore>) {
        self.instantiate_typed(name, MODEL_EXCHANGE, false)
    }

    fn instantiate_as(&self, name: &str, logging_on: bool) -> (Instance<'_>, Box<LogStore>) {
        self.instantiate_typed(name, CO_SIMULATION, logging_on)
    }

    fn instantiate_typed(
        &self,
        name: &str,
        fmu_type: c_int,
        logging_on: bool,
    ) -> (Instance<'_>, Box<LogStore>) {
        let guid = self.table.guid().to_owned();
        let (i, store) = self.instantiate_full(Some(name), fmu_type, Some(&guid), logging_on);
        (
            i.expect("instantiation with the right GUID succeeds"),
            store,
        )
    }
}

impl LogStore {
    /// Everything logged so far.
    pub fn records(&self) -> Vec<LogRecord> {
        self.records.lock().unwrap().clone()
    }

    /// The last message logged.
    pub fn last(&self) -> Option<LogRecord> {
        self.records.lock().unwrap().last().cloned()
    }

    /// Forgets what was logged.
    pub fn clear(&self) {
        self.records.lock().unwrap().clear();
    }
}

/// A live instance; freed on drop.
pub struct Instance<'a> {
    lib: &'a Library,
    /// The fmi2Component.
    pub c: *mut c_void,
    _callbacks: Box<CallbackFunctions>,
    log: *const LogStore,
}

impl Instance<'_> {
    /// The entry points.
    pub fn api(&self) -> &Api {
        &self.lib.api
    }

    /// The last logged record.
    pub fn last_log(&self) -> Option<LogRecord> {
        // SAFETY: the store is boxed by the caller and outlives the instance.
        unsafe { (*self.log).last() }
    }

    /// setupExperiment(start 0, no stop), enter and exit initialization.
    pub fn initialize(&self) -> c_int {
        unsafe {
            let s = (self.api().fmi2SetupExperiment)(self.c, 0, 0.0, 0.0, 0, 0.0);
            if s != OK {
                return s;
            }
            let s = (self.api().fmi2EnterInitializationMode)(self.c);
            if s != OK {
                return s;
            }
            (self.api().fmi2ExitInitializationMode)(self.c)
        }
    }

    /// Model Exchange: setupExperiment(start 0, no stop), initialization,
    /// fmi2NewDiscreteStates once and continuous-time mode.
    pub fn initialize_me(&self) -> c_int {
        let s = self.initialize();
        if s != OK {
            return s;
        }
        let (s, _) = self.new_discrete_states();
        if s != OK {
            return s;
        }
        unsafe { (self.api().fmi2EnterContinuousTimeMode)(self.c) }
    }

    /// fmi2NewDiscreteStates.
    pub fn new_discrete_states(&self) -> (c_int, EventInfo) {
        let mut info = EventInfo::default();
        let s = unsafe { (self.api().fmi2NewDiscreteStates)(self.c, &mut info) };
        (s, info)
    }

    /// fmi2SetTime.
    pub fn set_time(&self, t: f64) -> c_int {
        unsafe { (self.api().fmi2SetTime)(self.c, t) }
    }

    /// fmi2GetContinuousStates of `n` states.
    pub fn continuous_states(&self, n: usize) -> (c_int, Vec<f64>) {
        let mut x = vec![f64::NAN; n];
        let s = unsafe { (self.api().fmi2GetContinuousStates)(self.c, x.as_mut_ptr(), n) };
        (s, x)
    }

    /// fmi2SetContinuousStates.
    pub fn set_continuous_states(&self, x: &[f64]) -> c_int {
        unsafe { (self.api().fmi2SetContinuousStates)(self.c, x.as_ptr(), x.len()) }
    }

    /// fmi2GetDerivatives of `n` states.
    pub fn derivatives(&self, n: usize) -> (c_int, Vec<f64>) {
        let mut dx = vec![f64::NAN; n];
        let s = unsafe { (self.api().fmi2GetDerivatives)(self.c, dx.as_mut_ptr(), n) };
        (s, dx)
    }

    /// fmi2GetNominalsOfContinuousStates of `n` states.
    pub fn nominals(&self, n: usize) -> (c_int, Vec<f64>) {
        let mut x = vec![f64::NAN; n];
        let s =
            unsafe { (self.api().fmi2GetNominalsOfContinuousStates)(self.c, x.as_mut_ptr(), n) };
        (s, x)
    }

    /// fmi2CompletedIntegratorStep: (status, enterEventMode, terminateSimulation).
    pub fn completed_integrator_step(&self) -> (c_int, c_int, c_int) {
        let (mut event, mut terminate) = (7, 7);
        let s = unsafe {
            (self.api().fmi2CompletedIntegratorStep)(self.c, 1, &mut event, &mut terminate)
        };
        (s, event, terminate)
    }

    /// fmi2SetReal.
    pub fn set_real(&self, vr: &[u32], v: &[f64]) -> c_int {
        assert_eq!(vr.len(), v.len());
        unsafe { (self.api().fmi2SetReal)(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }

    /// fmi2SetInteger.
    pub fn set_integer(&self, vr: &[u32], v: &[c_int]) -> c_int {
        unsafe { (self.api().fmi2SetInteger)(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }

    /// fmi2SetBoolean.
    pub fn set_boolean(&self, vr: &[u32], v: &[c_int]) -> c_int {
        unsafe { (self.api().fmi2SetBoolean)(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }

    /// fmi2GetReal.
    pub fn get_real(&self, vr: &[u32]) -> (c_int, Vec<f64>) {
        let mut out = vec![f64::NAN; vr.len()];
        let s =
            unsafe { (self.api().fmi2GetReal)(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) };
        (s, out)
    }

    /// fmi2GetInteger.
    pub fn get_integer(&self, vr: &[u32]) -> (c_int, Vec<c_int>) {
        let mut out = vec![-1; vr.len()];
        let s =
            unsafe { (self.api().fmi2GetInteger)(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) };
        (s, out)
    }

    /// fmi2GetBoolean.
    pub fn get_boolean(&self, vr: &[u32]) -> (c_int, Vec<c_int>) {
        let mut out = vec![-1; vr.len()];
        let s =
            unsafe { (self.api().fmi2GetBoolean)(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) };
        (s, out)
    }

    /// fmi2DoStep, as a master that never rolls back
    /// (noSetFMUStatePriorToCurrentPoint = fmi2True).
    pub fn do_step(&self, t: f64, h: f64) -> c_int {
        unsafe { (self.api().fmi2DoStep)(self.c, t, h, 1) }
    }

    /// fmi2DoStep, as a master that may roll back to an earlier state
    /// (noSetFMUStatePriorToCurrentPoint = fmi2False).
    pub fn do_step_keeping_states(&self, t: f64, h: f64) -> c_int {
        unsafe { (self.api().fmi2DoStep)(self.c, t, h, 0) }
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        unsafe { (self.lib.api.fmi2FreeInstance)(self.c) }
    }
}

/// An fmi2FMUstate owned by the test; freed through the FMU on drop.
pub struct FmuState<'s> {
    inst: &'s Instance<'s>,
    /// The fmi2FMUstate pointer (NULL once freed).
    pub ptr: *mut c_void,
}

// The state methods pass the caller's pointer on unchecked on purpose: the FMU
// under test must recognise NULL and foreign state pointers itself.
#[allow(clippy::not_unsafe_ptr_arg_deref)]
impl Instance<'_> {
    /// fmi2GetFMUstate into a new state.
    pub fn get_state(&self) -> (c_int, FmuState<'_>) {
        let mut ptr = std::ptr::null_mut();
        let s = unsafe { (self.api().fmi2GetFMUstate)(self.c, &mut ptr) };
        (s, FmuState { inst: self, ptr })
    }

    /// fmi2SetFMUstate.
    pub fn set_state(&self, state: *mut c_void) -> c_int {
        unsafe { (self.api().fmi2SetFMUstate)(self.c, state) }
    }

    /// fmi2SerializedFMUstateSize then fmi2SerializeFMUstate.
    pub fn serialize(&self, state: *mut c_void) -> Result<Vec<u8>, c_int> {
        let mut size = 0usize;
        let s = unsafe { (self.api().fmi2SerializedFMUstateSize)(self.c, state, &mut size) };
        if s != OK {
            return Err(s);
        }
        let mut bytes = vec![0u8; size];
        let s = unsafe {
            (self.api().fmi2SerializeFMUstate)(self.c, state, bytes.as_mut_ptr().cast(), size)
        };
        if s != OK {
            return Err(s);
        }
        Ok(bytes)
    }

    /// fmi2DeSerializeFMUstate into a new state.
    pub fn deserialize(&self, bytes: &[u8]) -> (c_int, FmuState<'_>) {
        let mut ptr = std::ptr::null_mut();
        let s = unsafe {
            (self.api().fmi2DeSerializeFMUstate)(
                self.c,
                bytes.as_ptr().cast(),
                bytes.len(),
                &mut ptr,
            )
        };
        (s, FmuState { inst: self, ptr })
    }

    /// fmi2GetDirectionalDerivative.
    pub fn directional_derivative(
        &self,
        unknown: &[u32],
        known: &[u32],
        seed: &[f64],
    ) -> (c_int, Vec<f64>) {
        let mut out = vec![f64::NAN; unknown.len()];
        let s = unsafe {
            (self.api().fmi2GetDirectionalDerivative)(
                self.c,
                unknown.as_ptr(),
                unknown.len(),
                known.as_ptr(),
                known.len(),
                seed.as_ptr(),
                out.as_mut_ptr(),
            )
        };
        (s, out)
    }
}

impl Drop for FmuState<'_> {
    fn drop(&mut self) {
        if !self.ptr.is_null() {
            unsafe { (self.inst.api().fmi2FreeFMUstate)(self.inst.c, &mut self.ptr) };
        }
    }
}
