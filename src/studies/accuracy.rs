//! Accuracy versus cost (`perinet study accuracy`): each accuracy knob swept on one reduced
//! RVE network, the error of what users care about (peak cut-plane force, work at the end,
//! the two-fibre vdW force) against the finest setting, and the wall time it took.
//!
//! To compare node spacings on the same geometry, the network is generated once at the finest
//! spacing and every coarser network resamples the same fibre polylines along their
//! arclength; regenerating at each Δ would give a different random network each time.

use crate::error::{Error, Result};
use crate::integrate::Simulation;
use crate::io::atomic;
use crate::model::Model;
use crate::network::Network;
use crate::scene::LoadedScene;
use nalgebra::Vector3;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// One measured setting.
#[allow(non_snake_case)] // unit suffixes name the columns
#[derive(Debug, Clone, serde::Serialize)]
pub struct Point {
    pub knob: String,
    pub value: f64,
    pub nodes: usize,
    pub steps: u64,
    pub peak_force_pN: f64,
    pub work_zJ: f64,
    pub wall_s: f64,
    /// Relative errors against the knob's reference setting.
    pub peak_error: f64,
    pub work_error: f64,
}

/// Resamples a polyline at `spacing` along its arclength, starting at its first node.
pub fn resample(nodes: &[Vector3<f64>], spacing: f64) -> Vec<Vector3<f64>> {
    let mut out = vec![nodes[0]];
    let mut next = spacing; // arclength of the next node
    let mut s0 = 0.0; // arclength at the start of the current segment
    for w in nodes.windows(2) {
        let len = (w[1] - w[0]).norm();
        while next <= s0 + len + 1e-12 {
            let t = (next - s0) / len;
            out.push(w[0] + (w[1] - w[0]) * t);
            next += spacing;
        }
        s0 += len;
    }
    out
}

fn resampled(base: &Network, spacing: f64) -> Network {
    let fibres = (0..base.fibres())
        .map(|k| resample(&base.x0[base.fibre_range(k)], spacing))
        .collect();
    Network::from_fibres(fibres, spacing, Some(base.bounds))
}

/// The reduced RVE: the S2 construction scaled to a 200 nm box cut at l = 60 nm.
fn base_network(seed: u64, quick: bool) -> Network {
    let (half, cut, count) = if quick {
        (60.0, 35.0, 4)
    } else {
        (100.0, 60.0, 8)
    };
    let text = format!(
        r#"version = 1
seed = {seed}
[network.generate]
box_min = [-{half}, -{half}, -2.5]
box_max = [{half}, {half}, 2.5]
spacing = 0.5
gamma = 0.15
cut_half_width = {cut}
families = [ {{ direction = "+x", count = {count} }}, {{ direction = "+y", count = {count} }},
             {{ direction = "-x", count = {count} }}, {{ direction = "-y", count = {count} }} ]
"#
    );
    let ls = LoadedScene::from_str(&text, Path::new("<accuracy base network>")).expect("valid");
    crate::model::build_network(&ls).expect("network")
}

/// The accuracy knobs of one run.
#[derive(Debug, Clone, Copy)]
struct Setting {
    spacing: f64,
    horizon: f64,
    floor: f64,
    cutoff: f64,
    skin: f64,
    dt_fraction: f64,
}

const DEFAULT: Setting = Setting {
    spacing: 1.0,
    horizon: 3.0,
    floor: 0.5,
    cutoff: 3.0,
    skin: 1.0,
    dt_fraction: 0.7,
};

/// The physics of every run with one setting of the knobs.
fn scene_text(table: &Path, k: &Setting, duration: f64, grip: f64) -> String {
    format!(
        r#"version = 1
seed = 1
[network.table]
path = "{}"
spacing = {:?}
[material]
horizon = {:?}
bond_length_floor = {:?}
[effects.bonds]
[effects.breakage]
[effects.contact]
[effects.crosslinks]
[effects.vdw]
cutoff = {:?}
skin = {:?}
[loading]
mode = "biaxial"
velocity = 2.0
grip_width = {grip:?}
[run]
duration = {duration:?}
dt_fraction = {:?}
[output]
vtk = false
"#,
        table.display(),
        k.spacing,
        k.horizon,
        k.floor,
        k.cutoff,
        k.skin,
        k.dt_fraction
    )
}

/// Runs one scene in memory: (nodes, steps, peak F_x, work at the end, wall seconds).
fn measure(text: &str, net: Network) -> Result<(usize, u64, f64, f64, f64)> {
    let ls = LoadedScene::from_str(text, Path::new("<accuracy scene>"))?;
    let started = Instant::now();
    let model = Model::from_network(&ls, net)?;
    let step = crate::integrate::stable::choose(&ls, &model)?;
    let steps = step.steps;
    let nodes = model.net.nodes();
    let mut sim = Simulation::new(model, step);
    let mut peak = f64::NEG_INFINITY;
    while sim.state.step < steps {
        sim.step().map_err(|e| {
            Error::Other(format!("accuracy run went non-finite at step {}", e.step))
        })?;
        peak = peak.max(sim.cut.normal()[0]);
    }
    let work = sim.work.value;
    Ok((nodes, steps, peak, work, started.elapsed().as_secs_f64()))
}

/// Total y-force of one straight 200 nm fibre on a parallel one d apart (pN), nodes Δ apart.
pub fn two_fibre_force(spacing: f64, d: f64) -> f64 {
    let text = format!(
        r#"version = 1
[network.straight]
spacing = {spacing:?}
fibres = [ {{ start = [-100.0, 0.0, 0.0], end = [100.0, 0.0, 0.0] }}, {{ start = [-100.0, {d:?}, 0.0], end = [100.0, {d:?}, 0.0] }} ]
[effects.vdw]
cutoff = 5.0
[run]
dt = 0.001
"#
    );
    let ls = LoadedScene::from_str(&text, Path::new("<two fibres>")).expect("valid");
    let mut model = Model::build(&ls).expect("model");
    let x = model.net.x0.clone();
    let mut f = vec![Vector3::zeros(); x.len()];
    model.forces(&x, &mut f);
    (0..x.len())
        .filter(|&i| model.net.fibre[i] == 0)
        .map(|i| f[i].y)
        .sum()
}

/// Runs the whole study into `out` (CSV, markdown) and returns the points.
pub fn run(out: &Path, quick: bool) -> Result<Vec<Point>> {
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let base = base_network(7, quick);
    let duration = if quick { 4.0 } else { 10.0 };
    let grip = if quick { 8.0 } else { 15.0 };
    let mut points = Vec::new();
    let mut sweep = |knob: &str, settings: Vec<(f64, Setting)>| -> Result<()> {
        // The first setting of each knob is its reference (the finest).
        let mut rows = Vec::new();
        for (value, k) in settings {
            let net = resampled(&base, k.spacing);
            // The network is handed to the model directly; the scene names a table only
            // because a scene needs a network section.
            let text = scene_text(Path::new("resampled-network.csv"), &k, duration, grip);
            let (nodes, steps, peak, work, wall) = measure(&text, net)?;
            rows.push((value, nodes, steps, peak, work, wall));
        }
        let (_, _, _, p_ref, w_ref, _) = rows[0];
        for (value, nodes, steps, peak, work, wall) in rows {
            points.push(Point {
                knob: knob.to_string(),
                value,
                nodes,
                steps,
                peak_force_pN: peak,
                work_zJ: work,
                wall_s: wall,
                peak_error: ((peak - p_ref) / p_ref).abs(),
                work_error: ((work - w_ref) / w_ref).abs(),
            });
        }
        Ok(())
    };
    let with = |f: &dyn Fn(&mut Setting)| {
        let mut k = DEFAULT;
        f(&mut k);
        k
    };
    let spacings: &[f64] = if quick {
        &[0.5, 1.0, 1.5]
    } else {
        &[0.5, 0.75, 1.0, 1.5, 2.0]
    };
    let by_spacing: Vec<_> = spacings
        .iter()
        .map(|&d| (d, with(&|k| k.spacing = d)))
        .collect();
    sweep("spacing, h = 3 nm", by_spacing)?;
    let by_m: Vec<_> = spacings
        .iter()
        .map(|&d| {
            let k = with(&|k| {
                k.spacing = d;
                k.horizon = 3.0 * d;
            });
            (d, k)
        })
        .collect();
    sweep("spacing, m = h/Δ = 3", by_m)?;
    let fractions: &[f64] = if quick {
        &[0.1, 0.7]
    } else {
        &[0.1, 0.3, 0.5, 0.7, 0.95]
    };
    sweep(
        "dt fraction",
        fractions
            .iter()
            .map(|&f| (f, with(&|k| k.dt_fraction = f)))
            .collect(),
    )?;
    let cutoffs: &[f64] = if quick {
        &[4.0, 2.5]
    } else {
        &[5.0, 4.0, 3.0, 2.5, 2.0]
    };
    sweep(
        "vdW cutoff (nm)",
        cutoffs
            .iter()
            .map(|&c| (c, with(&|k| k.cutoff = c)))
            .collect(),
    )?;
    let skins: &[f64] = if quick {
        &[0.5, 1.0]
    } else {
        &[0.25, 0.5, 1.0, 2.0]
    };
    sweep(
        "skin (nm)",
        skins.iter().map(|&v| (v, with(&|k| k.skin = v))).collect(),
    )?;
    let floors: &[f64] = if quick {
        &[0.0, 0.5]
    } else {
        &[0.0, 0.25, 0.5, 1.0]
    };
    sweep(
        "bond length floor (nm)",
        floors
            .iter()
            .map(|&v| (v, with(&|k| k.floor = v)))
            .collect(),
    )?;

    let mut csv =
        String::from("knob,value,nodes,steps,peak_force_pN,work_zJ,wall_s,peak_error,work_error\n");
    for p in &points {
        let _ = writeln!(
            csv,
            "{},{:?},{},{},{:?},{:?},{:?},{:?},{:?}",
            p.knob,
            p.value,
            p.nodes,
            p.steps,
            p.peak_force_pN,
            p.work_zJ,
            p.wall_s,
            p.peak_error,
            p.work_error
        );
    }
    atomic::write(&out.join("accuracy.csv"), csv.as_bytes())?;
    Ok(points)
}

/// The two-fibre vdW force at d = 3 nm against the Δ = 0.1 nm limit, with the time of one
/// force evaluation: (Δ, force pN, relative error, seconds).
pub fn two_fibre_sweep(quick: bool) -> Vec<(f64, f64, f64, f64)> {
    let reference = two_fibre_force(0.1, 3.0);
    let spacings: &[f64] = if quick {
        &[2.0, 1.0]
    } else {
        &[2.0, 1.5, 1.0, 0.75, 0.5, 0.25]
    };
    spacings
        .iter()
        .map(|&d| {
            let t0 = Instant::now();
            let f = two_fibre_force(d, 3.0);
            (
                d,
                f,
                ((f - reference) / reference).abs(),
                t0.elapsed().as_secs_f64(),
            )
        })
        .collect()
}

/// The study as `perinet study accuracy`: runs the sweeps, plots error against wall time
/// (the Pareto view), writes the page into the study folder, and returns it.
pub fn report(ctx: &mut super::Ctx) -> Result<super::Report> {
    use super::plot::{save, Figure, Series};
    let points = run(&ctx.dir, ctx.quick)?;
    let two = two_fibre_sweep(ctx.quick);
    ctx.runs += points.len();
    ctx.run_wall_s += points.iter().map(|p| p.wall_s).sum::<f64>();
    let mut knobs: Vec<String> = Vec::new();
    for p in &points {
        if !knobs.contains(&p.knob) {
            knobs.push(p.knob.clone());
        }
    }
    // Errors of 0 (the references, and the skin: bit-identical) sit at the floor 1e-16.
    let floor = |e: f64| e.max(1e-16).log10();
    let mut fig = Figure {
        title: "Accuracy versus cost: worse of peak-force and work error".into(),
        x_label: "wall time of the run (s)".into(),
        y_label: "log10 relative error (1e-16 = exact)".into(),
        log_x: true,
        ..Default::default()
    };
    for (c, k) in knobs.iter().enumerate() {
        let pts = points
            .iter()
            .filter(|p| &p.knob == k)
            .map(|p| (p.wall_s, floor(p.peak_error.max(p.work_error))))
            .collect();
        fig.series.push(Series {
            mark: super::plot::Mark::Points,
            ..Series::points(k.clone(), pts, c)
        });
    }
    save(&fig, &ctx.dir, "pareto")?;
    let page = page(&points, &two, Some("pareto.svg"));
    Ok(super::Report {
        title: "Accuracy versus cost".into(),
        page,
        results: serde_json::json!({ "points": points, "two_fibre": two }),
    })
}

/// The markdown page: one table per knob, the two-fibre table and the recommendations
/// derived from the numbers (cheapest setting within 2 % of the reference on both peak force
/// and work).
pub fn page(points: &[Point], two: &[(f64, f64, f64, f64)], figure: Option<&str>) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Regenerate: `perinet study accuracy --out docs/accuracy` (this page is written to \
         `docs/accuracy.md`). One reduced RVE network (the S2 construction in a 200 nm box cut at \
         l = 60 nm, generated once at Δ = 0.5 nm and resampled along each fibre for coarser Δ), \
         biaxial at v0 = 2 nm/ns for 10 ns, all effects on. For each knob the first row is the \
         reference; errors are relative to it. Wall times are single measurements on a shared \
         2-core machine: read them as ratios within a table, not as absolutes.\n"
    );
    if let Some(fig) = figure {
        let _ = writeln!(s, "![error against time]({fig})\n");
    }
    let mut knobs: Vec<&str> = Vec::new();
    for p in points {
        if !knobs.contains(&p.knob.as_str()) {
            knobs.push(&p.knob);
        }
    }
    let mut recommend = Vec::new();
    for k in &knobs {
        let rows: Vec<&Point> = points.iter().filter(|p| &p.knob == k).collect();
        let _ = writeln!(s, "## {k}\n");
        let _ = writeln!(s, "| {k} | nodes | steps | peak F_x (pN) | work (zJ) | peak error | work error | wall (s) | time vs reference |");
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
        let t_ref = rows[0].wall_s;
        for p in &rows {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.1} | {:.4e} | {:.2e} | {:.2e} | {:.2} | {:.2} |",
                p.value,
                p.nodes,
                p.steps,
                p.peak_force_pN,
                p.work_zJ,
                p.peak_error,
                p.work_error,
                p.wall_s,
                p.wall_s / t_ref
            );
        }
        let ok = rows
            .iter()
            .filter(|p| p.peak_error <= 0.02 && p.work_error <= 0.02)
            .min_by(|a, b| a.wall_s.total_cmp(&b.wall_s));
        if let Some(p) = ok {
            recommend.push(format!("- **{k}**: {} (the cheapest setting within 2 % of the reference on peak force and work; {:.2}× the reference's time)", p.value, p.wall_s / t_ref));
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(
        s,
        "## Two-fibre vdW force (S1 geometry, d = 3 nm, reference Δ = 0.1 nm)\n"
    );
    let _ = writeln!(
        s,
        "| Δ (nm) | F_y (pN) | relative error | time of one evaluation (s) |"
    );
    let _ = writeln!(s, "|---|---|---|---|");
    for (d, f, e, t) in two {
        let _ = writeln!(s, "| {d} | {f:.6} | {e:.2e} | {t:.4} |");
    }
    let _ = writeln!(s, "\n## Recommended settings\n");
    let _ = writeln!(
        s,
        "Derived from the tables above by the rule stated with each line (not chosen by hand):\n"
    );
    for r in recommend {
        let _ = writeln!(s, "{r}");
    }
    s
}
