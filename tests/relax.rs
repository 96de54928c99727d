//! The relaxation stage (`[relax]`, FIRE with the grips held): a network under strong vdW
//! is brought to rest before loading; absent, nothing is done.

mod common;

use common::*;
use nalgebra::Vector3;
use perinet::integrate::driver::{self, RunOptions, Summary};

fn scene(relax: &str) -> String {
    small_network(
        9,
        &format!(
            "[effects.bonds]\n[effects.breakage]\n[effects.crosslinks]\n[effects.vdw]\nstrength = 10.0\n[loading]\nmode = \"uniaxial\"\ngrip_width = 5.0\n[run]\nduration = 0.5\n[output]\nvtk = false\n{relax}"
        ),
    )
}

#[test]
fn fire_brings_the_network_to_rest_with_the_grips_held() {
    let ls = common::scene(&scene(
        "[relax]\nforce_tolerance = 0.01\nmax_steps = 100000\n",
    ));
    let mut sim = perinet::integrate::Simulation::from_scene(&ls).unwrap();
    let x0 = sim.state.x.clone();
    let f0 = sim.state.f.iter().map(|f| f.amax()).fold(0.0, f64::max);
    let e0: f64 = sim.model.energies(&x0).iter().sum();
    let (r, csv) = perinet::integrate::relax::relax(
        &mut sim,
        ls.relax.as_ref().unwrap(),
        ls.loading.grip_width,
    );
    eprintln!("{r:?}");
    assert!(r.converged, "{r:?}");
    assert!(
        f0 > 1.0,
        "the start was at rest already ({f0} pN): nothing to test"
    );
    assert!(r.max_force_pN < 0.01);
    assert!(r.energy_end_zJ < e0, "relaxation lowers the energy");
    assert_eq!(r.energy_start_zJ, e0);
    // Every free component is now within the tolerance of equilibrium; gripped components
    // did not move.
    let grips = sim.model.load.grips.as_ref().unwrap();
    for (&p, mask) in grips.nodes.iter().zip(&grips.mask) {
        let moved = (sim.state.x[p as usize] - x0[p as usize]).component_mul(mask);
        assert_eq!(moved, Vector3::zeros(), "grip node {p} moved");
    }
    // Loading starts from here: the initial velocity profile, t = 0.
    assert_eq!(sim.state.v, sim.model.load.velocity);
    assert_eq!((sim.state.step, sim.state.t), (0, 0.0));
    assert!(csv.lines().count() >= 2 && csv.starts_with("step,max_force_pN"));
}

#[test]
fn a_run_with_relax_writes_its_history_and_resumes_after_it() {
    let dir = tempfile::tempdir().unwrap();
    let text = scene("[relax]\nforce_tolerance = 0.01\nmax_steps = 100000\n")
        .replace("[output]", "[output]\ncheckpoint_every = 0.2");
    let path = dir.path().join("relax.toml");
    std::fs::write(&path, &text).unwrap();
    let ls = perinet::scene::LoadedScene::from_file(&path).unwrap();
    let run = |out: &str, resume: bool| {
        driver::run(
            &ls,
            &RunOptions {
                out: dir.path().join(out),
                threads: 1,
                quiet: true,
                resume,
            },
        )
        .unwrap()
    };
    let s: Summary = run("a", false);
    let r = s
        .relax
        .as_ref()
        .expect("summary says what the relaxation did");
    assert!(r.converged && r.steps > 10, "{r:?}");
    assert!(dir.path().join("a/relax.csv").exists());
    // Resuming from the checkpoint does not relax again and gives the same history.
    let b = dir.path().join("b");
    std::fs::create_dir_all(&b).unwrap();
    for f in ["checkpoint.bin", "relax.csv"] {
        std::fs::copy(dir.path().join("a").join(f), b.join(f)).unwrap();
    }
    let s2 = run("b", true);
    assert!(s2.resumed_from_step.is_some());
    assert_eq!(s2.relax, s.relax);
    assert_eq!(
        std::fs::read(dir.path().join("a/history.csv")).unwrap(),
        std::fs::read(b.join("history.csv")).unwrap()
    );
}

#[test]
fn without_relax_nothing_is_relaxed() {
    let dir = tempfile::tempdir().unwrap();
    let ls = common::scene(&scene(""));
    let s = driver::run(
        &ls,
        &RunOptions {
            out: dir.path().to_path_buf(),
            threads: 1,
            quiet: true,
            resume: false,
        },
    )
    .unwrap();
    assert!(s.relax.is_none());
    assert!(!dir.path().join("relax.csv").exists());
}

/// `hold = "faces"` (the default) holds the faces the loading leaves free along their
/// normals while the mat relaxes, and releases them when the loading starts; `hold =
/// "grips"` leaves them free.
#[test]
fn free_faces_are_held_while_relaxing_and_released_for_loading() {
    for (hold, held) in [("faces", true), ("grips", false)] {
        let ls = common::scene(&scene(&format!(
            "[relax]\nforce_tolerance = 0.01\nmax_steps = 100000\nhold = \"{hold}\"\n"
        )));
        let mut sim = perinet::integrate::Simulation::from_scene(&ls).unwrap();
        let x0 = sim.state.x.clone();
        let [lo, hi] = sim.model.net.bounds;
        let w = ls.loading.grip_width;
        let face: Vec<usize> = (0..x0.len())
            .filter(|&p| x0[p].y <= lo.y + w || x0[p].y >= hi.y - w)
            .collect();
        assert!(face.len() > 10, "{} nodes on the free faces", face.len());
        let before = sim.inv_mass().to_vec();
        let (r, _) = perinet::integrate::relax::relax(&mut sim, ls.relax.as_ref().unwrap(), w);
        assert!(r.converged, "{hold}: {r:?}");
        let moved = face
            .iter()
            .map(|&p| (sim.state.x[p].y - x0[p].y).abs())
            .fold(0.0, f64::max);
        if held {
            assert_eq!(moved, 0.0, "a node on a free face moved along y");
        } else {
            assert!(moved > 1e-6, "the free faces did not move ({moved} nm)");
        }
        // Released for the loading: the inverse masses are the scene's again.
        assert_eq!(sim.inv_mass(), &before[..]);
    }
}

#[test]
fn the_largest_fire_step_is_step_factor_times_the_run_step() {
    // FIRE's step grows to `step_factor` × the run's step and no further; both settings
    // reach the tolerance, so the factor changes the cost, not the outcome's quality.
    let mut largest = Vec::new();
    for factor in [1.0, 2.0] {
        let ls = common::scene(&scene(&format!(
            "[relax]\nforce_tolerance = 0.01\nmax_steps = 100000\nstep_factor = {factor}\n"
        )));
        let mut sim = perinet::integrate::Simulation::from_scene(&ls).unwrap();
        let dt = sim.dt;
        let (r, csv) = perinet::integrate::relax::relax(
            &mut sim,
            ls.relax.as_ref().unwrap(),
            ls.loading.grip_width,
        );
        assert!(r.converged, "step_factor {factor}: {r:?}");
        let dt_max = csv
            .lines()
            .skip(1)
            .map(|l| l.rsplit(',').next().unwrap().parse::<f64>().unwrap())
            .fold(0.0, f64::max);
        assert!(dt_max <= factor * dt, "{dt_max} above {factor} x {dt}");
        assert!(
            dt_max > 0.99 * factor * dt,
            "{dt_max} never reached {factor} x {dt}"
        );
        largest.push((dt_max, r.steps));
    }
    eprintln!("{largest:?}");
}
