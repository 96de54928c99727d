//! A probe, not part of the engine (scripts/probe-kernels.sh copies it into a worktree's
//! tests/, with scripts/probes/at_checkpoint.rs): times the vdW kernel and the vdW energy of
//! the built-in S2 scene at the positions of a checkpoint (PERINET_PROBE_CHECKPOINT), its
//! list built there in full, on THREADS threads (default 1). The model's break state is its first (no bond broken), so the
//! crosslinked pairs stay off: a few hundred of the list's pairs. Prints the medians of 7
//! rounds (50 force passes, 20 energies each) and the energy's bits; writes one force pass
//! (from zero) to PERINET_PROBE_FORCES as f64 little-endian, x, y, z per node.
use nalgebra::Vector3;
use std::time::Instant;

mod at_checkpoint;

#[test]
#[ignore = "a probe: prints timings"]
fn probe_kernels() {
    at_checkpoint::with_vdw(1, |x, ctx, v, threads| {
        assert!(v.rebuild_now(x, ctx), "a full build");
        let mut f = vec![Vector3::zeros(); x.len()];
        let (mut forces, mut energies) = (Vec::new(), Vec::new());
        for _ in 0..7 {
            let t = Instant::now();
            for _ in 0..50 {
                v.add_forces(x, ctx, &mut f);
            }
            forces.push(t.elapsed().as_secs_f64() / 50.0 * 1e3);
            let t = Instant::now();
            for _ in 0..20 {
                std::hint::black_box(v.energy(x, ctx));
            }
            energies.push(t.elapsed().as_secs_f64() / 20.0 * 1e3);
        }
        forces.sort_by(f64::total_cmp);
        energies.sort_by(f64::total_cmp);
        f.fill(Vector3::zeros());
        v.add_forces(x, ctx, &mut f);
        if let Ok(out) = std::env::var("PERINET_PROBE_FORCES") {
            let bytes: Vec<u8> = f.iter().flatten().flat_map(|c| c.to_le_bytes()).collect();
            std::fs::write(out, bytes).expect("the forces written");
        }
        println!(
            "probe-kernels: {threads} thread(s), {} pairs: vdw forces {:.3} ms, energy {:.3} ms; energy bits {:016x}",
            v.counters()[0],
            forces[3],
            energies[3],
            v.energy(x, ctx).to_bits()
        );
    });
}
