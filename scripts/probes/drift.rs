//! A probe, not part of the engine (scripts/probe-drift.sh copies it into a worktree's
//! tests/, with scripts/probes/at_checkpoint.rs): how the machine's speed moves within one
//! process. At the positions of a checkpoint (PERINET_PROBE_CHECKPOINT) the built-in S2
//! scene's vdW list is built once, and the engine's vdW kernel runs ROUNDS (default 60)
//! rounds of 200 passes back to back on THREADS threads (default 2): nothing changes
//! between rounds but the machine. Prints each round's time per pass (ms), and their least,
//! median and largest.
use nalgebra::Vector3;
use std::time::Instant;

mod at_checkpoint;

#[test]
#[ignore = "a probe: prints timings"]
fn probe_drift() {
    let rounds: usize = std::env::var("ROUNDS").map_or(60, |t| t.parse().expect("ROUNDS"));
    at_checkpoint::with_vdw(2, |x, ctx, v, threads| {
        assert!(v.rebuild_now(x, ctx), "a full build");
        let mut f = vec![Vector3::zeros(); x.len()];
        let start = Instant::now();
        let mut times = Vec::with_capacity(rounds);
        for _ in 0..rounds {
            let t = Instant::now();
            for _ in 0..200 {
                v.add_forces(x, ctx, &mut f);
            }
            times.push(t.elapsed().as_secs_f64() / 200.0 * 1e3);
        }
        let wall = start.elapsed().as_secs_f64();
        let line: Vec<String> = times.iter().map(|t| format!("{t:.2}")).collect();
        times.sort_by(f64::total_cmp);
        println!(
            "probe-drift: {threads} thread(s), {rounds} rounds over {wall:.1} s, ms per pass: least {:.3}, median {:.3}, largest {:.3}; in turn: {}",
            times[0],
            times[rounds / 2],
            times[rounds - 1],
            line.join(" ")
        );
    });
}
