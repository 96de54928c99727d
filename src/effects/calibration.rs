//! The micromodulus calibrated on the bonds a network has (`material.micromodulus =
//! "calibrated"`, docs/physics.md "Micromodulus").
//!
//! The requirement (SPEC): a fibre under uniform strain ε carries E A ε across any interior
//! cut. A bond of reference length |ξ| stretched by ε|ξ| carries `c w ε` with
//! `w = g(|ξ|) V_p V_q |ξ|/ℓ` (ℓ = max(|ξ|, floor)), so the requirement is, for every cut t
//! between consecutive nodes of a fibre, `Σ_{bonds over t} c_b w_b = E A`. It is also the
//! one-dimensional patch test: the net force on a node under uniform strain is the difference
//! of the cut forces on its two sides, so exact cuts make uniform strain an equilibrium.
//!
//! On a regular fibre of spacing Δ every interior cut sees the same bonds and one c does it
//! (the regular rule, [`regular`]). A real network (a node table, a LAMMPS file, a digitised
//! micrograph) is irregular, and may state a nominal spacing the nodes do not have. So, per
//! fibre:
//! 1. every cut with at least one horizon of fibre on both sides (by arclength) is *interior*;
//! 2. the fibre's base value is `c_f = E A / median_t Σ w` over its interior cuts, so that a
//!    fibre whose nodes are regular at any spacing gets exactly the regular value (and a
//!    fibre shorter than two horizons the regular rule at its mean segment length);
//! 3. each bond gets a factor β_b, the product of one factor per interior cut it crosses,
//!    found by iterative proportional fitting (cut by cut, scale the bonds over it to E A):
//!    the positive solution closest to β = 1 in relative entropy. Cuts already within
//!    [`SNAP`] of E A are left alone, so a regular fibre keeps β = 1 exactly and generated
//!    networks keep their exact numbers.
//!
//! Bonds between nodes more than a horizon apart along their fibre (a fibre that folds back
//! onto itself) are self-contacts: they take the fibre's base value and no cut counts them.
//! Crosslink bonds join two fibres and take the mean of their base values. Cuts near a fibre
//! end are not interior: their bonds are not corrected (the peridynamic surface effect stays,
//! as it always was). The continuum rule is `c = 2E/(A h²)` for every bond, uncorrected.

use crate::error::{Error, Result};
use crate::material::{Material, Micromodulus};
use crate::network::topology::{BondKind, Topology, HORIZON_TOL};
use crate::network::Network;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Relative tolerance below which a cut (or a fibre's base value) counts as already exact:
/// far above rounding (1e-16), far below anything physical.
pub const SNAP: f64 = 1e-12;

/// Most sweeps of the iterative fit per fibre (±20 % jitter needs about 50).
const MAX_SWEEPS: usize = 1000;

/// What the calibration did, as `perinet check` and the summary show it (`micromodulus`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct CalibrationReport {
    pub rule: Micromodulus,
    /// The micromodulus of fibre bonds before per-cut factors: the one value when every fibre
    /// shares it (generated, straight and regular networks), else the mean over fibre bonds.
    pub c_pN_per_nm6: f64,
    pub c_min_pN_per_nm6: f64,
    pub c_max_pN_per_nm6: f64,
    /// Neighbours per side a fibre node has within the horizon: the most common count at
    /// interior nodes (those between two interior cuts), and the least and most.
    pub m: usize,
    pub m_min: usize,
    pub m_max: usize,
    /// Cuts with at least one horizon of fibre on each side: where E A is enforced.
    pub interior_cuts: usize,
    /// Fibre bonds whose per-cut factor is not exactly 1, and the range of the factors.
    pub corrected_bonds: usize,
    pub correction_min: f64,
    pub correction_max: f64,
    /// Largest |F/(E A ε) − 1| over the interior cuts after calibration (none: continuum).
    pub cut_force_error_max: Option<f64>,
    /// Fibres shorter than two horizons (no interior cut): regular rule at their mean segment.
    pub short_fibres: usize,
    /// Fibre bonds between nodes more than a horizon apart along their fibre (it folds back
    /// onto itself): self-contacts, at the fibre's base value and in no cut's sum.
    pub self_contact_bonds: usize,
}

/// The micromodulus of every bond.
#[derive(Debug, Clone)]
pub struct Calibration {
    /// c of every bond (pN/nm⁶), in bond order.
    pub c: Vec<f64>,
    pub report: CalibrationReport,
    /// Problems the geometry leaves (nodes without bonds, a fit that did not converge).
    pub warnings: Vec<String>,
}

/// The regular rule: on a straight fibre of spacing Δ and node volume V with m = ⌊h/Δ⌋
/// neighbours per side, k bonds of length kΔ cross an interior cut for k = 1..m, so
/// `c = E A / (V² Σ_k k g(kΔ) kΔ/ℓ_k)`. Returns (c, m).
pub fn regular(mat: &Material, spacing: f64, volume: f64) -> (f64, usize) {
    let (area, horizon) = (mat.area(), mat.horizon);
    let m = (horizon / spacing * (1.0 + HORIZON_TOL)).floor() as usize;
    let sum: f64 = (1..=m)
        .map(|k| {
            let len = k as f64 * spacing;
            k as f64 * mat.influence.at(len, horizon) * len / len.max(mat.bond_length_floor)
        })
        .sum();
    (mat.youngs_modulus * area / (volume * volume * sum), m)
}

/// A segment of a fibre longer than the horizon: no bond can join its ends, so the fibre
/// would fall apart there and no micromodulus can make it carry E A ε. Refused, by name.
pub fn check_segments(net: &Network, horizon: f64, scene: &Path) -> Result<()> {
    let reach = horizon * (1.0 + HORIZON_TOL);
    for k in 0..net.fibres() {
        let r = net.fibre_range(k);
        for i in r.start + 1..r.end {
            let (a, b) = (net.x0[i - 1], net.x0[i]);
            let d = (b - a).norm();
            if d > reach {
                return Err(Error::Network(format!(
                    "{}: fibre {k} has a segment of {d} nm between its nodes {} and {} \
                     (network nodes {} at [{}, {}, {}] and {} at [{}, {}, {}]), longer than the \
                     horizon `material.horizon` = {horizon} nm: no bond joins them, so the fibre \
                     would fall apart there; split the fibre in two, or raise the horizon",
                    scene.display(),
                    i - 1 - r.start,
                    i - r.start,
                    i - 1,
                    a.x,
                    a.y,
                    a.z,
                    i,
                    b.x,
                    b.y,
                    b.z
                )));
            }
        }
    }
    Ok(())
}

/// One fibre's part of the fit: its bonds and what the fit found.
struct FibreFit {
    /// Base value c_f (pN/nm⁶).
    c: f64,
    /// Per-bond factor β of the fibre's bonds (same order as the bonds given).
    beta: Vec<f64>,
    /// Bonds between nodes more than a horizon apart along the fibre.
    self_contact: usize,
    interior_cuts: usize,
    error: f64,
    sweeps_exhausted: bool,
    /// Neighbour counts per side at interior nodes.
    sides: Vec<usize>,
    short: bool,
}

/// The micromodulus of every bond of `topo` on `net` with node volumes `volume`.
pub fn calibrate(net: &Network, topo: &Topology, volume: &[f64], mat: &Material) -> Calibration {
    let nominal = regular(mat, net.spacing, mat.area() * net.spacing);
    let mut per_fibre: Vec<Vec<usize>> = vec![Vec::new(); net.fibres()];
    for b in 0..topo.len() {
        if topo.kind[b] == BondKind::Fibre {
            per_fibre[net.fibre[topo.pairs[b].0 as usize] as usize].push(b);
        }
    }
    let fits: Vec<FibreFit> = per_fibre
        .iter()
        .enumerate()
        .map(|(f, bonds)| fit_fibre(net, topo, volume, mat, f, bonds, nominal))
        .collect();
    let continuum = mat.micromodulus == Micromodulus::Continuum;
    let c_continuum = 2.0 * mat.youngs_modulus / (mat.area() * mat.horizon * mat.horizon);
    let mut c = vec![0.0; topo.len()];
    for (f, bonds) in per_fibre.iter().enumerate() {
        for (&b, &beta) in bonds.iter().zip(&fits[f].beta) {
            c[b] = if continuum {
                c_continuum
            } else {
                fits[f].c * beta
            };
        }
    }
    for (b, cb) in c.iter_mut().enumerate() {
        if topo.kind[b] == BondKind::Crosslink {
            let (i, j) = topo.pairs[b];
            let (fi, fj) = (net.fibre[i as usize], net.fibre[j as usize]);
            *cb = if continuum {
                c_continuum
            } else {
                0.5 * (fits[fi as usize].c + fits[fj as usize].c)
            };
        }
    }
    let report = summarise(mat, &per_fibre, &fits, nominal, c_continuum);
    let mut warnings = unbonded_nodes(net, topo);
    for (f, fit) in fits.iter().enumerate() {
        if fit.sweeps_exhausted && !continuum {
            warnings.push(format!(
                "fibre {f}: the per-cut calibration did not converge in {MAX_SWEEPS} sweeps \
                 (largest cut-force error {:.3e}); its bonds are as stiff as the fit got them",
                fit.error
            ));
        }
    }
    Calibration {
        c,
        report,
        warnings,
    }
}

/// The fit of fibre `f` whose fibre bonds are `bonds`.
fn fit_fibre(
    net: &Network,
    topo: &Topology,
    volume: &[f64],
    mat: &Material,
    f: usize,
    bonds: &[usize],
    nominal: (f64, usize),
) -> FibreFit {
    let range = net.fibre_range(f);
    let (lo, n) = (range.start, range.len());
    let h = mat.horizon;
    let s = arclength(net, lo, n);
    let along = along_fibre(topo, bonds, &s, lo, h);
    let cuts = Cuts::new(topo, volume, mat, bonds, &along, lo, n.saturating_sub(1));
    let interior = cuts.interior(&s, h * (1.0 - HORIZON_TOL));
    let target = mat.youngs_modulus * mat.area();
    let short = interior.is_empty();
    // The base value: E A over the median Σ w of the interior cuts (or the regular rule).
    let c = if short {
        short_fibre_value(mat, &s, range, volume, nominal.0)
    } else {
        snap(target / cuts.median_sum(&interior), nominal.0)
    };
    let (beta, sweeps_exhausted) = cuts.proportional_fit(&interior, c, target);
    let error = cuts.error(&interior, c, &beta, target);
    FibreFit {
        c,
        beta,
        self_contact: bonds.len() - along.len(),
        interior_cuts: interior.len(),
        error,
        sweeps_exhausted,
        sides: neighbour_sides(topo, bonds, &along, lo, n, &interior),
        short: short && n > 1,
    }
}

/// Arclength along the fibre of each of its `n` nodes (the first at `lo`), from its first.
fn arclength(net: &Network, lo: usize, n: usize) -> Vec<f64> {
    let mut s = vec![0.0; n];
    for t in 1..n {
        s[t] = s[t - 1] + (net.x0[lo + t] - net.x0[lo + t - 1]).norm();
    }
    s
}

/// The bonds (indices into `bonds`) along the fibre: at most one horizon `h` of fibre apart
/// by arclength `s`.
///
/// A bond between nodes farther apart along the fibre (it folds back onto itself, or bends
/// sharply enough that a chord of many segments falls inside the horizon) is a self-contact,
/// not part of the fibre's axial stiffness: like a crosslink it takes the base value and no
/// cut counts it (this also keeps the fit linear in the fibre's length when a fibre crumples).
fn along_fibre(topo: &Topology, bonds: &[usize], s: &[f64], lo: usize, h: f64) -> Vec<usize> {
    (0..bonds.len())
        .filter(|&k| {
            let (i, j) = topo.pairs[bonds[k]];
            s[j as usize - lo] - s[i as usize - lo] <= h * (1.0 + HORIZON_TOL)
        })
        .collect()
}

/// The cuts of one fibre (cut t between its local nodes t and t + 1): the bonds along the
/// fibre over each (CSR) and each bond's weight.
struct Cuts {
    /// Weight w = g V_p V_q |ξ|/ℓ of each of the fibre's bonds.
    w: Vec<f64>,
    /// The bonds over cut t are `over[off[t]..off[t + 1]]` (indices into the fibre's bonds).
    off: Vec<usize>,
    over: Vec<usize>,
}

impl Cuts {
    /// The `cuts` cuts of the fibre whose first node is `lo`, crossed by the bonds `along`
    /// (indices into its fibre bonds `bonds`).
    fn new(
        topo: &Topology,
        volume: &[f64],
        mat: &Material,
        bonds: &[usize],
        along: &[usize],
        lo: usize,
        cuts: usize,
    ) -> Self {
        let h = mat.horizon;
        let w: Vec<f64> = bonds
            .iter()
            .map(|&b| {
                let (i, j) = topo.pairs[b];
                let r0 = topo.r0[b];
                mat.influence.at(r0, h) * volume[i as usize] * volume[j as usize] * r0
                    / r0.max(mat.bond_length_floor)
            })
            .collect();
        let span = |k: usize| {
            let (i, j) = topo.pairs[bonds[k]];
            (i as usize - lo)..(j as usize - lo)
        };
        let mut off = vec![0usize; cuts + 1];
        for &k in along {
            for t in span(k) {
                off[t + 1] += 1;
            }
        }
        for t in 0..cuts {
            off[t + 1] += off[t];
        }
        let mut over = vec![0usize; off[cuts]];
        let mut fill = off.clone();
        for &k in along {
            for t in span(k) {
                over[fill[t]] = k;
                fill[t] += 1;
            }
        }
        Cuts { w, off, over }
    }

    /// The bonds over cut t.
    fn over(&self, t: usize) -> &[usize] {
        &self.over[self.off[t]..self.off[t + 1]]
    }

    /// Σ w β over the bonds over cut t.
    fn sum_over(&self, t: usize, beta: &[f64]) -> f64 {
        self.over(t).iter().map(|&k| self.w[k] * beta[k]).sum()
    }

    /// The interior cuts: at least `reach` of fibre (arclength `s`) on both sides, and some
    /// bond over them.
    fn interior(&self, s: &[f64], reach: f64) -> Vec<usize> {
        let n = s.len();
        let ones = vec![1.0; self.w.len()];
        (0..self.off.len() - 1)
            .filter(|&t| s[t + 1] - s[0] >= reach && s[n - 1] - s[t] >= reach)
            .filter(|&t| self.sum_over(t, &ones) > 0.0)
            .collect()
    }

    /// The median Σ w (all β = 1) over the `interior` cuts (not empty).
    fn median_sum(&self, interior: &[usize]) -> f64 {
        let ones = vec![1.0; self.w.len()];
        let mut sums: Vec<f64> = interior.iter().map(|&t| self.sum_over(t, &ones)).collect();
        sums.sort_by(f64::total_cmp);
        sums[sums.len() / 2]
    }

    /// Per-bond factors β by iterative proportional fitting from β = 1: cut by cut, the bonds
    /// over an interior cut more than [`SNAP`] off `target` at base value `c` are scaled to
    /// it, sweep after sweep until every cut is within SNAP. Returns β and whether the
    /// [`MAX_SWEEPS`] ran out first.
    fn proportional_fit(&self, interior: &[usize], c: f64, target: f64) -> (Vec<f64>, bool) {
        let mut beta = vec![1.0; self.w.len()];
        let mut sweeps_exhausted = !interior.is_empty();
        for _ in 0..MAX_SWEEPS {
            let mut worst = 0.0f64;
            for &t in interior {
                let r = target / (c * self.sum_over(t, &beta));
                worst = worst.max((r - 1.0).abs());
                if (r - 1.0).abs() > SNAP {
                    for &k in self.over(t) {
                        beta[k] *= r;
                    }
                }
            }
            if worst <= SNAP {
                sweeps_exhausted = false;
                break;
            }
        }
        (beta, sweeps_exhausted)
    }

    /// Largest |c Σ w β / target − 1| over the interior cuts.
    fn error(&self, interior: &[usize], c: f64, beta: &[f64], target: f64) -> f64 {
        interior
            .iter()
            .map(|&t| (c * self.sum_over(t, beta) / target - 1.0).abs())
            .fold(0.0, f64::max)
    }
}

/// `nominal` when `c` is within [`SNAP`] of it, else `c`.
fn snap(c: f64, nominal: f64) -> f64 {
    if (c / nominal - 1.0).abs() <= SNAP {
        nominal
    } else {
        c
    }
}

/// The base value of a fibre without interior cuts: the regular rule at its mean segment
/// length (arclength `s`) and mean node volume, snapped to `nominal` when within [`SNAP`] of
/// it; `nominal` for a fibre of one node.
fn short_fibre_value(
    mat: &Material,
    s: &[f64],
    range: std::ops::Range<usize>,
    volume: &[f64],
    nominal: f64,
) -> f64 {
    let n = range.len();
    if n > 1 {
        let v = range.map(|p| volume[p]).sum::<f64>() / n as f64;
        snap(regular(mat, s[n - 1] / (n - 1) as f64, v).0, nominal)
    } else {
        nominal
    }
}

/// Neighbours per side (along the fibre) of the nodes between two consecutive interior cuts:
/// left and right count of each such node, in order.
fn neighbour_sides(
    topo: &Topology,
    bonds: &[usize],
    along: &[usize],
    lo: usize,
    n: usize,
    interior: &[usize],
) -> Vec<usize> {
    let (mut left, mut right) = (vec![0usize; n], vec![0usize; n]);
    for &k in along {
        let (i, j) = topo.pairs[bonds[k]];
        right[i as usize - lo] += 1;
        left[j as usize - lo] += 1;
    }
    let mut sides = Vec::new();
    for w in interior.windows(2).filter(|w| w[1] == w[0] + 1) {
        sides.push(left[w[1]]);
        sides.push(right[w[1]]);
    }
    sides
}

fn summarise(
    mat: &Material,
    per_fibre: &[Vec<usize>],
    fits: &[FibreFit],
    nominal: (f64, usize),
    c_continuum: f64,
) -> CalibrationReport {
    let continuum = mat.micromodulus == Micromodulus::Continuum;
    let bonded: Vec<(&FibreFit, usize)> = fits
        .iter()
        .zip(per_fibre)
        .filter(|(_, b)| !b.is_empty())
        .map(|(f, b)| (f, b.len()))
        .collect();
    let (mut lo, mut hi, mut sum, mut count) = (f64::INFINITY, 0.0f64, 0.0, 0usize);
    for (f, n) in &bonded {
        lo = lo.min(f.c);
        hi = hi.max(f.c);
        sum += f.c * *n as f64;
        count += n;
    }
    let c = if count == 0 {
        nominal.0
    } else if lo == hi {
        lo
    } else {
        sum / count as f64
    };
    let (c, lo, hi) = if continuum {
        (c_continuum, c_continuum, c_continuum)
    } else if count == 0 {
        (c, c, c)
    } else {
        (c, lo, hi)
    };
    let sides: Vec<usize> = fits.iter().flat_map(|f| f.sides.iter().copied()).collect();
    let mut hist = std::collections::BTreeMap::new();
    for &s in &sides {
        *hist.entry(s).or_insert(0usize) += 1;
    }
    let m = hist
        .iter()
        .max_by_key(|(&s, &n)| (n, std::cmp::Reverse(s)))
        .map_or(nominal.1, |(&s, _)| s);
    let betas = || {
        fits.iter()
            .flat_map(|f| f.beta.iter().copied())
            .filter(|_| !continuum)
    };
    CalibrationReport {
        rule: mat.micromodulus,
        c_pN_per_nm6: c,
        c_min_pN_per_nm6: lo,
        c_max_pN_per_nm6: hi,
        m,
        m_min: sides.iter().copied().min().unwrap_or(m),
        m_max: sides.iter().copied().max().unwrap_or(m),
        interior_cuts: fits.iter().map(|f| f.interior_cuts).sum(),
        corrected_bonds: betas().filter(|&b| b != 1.0).count(),
        correction_min: betas().fold(1.0, f64::min),
        correction_max: betas().fold(1.0, f64::max),
        cut_force_error_max: (!continuum).then(|| fits.iter().map(|f| f.error).fold(0.0, f64::max)),
        short_fibres: fits.iter().filter(|f| f.short).count(),
        self_contact_bonds: fits.iter().map(|f| f.self_contact).sum(),
    }
}

/// Nodes no bond reaches: they move freely and carry nothing.
pub(crate) fn unbonded_nodes(net: &Network, topo: &Topology) -> Vec<String> {
    let lonely: Vec<usize> = (0..net.nodes()).filter(|&p| topo.degree(p) == 0).collect();
    if lonely.is_empty() {
        return Vec::new();
    }
    let named: Vec<String> = lonely
        .iter()
        .take(5)
        .map(|&p| {
            let f = net.fibre[p] as usize;
            let x = net.x0[p];
            format!(
                "node {p} (fibre {f} of {} node{}, at [{}, {}, {}])",
                net.fibre_range(f).len(),
                if net.fibre_range(f).len() == 1 {
                    ""
                } else {
                    "s"
                },
                x.x,
                x.y,
                x.z
            )
        })
        .collect();
    let more = if lonely.len() > named.len() {
        format!(" and {} more", lonely.len() - named.len())
    } else {
        String::new()
    };
    vec![format!(
        "{} node{} no bond, so {} freely and carr{} no load: {}{more}",
        lonely.len(),
        if lonely.len() == 1 { " has" } else { "s have" },
        if lonely.len() == 1 {
            "it moves"
        } else {
            "they move"
        },
        if lonely.len() == 1 { "ies" } else { "y" },
        named.join(", ")
    )]
}
