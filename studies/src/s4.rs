//! S4 (paper Figs. 7-8): the S2 run without vdW, and what vdW changes: work, peak force,
//! breakage, and the cut force after failure (which pairs across the plane carry it).

use crate::accuracy::{Estimate, Of};
use crate::biaxial::{force_figure, main_l, paper_t, scene, work_figure};
use crate::debris::{self, CutPairs, NEAR_PLANE_NM};
use crate::framework::{snapshot_figure, Ctx, Report};
use crate::measures::AfterFailure;
use crate::paper;
use crate::plot;
use crate::run::{RunResult, VdwNumbers};
use crate::text::{self, checks_cell, pct, sci, table, Cmp};
use perinet::measure::RunChecks;
use perinet::Result;
use serde::{Deserialize, Serialize};

/// A ratio of works (or peaks) counts as a change when it differs from 1 by more than this.
pub const EFFECT_TOL: f64 = 0.1;
/// "Failed": F_x below this fraction of its peak (the paper's S2 criterion).
pub const FAILED_BELOW: f64 = paper::S2_END_OVER_PEAK;

/// What S4 measured on one run.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct S4Run {
    pub name: String,
    pub peak_pN: f64,
    pub peak_time_ns: f64,
    pub w45_zJ: f64,
    pub w90_zJ: f64,
    pub failure_ns: Option<f64>,
    /// Largest |vdW part of F_x| up to failure, over the peak.
    pub vdw_share: f64,
    pub broken_at_peak: f64,
    pub broken_end: usize,
    pub after: Option<AfterFailure>,
    pub grip_work_end_zJ: f64,
    pub checks: RunChecks,
    /// The vdW pairs across the plane in each frame after failure (empty without frames).
    #[serde(default)]
    pub cut_pairs: Vec<CutPairs>,
}

impl S4Run {
    pub fn of(r: &RunResult, t45: f64, t90: f64, peak_time_on: f64) -> S4Run {
        let (p, tp) = r.peak_x();
        let failure = r.failure_time(FAILED_BELOW);
        S4Run {
            name: r.name.clone(),
            peak_pN: p,
            peak_time_ns: tp,
            w45_zJ: r.work_at(t45).unwrap_or(f64::NAN),
            w90_zJ: r.work_at(t90).unwrap_or(f64::NAN),
            failure_ns: failure,
            vdw_share: r.vdw_share(failure.unwrap_or(f64::INFINITY)),
            broken_at_peak: r.broken_at(peak_time_on),
            broken_end: r.broken_end(),
            after: failure.and_then(|t| AfterFailure::of(&r.history, t)),
            grip_work_end_zJ: r.summary.grip_work_end_zJ,
            checks: r.summary.checks.clone(),
            cut_pairs: Vec::new(),
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct S4Data {
    pub l: f64,
    pub t45: f64,
    pub t90: f64,
    pub on: S4Run,
    pub off: S4Run,
    pub vdw: Option<VdwNumbers>,
    pub accuracy: Option<Estimate>,
}

/// The cut force after failure in words: its sign, which effect carries it, and what it
/// does to the two work measures.
pub fn after_failure_text(who: &str, a: &AfterFailure) -> String {
    let sign = Cmp::abs(a.mean_pN, 0.0, 0.0).word(
        "positive (tension across the plane)",
        "negative (the pieces across the plane push each other apart: compression or \
         repulsion)",
        "zero",
    );
    let parts: Vec<String> = a
        .parts_mean_pN
        .iter()
        .map(|(n, v)| format!("{n} pairs {v:.1} pN"))
        .collect();
    let dominant = a
        .parts_mean_pN
        .iter()
        .max_by(|x, y| x.1.abs().total_cmp(&y.1.abs()))
        .map_or(String::new(), |(n, _)| {
            format!("; most of it is carried by {n} pairs")
        });
    format!(
        "After failure ({who}: F_x below {} of its peak from {:.1} ns to the end at {:.1} ns) \
         the cut force averages {:.1} pN, {sign}, minimum {:.1} pN ({}){dominant}. Over that \
         interval the cut-plane work (Eq. 8) changes by {} zJ while the work the grips put in \
         changes by {} zJ.",
        pct(FAILED_BELOW),
        a.from_ns,
        a.to_ns,
        a.mean_pN,
        a.min_pN,
        text::list(&parts),
        sci(a.cut_work_change_zJ),
        sci(a.grip_work_change_zJ),
    )
}

/// Which pairs carry the vdW part of the cut force in the frames after failure, in words
/// and a table, from [`debris::cut_pairs`].
pub fn cut_pairs_text(frames: &[CutPairs]) -> String {
    let Some(last) = frames.last() else {
        return "No VTK frame after failure is at hand (committed results keep none; rerunning \
                the study reads them), so the pairs across the plane are not located here."
            .to_string();
    };
    let rows: Vec<Vec<String>> = frames
        .iter()
        .map(|f| {
            vec![
                format!("{:.1}", f.time_ns),
                f.pairs.to_string(),
                format!("{:.1}", f.force_x_pN),
                f.engine_vdw_x_pN.map_or("—".into(), |v| format!("{v:.1}")),
                format!("{} ({:.1})", f.repulsive_pairs, f.repulsive_force_x_pN),
                f.mid_x_nm
                    .map_or("—".into(), |(a, b)| format!("{a:.0} to {b:.0}")),
                f.near_plane_pairs.to_string(),
                format!("{} ({:.1})", f.gripped_pairs, f.gripped_force_x_pN),
            ]
        })
        .collect();
    let t = last.time_ns;
    let place = if last.pairs == 0 {
        "no pair is within the cut-off".to_string()
    } else if last.near_plane_pairs == 0 {
        format!(
            "none of the {} pairs is within {NEAR_PLANE_NM:.0} nm of x = 0: they count for where \
             their nodes started, not for where they are",
            last.pairs
        )
    } else {
        format!(
            "{} of the {} pairs are within {NEAR_PLANE_NM:.0} nm of x = 0",
            last.near_plane_pairs, last.pairs
        )
    };
    let rest = last.force_x_pN - last.gripped_force_x_pN;
    let whose = if last.pairs == 0 {
        String::new()
    } else if rest.abs() > last.gripped_force_x_pN.abs() {
        "; so most of it is debris acting on itself, which no grip feels".to_string()
    } else {
        "; so most of it acts between pieces the grips still hold".to_string()
    };
    format!(
        "**Which pairs carry it.** Each frame after failure is searched for the vdW pairs \
         whose nodes started on opposite sides of x = 0 (`studies/src/debris.rs`). Their LJ \
         force on the negative side is an estimate: a frame does not say which broken \
         crosslinks' pairs the engine still excludes, so it stands beside the engine's own vdW \
         part of F_x.\n\n{}\nAt {t:.1} ns {place}. Pairs whose two nodes intact bonds still \
         connect to a grip carry {:.1} pN of the {:.1} pN; pairs with a node on a piece no \
         bond connects to a grip (debris) carry {rest:.1} pN{whose}.",
        table(
            &[
                "t (ns)",
                "pairs within the cut-off",
                "their F_x (pN)",
                "engine's vdW part of F_x (pN)",
                "repulsive pairs (their F_x)",
                "midpoints' x now (nm)",
                &format!("within {NEAR_PLANE_NM:.0} nm of x = 0"),
                "between gripped pieces (their F_x)",
            ],
            &rows
        ),
        last.gripped_force_x_pN,
        last.force_x_pN,
    )
}

/// The page body and its finding, from the data alone.
pub fn page(d: &S4Data) -> (String, String) {
    let e = d.accuracy.as_ref();
    let (on, off, t45, t90, l) = (&d.on, &d.off, d.t45, d.t90, d.l);
    let both = on.checks.valid && off.checks.valid;
    let ratio45 = on.w45_zJ / off.w45_zJ;
    let ratio90 = on.w90_zJ / off.w90_zJ;
    let ft = |t: Option<f64>| t.map_or("not within the run".into(), |t| format!("{t:.1} ns"));
    let rows = vec![
        vec![
            "peak F_x (pN)".into(),
            format!(
                "{} at {:.1} ns",
                Estimate::pm(e, on.peak_pN, Of::Peak, 1),
                on.peak_time_ns
            ),
            format!(
                "{} at {:.1} ns",
                Estimate::pm(e, off.peak_pN, Of::Peak, 1),
                off.peak_time_ns
            ),
            format!("{:.3}", on.peak_pN / off.peak_pN),
        ],
        vec![
            format!("W({t45:.0} ns) (zJ)"),
            Estimate::pm_sci(e, on.w45_zJ, Of::Work),
            Estimate::pm_sci(e, off.w45_zJ, Of::Work),
            format!("{ratio45:.3}"),
        ],
        vec![
            format!("W({t90:.0} ns) (zJ)"),
            Estimate::pm_sci(e, on.w90_zJ, Of::Work),
            Estimate::pm_sci(e, off.w90_zJ, Of::Work),
            format!("{ratio90:.3}"),
        ],
        vec![
            "grip work at the end (zJ)".into(),
            sci(on.grip_work_end_zJ),
            sci(off.grip_work_end_zJ),
            format!("{:.3}", on.grip_work_end_zJ / off.grip_work_end_zJ),
        ],
        vec![
            format!("F_x below {} of peak after", pct(FAILED_BELOW)),
            ft(on.failure_ns),
            ft(off.failure_ns),
            String::new(),
        ],
        vec![
            "largest \\|vdW part of F_x\\| before failure / peak".into(),
            pct(on.vdw_share),
            pct(off.vdw_share),
            String::new(),
        ],
        vec![
            format!("broken bonds at {:.1} ns (peak with vdW)", on.peak_time_ns),
            format!("{:.0}", on.broken_at_peak),
            format!("{:.0}", off.broken_at_peak),
            String::new(),
        ],
        vec![
            "broken bonds at the end".into(),
            on.broken_end.to_string(),
            off.broken_end.to_string(),
            String::new(),
        ],
        vec![
            "mean F_x after failure (pN)".into(),
            on.after
                .as_ref()
                .map_or("—".into(), |a| format!("{:.1}", a.mean_pN)),
            off.after
                .as_ref()
                .map_or("—".into(), |a| format!("{:.1}", a.mean_pN)),
            String::new(),
        ],
        vec![
            "checks".into(),
            checks_cell(&on.checks),
            checks_cell(&off.checks),
            String::new(),
        ],
    ];
    let checks = [
        (on.name.clone(), &on.checks),
        (off.name.clone(), &off.checks),
    ];
    let excluded = text::exclusions(&checks);
    let cmp = Cmp::rel(ratio90, 1.0, EFFECT_TOL);
    let verdict = if !both {
        "One of the two runs fails its checks, so there is no finding on what vdW changes."
            .to_string()
    } else {
        format!(
            "With vdW the work to {t90:.0} ns is {ratio90:.3} × the work without ({ratio45:.3} \
             at {t45:.0} ns): {}.",
            cmp.word(
                "vdW raises the work, the direction of the paper's finding",
                "vdW *lowers* the work, the opposite of the paper's finding",
                &format!(
                    "within {} of no change, so the paper's \"far less work without vdW\" does \
                     not appear at this strength (the map study sweeps it)",
                    pct(EFFECT_TOL)
                ),
            )
        )
    };
    let finding = format!("**Finding.** {verdict}");
    let strength = d.vdw.map_or(String::new(), |v| {
        format!(
            " At this strength the adhesion energy of two touching fibres ({:.3} zJ/nm, from \
             the engine's report) is {} of the elastic energy a fibre stores per nm at s_c \
             ({:.1} zJ/nm).",
            v.vdw_adhesion_per_length,
            pct(v.vdw_strength_number),
            v.fracture_energy_per_length
        )
    });
    let mechanism = if both {
        let peak = Cmp::rel(on.peak_pN / off.peak_pN, 1.0, EFFECT_TOL);
        let broken = Cmp::rel(on.broken_end as f64, off.broken_end as f64, EFFECT_TOL);
        format!(
            "**What vdW does here.** It carries at most {} of the peak cut force before \
             failure, and the peak force with vdW is {:.3} × the one without ({}).{strength} \
             {} bonds break with vdW by the end ({} vs {}). {}\n\n\
             **The post-failure cut force, and debris.** The cut-plane force sums every bond \
             and vdW pair whose nodes lie on the two sides of the plane (by reference \
             position), whatever they are still attached to. After failure the pairs that \
             still cross it belong to pieces that may no longer be connected to either grip \
             (debris): their forces change W although no grip feels them. W at the failure \
             time ({}) and the grips' own work (the grip-work row) exclude them; W at \
             {t90:.0} ns includes them, so a post-failure force of either sign moves it away \
             from the network's toughness.",
            pct(on.vdw_share),
            on.peak_pN / off.peak_pN,
            peak.word("higher", "lower", &format!("within {}", pct(EFFECT_TOL))),
            broken.word("More", "Fewer", "About as many"),
            on.broken_end,
            off.broken_end,
            on.after
                .as_ref()
                .map_or(String::new(), |a| after_failure_text("with vdW", a)),
            on.after.as_ref().map_or("n/a".into(), |a| format!(
                "{} zJ with vdW",
                sci(a.cut_work_at_failure_zJ)
            )),
        )
    } else {
        String::new()
    };
    let pairs = if both {
        format!("{}\n\n", cut_pairs_text(&on.cut_pairs))
    } else {
        String::new()
    };
    let page = format!(
        "The S2 run (seed 1, l = {l} nm) with and without vdW (`scenes/s2_biaxial_vdw.toml`, \
         `scenes/s4_biaxial_novdw.toml`); same network, same loading. VTK frames at the \
         paper's times (scaled) are in `novdw/vtk/` for the damage pattern.\n\n\
         | | paper (Figs. 6-8) | perinet |\n|---|---|---|\n\
         | work without vdW | \"far less\" (dramatic effect) | W_on/W_off = {ratio45:.3} at {t45:.0} ns, {ratio90:.3} at {t90:.0} ns |\n\
         | cellular damage | only with vdW | see the snapshots and the VTK frames (`damage`) |\n\n\
         {}\n{}\n\n{}{finding}\n\n{mechanism}\n\n{pairs}\
         ![force](s4_force.png)\n\n![work](s4_work.png)\n\n",
        table(&["", "vdW on", "vdW off", "on/off"], &rows),
        Estimate::note(e),
        excluded.map_or(String::new(), |x| format!("{x}\n\n")),
    );
    (page, finding)
}

pub fn run(ctx: &mut Ctx) -> Result<Report> {
    let l = main_l(ctx.quick);
    let on = ctx.run(scene(l, 1, true), "vdw")?;
    let off = ctx.run(scene(l, 1, false), "novdw")?;
    let (t45, t90) = (
        paper_t(ctx.quick, paper::S3_TIMES[0]),
        paper_t(ctx.quick, paper::S3_TIMES[1]),
    );
    let tp = on.peak_x().1;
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
    let mut panels: Vec<(String, &std::path::Path, f64)> = Vec::new();
    for (label, r, times) in [
        (
            "vdW on",
            &on,
            [0.0, paper::S2_SNAPSHOTS[0], paper::S2_SNAPSHOTS[1]],
        ),
        ("vdW off", &off, paper::S4_SNAPSHOTS),
    ] {
        for t in times {
            panels.push((label.to_string(), r.dir.as_path(), paper_t(ctx.quick, t)));
        }
    }
    let snaps = snapshot_figure(
        &ctx.dir,
        &panels,
        3,
        &format!("S4: biaxial with and without vdW, l = {l} nm (paper Figs. 5, 7)"),
        "s4_snapshots",
    );
    let mut on_run = S4Run::of(&on, t45, t90, tp);
    if let Some(t) = on_run.failure_ns {
        on_run.cut_pairs = debris::after(&on, t)?;
    }
    let data = S4Data {
        l,
        t45,
        t90,
        on: on_run,
        off: S4Run::of(&off, t45, t90, tp),
        vdw: on.vdw_numbers(),
        accuracy: ctx.accuracy.clone(),
    };
    let (page, finding) = page(&data);
    Ok(Report {
        title: "S4: RVE biaxial without vdW (paper Figs. 7-8)".into(),
        page: format!("{page}{snaps}"),
        finding,
        results: serde_json::to_value(&data).expect("serialises"),
    })
}
