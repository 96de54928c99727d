//! S5 (paper §5.1, Fig. 9): uniaxial stretch at v0 = 3 nm/ns with free top and bottom; the
//! paper sees a Poisson-type lateral contraction with vdW and none without.
//!
//! Lateral measure (sampled at every history row by the run's observer): the free nodes
//! whose *reference* x lies in the middle third of the specimen (a material band, away
//! from the grips); their current y positions give the 5–95 % span (robust to the few
//! fragments that fly off) and the median |y|. Lateral strain = span(t)/span(0) − 1:
//! negative is contraction.

use super::plot::{self, Figure, Series};
use super::run::{interp, RunResult};
use super::scenes::{self, QUICK_L};
use super::{force_unit, pct, sci, table, Ctx, Report};
use crate::error::Result;

fn lateral_at(r: &RunResult, col: &str, t: f64) -> f64 {
    r.lateral
        .as_ref()
        .and_then(|h| interp(h.time(), h.col(col), t))
        .unwrap_or(f64::NAN)
}

pub fn run(ctx: &mut Ctx) -> Result<Report> {
    let mut runs = Vec::new();
    for (name, base) in [("vdw", scenes::S5_VDW), ("novdw", scenes::S5_NOVDW)] {
        let mut s = scenes::base(base);
        if ctx.quick {
            scenes::resize(&mut s, QUICK_L);
        }
        runs.push(ctx.run(&s, name)?);
    }
    let k = if ctx.quick {
        scenes::time_scale(QUICK_L)
    } else {
        1.0
    };
    let times: Vec<f64> = [4.0, 8.0, 14.0, 28.0].iter().map(|t| t * k).collect();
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
        .flat_map(|r| r.history.col("force_x_pN").iter().copied())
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
    for (i, r) in runs.iter().enumerate() {
        let h = r.lateral.as_ref().expect("uniaxial run has lateral.csv");
        lat.series.push(Series::line(
            labels[i],
            h.series("lateral_strain", 1.0),
            2 * i,
        ));
        med.series.push(Series::line(
            labels[i],
            h.series("median_abs_y_ratio", 1.0),
            2 * i,
        ));
        force.series.push(Series::line(
            labels[i],
            r.history.series("force_x_pN", fk),
            2 * i,
        ));
    }
    plot::save(&lat, &ctx.dir, "s5_lateral")?;
    plot::save(&med, &ctx.dir, "s5_median_y")?;
    plot::save(&force, &ctx.dir, "s5_force")?;
    let mut rows = Vec::new();
    let mut res = serde_json::Map::new();
    for (i, r) in runs.iter().enumerate() {
        let ls: Vec<f64> = times
            .iter()
            .map(|&t| lateral_at(r, "lateral_strain", t))
            .collect();
        let ms: Vec<f64> = times
            .iter()
            .map(|&t| lateral_at(r, "median_abs_y_ratio", t))
            .collect();
        let (p, tp) = r.peak_x();
        let mut row = vec![labels[i].to_string()];
        row.extend(ls.iter().map(|v| pct(*v)));
        row.push(format!("{:.3}", ms[3]));
        row.push(format!("{p:.1} at {tp:.1} ns"));
        row.push(sci(r.history.last("work_zJ")));
        rows.push(row);
        res.insert(
            r.name.clone(),
            serde_json::json!({ "times": times, "lateral_strain": ls, "median_abs_y_ratio": ms,
                "peak_pN": p, "work_end_zJ": r.history.last("work_zJ") }),
        );
    }
    let mut snap_panels: Vec<(String, &std::path::Path, f64)> = Vec::new();
    for (i, r) in runs.iter().enumerate() {
        for &t in &times {
            snap_panels.push((labels[i].to_string(), r.dir.as_path(), t));
        }
    }
    let snaps_md = super::snapshot_figure(
        &ctx.dir,
        &snap_panels,
        4,
        "S5: uniaxial v0 = 3 nm/ns, with and without vdW (paper Fig. 9)",
        "s5_snapshots",
    );
    let on = res["vdw"]["lateral_strain"][3].as_f64().unwrap_or(f64::NAN);
    let off = res["novdw"]["lateral_strain"][3]
        .as_f64()
        .unwrap_or(f64::NAN);
    let verdict = if on < off - 0.02 {
        format!("With vdW the middle third contracts more ({} vs {} at {:.0} ns): the direction of the paper's Poisson effect", pct(on), pct(off), times[3])
    } else if (on - off).abs() <= 0.02 {
        format!("The lateral strain is about the same with and without vdW ({} vs {} at {:.0} ns): at strength 1 the contraction comes from fibre reorientation, not from vdW accretion, unlike the paper's reading", pct(on), pct(off), times[3])
    } else {
        format!(
            "the network contracts *less* with vdW ({} vs {} at {:.0} ns)",
            pct(on),
            pct(off),
            times[3]
        )
    };
    let head: Vec<String> = std::iter::once("".to_string())
        .chain(times.iter().map(|t| format!("lat. strain {t:.1} ns")))
        .chain([
            format!("median|y| ratio {:.1} ns", times[3]),
            "peak F_x (pN)".into(),
            "work end (zJ)".into(),
        ])
        .collect();
    let head_ref: Vec<&str> = head.iter().map(|s| s.as_str()).collect();
    let page = format!(
        "Uniaxial stretch of the RVE network (seed 1) at v0 = 3 nm/ns, grips at x = ±l, top and \
         bottom free, with and without vdW (`scenes/s5_uniaxial_vdw.toml`, \
         `scenes/s5_uniaxial_novdw.toml`). Snapshots at the paper's 4, 8, 14, 28 ns (7, 14, \
         25, 49.5 % strain) in `*/vtk/`. Lateral measure: y-span (5–95 %) of the free nodes \
         whose reference x is in the middle third, per history row, in `*/lateral.csv` \
         (see docs/physics-studies.md).\n\n\
         | | paper (Fig. 9) | perinet |\n|---|---|---|\n\
         | lateral contraction with vdW | visible Poisson-type contraction | {} at {:.0} ns |\n\
         | without vdW | none | {} at {:.0} ns |\n\n\
         {}\n**Finding.** {verdict}.\n\n\
         ![lateral](s5_lateral.png)\n\n![median](s5_median_y.png)\n\n![force](s5_force.png)\n\n{snaps_md}",
        pct(on),
        times[3],
        pct(off),
        times[3],
        table(&head_ref, &rows),
    );
    Ok(Report {
        title: "S5: uniaxial stretch and the Poisson effect (paper Fig. 9)".into(),
        page,
        results: serde_json::Value::Object(res),
    })
}
