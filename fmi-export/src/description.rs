//! What a model's shared library tells the packaging tool about itself:
//! its variable table and identity ([`ModelInfo`]), its GUID, and its
//! documentation sections, as JSON behind one exported C function,
//! `fmi_export_description`. Both sides of that interface are here, with
//! its only `unsafe` code: the export ([`export_description!`](crate::export_description)) and,
//! with the `loader` feature, the reading ([`describe_library`]).

use fmi_core::{Model, ModelInfo, ModelTable};
use serde::{Deserialize, Serialize};

/// The name of the exported function (`char *fmi_export_description(void)`):
/// the description as NUL-terminated JSON, owned by the caller, who returns
/// it to [`FREE_SYMBOL`].
pub const SYMBOL: &str = "fmi_export_description";

/// The name of the function that frees what [`SYMBOL`] returned
/// (`void fmi_export_description_free(char *)`). Nothing the description
/// allocates outlives the call pair: a library loaded to be described and
/// unloaded again leaves no memory behind.
pub const FREE_SYMBOL: &str = "fmi_export_description_free";

/// The version of the description's format.
pub const FORMAT: u32 = 1;

/// A model as its library describes it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Description {
    /// The format's version ([`FORMAT`]).
    pub format: u32,
    /// Identity, capabilities and variable table.
    pub info: ModelInfo,
    /// The GUID the library computes from it (the reader checks that the
    /// table it read gives the same).
    pub guid: String,
    /// The model's documentation sections ([`Model::documentation`]).
    pub documentation: String,
}

impl Description {
    /// The description of `M`; the error is the model's documentation's.
    pub fn of<M: Model>() -> Result<Self, String> {
        let table = M::table();
        let description = M::documentation(&table).map(|documentation| Description {
            format: FORMAT,
            info: table.info().clone(),
            guid: table.guid().to_owned(),
            documentation,
        });
        // The table is held for instances; none needs it now.
        drop(table);
        M::cell().release_unused();
        description
    }

    /// The table, checked against the GUID the library computed.
    pub fn table(&self) -> Result<ModelTable, String> {
        let table = ModelTable::new(self.info.clone());
        if table.guid() != self.guid {
            return Err(format!(
                "the table read back gives GUID {}, the library's is {}: the description lost something",
                table.guid(),
                self.guid
            ));
        }
        Ok(table)
    }
}

/// The JSON text of `M`'s description: `{"Ok": Description}` or
/// `{"Err": "why"}`.
pub fn json<M: Model>() -> String {
    let result: Result<Description, String> = Description::of::<M>();
    serde_json::to_string(&result).unwrap_or_else(|e| {
        serde_json::to_string(&Err::<Description, String>(format!(
            "the description cannot be written: {e}"
        )))
        .expect("a string serializes")
    })
}

/// Exports `fmi_export_description` and `fmi_export_description_free` for
/// `model` (part of [`crate::export!`]).
#[macro_export]
macro_rules! export_description {
    ($model:ty) => {
        /// The model's description for build-fmu: NUL-terminated JSON, owned
        /// by the caller, who frees it with `fmi_export_description_free`.
        #[no_mangle]
        pub extern "C" fn fmi_export_description() -> *mut ::std::ffi::c_char {
            let json = ::std::panic::catch_unwind($crate::description::json::<$model>)
                .unwrap_or_else(|_| {
                    "{\"Err\":\"the model panicked while describing itself\"}".to_owned()
                });
            ::std::ffi::CString::new(json)
                .unwrap_or_default()
                .into_raw()
        }

        /// Frees a description `fmi_export_description` returned (NULL is
        /// ignored).
        ///
        /// # Safety
        /// `text` is NULL or a pointer `fmi_export_description` returned,
        /// not freed before.
        #[no_mangle]
        pub unsafe extern "C" fn fmi_export_description_free(text: *mut ::std::ffi::c_char) {
            if !text.is_null() {
                // SAFETY: the caller passes back what CString::into_raw gave.
                drop(unsafe { ::std::ffi::CString::from_raw(text) });
            }
        }
    };
}

/// Loads the shared library at `path` and reads its description.
#[cfg(feature = "loader")]
pub fn describe_library(path: &std::path::Path) -> Result<Description, String> {
    let shown = path.display();
    // SAFETY: loading a library built from this workspace's model crates
    // (its initialisers are Rust's); the symbols, when present, have the
    // signatures `export_description!` gives them: the first returns a
    // NUL-terminated string, copied here and handed back to the second
    // once, before the library is unloaded.
    let text = unsafe {
        let lib = libloading::Library::new(path).map_err(|e| format!("loading {shown}: {e}"))?;
        let describe = lib
            .get::<unsafe extern "C" fn() -> *mut std::ffi::c_char>(SYMBOL.as_bytes())
            .map_err(|e| {
                format!("{shown} exports no {SYMBOL} ({e}): is the model exported with fmi_export::export!?")
            })?;
        let free = lib
            .get::<unsafe extern "C" fn(*mut std::ffi::c_char)>(FREE_SYMBOL.as_bytes())
            .map_err(|e| {
                format!("{shown} exports no {FREE_SYMBOL} ({e}): rebuild it with this fmi-export")
            })?;
        let p = describe();
        if p.is_null() {
            return Err(format!("{shown}: {SYMBOL} returned NULL"));
        }
        let text = std::ffi::CStr::from_ptr(p).to_string_lossy().into_owned();
        free(p);
        text
    };
    let result: Result<Description, String> = serde_json::from_str(&text)
        .map_err(|e| format!("{shown}: its description is not readable: {e}"))?;
    let description = result.map_err(|e| format!("{shown}: {e}"))?;
    if description.format != FORMAT {
        return Err(format!(
            "{shown}: description format {}, this tool reads {FORMAT}",
            description.format
        ));
    }
    Ok(description)
}
