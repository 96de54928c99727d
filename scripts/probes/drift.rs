//! A probe, not part of the engine (scripts/probe-drift.sh copies it into a worktree's
//! tests/): how the machine's speed moves within one process. At the positions of a
//! checkpoint (PERINET_PROBE_CHECKPOINT) the built-in S2 scene's vdW list is built once, and
//! the engine's vdW kernel runs ROUNDS (default 60) rounds of 200 passes back to back on
//! THREADS threads (default 2): nothing changes between rounds but the machine. Prints each
//! round's time per pass (ms), and their least, median and largest.
use nalgebra::Vector3;
use std::time::Instant;

#[test]
#[ignore = "a probe: prints timings"]
fn probe_drift() {
    let scene = perinet::scene::LoadedScene::default_scene();
    let mut sim = perinet::integrate::Simulation::from_scene(&scene).expect("the built-in scene");
    let path = std::env::var("PERINET_PROBE_CHECKPOINT").expect("PERINET_PROBE_CHECKPOINT");
    let c = perinet::io::checkpoint::read(std::path::Path::new(&path)).expect("a checkpoint");
    let x: Vec<Vector3<f64>> = c.x.iter().map(|p| Vector3::from(*p)).collect();
    let threads: usize = std::env::var("THREADS").map_or(2, |t| t.parse().expect("THREADS"));
    let rounds: usize = std::env::var("ROUNDS").map_or(60, |t| t.parse().expect("ROUNDS"));
    let mut effects = std::mem::take(&mut sim.model.effects);
    let ctx = sim.model.ctx();
    let v = effects
        .iter_mut()
        .find(|e| e.name() == "vdw")
        .expect("a vdW effect");
    perinet::integrate::with_threads(threads, || {
        assert!(v.rebuild_now(&x, &ctx), "a full build");
        let mut f = vec![Vector3::zeros(); x.len()];
        let start = Instant::now();
        let mut times = Vec::with_capacity(rounds);
        for _ in 0..rounds {
            let t = Instant::now();
            for _ in 0..200 {
                v.add_forces(&x, &ctx, &mut f);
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
    })
    .expect("a pool");
}
