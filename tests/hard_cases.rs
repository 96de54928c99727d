//! Hard cases (issue 5): scenes built to break a peridynamics engine. Each run must stay finite
//! and physically sane on a small network: no NaN (`Simulation::step` returns `NonFinite`
//! otherwise), no node faster than an absurd speed, and the total energy bounded.
//!
//! **Speed limit.** The elastic wave speed of the fibres is c = √(E/ρ) = √(1500/1.1) =
//! 36.9 nm/ns. No node of a sane run moves faster than 10 c = 369 nm/ns plus twice the grip
//! speed (a fragment released from a grip moving at v0 can rebound at up to 2 v0).
//!
//! **Energy bound.** The total energy E = kinetic + elastic + vdW + released (what broken bonds
//! held) changes only by the work W the grips put in (the energy balance of `docs/physics.md`).
//! So E(t) − E(0) − W(t) stays near zero; we require it below a margin of 5 % of the energy
//! scale max(|E(0)|, |W|, KE_max, 1 zJ) — the integrator's dt² error and the jumps of the
//! unshifted LJ energy at the cut-off live inside that margin — plus a breakage allowance.
//! A bond breaks at the first evaluation past its critical stretch δ_c, by then up to
//! δ_c + Δ with Δ ≤ v_rel dt, and it books ½ k (δ_c + Δ)² as released while the nodes only
//! paid about ½ k δ_c²: every break adds up to F_c Δ + ½ k Δ², F_c = k δ_c = c g V² s_c. So the
//! allowance is N_broken (F_c,max 2 v_max dt + ½ k_max (2 v_max dt)²). This error is first
//! order in dt (halving dt halves it; without breakage the excess of the same runs is < 0.1 %
//! of the scale). Above the bound, energy is being made from nothing: the signature of an
//! unstable step or an exploding core. Each test prints the numbers it observed;
//! `docs/physics.md` ("Hard cases") lists them.
//!
//! Run with `--nocapture` to see the observed numbers.

mod common;

use common::*;
use nalgebra::Vector3;
use perinet::effects::bonds::Bonds;
use perinet::error::NonFinite;
use perinet::integrate::Simulation;
use perinet::model::Model;

/// √(E/ρ) for E = 1500 MPa, ρ = 1.1 ag/nm³ (nm/ns).
fn wave_speed() -> f64 {
    (1500.0f64 / 1.1).sqrt()
}

/// What a run did.
#[derive(Debug, Clone, Copy)]
struct Watch {
    steps: u64,
    /// Largest node speed seen (nm/ns).
    max_speed: f64,
    /// Total energy at t = 0 (zJ).
    e0: f64,
    /// Largest E(t) − E(0) − W(t) seen (zJ): energy made from nothing.
    max_excess: f64,
    /// Largest |E(t) − E(0) − W(t)| seen (zJ).
    max_abs_excess: f64,
    /// Largest kinetic energy and grip work seen (zJ).
    max_ke: f64,
    max_work: f64,
    broken: usize,
    bonds: usize,
    /// Time step (ns), largest break force F_c = k δ_c (pN) and bond stiffness k (pN/nm).
    dt: f64,
    f_crit: f64,
    k_max: f64,
}

impl Watch {
    /// The energy scale of the margin: max(|E(0)|, |W|, KE_max, 1 zJ).
    fn scale(&self) -> f64 {
        self.e0
            .abs()
            .max(self.max_work.abs())
            .max(self.max_ke)
            .max(1.0)
    }

    /// The breakage allowance of the module doc (zJ).
    fn break_allowance(&self) -> f64 {
        let d = 2.0 * self.max_speed * self.dt;
        self.broken as f64 * (self.f_crit * d + 0.5 * self.k_max * d * d)
    }

    /// Asserts the bounds of the module doc: finite (implied), speed and energy.
    fn assert_sane(&self, what: &str, grip_speed: f64) {
        let limit = 10.0 * wave_speed() + 2.0 * grip_speed;
        assert!(
            self.max_speed <= limit,
            "{what}: a node reached {} nm/ns > {limit} nm/ns\n{self:?}",
            self.max_speed
        );
        assert!(
            self.max_excess <= 0.05 * self.scale() + self.break_allowance(),
            "{what}: energy grew {} zJ beyond E(0) + W (scale {} zJ, break allowance {} zJ)\n{self:?}",
            self.max_excess,
            self.scale(),
            self.break_allowance()
        );
    }
}

/// Steps `steps` times, sampling the energy every `every` steps and the speed every step.
/// `fibre_sc`: the fibre critical strain when breakage is on (for the break allowance).
fn watch(
    sim: &mut Simulation,
    steps: u64,
    every: u64,
    fibre_sc: Option<f64>,
) -> Result<Watch, Box<(NonFinite, Watch)>> {
    let first = sim.sample();
    let e0 = total_energy(&first);
    let mut w = Watch {
        steps: 0,
        max_speed: speed(sim),
        e0,
        max_excess: 0.0,
        max_abs_excess: 0.0,
        max_ke: first.kinetic_zJ,
        max_work: 0.0,
        broken: 0,
        bonds: sim.model.topo.len(),
        dt: sim.dt,
        f_crit: 0.0,
        k_max: 0.0,
    };
    if let (Some(b), Some(sc)) = (sim.model.get::<Bonds>(), fibre_sc) {
        for k in 0..b.len() {
            let crit = sim.model.topo.crit(k).unwrap_or(sc);
            w.f_crit = w
                .f_crit
                .max(b.stiffness(k) * crit * b.effective_length(&sim.model.topo, k));
            w.k_max = w.k_max.max(b.stiffness(k));
        }
    }
    for s in 1..=steps {
        if let Err(e) = sim.step() {
            return Err(Box::new((e, w)));
        }
        w.steps = s;
        w.max_speed = w.max_speed.max(speed(sim));
        if s % every == 0 || s == steps {
            let r = sim.sample();
            let excess = total_energy(&r) - e0 - r.grip_work_zJ;
            w.max_excess = w.max_excess.max(excess);
            w.max_abs_excess = w.max_abs_excess.max(excess.abs());
            w.max_ke = w.max_ke.max(r.kinetic_zJ);
            if r.grip_work_zJ.abs() > w.max_work.abs() {
                w.max_work = r.grip_work_zJ;
            }
            w.broken = r.broken.map_or(0, |b| b.0 as usize);
        }
    }
    Ok(w)
}

fn speed(sim: &Simulation) -> f64 {
    sim.state.v.iter().map(|v| v.norm()).fold(0.0, f64::max)
}

/// Smallest distance between nodes of different fibres (nm), O(N²).
fn closest_foreign_pair(m: &Model) -> f64 {
    let (x, f) = (&m.net.x0, &m.net.fibre);
    let mut best = f64::INFINITY;
    for i in 0..x.len() {
        for j in i + 1..x.len() {
            if f[i] != f[j] {
                best = best.min((x[i] - x[j]).norm());
            }
        }
    }
    best
}

fn sim(text: &str) -> Simulation {
    simulation(text)
}

// ---------------------------------------------------------------------------------------
// Interpenetrating fibres

/// A generated network in a box 1 nm thick: 6 + 6 wavy fibres, every x fibre crosses every
/// y fibre with their centre lines at most 1 nm apart in z, so unbonded crossing fibres sit
/// inside each other's LJ core (zero-force distance 1.235 nm). No crosslinks.
fn interpenetrating(vdw: &str) -> String {
    format!(
        r#"version = 1
seed = 3
[network.generate]
box_min = [-20.0, -20.0, -0.5]
box_max = [20.0, 20.0, 0.5]
gamma = 0.3
families = [ {{ direction = "+x", count = 6 }}, {{ direction = "+y", count = 6 }} ]
rotate = false
[effects.bonds]
[effects.breakage]
[effects.contact]
[effects.vdw]
{vdw}
[loading]
mode = "none"
[run]
duration = 10.0
"#
    )
}

#[test]
fn interpenetrating_fibres_with_the_capped_core_stay_sane() {
    let mut s = sim(&interpenetrating(""));
    let closest = closest_foreign_pair(&s.model);
    let w = watch(&mut s, 2000, 10, Some(0.3)).expect("capped core stays finite");
    eprintln!(
        "interpenetrating, capped core: closest foreign pair {closest:.4} nm, dt {:.3e} ns, {w:?}",
        s.dt
    );
    assert!(
        closest < 0.3,
        "the scene must really interpenetrate: {closest}"
    );
    w.assert_sane("capped core", 0.0);
}

/// The same scene with raw LJ (`core_radius = 0`). The stable step the engine computes at the
/// reference state follows the 12-power curvature of the closest pair and is far shorter;
/// at the capped run's step the overlap energy (∝ r⁻¹²) is released in a few steps.
#[test]
fn interpenetrating_fibres_with_raw_lj_blow_up() {
    let capped = sim(&interpenetrating(""));
    let dt_capped = capped.dt;
    let mut s = sim(&interpenetrating("core_radius = 0.0"));
    let dt_raw = s.dt;
    eprintln!(
        "raw LJ: dt bound {:.3e} ns vs capped {dt_capped:.3e} ns",
        dt_raw
    );
    s.dt = dt_capped;
    s.time_step.lower = None; // a fixed step
    match watch(&mut s, 2000, 10, Some(0.3)) {
        Err(b) => {
            let (e, w) = *b;
            eprintln!("raw LJ at the capped step: {e:?} after {w:?}");
            assert_eq!(e.effect, "vdw", "{e:?}");
        }
        Ok(w) => {
            eprintln!("raw LJ at the capped step stayed finite: {w:?}");
            assert!(w.max_speed > 10.0 * wave_speed(), "{w:?}");
        }
    }
}

// ---------------------------------------------------------------------------------------
// Node pairs at nearly zero distance

/// Three fibres from a node table: fibre 0 along x (21 nodes), fibre 1 along y whose node at
/// x = −5 sits 1e-6 nm above fibre 0's node, fibre 2 along y through x = 5 with a node exactly
/// on fibre 0's node. Gripped at both x ends.
fn near_zero_scene(dir: &std::path::Path, effects: &str) -> String {
    let mut csv = String::from("fibre,x,y,z\n");
    for k in -10..=10 {
        csv.push_str(&format!("0,{k},0,0\n"));
    }
    for k in -5..=5 {
        let z = if k == 0 { 1e-6 } else { 0.0 };
        csv.push_str(&format!("1,-5,{k},{z:e}\n"));
    }
    for k in -5..=5 {
        csv.push_str(&format!("2,5,{k},0\n"));
    }
    std::fs::write(dir.join("near.csv"), csv).unwrap();
    format!(
        r#"version = 1
[network.table]
path = "near.csv"
[effects.bonds]
[effects.breakage]
[effects.contact]
{effects}
[loading]
mode = "uniaxial"
grip_width = 2.0
velocity = 1.0
[run]
duration = 10.0
"#
    )
}

fn table_sim(dir: &std::path::Path, text: &str) -> Simulation {
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    let ls = perinet::scene::LoadedScene::from_file(&path).unwrap();
    Simulation::from_scene(&ls).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn nodes_at_nearly_zero_distance_stay_sane() {
    let dir = tempfile::tempdir().unwrap();
    for effects in [
        "[effects.vdw]",
        "[effects.vdw]\n[effects.crosslinks]",
        "[effects.vdw]\nbonded_pairs = \"include\"\n[effects.crosslinks]",
        "[effects.crosslinks]",
    ] {
        let mut s = table_sim(dir.path(), &near_zero_scene(dir.path(), effects));
        let closest = closest_foreign_pair(&s.model);
        assert_eq!(closest, 0.0);
        let w = watch(&mut s, 2000, 10, Some(0.3)).unwrap_or_else(|b| panic!("{effects}: {b:?}"));
        eprintln!(
            "near-zero [{}]: dt {:.3e} ns, bonds {}, crosslink bonds {}, {w:?}",
            effects.replace('\n', " "),
            s.dt,
            s.derived().counts.bonds,
            s.derived().counts.crosslink_bonds
        );
        w.assert_sane(effects, 1.0);
    }
}

// ---------------------------------------------------------------------------------------
// Grip speeds

#[test]
fn grip_speeds_from_slow_to_absurd_stay_sane() {
    for v0 in [0.1, 1.0, 10.0, 100.0] {
        let mut s = sim(&small_network(
            5,
            &format!(
                r#"[effects.bonds]
[effects.breakage]
[effects.contact]
[effects.crosslinks]
[effects.vdw]
[loading]
mode = "uniaxial"
grip_width = 5.0
velocity = {v0:?}
[run]
duration = 10.0
"#
            ),
        ));
        let w = watch(&mut s, 1500, 10, Some(0.3)).unwrap_or_else(|b| panic!("v0 {v0}: {b:?}"));
        eprintln!(
            "grip speed {v0} nm/ns: strain {:.3} after {} steps, {w:?}",
            s.strain(),
            w.steps
        );
        w.assert_sane(&format!("v0 = {v0}"), v0);
    }
}

// ---------------------------------------------------------------------------------------
// Every bond broken

/// s_c = 1e-3 and a uniform expansion v = λ (X − centre), λ = 2 /ns, plus a seeded random
/// field: every bond stretches at rate ≥ λ from the first step, so every bond breaks within a
/// few steps and the fragments (single nodes) fly apart.
#[test]
fn every_bond_broken_and_fragments_fly_free() {
    let mut s = sim(&small_network(
        6,
        r#"[effects.bonds]
[effects.breakage]
critical_strain = 1e-3
[effects.contact]
[effects.crosslinks]
[effects.vdw]
[loading]
mode = "none"
[run]
duration = 10.0
"#,
    ));
    let jitter = displaced(&vec![Vector3::zeros(); s.state.v.len()], 1.0, 9);
    for (i, v) in s.state.v.iter_mut().enumerate() {
        *v = 2.0 * s.model.net.x0[i] + jitter[i];
    }
    let v0max = speed(&s);
    let w = watch(&mut s, 2000, 10, Some(1e-3)).unwrap_or_else(|b| panic!("{b:?}"));
    eprintln!("all broken: initial max speed {v0max:.2} nm/ns, {w:?}");
    assert_eq!(w.broken, w.bonds, "every bond broken");
    assert!(w.bonds > 1000);
    w.assert_sane("all broken", 0.0);
    assert!(w.max_speed <= 1.1 * v0max, "free fragments do not speed up");
}

// ---------------------------------------------------------------------------------------
// One-node and two-node fibres

#[test]
fn fibres_of_one_and_two_nodes_stay_sane() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("tiny.csv"),
        "fibre,x,y,z\n0,0.3,0.2,0.9\n1,0,0,0\n1,1,0,0\n",
    )
    .unwrap();
    for effects in ["", "[effects.vdw]\n"] {
        let text = format!(
            "version = 1\n[network.table]\npath = \"tiny.csv\"\n[material]\nhorizon = 1.0\n[effects.bonds]\n[effects.breakage]\n[effects.contact]\n{effects}[run]\nduration = 10.0\n"
        );
        let mut s = table_sim(dir.path(), &text);
        s.state.v[1] = Vector3::new(-0.5, 0.2, 0.0);
        let w = watch(&mut s, 2000, 10, Some(0.3)).unwrap_or_else(|b| panic!("{effects}: {b:?}"));
        eprintln!(
            "one + two node fibres [{}]: dt {:.3e} ns, bonds {}, {w:?}",
            effects.trim(),
            s.dt,
            w.bonds
        );
        assert_eq!(w.bonds, 1);
        w.assert_sane(effects, 0.0);
    }
}

// ---------------------------------------------------------------------------------------
// A step at 0.99 of the stable bound

/// NVE from a seeded deformed state at rest at dt = 0.99 dt_bound over 3000 steps, without
/// breakage, with and without the contact branch (which the bound counts, making it loose).
/// Bound (tests/nve_energy_drift.rs): |E − E0| ≤ f²/(1 − f²) E_osc with E_osc = 2⟨KE⟩; at
/// f = 0.99 that is 49 E_osc. Observed excursions are far below it.
#[test]
fn step_at_099_of_the_bound_keeps_energy_bounded() {
    for contact in ["", "[effects.contact]\n"] {
        let mut s = sim(&small_network(
            4,
            &format!(
                "[effects.bonds]\n{contact}[effects.crosslinks]\n[effects.vdw]\nshift = true\n[loading]\nmode = \"none\"\n[run]\ndt_fraction = 0.99\nduration = 100.0\n"
            ),
        ));
        let bound = s.time_step.bound.unwrap();
        assert!((s.dt - 0.99 * bound).abs() < 1e-15);
        s.state.x = displaced(&s.model.net.x0, 0.05, 17);
        let mut f = vec![Vector3::zeros(); s.state.x.len()];
        s.model.forces(&s.state.x, &mut f);
        s.state.f = f;
        let e0 = total_energy(&s.sample());
        let (mut worst, mut ke_sum, mut n) = (0.0f64, 0.0, 0);
        let mut max_speed = 0.0f64;
        for _ in 0..3000 {
            s.step().expect("finite at 0.99 of the bound");
            let r = s.sample();
            worst = worst.max((total_energy(&r) - e0).abs());
            ke_sum += r.kinetic_zJ;
            n += 1;
            max_speed = max_speed.max(speed(&s));
        }
        let e_osc = 2.0 * ke_sum / n as f64;
        let f2: f64 = 0.99 * 0.99;
        eprintln!(
            "dt 0.99 bound [{}]: dt {:.3e} ns, max |E − E0| {worst:.3e} zJ, E_osc {e_osc:.3e} zJ ({:.3} E_osc), max speed {max_speed:.3} nm/ns",
            contact.trim(),
            s.dt,
            worst / e_osc
        );
        assert!(worst <= f2 / (1.0 - f2) * e_osc, "{worst} vs {e_osc}");
        assert!(max_speed < wave_speed());
    }
}

// ---------------------------------------------------------------------------------------
// vdW 100× stronger

#[test]
fn vdw_100_times_stronger_stays_sane() {
    let mut s = sim(&small_network(
        7,
        r#"[effects.bonds]
[effects.breakage]
[effects.contact]
[effects.crosslinks]
[effects.vdw]
strength = 100.0
[loading]
mode = "biaxial"
grip_width = 5.0
velocity = 1.0
[run]
duration = 10.0
"#,
    ));
    let w = watch(&mut s, 2000, 10, Some(0.3)).unwrap_or_else(|b| panic!("{b:?}"));
    eprintln!(
        "vdW ×100: dt {:.3e} ns (bound {:.3e}), vdW number {:.3}, {w:?}",
        s.dt,
        s.time_step.bound.unwrap(),
        s.derived().effects["vdw_strength_number"].as_f64().unwrap()
    );
    w.assert_sane("vdW x100", 1.0);
}

// ---------------------------------------------------------------------------------------
// A dense crossover cluster

/// 20 straight fibres 20 nm long in the plane, at angles kπ/20, each passing within 1.5 nm
/// (in-plane offset) and ±0.5 nm (z) of the origin: 190 crossovers in one spot, all bonded.
#[test]
fn dense_crossover_cluster_stays_sane() {
    let mut fibres = Vec::new();
    for k in 0..20 {
        let th = k as f64 * std::f64::consts::PI / 20.0;
        let e = [th.cos(), th.sin(), 0.0];
        let off = 1.5 * (k as f64 * 2.39996).sin();
        let c = [-th.sin() * off, th.cos() * off, 0.05 * k as f64 - 0.5];
        let a = [c[0] - 10.0 * e[0], c[1] - 10.0 * e[1], c[2]];
        let b = [c[0] + 10.0 * e[0], c[1] + 10.0 * e[1], c[2]];
        fibres.push((a, b, 0.0));
    }
    let text = straight(
        1.0,
        &fibres,
        r#"[effects.bonds]
[effects.breakage]
[effects.contact]
[effects.crosslinks]
[effects.vdw]
[loading]
mode = "biaxial"
grip_width = 3.0
velocity = 1.0
[run]
duration = 10.0
"#,
    );
    let mut s = sim(&text);
    let c = s.derived().counts;
    let w = watch(&mut s, 2000, 10, Some(0.3)).unwrap_or_else(|b| panic!("{b:?}"));
    eprintln!(
        "dense cluster: {} nodes, {} crossovers, {} crosslink bonds, dt {:.3e} ns, {w:?}",
        c.nodes,
        c.crossovers.unwrap(),
        c.crosslink_bonds,
        s.dt
    );
    assert!(c.crossovers.unwrap() >= 150, "{c:?}");
    w.assert_sane("dense cluster", 1.0);
}

/// No step makes raw LJ sane: at the engine's own bound for raw LJ (six orders of magnitude
/// shorter than the capped run's), the run stays finite and makes no energy, and that is the
/// problem: the overlap energy of the closest pair (∝ r⁻¹², ~10¹² zJ) becomes kinetic energy
/// and flings nodes far beyond any physical speed.
#[test]
fn raw_lj_at_its_own_stable_step_still_flings_nodes() {
    let mut s = sim(&interpenetrating("core_radius = 0.0"));
    let w = watch(&mut s, 2000, 50, Some(0.3)).unwrap_or_else(|b| panic!("{b:?}"));
    eprintln!("raw LJ at its own bound {:.3e} ns: {w:?}", s.dt);
    assert!(s.dt < 1e-6, "{}", s.dt);
    assert!(w.max_speed > 10.0 * wave_speed(), "{w:?}");
    // No energy from nothing (the steep core loses some: the bound follows the reference
    // curvature, and closing pairs are stiffer).
    assert!(w.max_excess <= 0.05 * w.scale(), "{w:?}");
}

// ---------------------------------------------------------------------------------------
// The driver on a run that goes non-finite

/// `perinet run` with `allow_unstable_dt = true` and dt = 5 × the stable bound: the
/// amplitude grows ~(ω dt)² per step until it overflows. The run must stop at once with exit
/// code 2, name the step, the node and the effect, and leave `last_good.vtp` that VTK reads.
#[test]
fn the_driver_stops_a_non_finite_run_and_writes_last_good_vtp() {
    let base = small_network(
        8,
        "[effects.bonds]\n[effects.vdw]\n[loading]\nmode = \"uniaxial\"\ngrip_width = 5.0\n",
    );
    let bound = simulation(&format!("{base}[run]\nduration = 10.0\n"))
        .time_step
        .bound
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("unstable.toml"),
        format!(
            "{base}[run]\nduration = 100.0\ndt = {:?}\nallow_unstable_dt = true\n",
            5.0 * bound
        ),
    )
    .unwrap();
    let out = perinet(
        dir.path(),
        &["run", "unstable.toml", "--out", "out", "--quiet"],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    eprintln!("{stderr}");
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    for frag in [
        "error: the run went non-finite at step ",
        "(t = ",
        "ns): node ",
        "; the last good state is in out/last_good.vtp",
    ] {
        assert!(stderr.contains(frag), "{frag:?} missing:\n{stderr}");
    }
    let effect = ["bond", "vdw", "position (integration)"]
        .into_iter()
        .find(|e| stderr.contains(&format!(", {e};")));
    assert!(effect.is_some(), "no effect named:\n{stderr}");
    let step: u64 = stderr
        .split("at step ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|t| t.parse().ok())
        .expect("step number");
    assert!(step > 1 && step < 2000, "step {step}");

    let last = dir.path().join("out/last_good.vtp");
    assert!(last.exists());
    let ds = vtk_read(&last)["datasets"][0].clone();
    let n = model(&format!("{base}[run]\nduration = 10.0\n"))
        .net
        .nodes();
    assert_eq!(ds["num_points"], n as u64);
    assert!(vtk_f64(&ds["points"]).iter().all(|v| v.is_finite()));
    let pa = &ds["point_arrays"];
    // Positions and velocities are those of the failed step after its drift (finite); the
    // force array is the failed evaluation's, so it holds the non-finite values (observed:
    // 117 of its components at step 97) — "last good" is the positions, not the forces.
    for name in ["velocity", "displacement"] {
        assert!(vtk_f64(&pa[name]).iter().all(|v| v.is_finite()), "{name}");
    }
    let bad = vtk_f64(&pa["force"])
        .iter()
        .filter(|v| !v.is_finite())
        .count();
    eprintln!("last_good.vtp: {bad} non-finite force components");
    // The summary records where it stopped.
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("out/summary.json")).unwrap())
            .unwrap();
    let stopped = summary["stopped"].as_str().unwrap();
    assert!(stopped.contains(&format!("step {step}")), "{stopped}");
}
