//! The timer the benchmarks share (`#[path]`-included by the ABI benchmark too).

use std::time::{Duration, Instant};

/// Median time per call over batches that each run ~20 ms.
pub fn time_per_call(mut f: impl FnMut()) -> Duration {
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
    let mut samples: Vec<Duration> = (0..15)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..per_batch {
                f();
            }
            t.elapsed() / per_batch
        })
        .collect();
    samples.sort();
    samples[samples.len() / 2]
}
