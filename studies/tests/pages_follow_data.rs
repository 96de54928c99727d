//! Text follows data: each study's page is a function of what it measured, so synthetic
//! results in which the paper's finding does occur (and in which it does not) must make the
//! page say so, in the numbers it was given; a run that fails its checks must be marked and
//! left out of the findings.

use perinet::integrate::relax::RelaxSummary;
use perinet::measure::{History, RunChecks};
use perinet_studies::accuracy::{Estimate, Setting};
use perinet_studies::map::{self, BiCell, MapData, UniCell};
use perinet_studies::run::VdwNumbers;
use perinet_studies::s3::{S3Data, SeedRun};
use perinet_studies::s4::{S4Data, S4Run};
use perinet_studies::s5::{S5Data, S5Run};
use perinet_studies::s6::{Measure, S6Data};
use perinet_studies::scenes;

fn ok() -> RunChecks {
    RunChecks::of(&History::default(), false, false)
}
fn bad() -> RunChecks {
    RunChecks::of(&History::default(), true, false)
}

fn numbers(strength: f64) -> VdwNumbers {
    VdwNumbers {
        vdw_adhesion_per_length: 0.61 * strength,
        fracture_energy_per_length: 76.3,
        vdw_strength_number: 0.61 * strength / 76.3,
    }
}

fn measure(name: &str, peak: f64, lateral: f64, teeth: usize, checks: RunChecks) -> Measure {
    Measure {
        name: name.into(),
        peak_pN: peak,
        peak_time_ns: 5.0,
        work_zJ: 10.0 * peak,
        teeth,
        broken_crosslinks: 10,
        lateral_end: lateral,
        strain_end: 0.388,
        residual_half: None,
        checks,
    }
}

/// A one-seed map at strengths ×1 and ×10: biaxial works (off, ×1, ×10), case A's lateral
/// strain at ×10, whether ×10 has A < B < C with saw-teeth in C, and the ×10 biaxial checks.
fn map_data(works: [f64; 3], lateral10: f64, abc10: bool, bi10: RunChecks) -> MapData {
    let mut uni = Vec::new();
    let mut bi = Vec::new();
    for (k, strength) in [None, Some(1.0), Some(10.0)].into_iter().enumerate() {
        let strong = strength == Some(10.0);
        let (b, c, teeth) = if strong && abc10 {
            (110.0, 120.0, 3)
        } else {
            (95.0, 90.0, 1)
        };
        let lateral = if strong { lateral10 } else { -0.10 };
        for (sd, peak, t) in [(None, 100.0, 1), (Some(0.1), b, 1), (Some(0.9), c, teeth)] {
            uni.push(UniCell {
                strength,
                relaxed: false,
                seed: 1,
                sd,
                m: measure(&format!("uni_{k}_{sd:?}"), peak, lateral, t, ok()),
                relax: None,
            });
        }
        bi.push(BiCell {
            strength,
            relaxed: false,
            seed: 1,
            name: format!("bi_{k}"),
            work_end_zJ: works[k],
            peak_pN: 50.0,
            vdw_share: 0.01 * k as f64,
            broken_at_peak: 10.0,
            after: None,
            residual_half: strong.then_some((0.3, 37.0)),
            checks: if strong { bi10.clone() } else { ok() },
            relax: None,
        });
    }
    MapData {
        l: 60.0,
        seeds: vec![1],
        strengths: vec![1.0, 10.0],
        sds: vec![0.1, 0.9],
        numbers: vec![(1.0, numbers(1.0)), (10.0, numbers(10.0))],
        uni,
        bi,
        variants: vec![],
        relax: scenes::relax(),
        accuracy: None,
    }
}

#[test]
fn the_map_says_toughening_where_the_data_toughen_and_not_elsewhere() {
    let (_, tough) = map::page(&map_data([100.0, 103.0, 150.0], -0.25, true, ok()));
    assert!(
        tough.contains("vdW raises the biaxial work by more than 10.0 % at ×10;"),
        "{tough}"
    );
    assert!(
        tough.contains("lowers it by more than that at no strength"),
        "{tough}"
    );
    assert!(
        tough.contains("holds in 1 of 3 (strength, seed) cells"),
        "{tough}"
    );
    assert!(
        tough.contains("runs with more than their main peak at ×10"),
        "{tough}"
    );
    assert!(
        tough.contains("vdW adds more than 2 points of contraction at ×10"),
        "{tough}"
    );
    assert!(tough.contains("No relaxed runs in this map"), "{tough}");

    let (_, weak) = map::page(&map_data([100.0, 98.0, 60.0], -0.10, false, ok()));
    assert!(
        weak.contains("raises the biaxial work by more than 10.0 % at no strength"),
        "{weak}"
    );
    assert!(
        weak.contains("lowers it by more than that at ×10"),
        "{weak}"
    );
    assert!(weak.contains("holds in 0 of 3"), "{weak}");
    assert!(weak.contains("contraction at no strength"), "{weak}");
    assert!(
        weak.contains("runs with more than their main peak at no level"),
        "{weak}"
    );
}

#[test]
fn the_map_rests_no_finding_on_an_invalid_run() {
    let (page, finding) = map::page(&map_data([100.0, 103.0, 150.0], -0.25, true, bad()));
    assert!(finding.contains("at no strength"), "{finding}");
    assert!(
        page.contains("**Excluded.** 1 of 12 runs") && page.contains("×10: 1 of 4 runs"),
        "{page}"
    );
    assert!(page.contains("time step above a stable bound"), "{page}");
    // The run failed its step check, not the energy balance: no residual timing.
    assert!(!page.contains("misses the energy balance"), "{page}");
}

#[test]
fn the_map_says_when_a_run_that_misses_the_energy_balance_got_its_residual() {
    let row = |w: f64, residual: f64| perinet::measure::HistoryRow {
        grip_work_zJ: w,
        energy_residual_zJ: residual,
        ..Default::default()
    };
    let h = History {
        rows: vec![row(0.0, 0.0), row(10.0, 4.0), row(100.0, 5.0)],
        ..Default::default()
    };
    let leaky = RunChecks::of(&h, false, false);
    assert!(!leaky.valid);
    let (page, _) = map::page(&map_data([100.0, 103.0, 150.0], -0.25, true, leaky));
    assert!(
        page.contains("energy residual above the tolerance"),
        "{page}"
    );
    assert!(
        page.contains(
            "The run that misses the energy balance reached half its largest residual by t = \
             0.30 ns, 0.8 % of its length."
        ),
        "{page}"
    );
}

#[test]
fn the_map_says_what_relaxation_changes() {
    let mut d = map_data([100.0, 103.0, 60.0], -0.10, false, bad());
    let mut relaxed: Vec<BiCell> =
        d.bi.iter()
            .filter(|c| c.strength.is_some())
            .cloned()
            .collect();
    for c in relaxed.iter_mut() {
        c.relaxed = true;
        c.checks = ok();
        c.work_end_zJ = 130.0;
        c.name.push_str("_relaxed");
        c.relax = Some(RelaxSummary {
            steps: 100,
            converged: true,
            max_force_pN: 0.005,
            energy_start_zJ: 10.0,
            energy_end_zJ: 4.0,
            broken_bonds: 2,
            wall_s: 0.1,
        });
    }
    d.bi.extend(relaxed);
    let (_, f) = map::page(&d);
    assert!(f.contains("**Toughening (relaxed).** vdW raises the biaxial work by more than 10.0 % at ×1 and ×10"), "{f}");
    assert!(
        f.contains(
            "at ×10 relaxation converged in 0 of the 0 uniaxial runs (free top and bottom) and 1 \
             of the 1 biaxial, released 6.0 zJ of potential energy and broke 2 bonds per run \
             (mean); unrelaxed → relaxed, the invalid runs go 1 → 0, the work ratio n/a → 1.300"
        ),
        "{f}"
    );
}

fn s4_run(name: &str, w: f64, checks: RunChecks) -> S4Run {
    S4Run {
        name: name.into(),
        peak_pN: 1000.0,
        peak_time_ns: 10.0,
        w45_zJ: w,
        w90_zJ: w,
        failure_ns: Some(20.0),
        vdw_share: 0.02,
        broken_at_peak: 10.0,
        broken_end: 100,
        after: None,
        grip_work_end_zJ: 2.0 * w,
        checks,
        cut_pairs: Vec::new(),
    }
}

fn s4(on: f64, checks: RunChecks) -> (String, String) {
    let estimate = Estimate {
        engine: perinet::ENGINE.into(),
        quick: true,
        setting: Setting::studies_default(),
        peak: 0.076,
        work: 0.118,
        knobs: vec![("spacing".into(), 0.076, 0.118)],
    };
    perinet_studies::s4::page(&S4Data {
        l: 80.0,
        t45: 13.2,
        t90: 26.5,
        on: s4_run("vdw", on, checks),
        off: s4_run("novdw", 1e4, ok()),
        vdw: Some(numbers(1.0)),
        accuracy: Some(estimate),
    })
}

#[test]
fn s4_says_which_way_vdw_moves_the_work() {
    let (page, f) = s4(2e4, ok());
    assert!(
        f.contains("2.000 × the work without")
            && f.contains("the direction of the paper's finding"),
        "{f}"
    );
    // The discretisation interval and its source are on the page.
    assert!(
        page.contains("1000.0 ± 76.0") && page.contains("7.6 %") && page.contains("11.8 %"),
        "{page}"
    );
    let (_, f) = s4(0.5e4, ok());
    assert!(f.contains("*lowers* the work, the opposite"), "{f}");
    let (_, f) = s4(1.05e4, ok());
    assert!(f.contains("does not appear at this strength"), "{f}");
    let (page, f) = s4(2e4, bad());
    assert!(f.contains("no finding on what vdW changes"), "{f}");
    assert!(
        page.contains("**Excluded.**") && page.contains("**invalid**"),
        "{page}"
    );
}

fn s5_run(vdw: bool, lateral: f64) -> S5Run {
    S5Run {
        name: if vdw { "vdw" } else { "novdw" }.into(),
        vdw,
        lateral_strain: vec![0.0, lateral],
        median_abs_y_ratio: vec![1.0, 0.9],
        peak_pN: 1000.0,
        peak_time_ns: 4.0,
        work_end_zJ: 1e4,
        checks: ok(),
    }
}

#[test]
fn s5_says_whether_vdw_drives_the_contraction() {
    let page = |on: f64, off: f64| {
        perinet_studies::s5::page(&S5Data {
            times: vec![1.0, 8.0],
            strains: vec![0.07, 0.49],
            on: s5_run(true, on),
            off: s5_run(false, off),
            accuracy: None,
        })
        .1
    };
    let f = page(-0.30, 0.0);
    assert!(
        f.contains("vdW adds contraction, the direction of the paper's Poisson effect"),
        "{f}"
    );
    assert!(
        f.contains("Without vdW the network contracts by less than 2 points"),
        "{f}"
    );
    let f = page(-0.11, -0.10);
    assert!(
        f.contains("is not vdW-driven") && f.contains("contracts as well"),
        "{f}"
    );
}

#[test]
fn s6_says_when_the_papers_ordering_holds() {
    let seed = |a: f64, b: f64, c: f64, teeth_c: usize| {
        [
            measure("A", a, -0.1, 1, ok()),
            measure("B", b, -0.1, 1, ok()),
            measure("C", c, -0.1, teeth_c, ok()),
        ]
    };
    let d = S6Data {
        l: 80.0,
        seeds: vec![1, 2],
        snapshot_time: 4.0,
        on: vec![seed(100.0, 110.0, 130.0, 3), seed(100.0, 105.0, 120.0, 2)],
        off: vec![seed(100.0, 90.0, 80.0, 1), seed(100.0, 95.0, 85.0, 1)],
        vdw: Some(numbers(1.0)),
        accuracy: None,
    };
    let (_, f) = perinet_studies::s6::page(&d);
    assert!(
        f.contains("the paper's A < B < C holds in 2 of 2 seeds"),
        "{f}"
    );
    assert!(f.contains("most in C; the paper: most in C"), "{f}");
    assert!(f.contains("its C < B in 2 of 2 seeds"), "{f}");
}

#[test]
fn s3_compares_the_ductility_with_the_papers() {
    let data = |ratio: f64| S3Data {
        l: 200.0,
        t45: 45.0,
        t90: 90.0,
        seeds: (1..=4)
            .map(|s| SeedRun {
                seed: s,
                name: format!("seed{s}"),
                fibres: 80,
                w45_zJ: 1e5 * (1.0 + 0.01 * s as f64),
                w90_zJ: ratio * 1e5 * (1.0 + 0.01 * s as f64),
                peak_xy_diff: 0.1,
                work_xy_diff: 0.05 * s as f64,
                failure_ns: Some(if ratio < 1.2 { 38.0 } else { 70.0 }),
                mean_force_between_pN: if ratio < 1.0 { -50.0 } else { 100.0 },
                checks: ok(),
            })
            .collect(),
        accuracy: None,
    };
    let (_, f) = perinet_studies::s3::page(&data(1.55));
    assert!(f.contains("as ductile as the paper's networks"), "{f}");
    assert!(f.contains("over all 4 triples"), "{f}");
    let (_, f) = perinet_studies::s3::page(&data(0.95));
    assert!(f.contains("less ductile than the paper's networks"), "{f}");
    assert!(
        f.contains("before 45 ns in 4 of 4 seeds") && f.contains("negative"),
        "{f}"
    );
    assert!(f.contains("ranges over 5.0 %–20.0 %"), "{f}");
}

fn pairs(force: f64, gripped: f64, near: usize) -> perinet_studies::debris::CutPairs {
    perinet_studies::debris::CutPairs {
        time_ns: 90.0,
        pairs: 100,
        force_x_pN: force,
        repulsive_pairs: 10,
        repulsive_force_x_pN: 1.5 * force,
        mid_x_nm: Some((-130.0, -70.0)),
        near_plane_pairs: near,
        gripped_pairs: 40,
        gripped_force_x_pN: gripped,
        engine_vdw_x_pN: Some(force),
    }
}

#[test]
fn s4_says_whether_debris_carries_the_post_failure_cut_force() {
    use perinet_studies::s4::cut_pairs_text;
    let debris = cut_pairs_text(&[pairs(-400.0, -50.0, 0)]);
    assert!(
        debris.contains("most of it is debris acting on itself"),
        "{debris}"
    );
    assert!(
        debris.contains("none of the 100 pairs is within 10 nm of x = 0"),
        "{debris}"
    );
    assert!(debris.contains("carry -350.0 pN"), "{debris}");
    let held = cut_pairs_text(&[pairs(-400.0, -300.0, 7)]);
    assert!(
        held.contains("most of it acts between pieces the grips still hold"),
        "{held}"
    );
    assert!(
        held.contains("7 of the 100 pairs are within 10 nm of x = 0"),
        "{held}"
    );
    assert!(cut_pairs_text(&[]).contains("not located here"));
}
