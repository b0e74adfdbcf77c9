//! The status a call returns.

/// The status of a call (fmi2Status, fmi3Status: the same values; Pending is FMI 2.0 only).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[repr(i32)]
pub enum Status {
    /// OK.
    #[default]
    Ok = 0,
    /// Warning.
    Warning = 1,
    /// Discard.
    Discard = 2,
    /// Error.
    Error = 3,
    /// Fatal.
    Fatal = 4,
    /// Pending (FMI 2.0 asynchronous steps).
    Pending = 5,
}
