//! S6 (paper §5.2, Figs. 10-13): uniaxial stretch of cases A (every crossover bonded, s_c as
//! the fibres), B (30 % bonded, s_c ~ N(s_c, 0.1 s_c)) and C (B's map, sd 0.9 s_c), with and
//! without vdW, over several network seeds, with each ordering and its spread.
//!
//! A, B and C of one seed share the network: growth and rotation draw from their own
//! streams of the seed. B and C share the crosslink map (`select_bonded`, its own stream)
//! and, crossover by crossover, the standard-normal draw z in s_c = mean + sd·z (one draw
//! per crossover in crossover order, `network/topology.rs`), so they differ only in sd.

use super::plot::{self, Figure, Mark, Series};
use super::run::{sawtooth_peaks, RunResult};
use super::scenes::{self, QUICK_L};
use super::stats::Spread;
use super::{force_unit, table, Ctx, Report};
use crate::error::Result;
use crate::scene::Scene;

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
            scenes::set_crosslinks(&mut s, 0.3, sd);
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

/// The numbers S6 and the map take from one run.
#[allow(non_snake_case)] // unit suffixes, as in the history columns
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Measure {
    pub peak_pN: f64,
    pub peak_time_ns: f64,
    pub work_zJ: f64,
    pub teeth: usize,
    pub broken_crosslinks: f64,
    pub vdw_number: f64,
}

/// Saw-tooth threshold: a peak counts when the force rose and then fell by 10 % of the
/// run's peak force around it.
pub const TOOTH: f64 = 0.1;

pub fn measure(r: &RunResult) -> Measure {
    let (p, t) = r.peak_x();
    Measure {
        peak_pN: p,
        peak_time_ns: t,
        work_zJ: r.history.last("work_zJ"),
        teeth: sawtooth_peaks(r.history.col("force_x_pN"), TOOTH),
        broken_crosslinks: r.history.last("broken_crosslinks"),
        vdw_number: r.summary_f64(&["derived", "vdw_strength_number"]),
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

/// Per-seed comparisons of A, B, C: how many seeds show each ordering, and the ratios.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Orderings {
    pub seeds: usize,
    pub peak_a_lt_b: usize,
    pub peak_b_lt_c: usize,
    pub peak_a_lt_b_lt_c: usize,
    pub work_a_lt_b: usize,
    pub work_b_lt_c: usize,
    pub peak_b_over_a: Spread,
    pub peak_c_over_b: Spread,
    pub work_b_over_a: Spread,
    pub work_c_over_b: Spread,
    pub teeth_a: Spread,
    pub teeth_b: Spread,
    pub teeth_c: Spread,
}

pub fn orderings(abc: &[[Measure; 3]]) -> Orderings {
    let n = abc.len();
    let count = |f: &dyn Fn(&[Measure; 3]) -> bool| abc.iter().filter(|m| f(m)).count();
    let ratio =
        |f: &dyn Fn(&[Measure; 3]) -> f64| Spread::of(&abc.iter().map(f).collect::<Vec<_>>());
    Orderings {
        seeds: n,
        peak_a_lt_b: count(&|m| m[0].peak_pN < m[1].peak_pN),
        peak_b_lt_c: count(&|m| m[1].peak_pN < m[2].peak_pN),
        peak_a_lt_b_lt_c: count(&|m| m[0].peak_pN < m[1].peak_pN && m[1].peak_pN < m[2].peak_pN),
        work_a_lt_b: count(&|m| m[0].work_zJ < m[1].work_zJ),
        work_b_lt_c: count(&|m| m[1].work_zJ < m[2].work_zJ),
        peak_b_over_a: ratio(&|m| m[1].peak_pN / m[0].peak_pN),
        peak_c_over_b: ratio(&|m| m[2].peak_pN / m[1].peak_pN),
        work_b_over_a: ratio(&|m| m[1].work_zJ / m[0].work_zJ),
        work_c_over_b: ratio(&|m| m[2].work_zJ / m[1].work_zJ),
        teeth_a: ratio(&|m| m[0].teeth as f64),
        teeth_b: ratio(&|m| m[1].teeth as f64),
        teeth_c: ratio(&|m| m[2].teeth as f64),
    }
}

/// Per seed: the measures of A, B, C and their runs.
pub type AbcRuns = (Vec<[Measure; 3]>, Vec<[RunResult; 3]>);

/// Runs A, B, C for the seeds at one vdW strength; returns per seed [A, B, C] and the runs.
pub fn run_abc(ctx: &mut Ctx, seeds: &[u64], strength: Option<f64>, l: f64) -> Result<AbcRuns> {
    let mut ms = Vec::new();
    let mut rs = Vec::new();
    for &seed in seeds {
        let mut one = Vec::new();
        for case in [Case::A, Case::B, Case::C] {
            one.push(ctx.run(
                &scene(case, seed, strength, l),
                &run_name(case, seed, strength),
            )?);
        }
        let m = [measure(&one[0]), measure(&one[1]), measure(&one[2])];
        ms.push(m);
        let [a, b, c]: [RunResult; 3] = one.try_into().expect("three cases");
        rs.push([a, b, c]);
    }
    Ok((ms, rs))
}

fn frac(k: usize, n: usize) -> String {
    format!("{k}/{n}")
}

fn ratio_cell(s: &Spread) -> String {
    format!("{:.3} ± {:.3} (sd)", s.mean, s.sd)
}

pub fn run(ctx: &mut Ctx) -> Result<Report> {
    let seeds = ctx.seed_list(2, 5);
    let l = if ctx.quick { QUICK_L } else { scenes::PAPER_L };
    let (on, on_runs) = run_abc(ctx, &seeds, Some(1.0), l)?;
    let (off, off_runs) = run_abc(ctx, &seeds, None, l)?;
    let o_on = orderings(&on);
    let o_off = orderings(&off);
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
            .flat_map(|r| r.history.col("force_x_pN").iter().copied())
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
                .map(|(i, (c, r))| Series::line(*c, r.history.series("force_x_pN", k), i))
                .collect(),
            hlines: vec![0.0],
            ..Default::default()
        };
        plot::save(&fig, &ctx.dir, name)?;
    }
    // Peak and work per case, mean ± sd over seeds.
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
            let mut pts = Vec::new();
            let mut err = Vec::new();
            for c in 0..3 {
                let s = Spread::of(&set.iter().map(|m| get(&m[c])).collect::<Vec<_>>());
                pts.push((c as f64 + 1.0 + 0.08 * i as f64, s.mean));
                err.push(s.sd);
            }
            let mut s = Series::points(*label, pts, 2 * i);
            s.err = Some(err);
            s.mark = Mark::LinePoints;
            series.push(s);
            // Each seed as a thin line.
            for (k, m) in set.iter().enumerate() {
                let mut t = Series::line(
                    "",
                    (0..3)
                        .map(|c| (c as f64 + 1.0 + 0.08 * i as f64, get(&m[c])))
                        .collect(),
                    2 * i,
                );
                t.thin = true;
                let _ = k;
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
    let mut rows = Vec::new();
    for (label, set) in [("vdW on", &on), ("vdW off", &off)] {
        for (c, name) in ["A", "B", "C"].iter().enumerate() {
            let p = Spread::of(&set.iter().map(|m| m[c].peak_pN).collect::<Vec<_>>());
            let w = Spread::of(&set.iter().map(|m| m[c].work_zJ).collect::<Vec<_>>());
            let t = Spread::of(&set.iter().map(|m| m[c].teeth as f64).collect::<Vec<_>>());
            let x = Spread::of(
                &set.iter()
                    .map(|m| m[c].broken_crosslinks)
                    .collect::<Vec<_>>(),
            );
            rows.push(vec![
                label.to_string(),
                name.to_string(),
                format!("{:.1} ± {:.1}", p.mean, p.sd),
                format!("{:.4e} ± {:.1e}", w.mean, w.sd),
                format!("{:.1} ({:.0}–{:.0})", t.mean, t.min, t.max),
                format!("{:.0}", x.mean),
            ]);
        }
    }
    let t14 = 14.0 * scenes::time_scale(l);
    let mut snap_panels: Vec<(String, &std::path::Path, f64)> = Vec::new();
    for (label, runs) in [("vdW on", &on_runs[0]), ("vdW off", &off_runs[0])] {
        for (c, r) in ["A", "B", "C"].iter().zip(runs.iter()) {
            snap_panels.push((format!("{c}, {label}"), r.dir.as_path(), t14));
        }
    }
    let snaps_md = super::snapshot_figure(
        &ctx.dir,
        &snap_panels,
        3,
        &format!(
            "S6: cases A, B, C at 25 % strain, seed {} (paper Figs. 10, 12)",
            seeds[0]
        ),
        "s6_snapshots",
    );
    let n = seeds.len();
    let ord_rows = [
        vec![
            "peak A < B".into(),
            "yes (with and without vdW)".into(),
            frac(o_on.peak_a_lt_b, n),
            ratio_cell(&o_on.peak_b_over_a),
            frac(o_off.peak_a_lt_b, n),
            ratio_cell(&o_off.peak_b_over_a),
        ],
        vec![
            "peak B < C".into(),
            "yes with vdW, **no** without (C < B)".into(),
            frac(o_on.peak_b_lt_c, n),
            ratio_cell(&o_on.peak_c_over_b),
            frac(o_off.peak_b_lt_c, n),
            ratio_cell(&o_off.peak_c_over_b),
        ],
        vec![
            "peak A < B < C".into(),
            "yes with vdW".into(),
            frac(o_on.peak_a_lt_b_lt_c, n),
            String::new(),
            frac(o_off.peak_a_lt_b_lt_c, n),
            String::new(),
        ],
        vec![
            "work A < B".into(),
            "—".into(),
            frac(o_on.work_a_lt_b, n),
            ratio_cell(&o_on.work_b_over_a),
            frac(o_off.work_a_lt_b, n),
            ratio_cell(&o_off.work_b_over_a),
        ],
        vec![
            "work B < C".into(),
            "C has most work with vdW".into(),
            frac(o_on.work_b_lt_c, n),
            ratio_cell(&o_on.work_c_over_b),
            frac(o_off.work_b_lt_c, n),
            ratio_cell(&o_off.work_c_over_b),
        ],
        vec![
            "saw-tooth peaks A / B / C".into(),
            "most in C".into(),
            format!(
                "{:.1} / {:.1} / {:.1}",
                o_on.teeth_a.mean, o_on.teeth_b.mean, o_on.teeth_c.mean
            ),
            String::new(),
            format!(
                "{:.1} / {:.1} / {:.1}",
                o_off.teeth_a.mean, o_off.teeth_b.mean, o_off.teeth_c.mean
            ),
            String::new(),
        ],
    ];
    let order = |o: &Orderings| -> String {
        let n = o.seeds;
        let a_gt_b = n - o.peak_a_lt_b;
        let b_gt_c = n - o.peak_b_lt_c;
        format!(
            "peak A > B in {a_gt_b}/{n} seeds (B/A = {:.3} ± {:.3}), B > C in {b_gt_c}/{n} \
             (C/B = {:.3} ± {:.3}), A < B < C in {}/{n}",
            o.peak_b_over_a.mean,
            o.peak_b_over_a.sd,
            o.peak_c_over_b.mean,
            o.peak_c_over_b.sd,
            o.peak_a_lt_b_lt_c
        )
    };
    let finding = format!(
        "**Finding.** With vdW: {}. Without vdW: {}. Mean saw-tooth peaks per run (10 % \
         hysteresis): A {:.1}, B {:.1}, C {:.1} with vdW. Broken crosslinks C / B: {:.0} / {:.0} \
         with vdW: C's sacrificial crosslinks do break (a draw below zero gives s_c = 0), but \
         at this vdW strength nothing re-adheres the freed fibres (adhesion is 0.8 % of the \
         fracture energy per length, see S4), so the network does not rearrange into a second \
         load peak; fewer crosslinks (30 %) means fewer load paths, a softer response after a \
         few ns and a lower peak.",
        order(&o_on),
        order(&o_off),
        o_on.teeth_a.mean,
        o_on.teeth_b.mean,
        o_on.teeth_c.mean,
        Spread::of(
            &on.iter()
                .map(|m| m[2].broken_crosslinks)
                .collect::<Vec<_>>()
        )
        .mean,
        Spread::of(
            &on.iter()
                .map(|m| m[1].broken_crosslinks)
                .collect::<Vec<_>>()
        )
        .mean,
    );
    let page = format!(
        "Uniaxial stretch at v0 = 3 nm/ns of the RVE network (l = {l} nm) for seeds {}, \
         cases A, B, C (`scenes/s6_case_{{a,b,c}}.toml`), with vdW at strength 1 and without. \
         A, B, C of a seed share the network, B and C the crosslink map and each crossover's \
         normal draw z. Peak force = maximum of the ±0.5 ns moving average of F_x across \
         x = 0; work = paper Eq. 8 at the end of the run; saw-tooth peaks = maxima of that \
         average with a rise and a fall of at least {:.0} % of the peak around them \
         (docs/physics-studies.md). Ratios are per seed, then mean ± sd over seeds.\n\n\
         | ordering | paper | vdW on: seeds | vdW on: ratio | vdW off: seeds | vdW off: ratio |\n|---|---|---|---|---|---|\n{}\n\n\
         {}\n{finding}\n\n\
         ![with vdW](s6_force_vdw.png)\n\n![without vdW](s6_force_novdw.png)\n\n\
         ![peak](s6_peak.png)\n\n![work](s6_work.png)\n\n{snaps_md}",
        seeds.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(", "),
        100.0 * TOOTH,
        ord_rows.iter().map(|r| format!("| {} |", r.join(" | "))).collect::<Vec<_>>().join("\n"),
        table(&["vdW", "case", "peak F_x (pN), mean ± sd", "work (zJ), mean ± sd", "saw-tooth peaks, mean (range)", "broken crosslinks"], &rows),
    );
    Ok(Report {
        title: "S6: sacrificial crosslinks, cases A, B, C with and without vdW (paper Figs. 10-13)"
            .into(),
        page,
        results: serde_json::json!({
            "seeds": seeds, "l": l, "vdw_on": on, "vdw_off": off,
            "orderings_on": o_on, "orderings_off": o_off,
        }),
    })
}
