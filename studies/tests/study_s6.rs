//! Reduced S6: cases A, B, C with and without vdW (strength 1) on the l = 80 nm network,
//! seeds 1 and 2 (the `--quick` version of `perinet study s6`).
//!
//! What perinet finds at this size: the crosslink map and spread change the peak force by a
//! few per cent, inside the seed-to-seed scatter, with vdW and without, and never raise it
//! on average. Also asserted: B and C have the same crosslink bonds (the same map), A has
//! more, C's wide spread breaks far more crosslinks than B's (its sacrificial bonds do
//! break), and the page says what the orderings are in the numbers it shows.

use perinet::integrate::driver::Summary;
use perinet_studies::s6::{self, S6Data};
use perinet_studies::{run_study, StudyName, StudyOptions};

#[test]
fn crosslink_spread_breaks_sacrificial_bonds_but_moves_the_peak_little() {
    let dir = tempfile::tempdir().unwrap();
    let opts = StudyOptions {
        out: dir.path().to_path_buf(),
        quick: true,
        ..Default::default()
    };
    let out = run_study(StudyName::S6, &opts).expect("study s6 runs");
    let d: S6Data = serde_json::from_value(out[0].results["data"].clone()).unwrap();
    for (set, runs) in [("vdW on", &d.on), ("vdW off", &d.off)] {
        for (k, seed) in runs.iter().enumerate() {
            for (num, den) in [(1, 0), (2, 1), (2, 0)] {
                let q = seed[num].peak_pN / seed[den].peak_pN;
                assert!(
                    (0.9..1.1).contains(&q),
                    "{set} seed {k}: peak ratio {num}/{den} = {q}"
                );
            }
            let (b, c) = (seed[1].broken_crosslinks, seed[2].broken_crosslinks);
            assert!(
                c >= 10 * b.max(1),
                "{set} seed {k}: broken crosslinks B {b} C {c}"
            );
        }
        // Sacrificial crosslinks do not strengthen the network: the mean ratios stay below 1.05.
        let all: Vec<[s6::Measure; 3]> = runs.clone();
        let mean = |num: usize, den: usize| {
            all.iter()
                .map(|m| m[num].peak_pN / m[den].peak_pN)
                .sum::<f64>()
                / all.len() as f64
        };
        assert!(mean(1, 0) < 1.05 && mean(2, 1) < 1.05, "{set}");
    }
    for seed in [1, 2] {
        let xl = |case: &str| {
            Summary::read(
                &dir.path()
                    .join(format!("{case}_vdw1_seed{seed}/summary.json")),
            )
            .unwrap()
            .derived
            .counts
            .crosslink_bonds
        };
        assert_eq!(xl("B"), xl("C"), "seed {seed}: B and C share the map");
        assert!(
            xl("A") > 2 * xl("B"),
            "seed {seed}: A bonds every crossover"
        );
    }
    // The page's orderings are those of its valid seeds.
    let page = std::fs::read_to_string(dir.path().join("README.md")).unwrap();
    let o = s6::orderings(&d.on);
    assert!(
        page.contains(&format!(
            "the paper's A < B < C holds in {} of {}",
            o.peak_a_lt_b_lt_c, o.valid_seeds
        )),
        "{page}"
    );
    assert!(dir.path().join("s6_force_vdw.png").exists());
}
