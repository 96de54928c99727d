//! The map: where do the paper's findings live? The vdW strength (`effects.vdw.strength`,
//! α and β together) is swept over several decades and the crosslink spread sd over the
//! paper's range, on a reduced network, every strength both from the generated (unrelaxed)
//! state and after the engine's relaxation stage (`[relax]`).
//!
//! - Toughening (S4): biaxial work with vdW over work without, per strength.
//! - Ordering (S6): uniaxial peak force of the 30 %-bonded network with spread sd over case A
//!   at the same strength; B = sd 0.1, C = sd 0.9; A < B < C per (strength, seed); C/B and
//!   the saw-tooth counts against strength.
//! - The Poisson effect (S5): lateral strain of case A at the end against strength.
//! - The post-failure cut force of the biaxial runs and which pairs carry it.
//!
//! The x axis is the dimensionless strength number of the engine's report (adhesion energy
//! per length of two touching fibres over the fracture energy per length ½ E A s_c²).

use crate::accuracy::{Estimate, Of};
use crate::framework::{Ctx, Report};
use crate::measures::AfterFailure;
use crate::plot::{self, Figure, Heatmap, Series};
use crate::run::{HalfTime, RunResult, VdwNumbers};
use crate::s6::{self, Case, Measure};
use crate::scenes;
use crate::stats::Spread;
use crate::text::{self, list, of_n, pct, table, Cmp};
use perinet::integrate::relax::{Relax, RelaxMethod, RelaxSummary};
use perinet::measure::RunChecks;
use perinet::scene::{BondedPairs, Scene};
use perinet::Result;
use serde::{Deserialize, Serialize};

/// A ratio counts as a change (toughening, a changed peak) when it differs from 1 by more
/// than this.
pub const EFFECT_TOL: f64 = 0.1;
/// Two lateral strains count as different when they differ by more than this (absolute).
pub const LATERAL_TOL: f64 = crate::s5::LATERAL_TOL;
/// "Failed": F_x below this fraction of its peak.
pub const FAILED_BELOW: f64 = crate::paper::S2_END_OVER_PEAK;

pub struct Grid {
    pub l: f64,
    pub seeds: Vec<u64>,
    pub strengths: Vec<f64>,
    pub sds: Vec<f64>,
    /// Strengths at which the variants of the biaxial toughening run.
    pub variant_strengths: Vec<f64>,
}

impl Grid {
    pub fn for_mode(quick: bool) -> Grid {
        if quick {
            Grid {
                l: 60.0,
                seeds: vec![1],
                strengths: vec![1.0, 10.0, 100.0],
                sds: vec![0.1, 0.9],
                variant_strengths: vec![10.0],
            }
        } else {
            Grid {
                l: 100.0,
                seeds: vec![1, 2],
                strengths: vec![0.1, 1.0, 10.0, 30.0, 100.0],
                sds: vec![0.1, 0.5, 0.9],
                variant_strengths: vec![10.0],
            }
        }
    }
}

/// Variants of the biaxial toughening: name (folder label) and what it changes.
pub const VARIANTS: [(&str, &str); 3] = [
    (
        "include",
        "vdW also between crosslinked nodes (`bonded_pairs = include`, the paper's words)",
    ),
    ("cutoff5", "vdW cut-off 5 nm instead of 3"),
    ("halfrate", "v0 halved, twice the duration"),
];

fn apply_variant(s: &mut Scene, name: &str) {
    match name {
        "include" => {
            if let Some(v) = s.effects.vdw.as_mut() {
                v.bonded_pairs = BondedPairs::Include;
            }
        }
        "cutoff5" => {
            if let Some(v) = s.effects.vdw.as_mut() {
                v.cutoff = 5.0;
            }
        }
        "halfrate" => {
            s.loading.velocity *= 0.5;
            s.run.duration *= 2.0;
        }
        _ => unreachable!("unknown variant {name}"),
    }
}

fn biaxial(seed: u64, strength: Option<f64>, l: f64) -> Scene {
    let mut s = scenes::base(scenes::S2);
    s.seed = seed;
    scenes::set_vdw_strength(&mut s, strength);
    scenes::resize(&mut s, l);
    // Map runs keep only the first and last frames.
    s.output.vtk_times.clear();
    s.title = format!(
        "map: biaxial, vdW {}, l = {l} nm, seed {seed}",
        strength.map_or("off".into(), |v| format!("x{v}"))
    );
    s
}

fn folder(strength: Option<f64>, relaxed: bool) -> String {
    let s = strength.map_or("novdw".into(), |v| format!("vdw{v}"));
    if relaxed {
        format!("{s}_relaxed")
    } else {
        s
    }
}

/// One uniaxial run of the map.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct UniCell {
    pub strength: Option<f64>,
    pub relaxed: bool,
    pub seed: u64,
    /// None for case A, else the crosslink sd / s_c of the 30 %-bonded network.
    pub sd: Option<f64>,
    pub m: Measure,
    pub relax: Option<RelaxSummary>,
}

/// One biaxial run of the map.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BiCell {
    pub strength: Option<f64>,
    pub relaxed: bool,
    pub seed: u64,
    pub name: String,
    pub work_end_zJ: f64,
    pub peak_pN: f64,
    /// Largest |vdW part of F_x| up to the peak, over the peak.
    pub vdw_share: f64,
    pub broken_at_peak: f64,
    pub after: Option<AfterFailure>,
    /// When the energy residual reached half its largest value, and the run's end (ns).
    #[serde(default)]
    pub residual_half: Option<HalfTime>,
    pub checks: RunChecks,
    pub relax: Option<RelaxSummary>,
}

impl BiCell {
    fn of(r: &RunResult, strength: Option<f64>, relaxed: bool, seed: u64) -> BiCell {
        let (p, tp) = r.peak_x();
        BiCell {
            strength,
            relaxed,
            seed,
            name: r.name.clone(),
            work_end_zJ: r.work_end(),
            peak_pN: p,
            vdw_share: r.vdw_share(tp),
            broken_at_peak: r.broken_at(tp),
            after: r
                .failure_time(FAILED_BELOW)
                .and_then(|t| AfterFailure::of(&r.history, t)),
            residual_half: r.residual_half_time(),
            checks: r.summary.checks.clone(),
            relax: r.summary.relax.clone(),
        }
    }
}

/// One variant of the biaxial toughening at one strength and seed.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct VariantCell {
    pub variant: String,
    pub description: String,
    pub strength: f64,
    pub seed: u64,
    /// Work with vdW over the same variant without vdW; None when either run is invalid.
    pub ratio: Option<f64>,
    /// The invalid runs of the pair, and their checks.
    pub invalid: Vec<String>,
    pub invalid_checks: Vec<RunChecks>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MapData {
    pub l: f64,
    pub seeds: Vec<u64>,
    pub strengths: Vec<f64>,
    pub sds: Vec<f64>,
    /// The engine's vdW numbers at each strength.
    pub numbers: Vec<(f64, VdwNumbers)>,
    pub uni: Vec<UniCell>,
    pub bi: Vec<BiCell>,
    pub variants: Vec<VariantCell>,
    /// The relaxation stage of the relaxed runs.
    pub relax: Relax,
    /// The default settings' discretisation error, when the accuracy study has run.
    pub accuracy: Option<Estimate>,
}

/// What the page reports of one level (a strength, or no vdW; relaxed or not).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct LevelStats {
    pub strength: Option<f64>,
    pub relaxed: bool,
    pub number: Option<f64>,
    pub runs: usize,
    pub invalid: usize,
    /// Biaxial work with vdW over without, per seed with both valid.
    pub toughening: Spread,
    /// Seeds with A < B < C (peak), of those with A, B, C valid.
    pub abc: (usize, usize),
    pub peak_b_over_a: Spread,
    pub peak_c_over_b: Spread,
    pub work_c_over_b: Spread,
    /// Saw-tooth peaks of A, B, C (valid runs).
    pub teeth: [Spread; 3],
    pub lateral_a: Spread,
    pub peak_a: Spread,
    pub work_a: Spread,
    pub vdw_share: Spread,
    pub broken_at_peak: Spread,
    /// Mean biaxial F_x after failure, and its vdW part.
    pub after_mean: Spread,
    pub after_vdw: Spread,
    /// Relaxations converged of those run, uniaxial and biaxial (free edges and held ones).
    pub relax_converged_uni: (usize, usize),
    pub relax_converged_bi: (usize, usize),
    /// Largest free force at the end of the relaxations that did not converge (pN).
    pub relax_unconverged_force: Spread,
    /// What the relaxation did: potential energy released (zJ) and bonds broken.
    pub relax_energy_drop: Spread,
    pub relax_broken: Spread,
}

impl MapData {
    /// Whether any run of the map was relaxed.
    pub fn has_relaxed(&self) -> bool {
        self.uni.iter().any(|c| c.relaxed) || self.bi.iter().any(|c| c.relaxed)
    }

    fn number(&self, strength: Option<f64>) -> Option<f64> {
        let s = strength?;
        self.numbers
            .iter()
            .find(|(x, _)| *x == s)
            .map(|(_, n)| n.vdw_strength_number)
    }

    /// The levels in page order: no vdW, then each strength unrelaxed, then relaxed.
    pub fn levels(&self) -> Vec<(Option<f64>, bool)> {
        let mut v = vec![(None, false)];
        for relaxed in [false, true] {
            if relaxed && !self.has_relaxed() {
                continue;
            }
            v.extend(self.strengths.iter().map(|&s| (Some(s), relaxed)));
        }
        v
    }

    pub fn stats(&self, strength: Option<f64>, relaxed: bool) -> LevelStats {
        let uni: Vec<&UniCell> = self
            .uni
            .iter()
            .filter(|c| c.strength == strength && c.relaxed == relaxed)
            .collect();
        let bi: Vec<&BiCell> = self
            .bi
            .iter()
            .filter(|c| c.strength == strength && c.relaxed == relaxed)
            .collect();
        let reference = |seed: u64| {
            self.bi
                .iter()
                .find(|c| c.strength.is_none() && c.seed == seed && c.checks.valid)
                .map(|c| c.work_end_zJ)
        };
        let valid_bi: Vec<&&BiCell> = bi.iter().filter(|c| c.checks.valid).collect();
        let toughening = Spread::of(
            &valid_bi
                .iter()
                .filter_map(|c| Some(c.work_end_zJ / reference(c.seed)?))
                .collect::<Vec<_>>(),
        );
        let case = |seed: u64, sd: Option<f64>| {
            uni.iter()
                .find(|c| c.seed == seed && c.sd == sd && c.m.valid())
                .map(|c| &c.m)
        };
        let present = |case: Case| self.sds.contains(&case.sd()).then_some(case.sd());
        let (b, c) = (present(Case::B), present(Case::C));
        // Per seed with A, B and C valid.
        let triples: Vec<[&Measure; 3]> = self
            .seeds
            .iter()
            .filter_map(|&s| Some([case(s, None)?, case(s, Some(b?))?, case(s, Some(c?))?]))
            .collect();
        let sp = |f: &dyn Fn(&[&Measure; 3]) -> f64| {
            Spread::of(&triples.iter().map(f).collect::<Vec<_>>())
        };
        let a_runs: Vec<&Measure> = self.seeds.iter().filter_map(|&s| case(s, None)).collect();
        let sa =
            |f: fn(&Measure) -> f64| Spread::of(&a_runs.iter().map(|m| f(m)).collect::<Vec<_>>());
        let sb = |f: &dyn Fn(&BiCell) -> Option<f64>| {
            Spread::of(&valid_bi.iter().filter_map(|c| f(c)).collect::<Vec<_>>())
        };
        let uni_relaxes: Vec<&RelaxSummary> = uni.iter().filter_map(|c| c.relax.as_ref()).collect();
        let bi_relaxes: Vec<&RelaxSummary> = bi.iter().filter_map(|c| c.relax.as_ref()).collect();
        let relaxes: Vec<&RelaxSummary> = uni_relaxes.iter().chain(&bi_relaxes).copied().collect();
        let converged = |v: &[&RelaxSummary]| (v.iter().filter(|r| r.converged).count(), v.len());
        LevelStats {
            strength,
            relaxed,
            number: self.number(strength),
            runs: uni.len() + bi.len(),
            invalid: uni.iter().filter(|c| !c.m.valid()).count()
                + bi.iter().filter(|c| !c.checks.valid).count(),
            toughening,
            abc: (
                triples
                    .iter()
                    .filter(|t| t[0].peak_pN < t[1].peak_pN && t[1].peak_pN < t[2].peak_pN)
                    .count(),
                triples.len(),
            ),
            peak_b_over_a: sp(&|t| t[1].peak_pN / t[0].peak_pN),
            peak_c_over_b: sp(&|t| t[2].peak_pN / t[1].peak_pN),
            work_c_over_b: sp(&|t| t[2].work_zJ / t[1].work_zJ),
            teeth: [0, 1, 2].map(|k| sp(&|t| t[k].teeth as f64)),
            lateral_a: sa(|m| m.lateral_end),
            peak_a: sa(|m| m.peak_pN),
            work_a: sa(|m| m.work_zJ),
            vdw_share: sb(&|c| Some(c.vdw_share)),
            broken_at_peak: sb(&|c| Some(c.broken_at_peak)),
            after_mean: sb(&|c| c.after.as_ref().map(|a| a.mean_pN)),
            after_vdw: sb(&|c| {
                c.after
                    .as_ref()
                    .and_then(|a| a.part(perinet::effects::vdw::NAME))
            }),
            relax_converged_uni: converged(&uni_relaxes),
            relax_converged_bi: converged(&bi_relaxes),
            relax_unconverged_force: Spread::of(
                &relaxes
                    .iter()
                    .filter(|r| !r.converged)
                    .map(|r| r.max_force_pN)
                    .collect::<Vec<_>>(),
            ),
            relax_energy_drop: Spread::of(
                &relaxes
                    .iter()
                    .map(|r| r.energy_start_zJ - r.energy_end_zJ)
                    .collect::<Vec<_>>(),
            ),
            relax_broken: Spread::of(
                &relaxes
                    .iter()
                    .map(|r| r.broken_bonds as f64)
                    .collect::<Vec<_>>(),
            ),
        }
    }
}

impl Case {
    fn sd(self) -> f64 {
        match self {
            Case::Partial(sd) => sd,
            Case::A => 0.0,
        }
    }
}

fn level_label(strength: Option<f64>, relaxed: bool) -> String {
    match (strength, relaxed) {
        (None, _) => "off".into(),
        (Some(s), false) => format!("×{s}"),
        (Some(s), true) => format!("×{s} relaxed"),
    }
}

/// A mean over seeds with its discretisation interval (the sd over seeds is in the text).
fn pm_cell(e: Option<&Estimate>, s: &Spread, q: Of, digits: usize) -> String {
    if s.n == 0 {
        "—".into()
    } else {
        Estimate::pm(e, s.mean, q, digits)
    }
}

fn mean_cell(s: &Spread, digits: usize) -> String {
    if s.n == 0 {
        "—".into()
    } else if s.n == 1 {
        text::num(s.mean, digits)
    } else {
        format!(
            "{} ± {}",
            text::num(s.mean, digits),
            text::num(s.sd, digits)
        )
    }
}

/// The invalid runs per level, in words, or None.
fn exclusions_text(d: &MapData) -> Option<String> {
    let runs: Vec<(String, &RunChecks, Option<HalfTime>)> = d
        .uni
        .iter()
        .map(|c| (c.m.name.clone(), &c.m.checks, c.m.residual_half))
        .chain(
            d.bi.iter()
                .map(|c| (c.name.clone(), &c.checks, c.residual_half)),
        )
        .collect();
    let bad = runs.iter().filter(|r| !r.1.valid).count();
    let bad_variants: usize = d.variants.iter().map(|v| v.invalid.len()).sum();
    if bad == 0 && bad_variants == 0 {
        return None;
    }
    let per_level: Vec<String> = d
        .levels()
        .iter()
        .map(|&(s, r)| d.stats(s, r))
        .filter(|st| st.invalid > 0)
        .map(|st| {
            format!(
                "{}: {}",
                level_label(st.strength, st.relaxed),
                of_n(st.invalid, st.runs, "run")
            )
        })
        .collect();
    let mut reasons: Vec<&str> = Vec::new();
    let variant_checks = d.variants.iter().flat_map(|v| &v.invalid_checks);
    for c in runs
        .iter()
        .filter(|r| !r.1.valid)
        .map(|r| r.1)
        .chain(variant_checks)
    {
        for k in text::failed_kinds(c) {
            if !reasons.contains(&k) {
                reasons.push(k);
            }
        }
    }
    let reasons: Vec<String> = reasons.iter().map(|s| s.to_string()).collect();
    let residual = residual_timing_text(
        runs.iter()
            .filter(|r| text::failed_kinds(r.1).contains(&text::ENERGY_FAILED))
            .filter_map(|r| r.2),
    );
    let variants = if bad_variants > 0 {
        format!(
            ", and {} of the variants' {} runs",
            bad_variants,
            2 * d.variants.len()
        )
    } else {
        String::new()
    };
    Some(format!(
        "**Excluded.** {} of the grid{variants} fail their checks ({}; failed: {}); every \
         table and figure marks them and no finding below rests on them.{residual} Each \
         run's reasons are in its `summary.json` (`checks.failed`).",
        of_n(bad, runs.len(), "run"),
        if per_level.is_empty() {
            "the grid: none".to_string()
        } else {
            list(&per_level)
        },
        list(&reasons),
    ))
}

/// When the grid runs that miss the energy balance got their residual: each run's time to
/// half its largest residual, as a range over the runs and a share of their length.
fn residual_timing_text(half: impl Iterator<Item = (f64, f64)>) -> String {
    let half: Vec<(f64, f64)> = half.collect();
    if half.is_empty() {
        return String::new();
    }
    let lo = half.iter().map(|h| h.0).fold(f64::INFINITY, f64::min);
    let hi = half.iter().map(|h| h.0).fold(f64::NEG_INFINITY, f64::max);
    let share = half
        .iter()
        .map(|h| h.0 / h.1)
        .fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = (text::num(lo, 2), text::num(hi, 2));
    let when = if lo == hi {
        format!("t = {lo} ns")
    } else {
        format!("t = {lo}–{hi} ns")
    };
    if half.len() == 1 {
        format!(
            " The run that misses the energy balance reached half its largest residual by \
             {when}, {} of its length.",
            pct(share)
        )
    } else {
        format!(
            " The {} runs that miss the energy balance reached half their largest residual \
             by {when}, at most {} of their length.",
            half.len(),
            pct(share)
        )
    }
}

/// The findings of the map in words, from the level statistics alone.
pub fn findings(d: &MapData) -> String {
    let off = d.stats(None, false);
    let mut out = Vec::new();
    for relaxed in [false, true] {
        if relaxed && !d.has_relaxed() {
            continue;
        }
        let which = if relaxed { "relaxed" } else { "unrelaxed" };
        let st: Vec<LevelStats> = d
            .strengths
            .iter()
            .map(|&s| d.stats(Some(s), relaxed))
            .collect();
        let measured: Vec<&LevelStats> = st.iter().filter(|s| s.toughening.n > 0).collect();
        let tough: Vec<String> = measured
            .iter()
            .filter(|s| Cmp::rel(s.toughening.mean, 1.0, EFFECT_TOL) == Cmp::Above)
            .map(|s| level_label(s.strength, false))
            .collect();
        let weak: Vec<String> = measured
            .iter()
            .filter(|s| Cmp::rel(s.toughening.mean, 1.0, EFFECT_TOL) == Cmp::Below)
            .map(|s| level_label(s.strength, false))
            .collect();
        let range = if measured.is_empty() {
            "no strength has a valid biaxial pair".to_string()
        } else {
            format!(
                "the work ratio goes {} over the strengths with valid runs ({})",
                text::arrow(
                    &measured
                        .iter()
                        .map(|s| format!("{:.3}", s.toughening.mean))
                        .collect::<Vec<_>>()
                ),
                list(
                    &measured
                        .iter()
                        .map(|s| level_label(s.strength, false))
                        .collect::<Vec<_>>()
                )
            )
        };
        out.push(format!(
            "**Toughening ({which}).** vdW raises the biaxial work by more than {} at {}; it \
             lowers it by more than that at {}; {range}.",
            pct(EFFECT_TOL),
            if tough.is_empty() {
                "no strength".to_string()
            } else {
                list(&tough)
            },
            if weak.is_empty() {
                "no strength".to_string()
            } else {
                list(&weak)
            },
        ));
        let (abc, cells) = st
            .iter()
            .chain(if relaxed { None } else { Some(&off) })
            .fold((0, 0), |a, s| (a.0 + s.abc.0, a.1 + s.abc.1));
        let ba: Vec<String> = std::iter::once(&off)
            .chain(st.iter())
            .filter(|s| s.peak_b_over_a.n > 0)
            .map(|s| {
                format!(
                    "{:.3} ({})",
                    s.peak_b_over_a.mean,
                    level_label(s.strength, false)
                )
            })
            .collect();
        let cb: Vec<String> = std::iter::once(&off)
            .chain(st.iter())
            .filter(|s| s.peak_c_over_b.n > 0)
            .map(|s| {
                format!(
                    "{:.3} ({})",
                    s.peak_c_over_b.mean,
                    level_label(s.strength, false)
                )
            })
            .collect();
        let teeth: Vec<String> = std::iter::once(&off)
            .chain(st.iter())
            .filter(|s| s.teeth[2].n > 0)
            .map(|s| {
                format!(
                    "{:.1} ({})",
                    s.teeth[2].mean,
                    level_label(s.strength, false)
                )
            })
            .collect();
        let more_teeth: Vec<String> = std::iter::once(&off)
            .chain(st.iter())
            .filter(|s| s.teeth.iter().any(|t| t.max > 1.0))
            .map(|s| level_label(s.strength, false))
            .collect();
        out.push(format!(
            "**A < B < C ({which}).** The paper's ordering of the peak force holds in {abc} of \
             {cells} (strength, seed) cells with A, B and C valid. B/A of the peak: {}; C/B: {}; \
             saw-tooth peaks of C (mean): {}; runs with more than their main peak at {}.",
            if ba.is_empty() {
                "n/a".into()
            } else {
                ba.join(", ")
            },
            if cb.is_empty() {
                "n/a".into()
            } else {
                cb.join(", ")
            },
            if teeth.is_empty() {
                "n/a".into()
            } else {
                teeth.join(", ")
            },
            if more_teeth.is_empty() {
                "no level".to_string()
            } else {
                list(&more_teeth)
            },
        ));
        let lat: Vec<&LevelStats> = st.iter().filter(|s| s.lateral_a.n > 0).collect();
        let more: Vec<String> = lat
            .iter()
            .filter(|s| Cmp::abs(s.lateral_a.mean, off.lateral_a.mean, LATERAL_TOL) == Cmp::Below)
            .map(|s| level_label(s.strength, false))
            .collect();
        let monotone = lat
            .windows(2)
            .all(|w| w[1].lateral_a.mean <= w[0].lateral_a.mean);
        if off.lateral_a.n > 0 && !lat.is_empty() {
            out.push(format!(
                "**Lateral contraction ({which}).** Case A's middle third ends (at {} \
                 strain) with lateral strain {} without vdW and {} at {}: vdW adds more than \
                 {} points of contraction at {}{}.",
                pct(d.uni.first().map_or(f64::NAN, |c| c.m.strain_end)),
                pct(off.lateral_a.mean),
                text::arrow(
                    &lat.iter()
                        .map(|s| pct(s.lateral_a.mean))
                        .collect::<Vec<_>>()
                ),
                list(
                    &lat.iter()
                        .map(|s| level_label(s.strength, false))
                        .collect::<Vec<_>>()
                ),
                100.0 * LATERAL_TOL,
                if more.is_empty() {
                    "no strength".to_string()
                } else {
                    list(&more)
                },
                if lat.len() > 1 {
                    if monotone {
                        "; over these strengths the contraction grows steadily"
                    } else {
                        "; over these strengths the contraction does not grow steadily"
                    }
                } else {
                    ""
                }
            ));
        }
        let share: Vec<String> = st
            .iter()
            .filter(|s| s.vdw_share.n > 0)
            .map(|s| {
                format!(
                    "{} at {}",
                    pct(s.vdw_share.mean),
                    level_label(s.strength, false)
                )
            })
            .collect();
        let broken: Vec<String> = std::iter::once(&off)
            .chain(st.iter())
            .filter(|s| s.broken_at_peak.n > 0)
            .map(|s| {
                format!(
                    "{:.0} ({})",
                    s.broken_at_peak.mean,
                    level_label(s.strength, false)
                )
            })
            .collect();
        if !share.is_empty() {
            // A share above 1: the vdW part alone was larger than the peak net force, so the
            // bonds across the cut then acted against it, not vdW carrying more than the load.
            let over: Vec<String> = st
                .iter()
                .filter(|s| s.vdw_share.n > 0 && s.vdw_share.mean > 1.0)
                .map(|s| level_label(s.strength, false))
                .collect();
            let over = if over.is_empty() {
                String::new()
            } else {
                format!(
                    " (above 100 % at {}: there the vdW part alone was larger than the \
                     peak net force, so the bonds across the cut acted against it)",
                    text::list(&over)
                )
            };
            out.push(format!(
                "**Load and breakage ({which}).** vdW's largest share of the biaxial cut \
                 force up to the peak: {}{over}; bonds broken by the peak: {}.",
                share.join(", "),
                broken.join(", ")
            ));
        }
    }
    let after: Vec<String> = d
        .levels()
        .iter()
        .map(|&(s, r)| d.stats(s, r))
        .filter(|s| s.after_mean.n > 0)
        .map(|s| {
            let vdw = if s.after_vdw.n > 0 {
                format!(" (vdW part {:.0})", s.after_vdw.mean)
            } else {
                String::new()
            };
            format!(
                "{:.0} pN{vdw} at {}",
                s.after_mean.mean,
                level_label(s.strength, s.relaxed)
            )
        })
        .collect();
    if !after.is_empty() {
        out.push(format!(
            "**After failure.** The biaxial cut force after F_x fell below {} of its peak \
             averages {} (see S4 for which pairs cross the plane and why this counts debris).",
            pct(FAILED_BELOW),
            after.join(", ")
        ));
    }
    out.push(relaxation_text(d));
    out.join("\n\n")
}

/// What relaxation changes, strength by strength.
fn relaxation_text(d: &MapData) -> String {
    if !d.has_relaxed() {
        return "**Relaxation.** No relaxed runs in this map.".into();
    }
    let r = &d.relax;
    let method = match r.method {
        RelaxMethod::Fire => "FIRE",
    };
    let rows: Vec<String> = d
        .strengths
        .iter()
        .map(|&s| {
            let (u, r) = (d.stats(Some(s), false), d.stats(Some(s), true));
            let unconverged = if r.relax_unconverged_force.n > 0 {
                format!(
                    " (the others stopped at {} steps with a largest force of {} pN, mean)",
                    d.relax.max_steps,
                    text::num(r.relax_unconverged_force.mean, 3)
                )
            } else {
                String::new()
            };
            format!(
                "at ×{s} relaxation converged in {} of the {} uniaxial runs (free top and \
                 bottom) and {} of the {} biaxial{unconverged}, released {} zJ of potential energy and broke {} bonds \
                 per run (mean); unrelaxed → relaxed, the invalid runs go {} → {}, the work \
                 ratio {} → {}, case A's lateral strain {} → {}, its peak {} → {} pN",
                r.relax_converged_uni.0,
                r.relax_converged_uni.1,
                r.relax_converged_bi.0,
                r.relax_converged_bi.1,
                text::num(r.relax_energy_drop.mean, 1),
                text::num(r.relax_broken.mean, 0),
                u.invalid,
                r.invalid,
                text::num(u.toughening.mean, 3),
                text::num(r.toughening.mean, 3),
                pct(u.lateral_a.mean),
                pct(r.lateral_a.mean),
                text::num(u.peak_a.mean, 0),
                text::num(r.peak_a.mean, 0),
            )
        })
        .collect();
    format!(
        "**Relaxation** ({method} to a largest free force of {} pN, at most {} steps of at most \
         {} × the run's step, grips held): {}.",
        r.force_tolerance,
        r.max_steps,
        r.step_factor,
        rows.join("; ")
    )
}

/// The page body and its finding, from the data alone.
pub fn page(d: &MapData) -> (String, String) {
    let rows: Vec<Vec<String>> = d
        .levels()
        .iter()
        .map(|&(s, r)| {
            let st = d.stats(s, r);
            vec![
                level_label(s, r),
                st.number.map_or("off".into(), |n| format!("{n:.1e}")),
                pm_cell(d.accuracy.as_ref(), &st.peak_a, Of::Peak, 1),
                pm_cell(d.accuracy.as_ref(), &st.work_a, Of::Work, 0),
                pct(st.lateral_a.mean),
                format!("{}/{}", st.abc.0, st.abc.1),
                mean_cell(&st.peak_c_over_b, 3),
                text::list(
                    &st.teeth
                        .iter()
                        .map(|t| text::num(t.mean, 1))
                        .collect::<Vec<_>>(),
                ),
                mean_cell(&st.toughening, 3),
                pct(st.vdw_share.mean),
                mean_cell(&st.after_mean, 0),
                format!("{}/{}", st.invalid, st.runs),
            ]
        })
        .collect();
    let variant_rows: Vec<Vec<String>> = d
        .variants
        .iter()
        .map(|v| {
            let base = d.stats(Some(v.strength), false).toughening;
            vec![
                v.description.clone(),
                format!("×{}", v.strength),
                format!("{}", v.seed),
                v.ratio
                    .map_or(format!("**invalid**: {}", v.invalid.join(", ")), |r| {
                        format!("{r:.3}")
                    }),
                text::num(base.mean, 3),
            ]
        })
        .collect();
    let variants_text: Vec<String> = d
        .variants
        .iter()
        .filter_map(|v| {
            let base = d.stats(Some(v.strength), false).toughening.mean;
            let r = v.ratio?;
            Some(format!(
                "{} {} the work ratio at ×{} ({r:.3} against {})",
                v.variant,
                Cmp::rel(r, base, EFFECT_TOL).word("raises", "lowers", "hardly changes"),
                v.strength,
                text::num(base, 3)
            ))
        })
        .collect();
    let mut finding = format!("**Where the findings appear.** {}", findings(d));
    if !variants_text.is_empty() {
        finding.push_str(&format!(
            "\n\n**Variants.** {} (seed {}).",
            list(&variants_text),
            d.variants.first().map_or(0, |v| v.seed)
        ));
    }
    let excluded = exclusions_text(d);
    let number1 = d
        .numbers
        .iter()
        .find(|(s, _)| *s == 1.0)
        .map_or(String::new(), |(_, n)| {
            format!(
                " ({:.4} at strength 1, from the engine's report)",
                n.vdw_strength_number
            )
        });
    let page = format!(
        "Reduced network (l = {} nm, seeds {}), times scaled to the paper's strains. vdW \
         strength multiplies α and β together (the zero-force distance stays the same); the \
         strength number is the engine's adhesion energy per length of two touching fibres \
         over ½ E A s_c²{number1}. Uniaxial (v0 = 3 nm/ns): case A and the 30 %-bonded \
         network at crosslink sd/s_c ∈ {{{}}} (B = 0.1, C = 0.9) at every strength and without \
         vdW. Biaxial (v0 = 1 nm/ns): work with vdW over work without (the S4 toughening). \
         Every strength runs from the generated state and, relaxed, after the `[relax]` \
         stage; the runs without vdW need no relaxation and are the reference of both. Run \
         folders `uni_*`, `bi_*` (`*_relaxed`). Means ± sd over seeds with valid runs.\n\n\
         {}{finding}\n\n\
         {}\n{}\n\n\
         Columns: peak and work of case A (mean over valid seeds), A's lateral strain at the end, seeds with A < B < C, \
         C/B of the peak, saw-tooth peaks of A, B and C, biaxial W / W(no vdW), vdW's largest \
         share of the biaxial F_x up to the peak (its largest |part| over the peak F_x), mean biaxial F_x after failure, invalid \
         runs.\n\n\
         Variants of the biaxial work ratio (the reference run without vdW has the same \
         variant applied, which matters only for the loading rate):\n\n{}\n\
         Heat maps: mean over valid seeds of X(sd)/X(A) at the same strength (unrelaxed), with \
         the number of seeds above 1 in brackets; blue below 1, red above, grey: no valid \
         run.\n\n\
         ![ratios](map_ratios.png)\n\n![lateral](map_lateral.png)\n\n![teeth](map_teeth.png)\n\n\
         ![peak](map_peak.png)\n\n![work](map_work.png)\n",
        d.l,
        list(&d.seeds.iter().map(|s| s.to_string()).collect::<Vec<_>>()),
        d.sds
            .iter()
            .map(|s| s.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        excluded.map_or(String::new(), |x| format!("{x}\n\n")),
        table(
            &[
                "strength",
                "number",
                "peak A (pN)",
                "work A (zJ)",
                "lateral A",
                "A < B < C",
                "peak C/B",
                "teeth A, B, C",
                "biaxial W / W(off)",
                "vdW share",
                "F_x after failure (pN)",
                "invalid",
            ],
            &rows
        ),
        Estimate::note(d.accuracy.as_ref()),
        table(
            &[
                "variant",
                "strength",
                "seed",
                "W / W(no vdW)",
                "the same without the variant"
            ],
            &variant_rows
        ),
    );
    (page, finding)
}

fn figures(ctx: &Ctx, d: &MapData) -> Result<()> {
    let x_label = "vdW strength number (adhesion / fracture energy per length)";
    let off = d.stats(None, false);
    let mut ratios = Vec::new();
    let mut lateral = Vec::new();
    let mut teeth = Vec::new();
    for relaxed in [false, true] {
        if relaxed && !d.has_relaxed() {
            continue;
        }
        let st: Vec<LevelStats> = d
            .strengths
            .iter()
            .map(|&s| d.stats(Some(s), relaxed))
            .filter(|s| s.number.is_some())
            .collect();
        let tag = if relaxed { ", relaxed" } else { "" };
        let pts = |f: &dyn Fn(&LevelStats) -> &Spread| -> (Vec<(f64, f64)>, Vec<f64>) {
            st.iter()
                .filter(|s| f(s).n > 0)
                .map(|s| ((s.number.unwrap_or(f64::NAN), f(s).mean), f(s).sd_or_zero()))
                .unzip()
        };
        let c0 = if relaxed { 4 } else { 0 };
        for (k, (name, f)) in [
            (
                "peak B / A",
                (|s: &LevelStats| &s.peak_b_over_a) as fn(&LevelStats) -> &Spread,
            ),
            ("peak C / B", |s: &LevelStats| &s.peak_c_over_b),
            ("work C / B", |s: &LevelStats| &s.work_c_over_b),
            ("biaxial W / W(no vdW)", |s: &LevelStats| &s.toughening),
        ]
        .into_iter()
        .enumerate()
        {
            let (p, e) = pts(&f);
            let mut s = Series::points(format!("{name}{tag}"), p, c0 + k);
            s.err = Some(e);
            ratios.push(s);
        }
        let (p, e) = pts(&|s| &s.lateral_a);
        let mut s = Series::points(format!("case A{tag}"), p, c0);
        s.err = Some(e);
        lateral.push(s);
        for (k, case) in ["A", "B", "C"].iter().enumerate() {
            let (p, _) = pts(&|s| &s.teeth[k]);
            teeth.push(Series::points(format!("{case}{tag}"), p, c0 + k));
        }
    }
    // Invalid runs, at their strength number, as crosses.
    let bad: Vec<(f64, f64)> = d
        .uni
        .iter()
        .filter(|c| c.sd.is_none() && !c.m.valid())
        .filter_map(|c| Some((d.number(c.strength)?, c.m.lateral_end)))
        .collect();
    if !bad.is_empty() {
        lateral.push(Series::points("case A", bad, 6).invalid_if(true));
    }
    let save = |title: String, y_label: &str, series: Vec<Series>, hlines: Vec<f64>, stem: &str| {
        plot::save(
            &Figure {
                title,
                x_label: x_label.into(),
                y_label: y_label.into(),
                series: series
                    .into_iter()
                    .map(|mut s| {
                        s.mark = plot::Mark::Points;
                        s
                    })
                    .collect(),
                log_x: true,
                hlines,
                legend_lower_left: true,
                ..Default::default()
            },
            &ctx.dir,
            stem,
        )
    };
    save(
        format!("map: ratios against vdW strength, l = {} nm", d.l),
        "ratio (1 = no effect)",
        ratios,
        vec![1.0],
        "map_ratios",
    )?;
    let mut h = vec![0.0];
    if off.lateral_a.n > 0 {
        h.push(off.lateral_a.mean);
    }
    save(
        format!(
            "map: lateral strain of case A at the end (lines: 0 and no vdW), l = {} nm",
            d.l
        ),
        "lateral strain of the middle third",
        lateral,
        h,
        "map_lateral",
    )?;
    save(
        format!(
            "map: saw-tooth peaks per run (mean over valid seeds), l = {} nm",
            d.l
        ),
        "peaks with a 10 % rise and fall",
        teeth,
        vec![1.0],
        "map_teeth",
    )?;
    // Heat maps: rows = sd, columns = level (unrelaxed); value = mean X(sd)/X(A).
    let cols: Vec<Option<f64>> = std::iter::once(None)
        .chain(d.strengths.iter().map(|&s| Some(s)))
        .collect();
    for (stem, what, get) in [
        (
            "map_peak",
            "peak force",
            (|m: &Measure| m.peak_pN) as fn(&Measure) -> f64,
        ),
        ("map_work", "work", |m: &Measure| m.work_zJ),
    ] {
        let mut values = vec![vec![f64::NAN; cols.len()]; d.sds.len()];
        let mut labels = vec![vec![String::new(); cols.len()]; d.sds.len()];
        for (j, &sd) in d.sds.iter().enumerate() {
            for (k, &s) in cols.iter().enumerate() {
                let find = |seed: u64, sdv: Option<f64>| {
                    d.uni
                        .iter()
                        .find(|c| {
                            c.strength == s
                                && !c.relaxed
                                && c.seed == seed
                                && c.sd == sdv
                                && c.m.valid()
                        })
                        .map(|c| get(&c.m))
                };
                let r: Vec<f64> = d
                    .seeds
                    .iter()
                    .filter_map(|&seed| Some(find(seed, Some(sd))? / find(seed, None)?))
                    .collect();
                let sp = Spread::of(&r);
                values[j][k] = sp.mean;
                labels[j][k] = if r.is_empty() {
                    "invalid".into()
                } else {
                    format!(
                        "{:.2} ({}/{})",
                        sp.mean,
                        r.iter().filter(|v| **v > 1.0).count(),
                        r.len()
                    )
                };
            }
        }
        plot::save_heatmap(
            &Heatmap {
                title: format!(
                    "map: {what} of 30 %-bonded (sd) / case A, uniaxial, l = {} nm",
                    d.l
                ),
                x_label: x_label.into(),
                y_label: "crosslink sd / s_c".into(),
                x_ticks: cols
                    .iter()
                    .map(|s| d.number(*s).map_or("off".into(), |n| format!("{n:.1e}")))
                    .collect(),
                y_ticks: d.sds.iter().map(|s| format!("{s}")).collect(),
                values,
                text: labels,
                centre: 1.0,
                saturate: 1.5,
            },
            &ctx.dir,
            stem,
        )?;
    }
    Ok(())
}

pub fn run(ctx: &mut Ctx) -> Result<Report> {
    let mut g = Grid::for_mode(ctx.quick);
    if ctx.seeds.is_some() {
        g.seeds = ctx.seed_list(1, 2);
    }
    let relax = scenes::relax();
    let levels: Vec<(Option<f64>, bool)> = std::iter::once((None, false))
        .chain(
            [false, true]
                .into_iter()
                .flat_map(|r| g.strengths.iter().map(move |&s| (Some(s), r))),
        )
        .collect();
    let cases: Vec<Case> = std::iter::once(Case::A)
        .chain(g.sds.iter().map(|&sd| Case::Partial(sd)))
        .collect();
    let mut uni = Vec::new();
    let mut bi = Vec::new();
    let mut numbers: Vec<(f64, VdwNumbers)> = Vec::new();
    for &(strength, relaxed) in &levels {
        let r = relaxed.then_some(&relax);
        for &seed in &g.seeds {
            for &case in &cases {
                let mut sc = s6::scene(case, seed, strength, g.l);
                sc.output.vtk_times.clear();
                let run = ctx.run(
                    scenes::with_relax(sc, r),
                    &format!(
                        "uni_{}_{}_seed{seed}",
                        folder(strength, relaxed),
                        case.label()
                    ),
                )?;
                if let (Some(s), Some(n)) = (strength, run.vdw_numbers()) {
                    if !numbers.iter().any(|(x, _)| *x == s) {
                        numbers.push((s, n));
                    }
                }
                uni.push(UniCell {
                    strength,
                    relaxed,
                    seed,
                    sd: match case {
                        Case::A => None,
                        Case::Partial(sd) => Some(sd),
                    },
                    m: Measure::of(&run),
                    relax: run.summary.relax.clone(),
                });
            }
            let run = ctx.run(
                scenes::with_relax(biaxial(seed, strength, g.l), r),
                &format!("bi_{}_seed{seed}", folder(strength, relaxed)),
            )?;
            bi.push(BiCell::of(&run, strength, relaxed, seed));
        }
    }
    // Variants of the biaxial toughening (unrelaxed, first seed): the paper's literal rule
    // (vdW also between crosslinked nodes), a longer cut-off, and half the loading rate.
    let vseed = g.seeds[0];
    let mut variants = Vec::new();
    for (name, desc) in VARIANTS {
        let mut sc = biaxial(vseed, None, g.l);
        apply_variant(&mut sc, name);
        let reference = ctx.run(sc, &format!("bi_{name}_novdw_seed{vseed}"))?;
        for &st in &g.variant_strengths {
            let mut sc = biaxial(vseed, Some(st), g.l);
            apply_variant(&mut sc, name);
            let r = ctx.run(sc, &format!("bi_{name}_vdw{st}_seed{vseed}"))?;
            let invalid: Vec<String> = [&reference, &r]
                .iter()
                .filter(|x| !x.valid())
                .map(|x| x.name.clone())
                .collect();
            variants.push(VariantCell {
                variant: name.into(),
                description: desc.into(),
                strength: st,
                seed: vseed,
                ratio: invalid
                    .is_empty()
                    .then(|| r.work_end() / reference.work_end()),
                invalid,
                invalid_checks: [&reference, &r]
                    .iter()
                    .filter(|x| !x.valid())
                    .map(|x| x.summary.checks.clone())
                    .collect(),
            });
        }
    }
    numbers.sort_by(|a, b| a.0.total_cmp(&b.0));
    let data = MapData {
        l: g.l,
        seeds: g.seeds.clone(),
        strengths: g.strengths.clone(),
        sds: g.sds.clone(),
        numbers,
        uni,
        bi,
        variants,
        relax,
        accuracy: ctx.accuracy.clone(),
    };
    figures(ctx, &data)?;
    let (page, finding) = page(&data);
    let stats: Vec<LevelStats> = data
        .levels()
        .iter()
        .map(|&(s, r)| data.stats(s, r))
        .collect();
    Ok(Report {
        title: "Map: vdW strength × crosslink spread, relaxed and not: where toughening, A < B < C and the Poisson effect appear".into(),
        page,
        finding,
        results: serde_json::json!({ "data": data, "levels": stats }),
    })
}

#[cfg(test)]
mod tests {
    use super::residual_timing_text;

    #[test]
    fn residual_timing_names_the_range_and_the_largest_share() {
        assert_eq!(residual_timing_text(std::iter::empty()), "");
        let t = residual_timing_text([(0.3, 37.0), (0.12, 37.0), (18.5, 37.0)].into_iter());
        assert!(t.contains("The 3 runs"), "{t}");
        assert!(t.contains("t = 0.12–18.50 ns"), "{t}");
        assert!(t.contains("at most 50.0 % of their length"), "{t}");
        let one = residual_timing_text([(0.3, 30.0)].into_iter());
        assert!(
            one.contains("The run that misses") && one.contains("by t = 0.30 ns"),
            "{one}"
        );
        assert!(one.contains(", 1.0 % of its length"), "{one}");
        // Times equal to the printed digit are one time, not a range.
        let same = residual_timing_text([(0.1, 37.0), (0.1000001, 36.0)].into_iter());
        assert!(same.contains("by t = 0.10 ns,"), "{same}");
    }
}
