//! Irreversible bond breakage (paper Eq. 7): a bond whose strain ever exceeds its critical
//! strain carries no elastic force from then on. Crosslink bonds carry their own critical
//! strain. The energy a bond held when it broke is kept, for the energy balance.
//!
//! The flags are relaxed atomics only so that the bond kernel can update bonds of many chunks
//! in parallel without splitting the arrays: every bond is read and written by exactly one
//! task per evaluation, so the result is the same for any number of threads.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering::Relaxed};

/// Break state of every bond.
#[derive(Debug)]
pub struct Breakage {
    /// Whether the bond has broken.
    pub broken: Vec<AtomicBool>,
    /// Elastic energy the bond held at the evaluation it broke (zJ), as f64 bits.
    released: Vec<AtomicU64>,
}

impl Breakage {
    pub fn new(n: usize) -> Self {
        Breakage {
            broken: (0..n).map(|_| AtomicBool::new(false)).collect(),
            released: (0..n).map(|_| AtomicU64::new(0)).collect(),
        }
    }

    #[inline(always)]
    pub fn is_broken(&self, b: usize) -> bool {
        self.broken[b].load(Relaxed)
    }

    /// Marks bond `b` broken, holding `energy` when it broke.
    #[inline(always)]
    pub fn set_broken(&self, b: usize, energy: f64) {
        self.broken[b].store(true, Relaxed);
        self.released[b].store(energy.to_bits(), Relaxed);
    }

    pub fn released(&self, b: usize) -> f64 {
        f64::from_bits(self.released[b].load(Relaxed))
    }

    /// Sets the state of every bond (checkpoint restore).
    pub fn restore(&self, broken: &[bool], released: &[f64]) {
        for (b, (&k, &e)) in broken.iter().zip(released).enumerate() {
            self.broken[b].store(k, Relaxed);
            self.released[b].store(e.to_bits(), Relaxed);
        }
    }

    pub fn broken_count(&self) -> usize {
        self.broken.iter().filter(|b| b.load(Relaxed)).count()
    }
}
