//! The fibre network: nodes in order along each fibre, where it comes from (Algorithm 1,
//! straight fibres, a node table, a LAMMPS data file: [`source`]), where fibres cross, and
//! which node pairs are bonded ([`topology`]).

pub mod crossovers;
pub mod generate;
pub mod geometry;
pub mod lammps_data;
pub mod rng;
pub mod source;
pub mod straight;
pub mod table;
pub mod topology;

use nalgebra::Vector3;

/// Nodes of all fibres, fibre by fibre: fibre `k` owns nodes `offsets[k]..offsets[k+1]`,
/// consecutive along the fibre.
#[derive(Debug, Clone, PartialEq)]
pub struct Network {
    /// Reference positions (nm).
    pub x0: Vec<Vector3<f64>>,
    /// Fibre id of each node.
    pub fibre: Vec<u32>,
    /// CSR offsets of the fibres, `len = fibres + 1`.
    pub offsets: Vec<usize>,
    /// Nominal node spacing Δ (nm), used for node volumes V = A Δ.
    pub spacing: f64,
    /// Faces of the specimen (lower and upper corner, nm): the cut box when there is one,
    /// else the bounding box of the nodes. Grips are measured from these faces.
    pub bounds: [Vector3<f64>; 2],
    /// Generator statistics (zero for networks that were read).
    pub stats: GenerationStats,
    /// What the source did not use or changed, one line each (e.g. sections of a data file
    /// that perinet does not read); `perinet check` prints them.
    pub notes: Vec<String>,
    /// Node masses (ag) when the source gives them (a data file's `Masses`); None: the
    /// scene's density times the node volume.
    pub mass: Option<Vec<f64>>,
    /// The bonds, when the source gives them with their laws (a data file with
    /// `bonds = "file"`); None: perinet builds them by the horizon rule.
    pub given_bonds: Option<Vec<topology::GivenBond>>,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct GenerationStats {
    /// Fibres grown by Algorithm 1.
    pub grown: usize,
    /// Grown fibres with at least one piece inside the cut.
    pub kept: usize,
    /// Nodes whose growth needed γ to be reduced at least once (box retries).
    pub retried_nodes: usize,
}

impl Network {
    /// Builds a network from fibres given as node lists, in order.
    pub fn from_fibres(
        fibres: Vec<Vec<Vector3<f64>>>,
        spacing: f64,
        bounds: Option<[Vector3<f64>; 2]>,
    ) -> Self {
        let mut x0 = Vec::new();
        let mut fibre = Vec::new();
        let mut offsets = vec![0];
        for (k, f) in fibres.into_iter().filter(|f| !f.is_empty()).enumerate() {
            fibre.extend(std::iter::repeat_n(k as u32, f.len()));
            x0.extend(f);
            offsets.push(x0.len());
        }
        let bounds = bounds.unwrap_or_else(|| bounding_box(&x0));
        Network {
            x0,
            fibre,
            offsets,
            spacing,
            bounds,
            stats: GenerationStats::default(),
            notes: Vec::new(),
            mass: None,
            given_bonds: None,
        }
    }

    pub fn nodes(&self) -> usize {
        self.x0.len()
    }

    pub fn fibres(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Node index range of fibre `k`.
    pub fn fibre_range(&self, k: usize) -> std::ops::Range<usize> {
        self.offsets[k]..self.offsets[k + 1]
    }

    /// Mean distance between consecutive nodes of a fibre (nm), or None without segments.
    pub fn mean_segment_length(&self) -> Option<f64> {
        let mut sum = 0.0;
        let mut n = 0usize;
        for k in 0..self.fibres() {
            let r = self.fibre_range(k);
            for i in r.start + 1..r.end {
                sum += (self.x0[i] - self.x0[i - 1]).norm();
                n += 1;
            }
        }
        (n > 0).then(|| sum / n as f64)
    }
}

/// Axis-aligned bounding box of points (a zero box at the origin for none).
pub fn bounding_box(x: &[Vector3<f64>]) -> [Vector3<f64>; 2] {
    if x.is_empty() {
        return [Vector3::zeros(), Vector3::zeros()];
    }
    let mut lo = x[0];
    let mut hi = x[0];
    for p in x {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    [lo, hi]
}
