//! Seeded random streams. Each purpose draws from its own ChaCha8 stream of the scene seed,
//! so that, e.g., the crosslink map does not change when the critical-strain spread does,
//! and results are identical on every machine (ChaCha is portable, unlike `StdRng`).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The purposes that draw random numbers.
#[derive(Debug, Clone, Copy)]
pub enum Stream {
    /// Seeds and growth steps of Algorithm 1.
    Growth = 0,
    /// Rotation angles of the fibres.
    Rotation = 1,
    /// Which crossovers are bonded.
    CrosslinkMap = 2,
    /// Critical strains of crosslink bonds.
    CriticalStrain = 3,
}

pub fn stream(seed: u64, which: Stream) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(which as u64);
    rng
}
