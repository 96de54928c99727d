//! What the paper (Bobaru 2007, `../shared/seed-paper.txt`) states, in one place: its
//! numbers and its claims, which every page sets beside perinet's measured values. Nothing
//! here is a perinet result.

/// S1 (§3.4, Fig. 3): at node spacing [`S1_SPACING`] and distance [`S1_DISTANCE`], the force
/// of the aligned and the shifted placements differs by less than this fraction.
pub const S1_PLACEMENT_DIFF: f64 = 0.10;
pub const S1_SPACING: f64 = 1.0;
pub const S1_DISTANCE: f64 = 3.0;

/// Half-width of the paper's RVE cut (nm, §4.1).
pub const RVE_L: f64 = 200.0;
/// Fibres the paper grew (25 per side, §4.1).
pub const GROWN_FIBRES: usize = 100;

/// S2 (§4.2): the snapshot times of Fig. 5 (ns at l = 200 nm, v0 = 1 nm/ns).
pub const S2_SNAPSHOTS: [f64; 4] = [17.0, 45.0, 62.0, 90.0];
/// S2: the force at [`S2_END_TIME`] is below this fraction of the peak.
pub const S2_END_OVER_PEAK: f64 = 0.20;
pub const S2_END_TIME: f64 = 90.0;

/// S3 (Table 1): the work of three realisations at 45 and 90 ns (in the paper's "nJ").
pub const S3_TIMES: [f64; 2] = [45.0, 90.0];
pub const S3_WORK: [[f64; 2]; 3] = [
    [6.3364e7, 9.8817e7],
    [7.0889e7, 1.0669e8],
    [6.2163e7, 9.7642e7],
];
/// Fibres the three realisations kept after the cut.
pub const S3_FIBRES: [usize; 3] = [73, 74, 70];
/// S3's claim: the works agree within these fractions at 45 and 90 ns.
pub const S3_CLAIM: [f64; 2] = [0.10, 0.03];

/// S4 (Fig. 7): snapshot times of the run without vdW (ns).
pub const S4_SNAPSHOTS: [f64; 3] = [6.0, 17.0, 45.0];

/// S5 (§5.1, Fig. 9): snapshot times of the uniaxial run (ns at v0 = 3 nm/ns).
pub const S5_SNAPSHOTS: [f64; 4] = [4.0, 8.0, 14.0, 28.0];

/// S6 (§5.2): the snapshot time of Figs. 10 and 12 (ns; 25 % strain).
pub const S6_SNAPSHOT: f64 = 14.0;

/// The paper's works at one of [`S3_TIMES`] (index 0: 45 ns, 1: 90 ns).
pub fn s3_work(at: usize) -> Vec<f64> {
    S3_WORK.iter().map(|w| w[at]).collect()
}

/// The paper's ductility ratios W(90 ns)/W(45 ns), one per realisation.
pub fn s3_ductility() -> Vec<f64> {
    S3_WORK.iter().map(|w| w[1] / w[0]).collect()
}
