//! What the biaxial RVE studies (S2, S3, S4 and the map's biaxial runs) share: the scene at
//! a cut size and seed, the paper's times in a resized run, and the force and work figures.

use crate::plot::{Figure, Series};
use crate::run::RunResult;
use crate::scenes::{self, PAPER_L, QUICK_L};
use crate::text::force_unit;
use perinet::scene::Scene;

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

/// The half-width of a study's main run.
pub fn main_l(quick: bool) -> f64 {
    if quick {
        QUICK_L
    } else {
        PAPER_L
    }
}

/// Paper time t (ns, at l = 200) in the run's own time.
pub fn paper_t(quick: bool, t: f64) -> f64 {
    t * scenes::time_scale(main_l(quick))
}

/// Force-time figure of the x-cut (and y-cut) forces of some runs; invalid runs dashed.
pub fn force_figure(title: &str, runs: &[(&str, &RunResult)], both: bool) -> Figure {
    let max = runs
        .iter()
        .flat_map(|(_, r)| r.force_x())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let (k, unit) = force_unit(max);
    let mut series = Vec::new();
    for (i, (name, r)) in runs.iter().enumerate() {
        let pts = |f: Vec<f64>| {
            r.time()
                .into_iter()
                .zip(f)
                .map(|(t, f)| (t, f * k))
                .collect()
        };
        series.push(
            Series::line(format!("{name} F_x (x = 0)"), pts(r.force_x()), 2 * i)
                .invalid_if(!r.valid()),
        );
        if both {
            series.push(
                Series::line(format!("{name} F_y (y = 0)"), pts(r.force_y()), 2 * i + 1)
                    .invalid_if(!r.valid()),
            );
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

/// The work (paper Eq. 8) of some runs against time; invalid runs dashed.
pub fn work_figure(title: &str, runs: &[(&str, &RunResult)]) -> Figure {
    let max = runs
        .iter()
        .map(|(_, r)| r.work_end().abs())
        .fold(0.0f64, f64::max);
    let (k, unit) = if max > 1e6 {
        (1e-6, "10⁶ zJ")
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
            .map(|(i, (n, r))| {
                let pts = r
                    .history
                    .rows
                    .iter()
                    .map(|row| (row.time_ns, row.work_zJ * k))
                    .collect();
                Series::line(*n, pts, 2 * i).invalid_if(!r.valid())
            })
            .collect(),
        ..Default::default()
    }
}
