//! Shared by the probe tests that time the vdW effect at a checkpoint's positions
//! (scripts/probes/engine.sh's `probe_copy_test` puts it beside each as
//! tests/at_checkpoint/mod.rs). Not part of the engine.
use nalgebra::Vector3;
use perinet::effects::{Ctx, Effect};

/// Runs `f` in a pool of THREADS threads (`threads` without it) with the positions of the
/// checkpoint PERINET_PROBE_CHECKPOINT names, the built-in S2 scene's context there and its
/// vdW effect, whose list is not built yet. The model's break state is its first (no bond
/// broken). `f` gets the number of threads too.
pub fn with_vdw(
    threads: usize,
    f: impl FnOnce(&[Vector3<f64>], &Ctx, &mut dyn Effect, usize) + Send,
) {
    let scene = perinet::scene::LoadedScene::default_scene();
    let mut sim = perinet::integrate::Simulation::from_scene(&scene).expect("the built-in scene");
    let path = std::env::var("PERINET_PROBE_CHECKPOINT").expect("PERINET_PROBE_CHECKPOINT");
    let c = perinet::io::checkpoint::read(std::path::Path::new(&path)).expect("a checkpoint");
    let x: Vec<Vector3<f64>> = c.x.iter().map(|p| Vector3::from(*p)).collect();
    let threads: usize = std::env::var("THREADS").map_or(threads, |t| t.parse().expect("THREADS"));
    let mut effects = std::mem::take(&mut sim.model.effects);
    let ctx = sim.model.ctx();
    let vdw = effects
        .iter_mut()
        .find(|e| e.name() == "vdw")
        .expect("a vdW effect");
    perinet::integrate::with_threads(threads, || f(&x, &ctx, vdw.as_mut(), threads))
        .expect("a pool");
}
