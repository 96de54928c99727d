//! A probe, not part of the engine (scripts/probe-order.sh copies it into a worktree's
//! tests/): does the order of the nodes in memory matter to the vdW kernel? Takes a scene
//! (PERINET_PROBE_SCENE, default the built-in S2) at its reference positions, and lays its
//! nodes out in memory in four orders: the network's own (fibre after fibre); the fibres
//! sorted by the Morton key of their centroid's 8 nm cell (in x, y); runs of up to 16
//! consecutive nodes of one fibre sorted by the Morton key of their first node's cell; and
//! those runs shuffled. For each it builds the list in full (`rebuild_now`) and times the
//! kernel and a build on THREADS threads (default 1), medians of 7 (kernel) and 5 (builds),
//! after a first pass over all four orders that warms up and is not printed.
//! Only the kernel's memory order differs: the same pairs (the scene should list every pair,
//! `bonded_pairs = "include"`, since the list's crosslinks are the network's own order's).
use nalgebra::Vector3;
use std::time::Instant;

fn morton(x: u32, y: u32) -> u64 {
    let spread = |v: u32| {
        let mut v = v as u64;
        v = (v | (v << 16)) & 0x0000_ffff_0000_ffff;
        v = (v | (v << 8)) & 0x00ff_00ff_00ff_00ff;
        v = (v | (v << 4)) & 0x0f0f_0f0f_0f0f_0f0f;
        v = (v | (v << 2)) & 0x3333_3333_3333_3333;
        v = (v | (v << 1)) & 0x5555_5555_5555_5555;
        v
    };
    spread(x) | (spread(y) << 1)
}

#[test]
#[ignore = "a probe: prints timings"]
fn probe_order() {
    let scene = match std::env::var("PERINET_PROBE_SCENE") {
        Ok(p) => perinet::scene::LoadedScene::from_file(std::path::Path::new(&p)).expect("a scene"),
        Err(_) => perinet::scene::LoadedScene::default_scene(),
    };
    let mut sim = perinet::integrate::Simulation::from_scene(&scene).expect("the scene");
    let x = sim.model.net.x0.clone();
    let threads: usize = std::env::var("THREADS").map_or(1, |t| t.parse().expect("THREADS"));
    let n = x.len();
    let reps = if n > 100_000 { 5 } else { 50 };
    let mut effects = std::mem::take(&mut sim.model.effects);
    let v = effects
        .iter_mut()
        .find(|e| e.name() == "vdw")
        .expect("a vdW effect");
    let fibre = sim.model.net.fibre.clone();
    let topo = perinet::network::topology::Topology::empty(n, vec![]);
    let lo = x
        .iter()
        .fold(Vector3::repeat(f64::INFINITY), |a, p| a.inf(p));
    let cell = |p: Vector3<f64>| {
        let d = p - lo;
        morton((d.x / 8.0) as u32, (d.y / 8.0) as u32)
    };
    // Every order twice, the first pass a warm-up (the first order timed in a process
    // would otherwise also pay for its caches and pages coming in): the second printed.
    for (pass, name) in (0..2).flat_map(|p| ["own", "fibres", "runs", "shuffled"].map(|n| (p, n))) {
        let order: Vec<usize> = if name == "own" {
            (0..n).collect()
        } else {
            let most = if name == "fibres" { usize::MAX } else { 16 };
            // (key, first node, end) of each run of consecutive nodes of one fibre.
            let mut runs: Vec<(u64, usize, usize)> = Vec::new();
            let mut s = 0;
            for i in 1..=n {
                if i == n || fibre[i] != fibre[s] || i - s == most {
                    let key = match name {
                        "fibres" => cell(x[s..i].iter().sum::<Vector3<f64>>() / (i - s) as f64),
                        "runs" => cell(x[s]),
                        _ => (s as u64)
                            .wrapping_mul(0x9e37_79b9_7f4a_7c15)
                            .rotate_left(29),
                    };
                    runs.push((key, s, i));
                    s = i;
                }
            }
            runs.sort();
            runs.iter().flat_map(|&(_, a, b)| a..b).collect()
        };
        let xp: Vec<Vector3<f64>> = order.iter().map(|&i| x[i]).collect();
        let mut net = sim.model.net.clone();
        net.fibre = order.iter().map(|&i| fibre[i]).collect();
        net.x0 = xp.clone();
        let ctx = perinet::effects::Ctx {
            net: &net,
            volume: &sim.model.volume,
            mass: &sim.model.mass,
            topo: &topo,
            breaks: None,
            motion: None,
        };
        perinet::integrate::with_threads(threads, || {
            v.rebuild_now(&xp, &ctx);
            let mut f = vec![Vector3::zeros(); n];
            let mut kernel = Vec::new();
            for _ in 0..7 {
                let t = Instant::now();
                for _ in 0..reps {
                    v.add_forces(&xp, &ctx, &mut f);
                }
                kernel.push(t.elapsed().as_secs_f64() / reps as f64 * 1e3);
            }
            kernel.sort_by(f64::total_cmp);
            let mut build = Vec::new();
            for _ in 0..5 {
                let t = Instant::now();
                v.rebuild_now(&xp, &ctx);
                build.push(t.elapsed().as_secs_f64() * 1e3);
            }
            build.sort_by(f64::total_cmp);
            if pass == 0 {
                return;
            }
            println!(
                "probe-order: {threads} thread(s), {n} nodes, {} pairs, order {name}: vdw forces {:.3} ms, build {:.2} ms",
                v.counters()[0],
                kernel[3],
                build[2]
            );
        })
        .expect("a pool");
    }
}
