//! The positive roots of a frequency function, in order: the scan and
//! bisection that both the exact beam ([`crate::plant::exact`]) and the `system`
//! basis ([`crate::plant::shapes::system_roots`]) solve their equations with.

use crate::ModelError;

/// The first `count` roots λ > 0 of `f`, a function without poles whose
/// roots are about π apart: sign changes on a grid, logarithmic from 1e-4
/// to 1 (heavy payloads push the first root towards 0), then in steps of
/// 0.01, far below the spacing, each bisected to the last bit.
pub(crate) fn scan_roots(f: impl Fn(f64) -> f64, count: usize) -> Result<Vec<f64>, ModelError> {
    let mut roots = Vec::with_capacity(count);
    let mut grid = (0..=200).map(|i| 1e-4 * 10f64.powf(i as f64 * 0.02)); // 1e-4 .. 1
    let mut prev_x = grid.next().unwrap_or(1e-4);
    let mut prev_f = f(prev_x);
    let limit = (count as f64 + 2.0) * std::f64::consts::PI * 2.0;
    let linear = (1..).map(|i| 1.0 + i as f64 * 0.01);
    for x in grid.chain(linear) {
        if roots.len() == count || x > limit {
            break;
        }
        let fx = f(x);
        if fx == 0.0 || (fx > 0.0) != (prev_f > 0.0) {
            roots.push(bisect(&f, prev_x, x));
        }
        prev_x = x;
        prev_f = fx;
    }
    if roots.len() < count {
        return Err(ModelError::Numerical(format!(
            "found only {} of {count} roots of the frequency equation",
            roots.len()
        )));
    }
    Ok(roots)
}

fn bisect(f: &impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let f_lo = f(lo);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let fm = f(mid);
        if fm == 0.0 {
            return mid;
        }
        if (fm > 0.0) == (f_lo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}
