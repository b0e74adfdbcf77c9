//! The experiment an importer sets up (fmi2SetupExperiment,
//! fmi3EnterInitializationMode): the same checks in every version.

/// Why `tolerance`, `start` and `stop` (the optional ones when defined) are
/// not an experiment: a start time that is not finite, a stop time before
/// it or not finite, a tolerance that is not finite and positive.
pub fn check(tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Result<(), String> {
    if !start.is_finite() {
        return Err(format!("startTime = {start} is not finite"));
    }
    if let Some(stop) = stop {
        if !(stop.is_finite() && stop >= start) {
            return Err(format!(
                "stopTime = {stop} must be finite and >= startTime = {start}"
            ));
        }
    }
    if let Some(t) = tolerance {
        if !(t.is_finite() && t > 0.0) {
            return Err(format!("tolerance = {t} must be finite and > 0"));
        }
    }
    Ok(())
}
