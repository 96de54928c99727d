//! The physical effects, one module each. A scene builds only the effects it declares: a
//! scene without vdW has no `Vdw` (and so no neighbour structure), a scene without breakage
//! runs a bond kernel compiled without break bookkeeping.

pub mod bonds;
pub mod breakage;
pub mod contact;
pub mod grips;
pub mod lj;
pub mod vdw;

/// Deterministic parallel sum: fixed chunks whose partial sums are added in order, so the
/// result does not depend on the number of threads.
pub fn det_sum<F>(n: usize, term: F) -> f64
where
    F: Fn(usize) -> f64 + Sync,
{
    use rayon::prelude::*;
    const CHUNK: usize = 4096;
    let chunks = n.div_ceil(CHUNK);
    let partial: Vec<f64> = (0..chunks)
        .into_par_iter()
        .map(|c| (c * CHUNK..((c + 1) * CHUNK).min(n)).map(&term).sum())
        .collect();
    partial.iter().sum()
}

/// Rayon chunk size for per-node and per-bond loops: large enough that scheduling does not
/// dominate the few nanoseconds of work per item.
pub(crate) const MIN_LEN: usize = 2048;
