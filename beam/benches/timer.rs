//! The timer the benchmarks share (`#[path]`-included by the ABI benchmark too).

use std::time::{Duration, Instant};

/// Median time per call over batches that each run ~20 ms.
#[allow(dead_code)] // not every benchmark that includes the timer needs both
pub fn time_per_call(f: impl FnMut()) -> Duration {
    Duration::from_secs_f64(seconds_per_call(f))
}

/// [`time_per_call`] in seconds, below the nanosecond (a call of a few
/// nanoseconds is not rounded to whole ones).
#[allow(dead_code)]
pub fn seconds_per_call(mut f: impl FnMut()) -> f64 {
    let mut per_batch = 1u32;
    loop {
        let t = Instant::now();
        for _ in 0..per_batch {
            f();
        }
        if t.elapsed() > Duration::from_millis(20) {
            break;
        }
        per_batch *= 2;
    }
    let mut samples: Vec<f64> = (0..15)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..per_batch {
                f();
            }
            t.elapsed().as_secs_f64() / f64::from(per_batch)
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}
