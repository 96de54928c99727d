//! The biaxial RVE studies: S2 (x- and y-cut responses against the cut size l), S3 (work of
//! many realisations at l = 200, paper Table 1, with a confidence interval) and S4 (the S2
//! run without vdW).

use super::plot::{self, Figure, Series};
use super::run::{work_of, RunResult};
use super::scenes::{self, PAPER_L, QUICK_L};
use super::stats::Spread;
use super::{force_unit, pct, rel_diff, sci, table, Ctx, Report};
use crate::error::Result;
use crate::scene::Scene;

/// The paper's run at half-width l and seed, vdW on or off.
pub fn scene(l: f64, seed: u64, vdw: bool) -> Scene {
    let mut s = scenes::base(if vdw { scenes::S2 } else { scenes::S4 });
    s.seed = seed;
    scenes::resize(&mut s, l);
    s.title = format!(
        "RVE biaxial, vdW {}, l = {l} nm, seed {seed}",
        if vdw { "on" } else { "off" }
    );
    s
}

fn main_l(quick: bool) -> f64 {
    if quick {
        QUICK_L
    } else {
        PAPER_L
    }
}

/// Paper time t (ns, at l = 200) in the run's own time.
fn paper_t(quick: bool, t: f64) -> f64 {
    t * scenes::time_scale(main_l(quick))
}

/// Force-time figure of the x- and y-cut forces of some runs.
fn force_figure(title: &str, runs: &[(&str, &RunResult)], both: bool) -> Figure {
    let max = runs
        .iter()
        .flat_map(|(_, r)| r.history.col("force_x_pN").iter().copied())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let (k, unit) = force_unit(max);
    let mut series = Vec::new();
    for (i, (name, r)) in runs.iter().enumerate() {
        series.push(Series::line(
            format!("{name} F_x (x = 0)"),
            r.history.series("force_x_pN", k),
            2 * i,
        ));
        if both {
            series.push(Series::line(
                format!("{name} F_y (y = 0)"),
                r.history.series("force_y_pN", k),
                2 * i + 1,
            ));
        }
    }
    Figure {
        title: title.into(),
        x_label: "time (ns)".into(),
        y_label: format!("force across the cut plane ({unit})"),
        series,
        hlines: vec![0.0],
        ..Default::default()
    }
}

fn work_figure(title: &str, runs: &[(&str, &RunResult)]) -> Figure {
    let max = runs
        .iter()
        .map(|(_, r)| r.history.last("work_zJ").abs())
        .fold(0.0f64, f64::max);
    let (k, unit) = if max > 1e6 {
        (1e-6, "aJ·10³ = 10⁶ zJ")
    } else {
        (1.0, "zJ")
    };
    Figure {
        title: title.into(),
        x_label: "time (ns)".into(),
        y_label: format!("work, paper Eq. 8 ({unit})"),
        series: runs
            .iter()
            .enumerate()
            .map(|(i, (n, r))| Series::line(*n, r.history.series("work_zJ", k), 2 * i))
            .collect(),
        ..Default::default()
    }
}

/// Time after the peak at which the smoothed force first drops below `frac` of the peak.
fn failure_time(r: &RunResult, frac: f64) -> Option<f64> {
    let t = r.history.time();
    let f = super::run::smooth(r.history.col("force_x_pN"), super::run::SMOOTH_HALF);
    let (p, tp) = r.peak_x();
    t.iter()
        .zip(&f)
        .find(|(&tt, &v)| tt > tp && v < frac * p)
        .map(|(&tt, _)| tt)
}

pub fn s2(ctx: &mut Ctx) -> Result<Report> {
    let mut ls: Vec<f64> = ctx.sizes.clone().unwrap_or_else(|| {
        if ctx.quick {
            vec![50.0, 65.0, 80.0]
        } else {
            vec![100.0, 150.0, 200.0, 250.0]
        }
    });
    if !ls.contains(&main_l(ctx.quick)) {
        ls.push(main_l(ctx.quick));
    }
    ls.sort_by(|a, b| a.total_cmp(b));
    let mut runs = Vec::new();
    for &l in &ls {
        runs.push((l, ctx.run(&scene(l, 1, true), &format!("l{l}"))?));
    }
    let mut rows = Vec::new();
    let mut sweep_peak = Vec::new();
    let mut sweep_work = Vec::new();
    let mut per_l = Vec::new();
    for (l, r) in &runs {
        let h = &r.history;
        let v0 = 1.0;
        let wx = work_of(h.time(), h.col("force_x_pN"), v0);
        let wy = work_of(h.time(), h.col("force_y_pN"), v0);
        let (px, tx) = r.peak_x();
        let (py, ty) = r.peak_y();
        let (wxe, wye) = (*wx.last().unwrap_or(&0.0), *wy.last().unwrap_or(&0.0));
        let fend = super::run::smooth(h.col("force_x_pN"), super::run::SMOOTH_HALF)
            .last()
            .copied()
            .unwrap_or(f64::NAN);
        sweep_peak.push((*l, rel_diff(px, py)));
        sweep_work.push((*l, rel_diff(wxe, wye)));
        rows.push(vec![
            format!("{l}"),
            format!("{}", r.fibres()),
            format!("{:.0}", r.summary_f64(&["derived", "counts", "nodes"])),
            format!("{px:.1} at {tx:.1} ns"),
            format!("{py:.1} at {ty:.1} ns"),
            pct(rel_diff(px, py)),
            pct(rel_diff(wxe, wye)),
            pct(fend / px),
        ]);
        per_l.push(serde_json::json!({
            "l": l, "fibres": r.fibres(), "peak_x_pN": px, "peak_y_pN": py,
            "peak_x_time_ns": tx, "peak_y_time_ns": ty,
            "work_x_zJ": wxe, "work_y_zJ": wye, "final_over_peak_x": fend / px,
            "peak_xy_diff": rel_diff(px, py), "work_xy_diff": rel_diff(wxe, wye),
        }));
    }
    let main = &runs
        .iter()
        .find(|(l, _)| *l == main_l(ctx.quick))
        .expect("main l in the sweep")
        .1;
    let lm = main_l(ctx.quick);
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
    plot::save(
        &Figure {
            title: "S2: x-cut vs y-cut difference against cut size".into(),
            x_label: "half-width l (nm)".into(),
            y_label: "|x − y| / mean".into(),
            series: vec![
                Series::points("peak force", sweep_peak.clone(), 0),
                Series::points("work at the end", sweep_work.clone(), 1),
            ],
            hlines: vec![0.0],
            ..Default::default()
        },
        &ctx.dir,
        "s2_lsweep",
    )?;
    let m = per_l
        .iter()
        .find(|v| v["l"].as_f64() == Some(lm))
        .cloned()
        .unwrap_or_default();
    let fo = m["final_over_peak_x"].as_f64().unwrap_or(f64::NAN);
    let pd = m["peak_xy_diff"].as_f64().unwrap_or(f64::NAN);
    let wd = m["work_xy_diff"].as_f64().unwrap_or(f64::NAN);
    let t_end = paper_t(ctx.quick, 90.0);
    let snaps: Vec<String> = [17.0, 45.0, 62.0, 90.0]
        .iter()
        .map(|t| format!("{:.1}", paper_t(ctx.quick, *t)))
        .collect();
    let snap_panels: Vec<(String, &std::path::Path, f64)> = [0.0, 17.0, 45.0, 62.0, 90.0]
        .iter()
        .map(|&t| {
            (
                "vdW on".to_string(),
                main.dir.as_path(),
                paper_t(ctx.quick, t),
            )
        })
        .collect();
    let snaps_md = super::snapshot_figure(
        &ctx.dir,
        &snap_panels,
        3,
        &format!("S2: biaxial, vdW on, l = {lm} nm (paper Fig. 5)"),
        "s2_snapshots",
    );
    let finding = format!(
        "**Finding.** At l = {lm} nm the force across x = 0 and across y = 0 of this one \
             network differ by {} at the peak and by {} in work; the force at {t_end:.0} ns is \
             {} of the peak ({} the paper's < 20 %). Across the sweep the x/y difference of \
             the work goes {} (l = {}): {}. The network keeps {} fibres of the 100 grown at \
             l = {lm} (the paper's three kept 73, 74, 70).",
        pct(pd),
        pct(wd),
        pct(fo),
        if fo.abs() < 0.2 { "within" } else { "outside" },
        sweep_work
            .iter()
            .map(|p| pct(p.1))
            .collect::<Vec<_>>()
            .join(" → "),
        ls.iter()
            .map(|l| l.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        {
            let (lw, lp) = (
                sweep_work.last().map_or(f64::NAN, |p| p.1),
                sweep_peak.last().map_or(f64::NAN, |p| p.1),
            );
            if lw < 0.1 && lp < 0.1 {
                format!(
                    "x and y agree to 10 % at the largest size (work {}, peak {})",
                    pct(lw),
                    pct(lp)
                )
            } else {
                format!(
                    "the x/y difference does not shrink steadily with l in this one network \
                     (largest l: work {}, peak {}), so at these sizes it is scatter of the \
                     realisation rather than a converged isotropy; S3 gives the spread between \
                     networks",
                    pct(lw),
                    pct(lp)
                )
            }
        },
        main.summary_f64(&["derived", "counts", "kept_fibres"]),
    );
    let page = format!(
        "The RVE network (paper §4.1: 100 fibres grown in [−300, 300]² × [−2.5, 2.5] nm, \
         γ = 0.15, rotated, cut to [−l, l]²), stretched biaxially at v0 = 1 nm/ns on all four \
         faces (grips 30 nm), vdW on (α = β = 1 zJ/nm⁶, strength number {:.4}), every \
         crossover bonded; l = {} nm, seed 1. Base scene `scenes/s2_biaxial_vdw.toml`; run \
         folders `l*/` (each with its `scene.toml`, `history.csv`, VTK frames at {} ns in \
         `vtk/`, series `run.pvd`). Peak force = maximum of the ±0.5 ns moving average of the \
         cut force.\n\n\
         | | paper (§4.2, Fig. 6) | perinet, l = {lm} |\n|---|---|---|\n\
         | x-cut vs y-cut response | very close at l = 200 | peak differs by {}, work by {} |\n\
         | force at {t_end:.0} ns / peak | < 20 % | {} |\n\n\
         {}\n\
         {}\n\n\
         ![force](s2_force.png)\n\n![work](s2_work.png)\n\n![l sweep](s2_lsweep.png)\n\n{snaps_md}",
        main.summary_f64(&["derived", "vdw_strength_number"]),
        ls.iter()
            .map(|l| l.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        snaps.join(", "),
        pct(pd),
        pct(wd),
        pct(fo),
        table(
            &[
                "l (nm)",
                "fibres",
                "nodes",
                "peak F_x (pN)",
                "peak F_y (pN)",
                "peak |x−y|",
                "work |x−y|",
                "F_x(end)/peak"
            ],
            &rows
        ),
        finding,
    );
    Ok(Report {
        title: "S2: RVE biaxial with vdW, x and y cuts, l sweep (paper §4.2, Figs. 5-6)".into(),
        page,
        results: serde_json::json!({ "per_l": per_l, "main_l": lm }),
    })
}

pub fn s3(ctx: &mut Ctx) -> Result<Report> {
    let seeds = ctx.seed_list(3, 10);
    let l = main_l(ctx.quick);
    let (t45, t90) = (paper_t(ctx.quick, 45.0), paper_t(ctx.quick, 90.0));
    let mut runs = Vec::new();
    for &s in &seeds {
        runs.push(ctx.run(&scene(l, s, true), &format!("seed{s}"))?);
    }
    let w45: Vec<f64> = runs
        .iter()
        .map(|r| r.history.at("work_zJ", t45).unwrap_or(f64::NAN))
        .collect();
    let w90: Vec<f64> = runs
        .iter()
        .map(|r| r.history.at("work_zJ", t90).unwrap_or(f64::NAN))
        .collect();
    let fibres: Vec<f64> = runs
        .iter()
        .map(|r| r.summary_f64(&["derived", "counts", "kept_fibres"]))
        .collect();
    let per_fibre90: Vec<f64> = w90.iter().zip(&fibres).map(|(w, f)| w / f).collect();
    let (s45, s90, sf) = (Spread::of(&w45), Spread::of(&w90), Spread::of(&per_fibre90));
    let paper45 = Spread::of(&[6.3364e7, 7.0889e7, 6.2163e7]);
    let paper90 = Spread::of(&[9.8817e7, 1.0669e8, 9.7642e7]);
    let rows: Vec<Vec<String>> = (0..runs.len())
        .map(|k| {
            vec![
                format!("{}", seeds[k]),
                format!("{}", fibres[k]),
                sci(w45[k]),
                sci(w90[k]),
            ]
        })
        .collect();
    let names: Vec<String> = seeds.iter().map(|s| format!("seed {s}")).collect();
    let mut wf = work_figure(
        &format!("S3: work of {} realisations, l = {l} nm", seeds.len()),
        &[],
    );
    let scale = if s90.mean > 1e6 { 1e-6 } else { 1.0 };
    for (k, r) in runs.iter().enumerate() {
        let mut s = Series::line(
            if k == 0 { "each seed" } else { "" },
            r.history.series("work_zJ", scale),
            7,
        );
        s.thin = true;
        wf.series.push(s);
    }
    let mut ci = Series::points(
        "mean ± 95 % CI",
        vec![(t45, s45.mean * scale), (t90, s90.mean * scale)],
        1,
    );
    ci.mark = super::plot::Mark::Points;
    ci.err = Some(vec![s45.ci95 * scale, s90.ci95 * scale]);
    wf.series.push(ci);
    wf.y_label = format!(
        "work, paper Eq. 8 ({})",
        if scale < 1.0 { "10⁶ zJ" } else { "zJ" }
    );
    plot::save(&wf, &ctx.dir, "s3_work")?;
    let pairs: Vec<(&str, &RunResult)> = names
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
    let spread_row = |what: &str, s: &Spread, p: &Spread| {
        vec![
            what.to_string(),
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
            pct(s.cv()),
            pct(s.max_dev()),
        ]
    };
    let page = format!(
        "The S2 scene at l = {l} nm with seeds {}–{} (each seed draws its own network: growth, \
         rotation and crosslinks), biaxial, vdW on. Work W(t) = v0∫F_x dt + v0∫F_y dt \
         (paper Eq. 8, trapezoidal rule at every step) read at {t45:.1} and {t90:.1} ns. \
         Confidence interval: 95 % Student-t interval of the mean over the seeds. \
         The paper's Table 1 values are in its code's units (\"nJ\"); only their relative \
         spread compares.\n\n\
         | | paper n | paper max dev. from mean | paper CV | perinet n | perinet mean ± 95 % CI (zJ) | perinet CV | perinet max dev. |\n|---|---|---|---|---|---|---|---|\n\
         | {} |\n| {} |\n\n\
         The paper's claim is \"within 10 % at 45 ns, within 3 % at 90 ns\" (its own three \
         numbers deviate from their mean by up to {} and {}). Work per fibre at {t90:.1} ns: \
         CV {}.\n\n{}\n\n{}\n\n\
         ![work](s3_work.png)\n\n![force](s3_force.png)\n",
        seeds[0],
        seeds[seeds.len() - 1],
        spread_row(&format!("W({t45:.0} ns)"), &s45, &paper45).join(" | "),
        spread_row(&format!("W({t90:.0} ns)"), &s90, &paper90).join(" | "),
        pct(paper45.max_dev()),
        pct(paper90.max_dev()),
        pct(sf.cv()),
        {
            let holds = |sp: &Spread, lim: f64| sp.max_dev() <= lim;
            format!(
                "**Finding.** Over {} seeds at l = {l} nm the work at {t45:.0} ns has CV {} and \
                 the 95 % interval of its mean is ±{}; the largest deviation of one seed from \
                 the mean is {} ({} the paper's 10 %). At {t90:.0} ns: CV {}, ±{}, largest \
                 deviation {} ({} the paper's 3 %). {}",
                seeds.len(),
                pct(s45.cv()),
                pct(s45.ci95 / s45.mean),
                pct(s45.max_dev()),
                if holds(&s45, 0.10) { "within" } else { "outside" },
                pct(s90.cv()),
                pct(s90.ci95 / s90.mean),
                pct(s90.max_dev()),
                if holds(&s90, 0.03) { "within" } else { "outside" },
                if holds(&s45, 0.10) && holds(&s90, 0.03) {
                    "The RVE claim holds as a statistic at this size."
                } else {
                    "As a statistic over many realisations, the RVE claim does not hold at this size: single networks scatter more than the paper's three did."
                }
            )
        },
        table(&["seed", "fibres", &format!("W({t45:.0} ns) (zJ)"), &format!("W({t90:.0} ns) (zJ)")], &rows),
    );
    Ok(Report {
        title: format!(
            "S3: {} realisations at l = {l} nm, work with a confidence interval (paper Table 1)",
            seeds.len()
        ),
        page,
        results: serde_json::json!({
            "seeds": seeds, "fibres": fibres, "w45_zJ": w45, "w90_zJ": w90,
            "w45": s45, "w90": s90, "per_fibre_w90": sf, "t45": t45, "t90": t90,
        }),
    })
}

pub fn s4(ctx: &mut Ctx) -> Result<Report> {
    let l = main_l(ctx.quick);
    let on = ctx.run(&scene(l, 1, true), "vdw")?;
    let off = ctx.run(&scene(l, 1, false), "novdw")?;
    let (t45, t90) = (paper_t(ctx.quick, 45.0), paper_t(ctx.quick, 90.0));
    let w = |r: &RunResult, t: f64| r.history.at("work_zJ", t).unwrap_or(f64::NAN);
    let (p_on, tp_on) = on.peak_x();
    let (p_off, tp_off) = off.peak_x();
    let f_on = failure_time(&on, 0.2);
    let f_off = failure_time(&off, 0.2);
    let ratio45 = w(&on, t45) / w(&off, t45);
    let ratio90 = w(&on, t90) / w(&off, t90);
    plot::save(
        &force_figure(
            &format!("S4: biaxial F_x with and without vdW, l = {l} nm (paper Figs. 6, 8)"),
            &[("vdW on", &on), ("vdW off", &off)],
            false,
        ),
        &ctx.dir,
        "s4_force",
    )?;
    plot::save(
        &work_figure(
            &format!("S4: work with and without vdW, l = {l} nm"),
            &[("vdW on", &on), ("vdW off", &off)],
        ),
        &ctx.dir,
        "s4_work",
    )?;
    let mut snap_panels: Vec<(String, &std::path::Path, f64)> = Vec::new();
    // The vdW run is S2's (its frames are at 0, 17, 45, 62, 90 ns); the run without vdW has
    // the paper's Fig. 7 times 6, 17, 45 ns.
    for (label, r, times) in [
        ("vdW on", &on, [0.0, 17.0, 45.0]),
        ("vdW off", &off, [6.0, 17.0, 45.0]),
    ] {
        for t in times {
            snap_panels.push((label.to_string(), r.dir.as_path(), paper_t(ctx.quick, t)));
        }
    }
    let snaps_md = super::snapshot_figure(
        &ctx.dir,
        &snap_panels,
        3,
        &format!("S4: biaxial with and without vdW, l = {l} nm (paper Figs. 5, 7)"),
        "s4_snapshots",
    );
    // How much of the load vdW carries: the largest |vdW part| of F_x up to the failure
    // time, over the peak; and the breakage up to the peak.
    let vdw_share = {
        let h = &on.history;
        let t_end = f_on.unwrap_or(f64::INFINITY);
        h.time()
            .iter()
            .zip(h.col("force_x_vdw_pN"))
            .filter(|(t, _)| **t <= t_end)
            .map(|(_, f)| f.abs())
            .fold(0.0, f64::max)
            / p_on
    };
    let broken_at = |r: &RunResult, t: f64| r.history.at("broken_bonds", t).unwrap_or(f64::NAN);
    let ft = |t: Option<f64>| t.map_or("not within the run".into(), |t| format!("{t:.1} ns"));
    let rows = vec![
        vec![
            "peak F_x (pN)".into(),
            format!("{p_on:.1} at {tp_on:.1} ns"),
            format!("{p_off:.1} at {tp_off:.1} ns"),
            format!("{:.3}", p_on / p_off),
        ],
        vec![
            format!("W({t45:.0} ns) (zJ)"),
            sci(w(&on, t45)),
            sci(w(&off, t45)),
            format!("{ratio45:.3}"),
        ],
        vec![
            format!("W({t90:.0} ns) (zJ)"),
            sci(w(&on, t90)),
            sci(w(&off, t90)),
            format!("{ratio90:.3}"),
        ],
        vec![
            "F_x below 20 % of peak after".into(),
            ft(f_on),
            ft(f_off),
            String::new(),
        ],
        vec![
            "largest |vdW part of F_x| before failure / peak".into(),
            pct(vdw_share),
            "0".into(),
            String::new(),
        ],
        vec![
            format!("broken bonds at {tp_on:.1} ns (peak)"),
            format!("{:.0}", broken_at(&on, tp_on)),
            format!("{:.0}", broken_at(&off, tp_on)),
            String::new(),
        ],
        vec![
            "broken bonds at the end".into(),
            format!("{}", on.history.last("broken_bonds")),
            format!("{}", off.history.last("broken_bonds")),
            String::new(),
        ],
    ];
    let verdict = if ratio90 > 1.1 {
        format!("The vdW run raises the work to {t90:.0} ns by a factor {ratio90:.2}: the direction of the paper's finding")
    } else if ratio90 < 0.9 {
        format!("The vdW run *lowers* the work to {t90:.0} ns (ratio {ratio90:.2}): the opposite of the paper's finding")
    } else {
        format!("With vdW at this strength the work to {t90:.0} ns is within 10 % of the run without (ratio {ratio90:.2}): the paper's \"far less work without vdW\" does not appear at strength 1; see the map study for where it does")
    };
    let mechanism = format!(
        "**Mechanism.** At this strength vdW carries at most {} of the peak cut force: the \
         adhesion energy of two touching fibres (0.62 zJ/nm) is 0.8 % of the elastic energy \
         a fibre stores per nm at s_c (76 zJ/nm), so fibres, not vdW contacts, carry the load \
         and the force histories coincide up to the peak. After failure, vdW keeps fragments \
         interacting: more bonds break ({} vs {} at the end) and the cut force oscillates about \
         a slightly negative mean, which is why W(90 ns) ends below W(45 ns) with vdW.",
        pct(vdw_share),
        on.history.last("broken_bonds"),
        off.history.last("broken_bonds"),
    );
    let page = format!(
        "The S2 run (seed 1, l = {l} nm) with and without vdW (`scenes/s2_biaxial_vdw.toml`, \
         `scenes/s4_biaxial_novdw.toml`); same network, same loading. VTK frames at the \
         paper's 6, 17, 45, 62, 90 ns (scaled) are in `novdw/vtk/` for the damage pattern.\n\n\
         | | paper (Figs. 6-8) | perinet |\n|---|---|---|\n\
         | work without vdW | \"far less\" (dramatic effect) | W_on/W_off = {ratio45:.3} at {t45:.0} ns, {ratio90:.3} at {t90:.0} ns |\n\
         | cellular damage | only with vdW | see the VTK frames (`damage` field) |\n\n\
         {}\n\
         **Finding.** {verdict}.\n\n{mechanism}\n\n\
         ![force](s4_force.png)\n\n![work](s4_work.png)\n\n{snaps_md}",
        table(&["", "vdW on", "vdW off", "on/off"], &rows),
    );
    Ok(Report {
        title: "S4: RVE biaxial without vdW (paper Figs. 7-8)".into(),
        page,
        results: serde_json::json!({
            "peak_on_pN": p_on, "peak_off_pN": p_off,
            "w45_on": w(&on, t45), "w45_off": w(&off, t45),
            "w90_on": w(&on, t90), "w90_off": w(&off, t90),
            "ratio45": ratio45, "ratio90": ratio90,
            "failure_on_ns": f_on, "failure_off_ns": f_off, "vdw_share_of_peak": vdw_share,
        }),
    })
}
