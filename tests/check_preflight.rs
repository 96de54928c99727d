//! `perinet check` as a pre-flight (issue 13): the state a run starts from (each effect's
//! energy, pairs inside the vdW core, the largest force), the strain length of each direction,
//! the gripped fraction, the step count and a wall-time estimate from timed steps, warnings
//! for a start far from equilibrium, a unit in every key, and without an argument the built-in
//! scene, as `run` takes.

mod common;

use common::*;
use serde_json::Value;

/// The small wavy network with breakage, crosslinks at `fraction` and vdW at `strength`, no
/// loading.
fn small(fraction: f64, strength: f64) -> String {
    small_network(
        3,
        &format!(
            "[effects.bonds]\n[effects.breakage]\n[effects.crosslinks]\nfraction = {fraction:?}\n[effects.vdw]\nstrength = {strength:?}\n[run]\nduration = 1.0\n"
        ),
    )
}

/// `perinet check` on scene text: (stdout JSON, stderr).
fn check(text: &str, args: &[&str]) -> (Value, String) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.toml"), text).unwrap();
    let mut all = vec!["check", "s.toml"];
    all.extend_from_slice(args);
    let out = perinet(dir.path(), &all);
    let stdout = String::from_utf8(out.stdout).unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(out.status.success(), "{stderr}");
    let (first, json) = stdout.split_once('\n').unwrap();
    assert_eq!(first, "scene s.toml is valid");
    (serde_json::from_str(json).unwrap(), stderr)
}

fn warnings(d: &Value) -> Vec<String> {
    d["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap().to_string())
        .collect()
}

#[test]
fn a_start_far_from_equilibrium_is_warned_and_a_calm_one_is_not() {
    // Half the crossovers unbonded: their interpenetrating nodes sit in the vdW core.
    let (d, stderr) = check(&small(0.5, 10.0), &[]);
    let w = warnings(&d);
    let init = &d["initial"];
    eprintln!("{}", serde_json::to_string_pretty(init).unwrap());
    assert!(init["vdw_zJ"].as_f64().unwrap() > 0.0);
    assert!(init["vdw_pairs_inside_core"].as_u64().unwrap() > 0);
    assert!(init["largest_force_over_break_force"].as_f64().unwrap() > 1.0);
    assert!(d["probe"]["broken_bonds"].as_u64().unwrap() > 0);
    for frag in [
        "the vdW energy at the start is +",
        "start with a net force above the force that breaks",
        "broke in the first 50 steps",
        "without any load",
    ] {
        assert!(w.iter().any(|l| l.contains(frag)), "{frag:?} not in {w:?}");
        assert!(stderr.contains(frag), "{frag:?} not on stderr:\n{stderr}");
    }
    // Every crossover bonded, vdW at the paper's strength: nothing to warn about.
    let (d, stderr) = check(&small(1.0, 1.0), &[]);
    assert_eq!(warnings(&d), Vec::<String>::new());
    assert!(stderr.is_empty(), "{stderr}");
    assert!(d["initial"]["vdw_zJ"].as_f64().unwrap() < 0.0);
    assert_eq!(d["probe"]["broken_bonds"], 0);
}

#[test]
fn the_initial_state_is_the_runs() {
    let text = small(1.0, 1.0);
    let (d, _) = check(&text, &[]);
    let mut sim = simulation(&text);
    let row = sim.sample();
    let init = &d["initial"];
    assert_eq!(
        init["vdw_zJ"].as_f64().unwrap(),
        effect_energy(&sim.model, "vdw_zJ", &sim.state.x)
    );
    assert_eq!(init["total_zJ"].as_f64().unwrap(), total_energy(&row));
    let fmax = sim.state.f.iter().map(|f| f.norm()).fold(0.0, f64::max);
    assert_eq!(init["max_force_pN"].as_f64().unwrap(), fmax);
    let node = init["max_force_node"].as_u64().unwrap() as usize;
    assert_eq!(sim.state.f[node].norm(), fmax);
    // The probe ran 50 steps of the run's own step; the estimate covers every step.
    let steps = d["steps"].as_u64().unwrap();
    assert_eq!(d["probe"]["steps"], 50.min(steps));
    let e = &d["estimate"];
    let per_step = e["wall_per_step_s"].as_f64().unwrap();
    let per_row = e["wall_per_history_row_s"].as_f64().unwrap();
    let rows = e["history_rows"].as_u64().unwrap();
    assert!(per_step > 0.0 && e["wall_s"].as_f64().unwrap() >= per_step * steps as f64);
    assert!(
        (e["wall_s"].as_f64().unwrap() - per_step * steps as f64 - per_row * rows as f64).abs()
            < 1e-9
    );
    // --probe-steps 0: no probe, no estimate, the same start.
    let (d0, _) = check(&text, &["--probe-steps", "0"]);
    assert!(d0["probe"].is_null() && d0["estimate"].is_null());
    assert_eq!(d0["initial"], d["initial"]);
}

/// Keys that are counts or ratios, hence without a unit; every other number's key ends in a
/// unit.
const UNITLESS: &[&str] = &[
    "steps",
    "vdw_every",
    "fibres",
    "nodes",
    "bonds",
    "fibre_bonds",
    "crosslink_bonds",
    "crossovers",
    "bonded_crossovers",
    "grip_nodes",
    "grown_fibres",
    "kept_fibres",
    "m",
    "m_min",
    "m_max",
    "interior_cuts",
    "corrected_bonds",
    "correction_min",
    "correction_max",
    "cut_force_error_max",
    "short_fibres",
    "self_contact_bonds",
    "gripped_fraction",
    "vdw_pairs",
    "vdw_strength_number",
    "vdw_pairs_repulsive",
    "vdw_pairs_inside_core",
    "vdw_pairs_inside_core_held_by_bonds",
    "largest_force_over_break_force",
    "max_force_node",
    "max_force_fibre",
    "broken_bonds",
    "broken_crosslinks",
    "strain",
    "timed_steps",
    "threads",
    "history_rows",
    "angles",
];

const UNITS: &[&str] = &[
    "_nm",
    "_nm2",
    "_nm3",
    "_ns",
    "_ag",
    "_pN",
    "_zJ",
    "_s",
    "_pN_per_nm6",
    "_zJ_per_nm",
    "_nm_per_ns",
    "_pN_nm2",
];

fn unitless_keys(v: &Value, path: &str, out: &mut Vec<String>) {
    let Value::Object(m) = v else { return };
    for (k, v) in m {
        let here = format!("{path}.{k}");
        let numeric = v.is_number() || v.as_array().is_some_and(|a| a.iter().all(Value::is_number));
        if v.is_object() {
            unitless_keys(v, &here, out);
        } else if numeric
            && !UNITLESS.contains(&k.as_str())
            && !UNITS.iter().any(|u| k.ends_with(u))
        {
            out.push(here);
        }
    }
}

#[test]
fn every_number_in_check_names_its_unit() {
    let text = small_network(
        3,
        "[effects.bonds]\n[effects.breakage]\n[effects.contact]\n[effects.crosslinks]\n[effects.vdw]\n[effects.bending]\n[loading]\nmode = \"biaxial\"\ngrip_width = 5.0\n[run]\nduration = 0.2\n",
    );
    let (d, _) = check(&text, &[]);
    let mut bad = Vec::new();
    unitless_keys(&d, "", &mut bad);
    assert!(bad.is_empty(), "keys without a unit: {bad:?}");
    for k in [
        "dt_bound_ns",
        "dt_ns",
        "spacing_nm",
        "node_mass_ag",
        "duration_ns",
    ] {
        assert!(d[k].is_number(), "{k} missing");
    }
}

/// Under multiple time stepping, `check` says the outer and the inner step as the run's
/// summary does: `dt_ns` k inner steps, `steps` the outer steps; without it, neither key.
#[test]
fn check_names_the_inner_step_under_multiple_time_stepping() {
    let with = |every: u32| {
        small_network(
            3,
            &format!(
                "[effects.bonds]\n[effects.vdw]\n[loading]\nmode = \"biaxial\"\ngrip_width = 5.0\n[run]\nduration = 0.2\nvdw_every = {every}\n"
            ),
        )
    };
    let (one, _) = check(&with(1), &["--probe-steps", "0"]);
    let (two, _) = check(&with(2), &["--probe-steps", "0"]);
    assert!(one.get("dt_inner_ns").is_none() && one.get("vdw_every").is_none());
    assert_eq!(two["vdw_every"], 2);
    let inner = two["dt_inner_ns"].as_f64().unwrap();
    assert_eq!(inner, one["dt_ns"].as_f64().unwrap());
    assert_eq!(two["dt_ns"].as_f64().unwrap(), 2.0 * inner);
    assert_eq!(
        two["steps"].as_u64().unwrap(),
        one["steps"].as_u64().unwrap().div_ceil(2)
    );
}

#[test]
fn check_without_an_argument_takes_the_built_in_scene() {
    let dir = tempfile::tempdir().unwrap();
    let out = perinet_ok(dir.path(), &["check", "--probe-steps", "0"]);
    let (first, json) = out.split_once('\n').unwrap();
    assert_eq!(
        first,
        format!("scene {} is valid", perinet::scene::DEFAULT_SCENE_NAME)
    );
    let d: Value = serde_json::from_str(json).unwrap();
    let m = model(perinet::scene::DEFAULT_SCENE);
    assert_eq!(d["counts"]["nodes"], m.net.nodes());
    assert_eq!(d["duration_ns"], 90.0);
    // The paper's effective length, 2 l − 2 w = 340 nm, in both directions.
    assert_eq!(d["effective_length_x_nm"], 340.0);
    assert_eq!(d["effective_length_y_nm"], 340.0);
}

/// Fibres along x at five heights and along y at five places: a 200 × 60 nm network.
fn wide(grip: f64) -> String {
    let mut fibres = Vec::new();
    for k in 0..5 {
        let y = -30.0 + 15.0 * k as f64;
        fibres.push(([-100.0, y, 0.0], [100.0, y, 0.0], 0.0));
        let x = -90.0 + 45.0 * k as f64;
        fibres.push(([x, -30.0, 0.0], [x, 30.0, 0.0], 0.0));
    }
    straight(
        1.0,
        &fibres,
        &format!("[effects.bonds]\n[loading]\nmode = \"biaxial\"\ngrip_width = {grip:?}\n[run]\nduration = 0.5\n"),
    )
}

#[test]
fn each_direction_has_its_own_length_and_grips_that_hold_most_nodes_are_named() {
    let (d, stderr) = check(&wide(20.0), &["--probe-steps", "0"]);
    assert_eq!(d["effective_length_x_nm"], 160.0);
    assert_eq!(d["effective_length_y_nm"], 20.0);
    let m = model(&wide(20.0));
    let grips = m.load.grips.as_ref().unwrap();
    let fraction = grips.nodes.len() as f64 / m.net.nodes() as f64;
    assert_eq!(d["gripped_fraction"].as_f64().unwrap(), fraction);
    assert!(stderr.contains("the grips hold"), "{stderr}");
    assert!(stderr.contains("20 nm of 60 nm along y"), "{stderr}");
    // Grips of half the height meet: refused, naming the field and the limit.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.toml"), wide(30.0)).unwrap();
    let out = perinet(dir.path(), &["check", "s.toml"]);
    let e = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(
        e.contains("field `loading.grip_width` = 30: must be less than half the network's extent along y (60 nm, so < 30 nm)"),
        "{e}"
    );
}

#[test]
fn a_node_without_bonds_and_a_spacing_the_nodes_do_not_have_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let mut csv = String::from("fibre,x,y,z\n");
    for k in -15..=15 {
        csv.push_str(&format!("0,{:?},0,0\n", k as f64 * 1.05));
    }
    csv.push_str("1,0,7,0\n");
    std::fs::write(dir.path().join("nodes.csv"), csv).unwrap();
    std::fs::write(
        dir.path().join("s.toml"),
        "version = 1\n[network.table]\npath = \"nodes.csv\"\nspacing = 1.0\n[effects.bonds]\n[run]\nduration = 0.5\n",
    )
    .unwrap();
    let out = perinet(dir.path(), &["check", "s.toml", "--probe-steps", "0"]);
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("1 node has no bond, so it moves freely and carries no load: node 31 (fibre 1 of 1 node, at [0, 7, 0])"),
        "{stderr}"
    );
    assert!(
        stderr.contains("spacing Δ = 1 nm, but the fibres' mean segment is 1.050000 nm"),
        "{stderr}"
    );
    // `run` gives the same warnings before it starts, and keeps them in the summary.
    let out = perinet(dir.path(), &["run", "s.toml", "--out", "o", "--quiet"]);
    let run_err = String::from_utf8(out.stderr).unwrap();
    assert!(out.status.success(), "{run_err}");
    assert!(run_err.contains("node 31 (fibre 1"), "{run_err}");
    let s: Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("o/summary.json")).unwrap()).unwrap();
    assert_eq!(s["setup_warnings"].as_array().unwrap().len(), 2);
}

#[test]
fn a_scene_that_relaxes_first_says_what_the_start_describes() {
    let text = format!("{}[relax]\nmax_steps = 200\n", small(1.0, 1.0));
    let (d, stderr) = check(&text, &["--probe-steps", "0"]);
    let w = warnings(&d);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("relaxes (`[relax]`, at most 200 steps) before loading"),
        "{w:?}"
    );
    assert!(
        stderr.contains("describe the network before relaxation"),
        "{stderr}"
    );
}
