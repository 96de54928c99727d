//! S2 (paper §4.2, Figs. 5-6): the biaxial RVE with vdW, the forces across x = 0 and y = 0,
//! and how their difference depends on the cut size l (seed 1).

use crate::accuracy::{Estimate, Of};
use crate::biaxial::{force_figure, main_l, paper_t, scene, work_figure};
use crate::framework::{snapshot_figure, Ctx, Report};
use crate::measures::smoothed;
use crate::paper;
use crate::plot::{self, Figure, Series};
use crate::run::VdwNumbers;
use crate::text::{self, arrow, checks_cell, pct, rel_diff, table, within};
use perinet::measure::RunChecks;
use perinet::Result;
use serde::{Deserialize, Serialize};

/// What S2 measured on one cut size.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SizeRun {
    pub l: f64,
    pub name: String,
    pub fibres: usize,
    pub nodes: usize,
    pub peak_x_pN: f64,
    pub peak_x_time_ns: f64,
    pub peak_y_pN: f64,
    pub peak_y_time_ns: f64,
    /// The two terms of paper Eq. 8 at the end.
    pub work_x_zJ: f64,
    pub work_y_zJ: f64,
    /// Smoothed F_x at the end of the run over its peak.
    pub end_over_peak: f64,
    pub checks: RunChecks,
}

impl SizeRun {
    pub fn peak_diff(&self) -> f64 {
        rel_diff(self.peak_x_pN, self.peak_y_pN)
    }
    pub fn work_diff(&self) -> f64 {
        rel_diff(self.work_x_zJ, self.work_y_zJ)
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct S2Data {
    pub main_l: f64,
    /// The paper's end time (90 ns) in the runs' time.
    pub end_time: f64,
    pub snapshot_times: Vec<f64>,
    pub grown_fibres: usize,
    pub sizes: Vec<SizeRun>,
    pub vdw: Option<VdwNumbers>,
    pub accuracy: Option<Estimate>,
}

/// The page body and its finding, from the data alone.
pub fn page(d: &S2Data) -> (String, String) {
    let e = d.accuracy.as_ref();
    let lm = d.main_l;
    let rows: Vec<Vec<String>> = d
        .sizes
        .iter()
        .map(|r| {
            vec![
                format!("{}", r.l),
                r.fibres.to_string(),
                r.nodes.to_string(),
                format!(
                    "{} at {:.1} ns",
                    Estimate::pm(e, r.peak_x_pN, Of::Peak, 1),
                    r.peak_x_time_ns
                ),
                format!(
                    "{} at {:.1} ns",
                    Estimate::pm(e, r.peak_y_pN, Of::Peak, 1),
                    r.peak_y_time_ns
                ),
                pct(r.peak_diff()),
                pct(r.work_diff()),
                pct(r.end_over_peak),
                checks_cell(&r.checks),
            ]
        })
        .collect();
    let checks: Vec<(String, &RunChecks)> = d
        .sizes
        .iter()
        .map(|r| (r.name.clone(), &r.checks))
        .collect();
    let excluded = text::exclusions(&checks);
    let valid: Vec<&SizeRun> = d.sizes.iter().filter(|r| r.checks.valid).collect();
    let main = valid.iter().find(|r| r.l == lm);
    let at_main = match main {
        Some(m) => format!(
            "At l = {lm} nm the force across x = 0 and across y = 0 of this one network differ \
             by {} at the peak and by {} in work; the smoothed F_x at {:.0} ns is {} of its \
             peak ({} the paper's < {}). The network keeps {} of the {} fibres grown (the \
             paper's three kept {}).",
            pct(m.peak_diff()),
            pct(m.work_diff()),
            d.end_time,
            pct(m.end_over_peak),
            within(m.end_over_peak.abs(), paper::S2_END_OVER_PEAK),
            pct(paper::S2_END_OVER_PEAK),
            m.fibres,
            d.grown_fibres,
            text::list(&paper::S3_FIBRES.map(|f| f.to_string())),
        ),
        None => format!(
            "The run at l = {lm} nm has no valid result, so there is no finding at the paper's \
             size."
        ),
    };
    let sweep = if valid.len() >= 2 {
        let w: Vec<f64> = valid.iter().map(|r| r.work_diff()).collect();
        let shrinks = w.windows(2).all(|p| p[1] < p[0]);
        format!(
            " Across the valid sizes the x/y difference of the work goes {} (l = {} nm): it \
             {} with l in this one network.",
            arrow(&w.iter().map(|&x| pct(x)).collect::<Vec<_>>()),
            text::list(&valid.iter().map(|r| r.l.to_string()).collect::<Vec<_>>()),
            if shrinks {
                "shrinks steadily"
            } else {
                "does not shrink steadily"
            }
        )
    } else {
        String::new()
    };
    let finding = format!(
        "**Finding.** {at_main}{sweep} The spread of this difference between networks is in \
         S3."
    );
    let strength = d.vdw.map_or("n/a".to_string(), |v| {
        format!("{:.4}", v.vdw_strength_number)
    });
    let main_diff = main.map_or("n/a".to_string(), |m| {
        format!(
            "peak differs by {}, work by {}",
            pct(m.peak_diff()),
            pct(m.work_diff())
        )
    });
    let main_end = main.map_or("n/a".to_string(), |m| pct(m.end_over_peak));
    let page = format!(
        "The RVE network (paper §4.1: {} fibres grown in [−300, 300]² × [−2.5, 2.5] nm, \
         γ = 0.15, rotated, cut to [−l, l]²), stretched biaxially at v0 = 1 nm/ns on all four \
         faces (grips 30 nm), vdW on (strength number {strength}, from the engine's report), \
         every crossover bonded; l = {} nm, seed 1. Base scene `scenes/s2_biaxial_vdw.toml`; \
         run folders `l*/` (each with its `scene.toml`, `history.csv`, VTK frames at {} ns \
         in `vtk/`, series `run.pvd`). Peak force = the engine's peak (maximum of the \
         moving average of the cut force).\n\n\
         | | paper (§4.2, Fig. 6) | perinet, l = {lm} |\n|---|---|---|\n\
         | x-cut vs y-cut response | very close at l = 200 | {main_diff} |\n\
         | force at {:.0} ns / peak | < {} | {main_end} |\n\n\
         {}\n{}\n\n{}{finding}\n\n\
         ![force](s2_force.png)\n\n![work](s2_work.png)\n\n![l sweep](s2_lsweep.png)\n\n",
        d.grown_fibres,
        text::list(&d.sizes.iter().map(|r| r.l.to_string()).collect::<Vec<_>>()),
        text::list(
            &d.snapshot_times
                .iter()
                .map(|t| format!("{t:.1}"))
                .collect::<Vec<_>>()
        ),
        d.end_time,
        pct(paper::S2_END_OVER_PEAK),
        table(
            &[
                "l (nm)",
                "fibres",
                "nodes",
                "peak F_x (pN)",
                "peak F_y (pN)",
                "peak \\|x−y\\|",
                "work \\|x−y\\|",
                "F_x(end)/peak",
                "checks",
            ],
            &rows
        ),
        Estimate::note(e),
        excluded.map_or(String::new(), |x| format!("{x}\n\n")),
    );
    (page, finding)
}

pub fn run(ctx: &mut Ctx) -> Result<Report> {
    let lm = main_l(ctx.quick);
    let mut ls: Vec<f64> = ctx.sizes.clone().unwrap_or_else(|| {
        if ctx.quick {
            vec![50.0, 65.0, 80.0]
        } else {
            vec![100.0, 150.0, 200.0, 250.0]
        }
    });
    if !ls.contains(&lm) {
        ls.push(lm);
    }
    ls.sort_by(f64::total_cmp);
    let mut runs = Vec::new();
    for &l in &ls {
        runs.push((l, ctx.run(scene(l, 1, true), &format!("l{l}"))?));
    }
    let mut sizes = Vec::new();
    for (l, r) in &runs {
        let (wx, wy) = r.work_axes();
        let (px, tx) = r.peak_x();
        let (py, ty) = r.peak_y();
        let fend = smoothed(&r.force_x()).last().copied().unwrap_or(f64::NAN);
        sizes.push(SizeRun {
            l: *l,
            name: r.name.clone(),
            fibres: r.kept_fibres(),
            nodes: r.summary.derived.counts.nodes,
            peak_x_pN: px,
            peak_x_time_ns: tx,
            peak_y_pN: py,
            peak_y_time_ns: ty,
            work_x_zJ: wx.last().copied().unwrap_or(f64::NAN),
            work_y_zJ: wy.last().copied().unwrap_or(f64::NAN),
            end_over_peak: fend / px,
            checks: r.summary.checks.clone(),
        });
    }
    let main = &runs
        .iter()
        .find(|(l, _)| *l == lm)
        .expect("main l in the sweep")
        .1;
    plot::save(
        &force_figure(
            &format!("S2: biaxial, vdW on, l = {lm} nm (paper Fig. 6)"),
            &[("", main)],
            true,
        ),
        &ctx.dir,
        "s2_force",
    )?;
    plot::save(
        &work_figure(
            &format!("S2: work, biaxial, vdW on, l = {lm} nm"),
            &[("vdW on", main)],
        ),
        &ctx.dir,
        "s2_work",
    )?;
    let sweep = |f: fn(&SizeRun) -> f64, valid: bool| -> Vec<(f64, f64)> {
        sizes
            .iter()
            .filter(|r| r.checks.valid == valid)
            .map(|r| (r.l, f(r)))
            .collect()
    };
    let mut series = vec![
        Series::points("peak force", sweep(SizeRun::peak_diff, true), 0),
        Series::points("work at the end", sweep(SizeRun::work_diff, true), 1),
    ];
    for (name, f, c) in [
        ("peak force", SizeRun::peak_diff as fn(&SizeRun) -> f64, 0),
        ("work at the end", SizeRun::work_diff, 1),
    ] {
        let bad = sweep(f, false);
        if !bad.is_empty() {
            series.push(Series::points(name, bad, c).invalid_if(true));
        }
    }
    plot::save(
        &Figure {
            title: "S2: x-cut vs y-cut difference against cut size".into(),
            x_label: "half-width l (nm)".into(),
            y_label: "|x − y| / mean".into(),
            series,
            hlines: vec![0.0],
            ..Default::default()
        },
        &ctx.dir,
        "s2_lsweep",
    )?;
    let snapshot_times: Vec<f64> = paper::S2_SNAPSHOTS
        .iter()
        .map(|&t| paper_t(ctx.quick, t))
        .collect();
    let panels: Vec<(String, &std::path::Path, f64)> = std::iter::once(0.0)
        .chain(snapshot_times.iter().copied())
        .map(|t| ("vdW on".to_string(), main.dir.as_path(), t))
        .collect();
    let snaps = snapshot_figure(
        &ctx.dir,
        &panels,
        3,
        &format!("S2: biaxial, vdW on, l = {lm} nm (paper Fig. 5)"),
        "s2_snapshots",
    );
    let data = S2Data {
        main_l: lm,
        end_time: paper_t(ctx.quick, paper::S2_END_TIME),
        snapshot_times,
        grown_fibres: main.summary.derived.counts.grown_fibres,
        sizes,
        vdw: main.vdw_numbers(),
        accuracy: ctx.accuracy.clone(),
    };
    let (page, finding) = page(&data);
    Ok(Report {
        title: "S2: RVE biaxial with vdW, x and y cuts, l sweep (paper §4.2, Figs. 5-6)".into(),
        page: format!("{page}{snaps}"),
        finding,
        results: serde_json::to_value(&data).expect("serialises"),
    })
}
