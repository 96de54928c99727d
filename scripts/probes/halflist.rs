//! A probe, not part of the engine (scripts/probe-halflist.sh copies it into a worktree's
//! tests/, with scripts/probes/at_checkpoint.rs): would a half list pay for the vdW kernel?
//! At the positions of a checkpoint (PERINET_PROBE_CHECKPOINT) the built-in S2 scene's list
//! is built in full, and its pairs (each once, i < j) are laid out as a half list: node i's
//! partners j > i, increasing. Two kernels over it, each in parallel with a deterministic
//! reduction (the same sums for any number of threads), against the engine's own
//! `add_forces` (the full list: every pair under both nodes, so twice the evaluations and
//! no reduction):
//!   gather   each node sums its own pairs' forces (the law BLOCK pairs at a time, as the
//!            engine does) and writes each pair's force to the pair's slot, in row order;
//!            then each node takes off the slots of the pairs it is the partner in,
//!            gathered in increasing i;
//!   scatter  as gather, but each pair's force is written straight to its place in the
//!            partners' order (a scattered write), which the second pass reads in turn.
//! Every pair is one evaluation of the engine's law. Both give the engine's forces to the
//! rounding of another order of summation: checked to 1e-9 of the largest against the
//! pairs' forces added one by one. The half kernels take every listed pair as acting; the
//! engine leaves the crosslinked ones off (the model's break state is its first, no bond
//! broken): a few hundred of the list's pairs, which it still reads.
//! On THREADS threads (default 1); medians of 7 rounds of 50 passes, in turns.
use nalgebra::Vector3;
use perinet::effects::vdw::Vdw;
use rayon::prelude::*;
use std::time::Instant;

mod at_checkpoint;

const BLOCK: usize = 8;

/// A half list: `off`/`part` the rows (j > i, increasing), `inc_off`/`inc` each node's
/// incoming pairs (slots, increasing i), `place` each slot's place in the incoming order.
struct Half {
    off: Vec<usize>,
    part: Vec<u32>,
    inc_off: Vec<usize>,
    inc: Vec<u32>,
    place: Vec<u32>,
}

impl Half {
    fn of(n: usize, pairs: &[(u32, u32)]) -> Self {
        let mut off = vec![0usize; n + 1];
        let mut inc_off = vec![0usize; n + 1];
        for &(i, j) in pairs {
            off[i as usize + 1] += 1;
            inc_off[j as usize + 1] += 1;
        }
        for k in 0..n {
            off[k + 1] += off[k];
            inc_off[k + 1] += inc_off[k];
        }
        // `pairs` is sorted by (i, j): slot p is pair p.
        let part: Vec<u32> = pairs.iter().map(|p| p.1).collect();
        let mut next = inc_off.clone();
        let mut inc = vec![0u32; pairs.len()];
        let mut place = vec![0u32; pairs.len()];
        for (p, &(_, j)) in pairs.iter().enumerate() {
            let at = next[j as usize];
            inc[at] = p as u32;
            place[p] = at as u32;
            next[j as usize] += 1;
        }
        Half {
            off,
            part,
            inc_off,
            inc,
            place,
        }
    }
}

/// The forward pass: each node's sum of its rows' forces into `fwd`, each pair's force to
/// `slot[at(p)]`.
fn forward(
    law: &perinet::effects::lj::LjLaw,
    vv: f64,
    x: &[Vector3<f64>],
    h: &Half,
    fwd: &mut [Vector3<f64>],
    slot: &mut [Vector3<f64>],
    scatter: bool,
) {
    let slot_ptr = SendPtr(slot.as_mut_ptr());
    fwd.par_iter_mut()
        .with_min_len(64)
        .enumerate()
        .for_each(|(i, fi)| {
            // The whole wrapper, which is Sync (not its raw pointer field alone).
            let _ = &slot_ptr;
            let xi = x[i];
            let (a, b) = (h.off[i], h.off[i + 1]);
            let mut s = Vector3::zeros();
            for (c, block) in h.part[a..b].chunks(BLOCK).enumerate() {
                let mut d = [Vector3::zeros(); BLOCK];
                let mut r2 = [f64::INFINITY; BLOCK];
                for (k, &j) in block.iter().enumerate() {
                    d[k] = x[j as usize] - xi;
                    r2[k] = d[k].norm_squared();
                }
                let g = law
                    .de_dr_over_r_block(&r2)
                    .unwrap_or_else(|| r2.map(|r| if r > 0.0 { law.de_dr_over_r(r) } else { 0.0 }));
                for k in 0..block.len() {
                    let f = d[k] * (g[k] * vv);
                    s += f;
                    let p = a + c * BLOCK + k;
                    let at = if scatter { h.place[p] as usize } else { p };
                    // SAFETY: every slot index is written by exactly one pair, once.
                    unsafe { *slot_ptr.0.add(at) = f };
                }
            }
            *fi = s;
        });
}

struct SendPtr(*mut Vector3<f64>);
unsafe impl Send for SendPtr {}
unsafe impl Sync for SendPtr {}

/// The reduction: each node's forward sum less its incoming pairs' forces, in increasing i.
fn reduce(
    h: &Half,
    fwd: &[Vector3<f64>],
    slot: &[Vector3<f64>],
    f: &mut [Vector3<f64>],
    scatter: bool,
) {
    f.par_iter_mut()
        .with_min_len(64)
        .enumerate()
        .for_each(|(j, fj)| {
            let (a, b) = (h.inc_off[j], h.inc_off[j + 1]);
            let mut s = fwd[j];
            if scatter {
                for g in &slot[a..b] {
                    s -= g;
                }
            } else {
                for &p in &h.inc[a..b] {
                    s -= slot[p as usize];
                }
            }
            *fj += s;
        });
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[test]
#[ignore = "a probe: prints timings"]
fn probe_halflist() {
    at_checkpoint::with_vdw(1, |x, ctx, e, threads| {
        let n = x.len();
        let volume = ctx.volume;
        assert!(
            volume.iter().all(|&v| v == volume[0]),
            "the probe takes one volume for every node"
        );
        let vv = volume[0] * volume[0];
        assert!(e.rebuild_now(x, ctx), "a full build");
        let v = (&*e as &dyn std::any::Any)
            .downcast_ref::<Vdw>()
            .expect("the vdW effect");
        let (law, pairs, entries) = (v.law, v.pairs(), v.list_len());
        let h = Half::of(n, &pairs);
        let mut engine = vec![Vector3::zeros(); n];
        let mut fwd = vec![Vector3::zeros(); n];
        let mut slot = vec![Vector3::zeros(); pairs.len()];
        let mut out = vec![Vector3::zeros(); n];
        let (mut t_engine, mut t_gather, mut t_scatter) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..7 {
            let t = Instant::now();
            for _ in 0..50 {
                e.add_forces(x, ctx, &mut engine);
            }
            t_engine.push(t.elapsed().as_secs_f64() / 50.0 * 1e3);
            for (scatter, times) in [(false, &mut t_gather), (true, &mut t_scatter)] {
                let t = Instant::now();
                for _ in 0..50 {
                    forward(&law, vv, x, &h, &mut fwd, &mut slot, scatter);
                    reduce(&h, &fwd, &slot, &mut out, scatter);
                }
                times.push(t.elapsed().as_secs_f64() / 50.0 * 1e3);
            }
        }
        // The check: one pass of each from zero against the pairs' forces added one by one.
        engine.fill(Vector3::zeros());
        for &(i, j) in &pairs {
            let (i, j) = (i as usize, j as usize);
            let d = x[j] - x[i];
            let r2 = d.norm_squared();
            let g = if r2 > 0.0 { law.de_dr_over_r(r2) } else { 0.0 };
            engine[i] += d * (g * vv);
            engine[j] -= d * (g * vv);
        }
        let largest = engine.iter().map(|f| f.norm()).fold(0.0, f64::max);
        for scatter in [false, true] {
            out.fill(Vector3::zeros());
            forward(&law, vv, x, &h, &mut fwd, &mut slot, scatter);
            reduce(&h, &fwd, &slot, &mut out, scatter);
            let worst = engine
                .iter()
                .zip(&out)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max);
            assert!(
                worst <= 1e-9 * largest,
                "scatter {scatter}: {worst:e} against the largest force {largest:e}"
            );
            println!("probe-halflist check: scatter {scatter}, largest difference / largest force {:.2e}", worst / largest);
        }
        let (e_ms, g_ms, s_ms) = (median(t_engine), median(t_gather), median(t_scatter));
        println!(
            "probe-halflist: {threads} thread(s), {} pairs (each once), {} full-list entries; engine {e_ms:.3} ms, half gather {g_ms:.3} ms ({:.3}), half scatter {s_ms:.3} ms ({:.3})",
            pairs.len(),
            entries,
            g_ms / e_ms,
            s_ms / e_ms
        );
    });
}
