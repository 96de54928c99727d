//! Irreversible bond breakage (paper Eq. 7): a bond whose strain ever exceeds its critical
//! strain carries no elastic force from then on. Crosslink bonds carry their own critical
//! strain. The energy a bond held when it broke is kept, for the energy balance.

/// Break state of every bond.
#[derive(Debug, Clone)]
pub struct Breakage {
    /// Critical strain s_c of each bond.
    pub crit: Vec<f64>,
    /// Whether the bond has broken.
    pub broken: Vec<bool>,
    /// Elastic energy the bond held at the step it broke (zJ).
    pub released: Vec<f64>,
}

impl Breakage {
    pub fn new(crit: Vec<f64>) -> Self {
        let n = crit.len();
        Breakage {
            crit,
            broken: vec![false; n],
            released: vec![0.0; n],
        }
    }

    pub fn broken_count(&self) -> usize {
        self.broken.iter().filter(|b| **b).count()
    }
}
