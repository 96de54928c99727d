//! S3 (paper Table 1): the work of many realisations of the RVE at l = 200 nm, compared with
//! the paper's three like for like: the largest deviation over every triple of seeds, the
//! 95 % interval of the mean, the ductility W(90)/W(45), and the x/y spread of S2 across seeds.

use crate::accuracy::{Estimate, Of};
use crate::biaxial::{force_figure, main_l, paper_t, scene, work_figure};
use crate::framework::{Ctx, Report};
use crate::paper;
use crate::plot::{self, Mark, Series};
use crate::stats::{quantile, triples_max_dev, Spread};
use crate::text::{self, checks_cell, of_n, pct, rel_diff, sci, table, Cmp};
use perinet::measure::RunChecks;
use perinet::Result;
use serde::{Deserialize, Serialize};

/// Tolerance of "the same ductility" as the paper's (relative).
pub const DUCTILITY_TOL: f64 = 0.1;
/// The failure criterion of the reason given for the ductility: F_x below this fraction of
/// its peak (the paper's S2 end criterion).
pub const FAILED_BELOW: f64 = paper::S2_END_OVER_PEAK;

/// What S3 measured on one seed.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SeedRun {
    pub seed: u64,
    pub name: String,
    pub fibres: usize,
    pub w45_zJ: f64,
    pub w90_zJ: f64,
    /// |x − y|/mean of the peak force and of the two work terms at the end (S2's measure).
    pub peak_xy_diff: f64,
    pub work_xy_diff: f64,
    /// When F_x fell below [`FAILED_BELOW`] of its peak.
    pub failure_ns: Option<f64>,
    /// Mean of F_x + F_y between the two times (pN): what changes W between them.
    pub mean_force_between_pN: f64,
    pub checks: RunChecks,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct S3Data {
    pub l: f64,
    pub t45: f64,
    pub t90: f64,
    pub seeds: Vec<SeedRun>,
    pub accuracy: Option<Estimate>,
}

/// The like-for-like comparison of one time with the paper's three realisations.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Triples {
    pub count: usize,
    pub median: f64,
    pub q25: f64,
    pub q75: f64,
    /// Fraction of triples within the paper's claim.
    pub within_claim: f64,
}

impl Triples {
    fn of(v: &[f64], claim: f64) -> Triples {
        let t = triples_max_dev(v);
        Triples {
            count: t.len(),
            median: quantile(&t, 0.5),
            q25: quantile(&t, 0.25),
            q75: quantile(&t, 0.75),
            within_claim: t.iter().filter(|&&d| d <= claim).count() as f64 / t.len() as f64,
        }
    }
}

/// Everything the page says, computed from the valid seeds.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct S3Numbers {
    pub valid: usize,
    pub w45: Spread,
    pub w90: Spread,
    pub triples45: Triples,
    pub triples90: Triples,
    /// Fraction of triples within both claims at once.
    pub triples_both: f64,
    pub ductility: Spread,
    pub paper_ductility: Spread,
    pub xy_work: Spread,
    pub xy_peak: Spread,
    pub per_fibre_w90: Spread,
    pub failure: Spread,
    pub failed_before_t45: usize,
    pub mean_force_between: Spread,
}

impl S3Numbers {
    pub fn of(d: &S3Data) -> S3Numbers {
        let v: Vec<&SeedRun> = d.seeds.iter().filter(|s| s.checks.valid).collect();
        let col = |f: &dyn Fn(&SeedRun) -> f64| v.iter().map(|s| f(s)).collect::<Vec<f64>>();
        let (w45, w90) = (col(&|s| s.w45_zJ), col(&|s| s.w90_zJ));
        let both = {
            let idx: Vec<usize> = (0..v.len()).collect();
            let mut n = (0, 0);
            for (a, &i) in idx.iter().enumerate() {
                for (b, &j) in idx.iter().enumerate().skip(a + 1) {
                    for &k in idx.iter().skip(b + 1) {
                        let ok = |w: &[f64], c: f64| Spread::of(&[w[i], w[j], w[k]]).max_dev() <= c;
                        n.0 += 1;
                        n.1 +=
                            (ok(&w45, paper::S3_CLAIM[0]) && ok(&w90, paper::S3_CLAIM[1])) as usize;
                    }
                }
            }
            n.1 as f64 / n.0 as f64
        };
        let failures: Vec<f64> = v.iter().filter_map(|s| s.failure_ns).collect();
        S3Numbers {
            valid: v.len(),
            w45: Spread::of(&w45),
            w90: Spread::of(&w90),
            triples45: Triples::of(&w45, paper::S3_CLAIM[0]),
            triples90: Triples::of(&w90, paper::S3_CLAIM[1]),
            triples_both: both,
            ductility: Spread::of(&col(&|s| s.w90_zJ / s.w45_zJ)),
            paper_ductility: Spread::of(&paper::s3_ductility()),
            xy_work: Spread::of(&col(&|s| s.work_xy_diff)),
            xy_peak: Spread::of(&col(&|s| s.peak_xy_diff)),
            per_fibre_w90: Spread::of(&col(&|s| s.w90_zJ / s.fibres as f64)),
            failed_before_t45: failures.iter().filter(|&&t| t <= d.t45).count(),
            failure: Spread::of(&failures),
            mean_force_between: Spread::of(&col(&|s| s.mean_force_between_pN)),
        }
    }
}

/// The reason the ductility differs from the paper's, from the failure times and the force
/// after 45 ns; None when it does not differ.
fn ductility_reason(d: &S3Data, n: &S3Numbers, cmp: Cmp) -> Option<String> {
    if !matches!(cmp, Cmp::Above | Cmp::Below) {
        return None;
    }
    let growth = n.paper_ductility.mean - 1.0;
    let failed = if n.failure.n > 0 {
        format!(
            "F_x has fallen below {} of its peak by {:.1} ns on average (range {:.1}–{:.1} ns), \
             before {:.0} ns in {}",
            pct(FAILED_BELOW),
            n.failure.mean,
            n.failure.min,
            n.failure.max,
            d.t45,
            of_n(n.failed_before_t45, n.valid, "seed")
        )
    } else {
        format!("F_x never falls below {} of its peak", pct(FAILED_BELOW))
    };
    let force = n.mean_force_between.mean;
    let sign = Cmp::abs(force, 0.0, 0.0).word(
        "positive: the halves still pull on each other, so W grows",
        "negative: after failure the pairs counted across the cut planes (by where their \
         nodes started) push apart, by compression or repulsion, which Eq. 8 counts as \
         negative work, so W falls; S4 locates those pairs",
        "zero",
    );
    Some(format!(
        "Why: in perinet's networks {failed}, and between {:.0} and {:.0} ns the cut forces \
         (F_x + F_y) average {:.1} pN ({sign}). The paper's W grows by {} from 45 to 90 ns, so \
         its networks carried load well after 45 ns.",
        d.t45,
        d.t90,
        force,
        pct(growth)
    ))
}

/// The page body and its finding, from the data alone.
pub fn page(d: &S3Data) -> (String, String) {
    let e = d.accuracy.as_ref();
    let n = S3Numbers::of(d);
    let (t45, t90, l) = (d.t45, d.t90, d.l);
    let paper45 = Spread::of(&paper::s3_work(0));
    let paper90 = Spread::of(&paper::s3_work(1));
    let spread_row = |what: String, s: &Spread, p: &Spread, t: &Triples, q: Of| {
        vec![
            what,
            format!("{}", p.n),
            pct(p.max_dev()),
            pct(p.cv()),
            format!("{}", s.n),
            format!(
                "{} ± {} ({} of the mean)",
                sci(s.mean),
                sci(s.ci95),
                pct(s.ci95 / s.mean)
            ),
            e.map_or("n/a".into(), |e| format!("± {}", pct(e.of(q)))),
            pct(s.cv()),
            pct(s.max_dev()),
            format!("{} ({}–{})", pct(t.median), pct(t.q25), pct(t.q75)),
        ]
    };
    let rows: Vec<Vec<String>> = d
        .seeds
        .iter()
        .map(|s| {
            vec![
                s.seed.to_string(),
                s.fibres.to_string(),
                Estimate::pm_sci(e, s.w45_zJ, Of::Work),
                Estimate::pm_sci(e, s.w90_zJ, Of::Work),
                format!("{:.3}", s.w90_zJ / s.w45_zJ),
                pct(s.work_xy_diff),
                pct(s.peak_xy_diff),
                s.failure_ns.map_or("—".into(), |t| format!("{t:.1}")),
                checks_cell(&s.checks),
            ]
        })
        .collect();
    let checks: Vec<(String, &RunChecks)> = d
        .seeds
        .iter()
        .map(|s| (s.name.clone(), &s.checks))
        .collect();
    let excluded = text::exclusions(&checks);
    let cmp = Cmp::rel(n.ductility.mean, n.paper_ductility.mean, DUCTILITY_TOL);
    let finding = if n.valid < 3 {
        format!(
            "**Finding.** Only {} valid: too few to compare with the paper's three \
             realisations.",
            of_n(n.valid, d.seeds.len(), "seed")
        )
    } else {
        format!(
            "**Finding.** Over {} valid seeds at l = {l} nm, W({t45:.0} ns) = {} ± {} (95 % \
             interval of the mean, {} of it) and W({t90:.0} ns) = {} ± {} ({}). Like for like \
             with the paper's three realisations: over {} the largest \
             deviation from the triple's mean has median {} at {t45:.0} ns and {} at \
             {t90:.0} ns; the paper's claim (within {} at 45 ns, {} at 90 ns) holds in {} and \
             {} of the triples, both at once in {}. Ductility W({t90:.0})/W({t45:.0}) = {:.3} \
             ± {:.3} (range {:.3}–{:.3}) against the paper's {:.2}–{:.2} (mean {:.2}): {}. {} \
             The x/y difference of the work (S2's measure) ranges over {}–{} between seeds \
             (median {}), that of the peak force over {}–{}.",
            n.valid,
            sci(n.w45.mean),
            sci(n.w45.ci95),
            pct(n.w45.ci95 / n.w45.mean),
            sci(n.w90.mean),
            sci(n.w90.ci95),
            pct(n.w90.ci95 / n.w90.mean),
            if n.triples45.count == 1 {
                "the one triple of seeds".to_string()
            } else {
                format!("all {} triples of seeds", n.triples45.count)
            },
            pct(n.triples45.median),
            pct(n.triples90.median),
            pct(paper::S3_CLAIM[0]),
            pct(paper::S3_CLAIM[1]),
            pct(n.triples45.within_claim),
            pct(n.triples90.within_claim),
            pct(n.triples_both),
            n.ductility.mean,
            n.ductility.ci95,
            n.ductility.min,
            n.ductility.max,
            n.paper_ductility.min,
            n.paper_ductility.max,
            n.paper_ductility.mean,
            cmp.word(
                "more ductile than the paper's networks",
                "less ductile than the paper's networks",
                "as ductile as the paper's networks"
            ),
            ductility_reason(d, &n, cmp).unwrap_or_default(),
            pct(n.xy_work.min),
            pct(n.xy_work.max),
            pct(quantile(
                &d.seeds
                    .iter()
                    .filter(|s| s.checks.valid)
                    .map(|s| s.work_xy_diff)
                    .collect::<Vec<_>>(),
                0.5
            )),
            pct(n.xy_peak.min),
            pct(n.xy_peak.max),
        )
    };
    let per_fibre = if n.valid >= 2 {
        format!(
            "Work per fibre at {t90:.1} ns: CV {} (normalising by the fibre count {} the \
             spread of W({t90:.0} ns), CV {}).\n\n",
            pct(n.per_fibre_w90.cv()),
            if n.per_fibre_w90.cv() < n.w90.cv() {
                "reduces"
            } else {
                "does not reduce"
            },
            pct(n.w90.cv()),
        )
    } else {
        String::new()
    };
    let page = format!(
        "The S2 scene at l = {l} nm with seeds {} (each seed draws its own network: growth, \
         rotation and crosslinks), biaxial, vdW on. Work W(t) = v0∫F_x dt + v0∫F_y dt (paper \
         Eq. 8, trapezoidal rule at every step) read at {t45:.1} and {t90:.1} ns. The \
         paper's Table 1 values are in its code's units (\"nJ\"); only their relative spread \
         compares. Its claim is \"within {} at 45 ns, within {} at 90 ns\" for three \
         realisations; with more seeds the like-for-like measure is the largest deviation \
         within each triple of seeds, whose median and quartiles are in the last column. \
         Ductility = W(90)/W(45) per seed, the paper's {:.3}, {:.3}, {:.3}.\n\n\
         | | paper n | paper max dev. | paper CV | perinet n | perinet mean ± 95 % CI (zJ) | discretisation | perinet CV | perinet max dev. (all valid seeds) | max dev. over triples: median (quartiles) |\n|---|---|---|---|---|---|---|---|---|---|\n\
         | {} |\n| {} |\n\n\
         {}\n\n{}\n{}{finding}\n\n\
         {}\
         ![work](s3_work.png)\n\n![force](s3_force.png)\n",
        text::list(&d.seeds.iter().map(|s| s.seed.to_string()).collect::<Vec<_>>()),
        pct(paper::S3_CLAIM[0]),
        pct(paper::S3_CLAIM[1]),
        paper::s3_ductility()[0],
        paper::s3_ductility()[1],
        paper::s3_ductility()[2],
        spread_row(format!("W({t45:.0} ns)"), &n.w45, &paper45, &n.triples45, Of::Work)
            .join(" | "),
        spread_row(format!("W({t90:.0} ns)"), &n.w90, &paper90, &n.triples90, Of::Work)
            .join(" | "),
        Estimate::note(e),
        table(
            &[
                "seed",
                "fibres",
                &format!("W({t45:.0} ns) (zJ)"),
                &format!("W({t90:.0} ns) (zJ)"),
                &format!("W({t90:.0})/W({t45:.0})"),
                "work \\|x−y\\|",
                "peak \\|x−y\\|",
                &format!("F_x < {} of peak after (ns)", pct(FAILED_BELOW)),
                "checks",
            ],
            &rows
        ),
        excluded.map_or(String::new(), |x| format!("{x}\n\n")),
        per_fibre,
    );
    (page, finding)
}

pub fn run(ctx: &mut Ctx) -> Result<Report> {
    let seeds = ctx.seed_list(3, 10);
    let l = main_l(ctx.quick);
    let (t45, t90) = (
        paper_t(ctx.quick, paper::S3_TIMES[0]),
        paper_t(ctx.quick, paper::S3_TIMES[1]),
    );
    let mut runs = Vec::new();
    for &s in &seeds {
        runs.push(ctx.run(scene(l, s, true), &format!("seed{s}"))?);
    }
    let mut rows = Vec::new();
    for (r, &seed) in runs.iter().zip(&seeds) {
        let (wx, wy) = r.work_axes();
        let w45 = r.work_at(t45).unwrap_or(f64::NAN);
        let w90 = r.work_at(t90).unwrap_or(f64::NAN);
        let t = r.time();
        let (fx, fy) = (r.force_x(), r.force_y());
        let between: Vec<f64> = (0..t.len())
            .filter(|&k| t[k] >= t45 && t[k] <= t90)
            .map(|k| fx[k] + fy[k])
            .collect();
        rows.push(SeedRun {
            seed,
            name: r.name.clone(),
            fibres: r.kept_fibres(),
            w45_zJ: w45,
            w90_zJ: w90,
            peak_xy_diff: rel_diff(r.peak_x().0, r.peak_y().0),
            work_xy_diff: rel_diff(
                wx.last().copied().unwrap_or(f64::NAN),
                wy.last().copied().unwrap_or(f64::NAN),
            ),
            failure_ns: r.failure_time(FAILED_BELOW),
            mean_force_between_pN: between.iter().sum::<f64>() / between.len() as f64,
            checks: r.summary.checks.clone(),
        });
    }
    let data = S3Data {
        l,
        t45,
        t90,
        seeds: rows,
        accuracy: ctx.accuracy.clone(),
    };
    let numbers = S3Numbers::of(&data);
    // Work of every seed, and the mean ± 95 % interval of the valid ones at the two times.
    let mut wf = work_figure(
        &format!("S3: work of {} realisations, l = {l} nm", seeds.len()),
        &[],
    );
    let scale = if numbers.w90.mean > 1e6 { 1e-6 } else { 1.0 };
    for (k, r) in runs.iter().enumerate() {
        let pts = r
            .history
            .rows
            .iter()
            .map(|row| (row.time_ns, row.work_zJ * scale))
            .collect();
        let mut s =
            Series::line(if k == 0 { "each seed" } else { "" }, pts, 7).invalid_if(!r.valid());
        s.thin = true;
        wf.series.push(s);
    }
    let mut ci = Series::points(
        "mean ± 95 % CI (valid seeds)",
        vec![
            (t45, numbers.w45.mean * scale),
            (t90, numbers.w90.mean * scale),
        ],
        1,
    );
    ci.mark = Mark::Points;
    ci.err = Some(vec![numbers.w45.ci95 * scale, numbers.w90.ci95 * scale]);
    wf.series.push(ci);
    wf.y_label = format!(
        "work, paper Eq. 8 ({})",
        if scale < 1.0 { "10⁶ zJ" } else { "zJ" }
    );
    plot::save(&wf, &ctx.dir, "s3_work")?;
    let names: Vec<String> = seeds.iter().map(|s| format!("seed {s}")).collect();
    let pairs: Vec<(&str, &crate::run::RunResult)> = names
        .iter()
        .map(|n| n.as_str())
        .zip(runs.iter())
        .take(3)
        .collect();
    plot::save(
        &force_figure(
            &format!("S3: F_x of the first three seeds, l = {l} nm"),
            &pairs,
            false,
        ),
        &ctx.dir,
        "s3_force",
    )?;
    let (page, finding) = page(&data);
    Ok(Report {
        title: format!(
            "S3: {} realisations at l = {l} nm, work with a confidence interval (paper Table 1)",
            seeds.len()
        ),
        page,
        finding,
        results: serde_json::json!({ "data": data, "numbers": numbers }),
    })
}
