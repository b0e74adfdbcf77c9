//! The FMI 3.0 importer of the tests: the entry points of a model library
//! loaded by libloading into the table that `fmi3::fmi3_functions!` defines
//! from the same signatures the library exports, a logger that records, and
//! helpers that drive an instance into each state.

use std::ffi::{c_char, c_void, CStr, CString};
use std::sync::{Arc, Mutex};

use fmi_core::ModelTable;

use crate::{library_path, Model};

fmi3::fmi3_functions!(fmi3_importer!(Api3));

// fmi3Status has fmi2Status's values (OK 0 to Error 3).
pub use crate::{DISCARD, ERROR, OK, WARNING};

/// One call of the logger: status, category, message.
#[derive(Debug, Clone, PartialEq)]
pub struct Record3 {
    /// fmi3Status.
    pub status: i32,
    /// Category.
    pub category: String,
    /// Message.
    pub message: String,
}

/// What instanceEnvironment points to.
#[derive(Default)]
pub struct Log3 {
    records: Mutex<Vec<Record3>>,
}

impl Log3 {
    /// Everything logged so far.
    pub fn records(&self) -> Vec<Record3> {
        self.records.lock().unwrap().clone()
    }

    /// Whether any message contains `text`.
    pub fn contains(&self, text: &str) -> bool {
        self.records().iter().any(|r| r.message.contains(text))
    }

    /// Forgets what was logged.
    pub fn clear(&self) {
        self.records.lock().unwrap().clear();
    }
}

/// fmi3LogMessageCallback: records into the [`Log3`] behind `env`.
///
/// # Safety
/// `env` is NULL or a live `Log3`; the strings are NUL-terminated or NULL.
pub unsafe extern "C" fn log_message(
    env: *mut c_void,
    status: i32,
    category: *const c_char,
    message: *const c_char,
) {
    let text = |p: *const c_char| {
        if p.is_null() {
            String::from("<NULL>")
        } else {
            CStr::from_ptr(p).to_string_lossy().into_owned()
        }
    };
    if let Some(store) = (env as *const Log3).as_ref() {
        store.records.lock().unwrap().push(Record3 {
            status,
            category: text(category),
            message: text(message),
        });
    }
}

/// A loaded library with its FMI 3.0 entry points.
pub struct Library3 {
    /// Keeps the library mapped.
    pub lib: libloading::Library,
    /// The entry points.
    pub api: Api3,
    /// The model's table.
    pub table: Arc<ModelTable>,
    token: CString,
}

/// The interface of an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// fmi3InstantiateCoSimulation.
    CoSimulation,
    /// fmi3InstantiateModelExchange.
    ModelExchange,
}

impl Library3 {
    /// Loads `model`'s library and resolves every FMI 3.0 entry point.
    pub fn load(model: &Model) -> Library3 {
        let path = library_path(model);
        // SAFETY: our own FMU library, whose symbols have these signatures.
        unsafe {
            let lib = libloading::Library::new(&path)
                .unwrap_or_else(|e| panic!("loading {}: {e}", path.display()));
            let api = Api3::load(&lib).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let table = (model.table)();
            let token = CString::new(table.guid()).unwrap();
            Library3 {
                lib,
                api,
                table,
                token,
            }
        }
    }

    /// The FMI 3.0 value reference of the variable `name` (its row + 1).
    pub fn vr(&self, name: &str) -> u32 {
        let p = self
            .table
            .info()
            .index_of(name)
            .unwrap_or_else(|| panic!("no variable {name}"));
        fmi_core::fmi3_view::value_reference(p)
    }

    /// A new instance of `kind` (logging on), with its log.
    pub fn instantiate(&self, kind: Kind) -> (Instance3<'_>, Box<Log3>) {
        self.instantiate_with(kind, true)
    }

    /// A new instance of `kind` with `loggingOn`.
    pub fn instantiate_with(&self, kind: Kind, logging_on: bool) -> (Instance3<'_>, Box<Log3>) {
        let log = Box::<Log3>::default();
        let env = &*log as *const Log3 as *mut c_void;
        let name = c"fmi3 test";
        // SAFETY: valid strings and a logger that outlives the instance (the Box).
        let c = unsafe {
            match kind {
                Kind::CoSimulation => (self.api.fmi3InstantiateCoSimulation)(
                    name.as_ptr(),
                    self.token.as_ptr(),
                    std::ptr::null(),
                    0,
                    u8::from(logging_on),
                    0,
                    0,
                    std::ptr::null(),
                    0,
                    env,
                    Some(log_message),
                    None,
                ),
                Kind::ModelExchange => (self.api.fmi3InstantiateModelExchange)(
                    name.as_ptr(),
                    self.token.as_ptr(),
                    std::ptr::null(),
                    0,
                    u8::from(logging_on),
                    env,
                    Some(log_message),
                ),
            }
        };
        assert!(!c.is_null(), "instantiation failed: {:?}", log.records());
        (Instance3 { lib: self, c, kind }, log)
    }
}

/// A live instance, freed on drop.
pub struct Instance3<'a> {
    /// Its library.
    pub lib: &'a Library3,
    /// fmi3Instance.
    pub c: *mut c_void,
    /// Its interface.
    pub kind: Kind,
}

impl Drop for Instance3<'_> {
    fn drop(&mut self) {
        // SAFETY: a live instance of this library.
        unsafe { (self.lib.api.fmi3FreeInstance)(self.c) }
    }
}

impl Instance3<'_> {
    /// The entry points.
    pub fn api(&self) -> &Api3 {
        &self.lib.api
    }

    /// fmi3EnterInitializationMode (start 0, no stop time) and fmi3ExitInitializationMode.
    pub fn initialize(&self) -> i32 {
        // SAFETY: a live instance.
        unsafe {
            let s = (self.api().fmi3EnterInitializationMode)(self.c, 0, 0.0, 0.0, 0, 0.0);
            if s != OK {
                return s;
            }
            (self.api().fmi3ExitInitializationMode)(self.c)
        }
    }

    /// fmi3SetFloat64.
    pub fn set_f64(&self, vrs: &[u32], values: &[f64]) -> i32 {
        // SAFETY: arrays of their lengths.
        unsafe {
            (self.api().fmi3SetFloat64)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        }
    }

    /// fmi3GetFloat64 of `n` values.
    pub fn get_f64(&self, vrs: &[u32], n: usize) -> (i32, Vec<f64>) {
        let mut out = vec![0.0; n];
        // SAFETY: arrays of their lengths.
        let s = unsafe {
            (self.api().fmi3GetFloat64)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), n)
        };
        (s, out)
    }

    /// fmi3SetUInt64.
    pub fn set_u64(&self, vrs: &[u32], values: &[u64]) -> i32 {
        // SAFETY: arrays of their lengths.
        unsafe {
            (self.api().fmi3SetUInt64)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        }
    }

    /// fmi3SetBoolean.
    pub fn set_bool(&self, vrs: &[u32], values: &[bool]) -> i32 {
        let bytes: Vec<u8> = values.iter().map(|&b| u8::from(b)).collect();
        // SAFETY: arrays of their lengths.
        unsafe {
            (self.api().fmi3SetBoolean)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                bytes.as_ptr(),
                bytes.len(),
            )
        }
    }

    /// fmi3DoStep, returning the status and lastSuccessfulTime.
    pub fn do_step(&self, t: f64, h: f64) -> (i32, f64) {
        let (mut a, mut b, mut e, mut last) = (0u8, 0u8, 0u8, f64::NAN);
        // SAFETY: writable outputs.
        let s =
            unsafe { (self.api().fmi3DoStep)(self.c, t, h, 1, &mut a, &mut b, &mut e, &mut last) };
        assert_eq!(
            (a, b, e),
            (0, 0, 0),
            "no events, no termination, no early return"
        );
        (s, last)
    }

    /// Sets n_modes in Configuration Mode (from Instantiated).
    pub fn configure_modes(&self, n: u64) -> i32 {
        // SAFETY: a live instance.
        unsafe {
            let s = (self.api().fmi3EnterConfigurationMode)(self.c);
            if s != OK {
                return s;
            }
            let s = self.set_u64(&[self.lib.vr("n_modes")], &[n]);
            if s != OK {
                return s;
            }
            (self.api().fmi3ExitConfigurationMode)(self.c)
        }
    }

    /// The serialized FMU state of the instance now.
    pub fn serialized(&self) -> Vec<u8> {
        let api = self.api();
        let mut state = std::ptr::null_mut();
        // SAFETY: a live instance and its own state.
        unsafe {
            assert_eq!((api.fmi3GetFMUState)(self.c, &mut state), OK);
            let mut size = 0usize;
            assert_eq!(
                (api.fmi3SerializedFMUStateSize)(self.c, state, &mut size),
                OK
            );
            let mut bytes = vec![0u8; size];
            assert_eq!(
                (api.fmi3SerializeFMUState)(self.c, state, bytes.as_mut_ptr(), size),
                OK
            );
            assert_eq!((api.fmi3FreeFMUState)(self.c, &mut state), OK);
            bytes
        }
    }
}
