//! What a model's shared library tells the packaging tool about itself:
//! its variable table and identity ([`ModelInfo`]), its GUID, and its
//! documentation sections, as JSON behind one exported C function,
//! `fmi_export_description`. Both sides of that interface are here, with
//! its only `unsafe` code: the export ([`export_description!`]) and,
//! with the `loader` feature, the reading ([`describe_library`]).

use fmi_core::{Model, ModelInfo, ModelTable};
use serde::{Deserialize, Serialize};

/// The name of the exported function (`const char *fmi_export_description(void)`).
pub const SYMBOL: &str = "fmi_export_description";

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
        let documentation = M::documentation(&table)?;
        Ok(Description {
            format: FORMAT,
            info: table.info().clone(),
            guid: table.guid().to_owned(),
            documentation,
        })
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

/// Exports `fmi_export_description` for `model` (part of [`crate::export!`]).
#[macro_export]
macro_rules! export_description {
    ($model:ty) => {
        /// The model's description for build-fmu: NUL-terminated JSON, valid
        /// while the library is loaded.
        #[no_mangle]
        pub extern "C" fn fmi_export_description() -> *const ::std::ffi::c_char {
            static TEXT: ::std::sync::OnceLock<::std::ffi::CString> = ::std::sync::OnceLock::new();
            TEXT.get_or_init(|| {
                let json = ::std::panic::catch_unwind($crate::description::json::<$model>)
                    .unwrap_or_else(|_| {
                        "{\"Err\":\"the model panicked while describing itself\"}".to_owned()
                    });
                ::std::ffi::CString::new(json).unwrap_or_default()
            })
            .as_ptr()
        }
    };
}

/// Loads the shared library at `path` and reads its description.
#[cfg(feature = "loader")]
pub fn describe_library(path: &std::path::Path) -> Result<Description, String> {
    let shown = path.display();
    // SAFETY: loading a library built from this workspace's model crates
    // (its initialisers are Rust's); the symbol, when present, has the
    // signature `export_description!` gives it, and returns a
    // NUL-terminated string that lives as long as the library, which is
    // copied before the library is unloaded.
    let text = unsafe {
        let lib = libloading::Library::new(path).map_err(|e| format!("loading {shown}: {e}"))?;
        let describe = lib
            .get::<unsafe extern "C" fn() -> *const std::ffi::c_char>(SYMBOL.as_bytes())
            .map_err(|e| {
                format!("{shown} exports no {SYMBOL} ({e}): is the model exported with fmi_export::export!?")
            })?;
        let p = describe();
        if p.is_null() {
            return Err(format!("{shown}: {SYMBOL} returned NULL"));
        }
        std::ffi::CStr::from_ptr(p).to_string_lossy().into_owned()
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
