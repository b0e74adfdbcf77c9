//! Log categories and which of them an instance passes to the importer's
//! logger (fmi2Instantiate's `loggingOn` and fmi2SetDebugLogging).

use std::ffi::CString;

use crate::status::Status;

/// Receives (status, category, message) for the importer's logger.
pub type LogSink = Box<dyn Fn(Status, &str, &str) + Send>;

/// The log categories of the layer, as declared in `<LogCategories>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    /// Calls that return fmi2Error or fmi2Fatal.
    StatusError = 0,
    /// Calls that return fmi2Warning.
    StatusWarning = 1,
    /// Calls that return fmi2Discard.
    StatusDiscard = 2,
    /// Every call into the FMU and what it returned.
    Calls = 3,
}

/// Name and description of each [`Category`], in its order.
pub const LOG_CATEGORIES: [(&str, &str); 4] = [
    (
        "logStatusError",
        "Calls that return fmi2Error or fmi2Fatal, with the reason (on unless switched off)",
    ),
    (
        "logStatusWarning",
        "Calls that return fmi2Warning, with the reason (on unless switched off)",
    ),
    (
        "logStatusDiscard",
        "Calls that return fmi2Discard, with the reason (on unless switched off)",
    ),
    (
        "logCalls",
        "Every call into the FMU and its status (on with loggingOn or fmi2SetDebugLogging)",
    ),
];

impl Category {
    /// The category's name in the model description.
    pub fn name(self) -> &'static str {
        LOG_CATEGORIES[self as usize].0
    }

    fn bit(self) -> u8 {
        1 << self as u8
    }
}

/// The set of categories an instance logs.
///
/// The status categories report why a call did not succeed; the standard's
/// definition of fmi2Error, fmi2Discard and fmi2Warning says that the
/// logger was called, so they are on by default, and a master can switch
/// them off with fmi2SetDebugLogging. `logCalls` is debug logging proper: on
/// with `loggingOn`, or when enabled by fmi2SetDebugLogging.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LogFilter(u8);

const STATUS: u8 = 0b0111;
const ALL: u8 = 0b1111;

impl LogFilter {
    /// What fmi2Instantiate with `logging_on` enables.
    pub fn at_instantiation(logging_on: bool) -> Self {
        LogFilter(if logging_on { ALL } else { STATUS })
    }

    /// Nothing logged (FMI 3.0 instantiation with `loggingOn = false`).
    pub fn none() -> Self {
        LogFilter(0)
    }

    /// Whether `category` is logged.
    #[inline]
    pub fn enabled(self, category: Category) -> bool {
        self.0 & category.bit() != 0
    }

    /// fmi2SetDebugLogging: `on` for the named categories, or for all when
    /// none are named. An unknown name changes nothing and is reported.
    pub fn set(&mut self, on: bool, categories: &[&str]) -> Result<(), String> {
        let mut mask = 0u8;
        for c in categories {
            match LOG_CATEGORIES.iter().position(|(name, _)| name == c) {
                Some(i) => mask |= 1 << i,
                None => {
                    let known: Vec<&str> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
                    return Err(format!(
                        "unknown log category \"{c}\" (known: {})",
                        known.join(", ")
                    ));
                }
            }
        }
        if categories.is_empty() {
            mask = ALL;
        }
        if on {
            self.0 |= mask;
        } else {
            self.0 &= !mask;
        }
        Ok(())
    }
}

/// A message as a C string for the importer's logger (a NUL inside it,
/// which C cannot carry, becomes U+FFFD).
pub fn to_cstring(s: &str) -> CString {
    CString::new(s.replace('\0', "\u{FFFD}")).unwrap_or_default()
}

/// The text of a caught panic's payload.
pub fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_owned()
    }
}

/// Escapes text for HTML (a model's documentation sections, the generated
/// page).
pub fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
