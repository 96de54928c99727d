//! Reduced S6: cases A, B, C with and without vdW (strength 1) on the l = 80 nm network,
//! seeds 1 and 2, through `perinet::studies` (the `--quick` version of `perinet study s6`).
//!
//! What perinet finds at this size: the crosslink map and spread change the peak force by a
//! few per cent, inside the seed-to-seed scatter, with vdW and without, and never raise it
//! on average. At full size (l = 200, 5 seeds, docs/results.md) the same direction is
//! clear: A > B > C in 5/5 seeds with and without vdW, the reverse of the paper's A < B < C.
//! Also asserted: B and C have the same crosslink bonds (the same map), A has more, and C's
//! wide spread breaks far more crosslinks than B's (its sacrificial bonds do break).

use perinet::studies::{run_study, StudyName, StudyOptions};

fn summary(dir: &std::path::Path, run: &str) -> serde_json::Value {
    let t = std::fs::read_to_string(dir.join(run).join("summary.json")).unwrap();
    serde_json::from_str(&t).unwrap()
}

#[test]
fn crosslink_spread_breaks_sacrificial_bonds_but_moves_the_peak_little() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_study(
        StudyName::S6,
        &StudyOptions {
            out: dir.path().to_path_buf(),
            quick: true,
            threads: 0,
            index: None,
            collect: false,
            seeds: None,
            sizes: None,
            verbose: false,
        },
    )
    .expect("study s6 runs");
    let r = &out[0].results;
    for set in ["vdw_on", "vdw_off"] {
        for (k, seed) in r[set].as_array().unwrap().iter().enumerate() {
            let peak = |c: usize| seed[c]["peak_pN"].as_f64().unwrap();
            let broken = |c: usize| seed[c]["broken_crosslinks"].as_f64().unwrap();
            for (num, den) in [(1, 0), (2, 1), (2, 0)] {
                let q = peak(num) / peak(den);
                assert!(
                    (0.9..1.1).contains(&q),
                    "{set} seed {k}: peak ratio {num}/{den} = {q}"
                );
            }
            assert!(
                broken(2) >= 10.0 * broken(1).max(1.0),
                "{set} seed {k}: broken crosslinks B {} C {}",
                broken(1),
                broken(2)
            );
        }
    }
    // Sacrificial crosslinks do not strengthen the network: the mean ratios stay below 1.05.
    for set in ["orderings_on", "orderings_off"] {
        for q in ["peak_b_over_a", "peak_c_over_b"] {
            let m = r[set][q]["mean"].as_f64().unwrap();
            assert!(m < 1.05, "{set} {q} = {m}");
        }
    }
    for seed in [1, 2] {
        let xl = |case: &str| {
            summary(dir.path(), &format!("{case}_vdw1_seed{seed}"))["derived"]["counts"]
                ["crosslink_bonds"]
                .as_u64()
                .unwrap()
        };
        assert_eq!(xl("B"), xl("C"), "seed {seed}: B and C share the map");
        assert!(
            xl("A") > 2 * xl("B"),
            "seed {seed}: A bonds every crossover"
        );
    }
    assert!(dir.path().join("s6_force_vdw.png").exists());
    assert!(dir.path().join("README.md").exists());
}
