//! Deterministic global reductions: fixed-size chunks summed in parallel, the chunk sums added in chunk
//! order, so the result does not depend on the thread count or scheduling.

use rayon::prelude::*;

const CHUNK: usize = 4096;

/// Σ f(i) for i in 0..n, in f64, reproducible bit for bit.
pub fn sum(n: usize, f: impl Fn(usize) -> f64 + Sync) -> f64 {
    let chunks: Vec<f64> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| (c * CHUNK..((c + 1) * CHUNK).min(n)).map(&f).sum::<f64>())
        .collect();
    chunks.iter().sum()
}

/// max f(i) for i in 0..n (0 for n = 0); max is exact, so any order gives the same value.
pub fn max(n: usize, f: impl Fn(usize) -> f64 + Sync) -> f64 {
    (0..n).into_par_iter().map(&f).reduce(|| 0.0, f64::max)
}

/// Mean of f(i) over 0..n (0 for n = 0).
pub fn mean(n: usize, f: impl Fn(usize) -> f64 + Sync) -> f64 {
    if n == 0 {
        0.0
    } else {
        sum(n, f) / n as f64
    }
}
