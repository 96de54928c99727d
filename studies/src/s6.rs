//! S6 (paper §5.2, Figs. 10-13): uniaxial stretch of cases A (every crossover bonded, s_c as
//! the fibres), B (30 % bonded, s_c ~ N(s_c, 0.1 s_c)) and C (B's map, sd 0.9 s_c), with and
//! without vdW, over several network seeds, with each ordering and its spread.
//!
//! A, B and C of one seed share the network: growth and rotation draw from their own
//! streams of the seed. B and C share the crosslink map and, crossover by crossover, the
//! standard-normal draw z in s_c = mean + sd·z, so they differ only in sd.

use crate::accuracy::{Estimate, Of};
use crate::framework::{snapshot_figure, Ctx, Report};
use crate::measures::sawtooth_peaks;
use crate::paper;
use crate::plot::{self, Figure, Mark, Series};
use crate::run::{HalfTime, RunResult, VdwNumbers};
use crate::scenes::{self, QUICK_L};
use crate::stats::Spread;
use crate::text::{self, force_unit, of_n, table, Cmp};
use perinet::measure::RunChecks;
use perinet::scene::Scene;
use perinet::Result;
use serde::{Deserialize, Serialize};

/// Crosslink case: A (all bonded, no spread) or 30 % bonded with sd = `sd_rel`·s_c.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Case {
    A,
    Partial(f64),
}

impl Case {
    pub const B: Case = Case::Partial(0.1);
    pub const C: Case = Case::Partial(0.9);
    pub fn label(self) -> String {
        match self {
            Case::A => "A".into(),
            Case::Partial(0.1) => "B".into(),
            Case::Partial(0.9) => "C".into(),
            Case::Partial(sd) => format!("sd{sd}"),
        }
    }
}

/// The S6 scene of a case, seed, vdW strength (None: off) and half-width l.
pub fn scene(case: Case, seed: u64, strength: Option<f64>, l: f64) -> Scene {
    let mut s = scenes::base(match case {
        Case::A => scenes::S6_A,
        Case::Partial(0.9) => scenes::S6_C,
        Case::Partial(_) => scenes::S6_B,
    });
    // B and C keep their files' values; other spreads (the map) are set here.
    if let Case::Partial(sd) = case {
        if sd != 0.1 && sd != 0.9 {
            let fraction = s.effects.crosslinks.as_ref().map_or(0.3, |x| x.fraction);
            scenes::set_crosslinks(&mut s, fraction, sd);
        }
    }
    s.seed = seed;
    scenes::set_vdw_strength(&mut s, strength);
    scenes::resize(&mut s, l);
    s.title = format!(
        "S6 case {}, seed {seed}, vdW {}, l = {l} nm",
        case.label(),
        strength.map_or("off".to_string(), |v| format!("x{v}"))
    );
    s
}

/// The vdW strength of S6's runs with vdW (the SPEC's α = β = 1).
pub const STRENGTH: f64 = 1.0;

/// Saw-tooth threshold: a peak counts when the force rose and then fell by this fraction of
/// the run's peak force around it.
pub const TOOTH: f64 = 0.1;
/// Two means count as different when they differ by more than this (relative).
pub const EFFECT_TOL: f64 = 0.05;

/// The numbers S6 and the map take from one uniaxial run.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Measure {
    pub name: String,
    pub peak_pN: f64,
    pub peak_time_ns: f64,
    pub work_zJ: f64,
    pub teeth: usize,
    pub broken_crosslinks: usize,
    /// Lateral strain of the middle third at the end of the run, and the strain there.
    pub lateral_end: f64,
    pub strain_end: f64,
    /// When the energy residual reached half its largest value, and the run's end (ns).
    #[serde(default)]
    pub residual_half: Option<HalfTime>,
    pub checks: RunChecks,
}

impl Measure {
    pub fn of(r: &RunResult) -> Measure {
        let (p, t) = r.peak_x();
        let (lateral_end, strain_end) = r.lateral_end();
        Measure {
            name: r.name.clone(),
            peak_pN: p,
            peak_time_ns: t,
            work_zJ: r.work_end(),
            teeth: sawtooth_peaks(&r.force_x(), TOOTH),
            broken_crosslinks: r.broken_crosslinks_end(),
            lateral_end,
            strain_end,
            residual_half: r.residual_half_time(),
            checks: r.summary.checks.clone(),
        }
    }
    pub fn valid(&self) -> bool {
        self.checks.valid
    }
}

/// Sub-folder name of a run.
pub fn run_name(case: Case, seed: u64, strength: Option<f64>) -> String {
    format!(
        "{}_{}_seed{seed}",
        case.label(),
        strength.map_or("novdw".to_string(), |v| format!("vdw{v}"))
    )
}

/// Per-seed comparisons of A, B, C over the seeds whose three runs are valid.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Orderings {
    pub seeds: usize,
    pub valid_seeds: usize,
    pub peak_a_lt_b: usize,
    pub peak_b_lt_c: usize,
    pub peak_a_lt_b_lt_c: usize,
    pub work_a_lt_b: usize,
    pub work_b_lt_c: usize,
    pub peak_b_over_a: Spread,
    pub peak_c_over_b: Spread,
    pub work_b_over_a: Spread,
    pub work_c_over_b: Spread,
    pub teeth: [Spread; 3],
    pub broken_crosslinks: [Spread; 3],
}

pub fn orderings(abc: &[[Measure; 3]]) -> Orderings {
    let v: Vec<&[Measure; 3]> = abc
        .iter()
        .filter(|m| m.iter().all(Measure::valid))
        .collect();
    let count = |f: &dyn Fn(&[Measure; 3]) -> bool| v.iter().filter(|m| f(m)).count();
    let spread =
        |f: &dyn Fn(&[Measure; 3]) -> f64| Spread::of(&v.iter().map(|m| f(m)).collect::<Vec<_>>());
    Orderings {
        seeds: abc.len(),
        valid_seeds: v.len(),
        peak_a_lt_b: count(&|m| m[0].peak_pN < m[1].peak_pN),
        peak_b_lt_c: count(&|m| m[1].peak_pN < m[2].peak_pN),
        peak_a_lt_b_lt_c: count(&|m| m[0].peak_pN < m[1].peak_pN && m[1].peak_pN < m[2].peak_pN),
        work_a_lt_b: count(&|m| m[0].work_zJ < m[1].work_zJ),
        work_b_lt_c: count(&|m| m[1].work_zJ < m[2].work_zJ),
        peak_b_over_a: spread(&|m| m[1].peak_pN / m[0].peak_pN),
        peak_c_over_b: spread(&|m| m[2].peak_pN / m[1].peak_pN),
        work_b_over_a: spread(&|m| m[1].work_zJ / m[0].work_zJ),
        work_c_over_b: spread(&|m| m[2].work_zJ / m[1].work_zJ),
        teeth: [0, 1, 2].map(|c| spread(&|m| m[c].teeth as f64)),
        broken_crosslinks: [0, 1, 2].map(|c| spread(&|m| m[c].broken_crosslinks as f64)),
    }
}

/// The orderings of one vdW setting in words, with the paper's for comparison.
pub fn orderings_text(label: &str, o: &Orderings, vdw: bool) -> String {
    let n = o.valid_seeds;
    if n == 0 {
        return format!("{label}: no seed has three valid runs.");
    }
    let paper = if vdw {
        format!(
            "the paper's A < B < C holds in {}",
            of_n(o.peak_a_lt_b_lt_c, n, "seed")
        )
    } else {
        format!(
            "the paper's B > A holds in {}, its C < B in {}",
            of_n(o.peak_a_lt_b, n, "seed"),
            of_n(n - o.peak_b_lt_c, n, "seed")
        )
    };
    let teeth = ["A", "B", "C"]
        .iter()
        .zip(&o.teeth)
        .map(|(c, t)| format!("{c} {:.1}", t.mean))
        .collect::<Vec<_>>();
    let most = ["A", "B", "C"]
        .iter()
        .zip(&o.teeth)
        .max_by(|a, b| a.1.mean.total_cmp(&b.1.mean))
        .map_or("", |x| x.0);
    let all_one = o.teeth.iter().all(|t| t.max <= 1.0);
    format!(
        "{label}: peak B/A = {:.3} ± {:.3} and C/B = {:.3} ± {:.3} (mean ± sd over {n} valid \
         seeds); {paper}. Saw-tooth peaks per run, mean: {}{}.",
        o.peak_b_over_a.mean,
        o.peak_b_over_a.sd_or_zero(),
        o.peak_c_over_b.mean,
        o.peak_c_over_b.sd_or_zero(),
        text::list(&teeth),
        if all_one {
            " (no run has more than its main peak)".to_string()
        } else {
            format!(" (most in {most}; the paper: most in C)")
        },
    )
}

/// Per seed: the runs of A, B, C.
pub type AbcRuns = Vec<[RunResult; 3]>;

/// Runs A, B, C for the seeds at one vdW strength.
pub fn run_abc(
    ctx: &mut Ctx,
    seeds: &[u64],
    strength: Option<f64>,
    l: f64,
    cases: [Case; 3],
) -> Result<AbcRuns> {
    let mut rs = Vec::new();
    for &seed in seeds {
        let mut one = Vec::new();
        for case in cases {
            one.push(ctx.run(
                scene(case, seed, strength, l),
                &run_name(case, seed, strength),
            )?);
        }
        let [a, b, c]: [RunResult; 3] = one.try_into().expect("three cases");
        rs.push([a, b, c]);
    }
    Ok(rs)
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct S6Data {
    pub l: f64,
    pub seeds: Vec<u64>,
    pub snapshot_time: f64,
    /// Per seed [A, B, C], with vdW at strength 1 and without.
    pub on: Vec<[Measure; 3]>,
    pub off: Vec<[Measure; 3]>,
    pub vdw: Option<VdwNumbers>,
    pub accuracy: Option<Estimate>,
}

fn frac(k: usize, n: usize) -> String {
    format!("{k}/{n}")
}

fn ratio_cell(s: &Spread) -> String {
    format!("{:.3} ± {:.3} (sd)", s.mean, s.sd_or_zero())
}

/// The page body and its finding, from the data alone.
pub fn page(d: &S6Data) -> (String, String) {
    let e = d.accuracy.as_ref();
    let (o_on, o_off) = (orderings(&d.on), orderings(&d.off));
    let (n_on, n_off) = (o_on.valid_seeds, o_off.valid_seeds);
    let ord =
        |what: &str, paper: &str, a: usize, ra: Option<&Spread>, b: usize, rb: Option<&Spread>| {
            vec![
                what.to_string(),
                paper.to_string(),
                frac(a, n_on),
                ra.map_or(String::new(), ratio_cell),
                frac(b, n_off),
                rb.map_or(String::new(), ratio_cell),
            ]
        };
    let teeth = |o: &Orderings| {
        o.teeth
            .iter()
            .map(|t| format!("{:.1}", t.mean))
            .collect::<Vec<_>>()
            .join(" / ")
    };
    let ord_rows = [
        ord(
            "peak A < B",
            "yes (with and without vdW)",
            o_on.peak_a_lt_b,
            Some(&o_on.peak_b_over_a),
            o_off.peak_a_lt_b,
            Some(&o_off.peak_b_over_a),
        ),
        ord(
            "peak B < C",
            "yes with vdW, **no** without (C < B)",
            o_on.peak_b_lt_c,
            Some(&o_on.peak_c_over_b),
            o_off.peak_b_lt_c,
            Some(&o_off.peak_c_over_b),
        ),
        ord(
            "peak A < B < C",
            "yes with vdW",
            o_on.peak_a_lt_b_lt_c,
            None,
            o_off.peak_a_lt_b_lt_c,
            None,
        ),
        ord(
            "work A < B",
            "—",
            o_on.work_a_lt_b,
            Some(&o_on.work_b_over_a),
            o_off.work_a_lt_b,
            Some(&o_off.work_b_over_a),
        ),
        ord(
            "work B < C",
            "C has most work with vdW",
            o_on.work_b_lt_c,
            Some(&o_on.work_c_over_b),
            o_off.work_b_lt_c,
            Some(&o_off.work_c_over_b),
        ),
        vec![
            "saw-tooth peaks A / B / C".into(),
            "most in C".into(),
            teeth(&o_on),
            String::new(),
            teeth(&o_off),
            String::new(),
        ],
    ];
    let mut rows = Vec::new();
    for (label, set) in [("vdW on", &d.on), ("vdW off", &d.off)] {
        for (c, name) in ["A", "B", "C"].iter().enumerate() {
            let valid: Vec<&Measure> = set.iter().map(|m| &m[c]).filter(|m| m.valid()).collect();
            let sp = |f: fn(&Measure) -> f64| {
                Spread::of(&valid.iter().map(|m| f(m)).collect::<Vec<_>>())
            };
            let (p, w, t, x) = (
                sp(|m| m.peak_pN),
                sp(|m| m.work_zJ),
                sp(|m| m.teeth as f64),
                sp(|m| m.broken_crosslinks as f64),
            );
            rows.push(vec![
                label.to_string(),
                name.to_string(),
                format!(
                    "{} ± {:.1}",
                    Estimate::pm(e, p.mean, Of::Peak, 1),
                    p.sd_or_zero()
                ),
                format!(
                    "{} ± {:.1e}",
                    Estimate::pm_sci(e, w.mean, Of::Work),
                    w.sd_or_zero()
                ),
                format!("{:.1} ({:.0}–{:.0})", t.mean, t.min, t.max),
                format!("{:.0}", x.mean),
                format!("{}/{}", valid.len(), set.len()),
            ]);
        }
    }
    let checks: Vec<(String, &RunChecks)> =
        d.on.iter()
            .chain(&d.off)
            .flat_map(|m| m.iter())
            .map(|m| (m.name.clone(), &m.checks))
            .collect();
    let excluded = text::exclusions(&checks);
    let broken = &o_on.broken_crosslinks;
    let sacrificial = if n_on > 0 {
        let more = Cmp::rel(broken[2].mean, broken[1].mean, EFFECT_TOL);
        let peaks = Cmp::rel(o_on.teeth[2].mean, o_on.teeth[1].mean, EFFECT_TOL);
        let number = d.vdw.map_or(String::new(), |v| {
            format!(
                " (vdW strength number {:.4}: adhesion is {} of the fracture energy per \
                 length, from the engine's report)",
                v.vdw_strength_number,
                text::pct(v.vdw_strength_number)
            )
        });
        format!(
            " With vdW, C breaks {:.0} crosslinks per run against B's {:.0}: {}; C has {} \
             saw-tooth peaks {} B ({:.1} vs {:.1}) and its peak is {:.3} × B's{number}.",
            broken[2].mean,
            broken[1].mean,
            more.word(
                "its sacrificial crosslinks do break",
                "B breaks more",
                "about as many"
            ),
            peaks.word("more", "fewer", "as many"),
            peaks.word("than", "than", "as"),
            o_on.teeth[2].mean,
            o_on.teeth[1].mean,
            o_on.peak_c_over_b.mean,
        )
    } else {
        String::new()
    };
    let finding = format!(
        "**Finding.** {} {}{sacrificial}",
        orderings_text("With vdW", &o_on, true),
        orderings_text("Without vdW", &o_off, false),
    );
    let page = format!(
        "Uniaxial stretch at v0 = 3 nm/ns of the RVE network (l = {} nm) for seeds {}, cases \
         A, B, C (`scenes/s6_case_{{a,b,c}}.toml`), with vdW at strength {STRENGTH} and without. A, B, \
         C of a seed share the network, B and C the crosslink map and each crossover's normal \
         draw z. Peak force = the engine's peak of F_x across x = 0; work = paper Eq. 8 at the \
         end of the run; saw-tooth peaks = maxima of the smoothed force with a rise and a fall \
         of at least {} of the peak around them (docs/physics-studies.md). Ratios are per \
         seed over the seeds whose A, B and C are all valid ({} with vdW, {} without), then \
         mean ± sd.\n\n\
         | ordering | paper | vdW on: seeds | vdW on: ratio | vdW off: seeds | vdW off: ratio |\n|---|---|---|---|---|---|\n{}\n\n\
         {}\n{}\n\n{}{finding}\n\n\
         ![with vdW](s6_force_vdw.png)\n\n![without vdW](s6_force_novdw.png)\n\n\
         ![peak](s6_peak.png)\n\n![work](s6_work.png)\n\n",
        d.l,
        text::list(&d.seeds.iter().map(|s| s.to_string()).collect::<Vec<_>>()),
        text::pct(TOOTH),
        n_on,
        n_off,
        ord_rows.iter().map(|r| format!("| {} |", r.join(" | "))).collect::<Vec<_>>().join("\n"),
        table(
            &[
                "vdW",
                "case",
                "peak F_x (pN), mean ± sd",
                "work (zJ), mean ± sd",
                "saw-tooth peaks, mean (range)",
                "broken crosslinks",
                "valid runs",
            ],
            &rows
        ),
        Estimate::note(e),
        excluded.map_or(String::new(), |x| format!("{x}\n\n")),
    );
    (page, finding)
}

pub fn run(ctx: &mut Ctx) -> Result<Report> {
    let seeds = ctx.seed_list(2, 5);
    let l = if ctx.quick { QUICK_L } else { scenes::PAPER_L };
    let cases = [Case::A, Case::B, Case::C];
    let on_runs = run_abc(ctx, &seeds, Some(STRENGTH), l, cases)?;
    let off_runs = run_abc(ctx, &seeds, None, l, cases)?;
    let measure = |rs: &AbcRuns| -> Vec<[Measure; 3]> {
        rs.iter()
            .map(|r| [0, 1, 2].map(|c| Measure::of(&r[c])))
            .collect()
    };
    let (on, off) = (measure(&on_runs), measure(&off_runs));
    // Force histories of the first seed, as the paper's Figs. 11 and 13.
    for (runs, name, title) in [
        (&on_runs[0], "s6_force_vdw", "with vdW (paper Fig. 11)"),
        (
            &off_runs[0],
            "s6_force_novdw",
            "without vdW (paper Fig. 13)",
        ),
    ] {
        let max = runs
            .iter()
            .flat_map(|r| r.force_x())
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let (k, unit) = force_unit(max);
        let fig = Figure {
            title: format!("S6: F_x across x = 0, seed {}, {title}", seeds[0]),
            x_label: "time (ns)".into(),
            y_label: format!("force ({unit})"),
            series: ["A", "B", "C"]
                .iter()
                .zip(runs.iter())
                .enumerate()
                .map(|(i, (c, r))| {
                    let pts = r
                        .time()
                        .into_iter()
                        .zip(r.force_x())
                        .map(|(t, f)| (t, f * k))
                        .collect();
                    Series::line(*c, pts, i).invalid_if(!r.valid())
                })
                .collect(),
            hlines: vec![0.0],
            ..Default::default()
        };
        plot::save(&fig, &ctx.dir, name)?;
    }
    // Peak and work per case: mean ± sd over the valid runs, and each seed as a thin line.
    for (what, stem, get) in [
        (
            "peak force (pN)",
            "s6_peak",
            (|m: &Measure| m.peak_pN) as fn(&Measure) -> f64,
        ),
        ("work at the end (zJ)", "s6_work", |m: &Measure| m.work_zJ),
    ] {
        let mut series = Vec::new();
        for (i, (label, set)) in [("vdW on", &on), ("vdW off", &off)].iter().enumerate() {
            let x = |c: usize| c as f64 + 1.0 + 0.08 * i as f64;
            let mut pts = Vec::new();
            let mut err = Vec::new();
            for c in 0..3 {
                let s = Spread::of(
                    &set.iter()
                        .filter(|m| m[c].valid())
                        .map(|m| get(&m[c]))
                        .collect::<Vec<_>>(),
                );
                pts.push((x(c), s.mean));
                err.push(s.sd_or_zero());
            }
            let mut s = Series::points(format!("{label}, valid runs"), pts, 2 * i);
            s.err = Some(err);
            s.mark = Mark::LinePoints;
            series.push(s);
            for m in set.iter() {
                let mut t = Series::line("", (0..3).map(|c| (x(c), get(&m[c]))).collect(), 2 * i)
                    .invalid_if(!m.iter().all(Measure::valid));
                t.thin = true;
                series.push(t);
            }
        }
        plot::save(
            &Figure {
                title: format!(
                    "S6: {what} of cases A (1), B (2), C (3), {} seeds",
                    seeds.len()
                ),
                x_label: "case: 1 = A, 2 = B, 3 = C".into(),
                y_label: what.into(),
                series,
                x_range: Some((0.7, 3.4)),
                ..Default::default()
            },
            &ctx.dir,
            stem,
        )?;
    }
    let t = paper::S6_SNAPSHOT * scenes::time_scale(l);
    let mut panels: Vec<(String, &std::path::Path, f64)> = Vec::new();
    for (label, runs) in [("vdW on", &on_runs[0]), ("vdW off", &off_runs[0])] {
        for (c, r) in ["A", "B", "C"].iter().zip(runs.iter()) {
            panels.push((format!("{c}, {label}"), r.dir.as_path(), t));
        }
    }
    let snaps = snapshot_figure(
        &ctx.dir,
        &panels,
        3,
        &format!(
            "S6: cases A, B, C at {t:.1} ns, seed {} (paper Figs. 10, 12)",
            seeds[0]
        ),
        "s6_snapshots",
    );
    let data = S6Data {
        l,
        seeds,
        snapshot_time: t,
        vdw: on_runs[0][0].vdw_numbers(),
        on,
        off,
        accuracy: ctx.accuracy.clone(),
    };
    let (page, finding) = page(&data);
    Ok(Report {
        title: "S6: sacrificial crosslinks, cases A, B, C with and without vdW (paper Figs. 10-13)"
            .into(),
        page: format!("{page}{snaps}"),
        finding,
        results: serde_json::json!({
            "data": data,
            "orderings_on": orderings(&data.on),
            "orderings_off": orderings(&data.off),
        }),
    })
}
