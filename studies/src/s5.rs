//! S5 (paper §5.1, Fig. 9): uniaxial stretch at v0 = 3 nm/ns with free top and bottom; the
//! paper sees a Poisson-type lateral contraction with vdW and none without.
//!
//! Lateral measure (sampled at every history row by the run's observer, `lateral.csv`): the
//! free nodes whose *reference* x lies in the middle third of the specimen (a material band,
//! away from the grips); their current y positions give the 5–95 % span (robust to the few
//! fragments that fly off) and the median |y|. Lateral strain = span(t)/span(0) − 1:
//! negative is contraction.

use crate::accuracy::{Estimate, Of};
use crate::framework::{snapshot_figure, Ctx, Report};
use crate::paper;
use crate::plot::{self, Figure, Series};
use crate::scenes::{self, QUICK_L};
use crate::text::{self, checks_cell, force_unit, pct, table, Cmp};
use perinet::measure::RunChecks;
use perinet::Result;
use serde::{Deserialize, Serialize};

/// Two lateral strains count as different when they differ by more than this (absolute).
pub const LATERAL_TOL: f64 = 0.02;

/// What S5 measured on one run.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct S5Run {
    pub name: String,
    pub vdw: bool,
    /// Lateral strain and median |y| ratio at the snapshot times.
    pub lateral_strain: Vec<f64>,
    pub median_abs_y_ratio: Vec<f64>,
    pub peak_pN: f64,
    pub peak_time_ns: f64,
    pub work_end_zJ: f64,
    pub checks: RunChecks,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct S5Data {
    pub times: Vec<f64>,
    /// Nominal strain at those times.
    pub strains: Vec<f64>,
    pub on: S5Run,
    pub off: S5Run,
    pub accuracy: Option<Estimate>,
}

/// The page body and its finding, from the data alone.
pub fn page(d: &S5Data) -> (String, String) {
    let e = d.accuracy.as_ref();
    let last = d.times.len() - 1;
    let (t_end, s_end) = (d.times[last], d.strains[last]);
    let (on, off) = (d.on.lateral_strain[last], d.off.lateral_strain[last]);
    let both = d.on.checks.valid && d.off.checks.valid;
    let finding = if !both {
        "**Finding.** One of the two runs fails its checks, so there is no finding on what \
         vdW changes."
            .to_string()
    } else {
        let vdw = Cmp::abs(on, off, LATERAL_TOL);
        let without = Cmp::abs(off, 0.0, LATERAL_TOL);
        format!(
            "**Finding.** At {t_end:.1} ns ({} strain) the middle third's lateral strain is {} \
             with vdW and {} without: {}. Without vdW the network {} (the paper: no Poisson \
             effect without vdW, reorientation alone).",
            pct(s_end),
            pct(on),
            pct(off),
            vdw.word(
                "the network contracts *less* with vdW, unlike the paper's vdW-driven Poisson \
                 effect",
                "vdW adds contraction, the direction of the paper's Poisson effect",
                &format!(
                    "vdW changes it by less than {} points, so at this strength the \
                     contraction is not vdW-driven",
                    100.0 * LATERAL_TOL
                ),
            ),
            without.word(
                "widens",
                "contracts as well",
                &format!("contracts by less than {} points", 100.0 * LATERAL_TOL)
            ),
        )
    };
    let rows: Vec<Vec<String>> = [&d.on, &d.off]
        .iter()
        .map(|r| {
            let mut row = vec![if r.vdw { "vdW on" } else { "vdW off" }.to_string()];
            row.extend(r.lateral_strain.iter().map(|v| pct(*v)));
            row.push(format!("{:.3}", r.median_abs_y_ratio[last]));
            row.push(format!(
                "{} at {:.1} ns",
                Estimate::pm(e, r.peak_pN, Of::Peak, 1),
                r.peak_time_ns
            ));
            row.push(Estimate::pm_sci(e, r.work_end_zJ, Of::Work));
            row.push(checks_cell(&r.checks));
            row
        })
        .collect();
    let head: Vec<String> = std::iter::once(String::new())
        .chain(d.times.iter().map(|t| format!("lat. strain {t:.1} ns")))
        .chain([
            format!("median|y| ratio {t_end:.1} ns"),
            "peak F_x (pN)".into(),
            "work end (zJ)".into(),
            "checks".into(),
        ])
        .collect();
    let head: Vec<&str> = head.iter().map(|s| s.as_str()).collect();
    let checks = [
        (d.on.name.clone(), &d.on.checks),
        (d.off.name.clone(), &d.off.checks),
    ];
    let excluded = text::exclusions(&checks);
    let page = format!(
        "Uniaxial stretch of the RVE network (seed 1) at v0 = 3 nm/ns, grips at x = ±l, top \
         and bottom free, with and without vdW (`scenes/s5_uniaxial_vdw.toml`, \
         `scenes/s5_uniaxial_novdw.toml`). Snapshots at the paper's times ({} ns, {} strain) \
         in `*/vtk/`. Lateral measure: y-span (5–95 %) of the free nodes whose reference x is \
         in the middle third, per history row, in `*/lateral.csv` (docs/physics-studies.md). \
         How the contraction grows with the vdW strength is in the map study.\n\n\
         | | paper (Fig. 9) | perinet |\n|---|---|---|\n\
         | lateral contraction with vdW | visible Poisson-type contraction | {} at {t_end:.1} ns |\n\
         | without vdW | none | {} at {t_end:.1} ns |\n\n\
         {}\n{}\n\n{}{finding}\n\n\
         ![lateral](s5_lateral.png)\n\n![median](s5_median_y.png)\n\n![force](s5_force.png)\n\n",
        text::list(&d.times.iter().map(|t| format!("{t:.1}")).collect::<Vec<_>>()),
        text::list(&d.strains.iter().map(|s| pct(*s)).collect::<Vec<_>>()),
        pct(on),
        pct(off),
        table(&head, &rows),
        Estimate::note(e),
        excluded.map_or(String::new(), |x| format!("{x}\n\n")),
    );
    (page, finding)
}

pub fn run(ctx: &mut Ctx) -> Result<Report> {
    let mut runs = Vec::new();
    for (name, base) in [("vdw", scenes::S5_VDW), ("novdw", scenes::S5_NOVDW)] {
        let mut s = scenes::base(base);
        if ctx.quick {
            scenes::resize(&mut s, QUICK_L);
        }
        runs.push(ctx.run(s, name)?);
    }
    let k = if ctx.quick {
        scenes::time_scale(QUICK_L)
    } else {
        1.0
    };
    let times: Vec<f64> = paper::S5_SNAPSHOTS.iter().map(|t| t * k).collect();
    let mut lat = Figure {
        title: "S5: lateral strain of the middle third, uniaxial v0 = 3 nm/ns".into(),
        x_label: "time (ns)".into(),
        y_label: "lateral strain: y-span (5–95 %) / initial − 1".into(),
        hlines: vec![0.0],
        ..Default::default()
    };
    let mut med = Figure {
        title: "S5: median |y| of the middle third / initial".into(),
        x_label: "time (ns)".into(),
        y_label: "median |y| / median |y| at t = 0".into(),
        hlines: vec![1.0],
        ..Default::default()
    };
    let max = runs
        .iter()
        .flat_map(|r| r.force_x())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let (fk, unit) = force_unit(max);
    let mut force = Figure {
        title: "S5: uniaxial F_x across x = 0".into(),
        x_label: "time (ns)".into(),
        y_label: format!("force ({unit})"),
        hlines: vec![0.0],
        ..Default::default()
    };
    let labels = ["vdW on", "vdW off"];
    let mut measured = Vec::new();
    for (i, r) in runs.iter().enumerate() {
        let rows = r.lateral.as_deref().unwrap_or_default();
        let pts = |g: fn(&crate::run::LateralRow) -> f64| {
            rows.iter().map(|row| (row.time_ns, g(row))).collect()
        };
        lat.series
            .push(Series::line(labels[i], pts(|r| r.lateral_strain), 2 * i).invalid_if(!r.valid()));
        med.series.push(
            Series::line(labels[i], pts(|r| r.median_abs_y_ratio), 2 * i).invalid_if(!r.valid()),
        );
        let f = r
            .time()
            .into_iter()
            .zip(r.force_x())
            .map(|(t, f)| (t, f * fk))
            .collect();
        force
            .series
            .push(Series::line(labels[i], f, 2 * i).invalid_if(!r.valid()));
        let (p, tp) = r.peak_x();
        measured.push(S5Run {
            name: r.name.clone(),
            vdw: i == 0,
            lateral_strain: times
                .iter()
                .map(|&t| r.lateral_at(t, |x| x.lateral_strain))
                .collect(),
            median_abs_y_ratio: times
                .iter()
                .map(|&t| r.lateral_at(t, |x| x.median_abs_y_ratio))
                .collect(),
            peak_pN: p,
            peak_time_ns: tp,
            work_end_zJ: r.work_end(),
            checks: r.summary.checks.clone(),
        });
    }
    plot::save(&lat, &ctx.dir, "s5_lateral")?;
    plot::save(&med, &ctx.dir, "s5_median_y")?;
    plot::save(&force, &ctx.dir, "s5_force")?;
    let mut panels: Vec<(String, &std::path::Path, f64)> = Vec::new();
    for (i, r) in runs.iter().enumerate() {
        for &t in &times {
            panels.push((labels[i].to_string(), r.dir.as_path(), t));
        }
    }
    let snaps = snapshot_figure(
        &ctx.dir,
        &panels,
        4,
        "S5: uniaxial v0 = 3 nm/ns, with and without vdW (paper Fig. 9)",
        "s5_snapshots",
    );
    let strains: Vec<f64> = times
        .iter()
        .map(|&t| runs[0].lateral_at(t, |x| x.strain))
        .collect();
    let off = measured.pop().expect("two runs");
    let on = measured.pop().expect("two runs");
    let data = S5Data {
        times,
        strains,
        on,
        off,
        accuracy: ctx.accuracy.clone(),
    };
    let (page, finding) = page(&data);
    Ok(Report {
        title: "S5: uniaxial stretch and the Poisson effect (paper Fig. 9)".into(),
        page: format!("{page}{snaps}"),
        finding,
        results: serde_json::to_value(&data).expect("serialises"),
    })
}
