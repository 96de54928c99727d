//! A corpus of bad scenes (tests/bad/, see its README): each must be refused by `perinet run`
//! with exit code 2, a message naming the file, the field and the allowed values, and
//! nothing written to the `--out` folder.

mod common;

use common::*;
use std::path::Path;

struct Case {
    file: &'static str,
    fragments: &'static [&'static str],
    /// Whether the message names the scene file. Two messages do not (engine bugs, see
    /// tests/bad/README.md and the test report); the test pins what they do say.
    names_scene: bool,
}

const CASES: &[Case] = &[
    Case {
        file: "unknown_top_level_key",
        fragments: &["unknown field `colour`", "line 2", "`version`", "`effects`"],
        names_scene: true,
    },
    Case {
        file: "unknown_nested_key",
        fragments: &["unknown field `youngs`", "`youngs_modulus`", "`horizon`"],
        names_scene: true,
    },
    Case {
        file: "negative_spacing",
        fragments: &[
            "field `network.straight.spacing` = -1",
            "a finite number > 0",
        ],
        names_scene: true,
    },
    Case {
        file: "negative_generate_spacing",
        fragments: &[
            "field `network.generate.spacing` = -0.5",
            "a finite number > 0",
        ],
        names_scene: true,
    },
    Case {
        file: "horizon_below_spacing",
        fragments: &["field `material.horizon` = 0.5", ">= the node spacing 1 nm"],
        names_scene: true,
    },
    Case {
        file: "dt_above_bound",
        fragments: &[
            "time step 0.5 ns",
            "above the stable bound 0.04",
            "`run.dt`",
            "allow_unstable_dt",
        ],
        names_scene: true,
    },
    Case {
        file: "missing_table",
        fragments: &[
            "field `network.table.path`",
            "tests/bad/no_such_nodes.csv",
            "No such file",
        ],
        names_scene: true,
    },
    Case {
        file: "wrong_version",
        fragments: &["field `version` = 2: must be 1"],
        names_scene: true,
    },
    Case {
        file: "bad_enum_loading_mode",
        fragments: &[
            "mode = \"triaxial\"",
            "unknown variant `triaxial`",
            "`biaxial`, `uniaxial`, `none`",
        ],
        names_scene: true,
    },
    Case {
        file: "bad_enum_micromodulus",
        fragments: &["unknown variant `magic`", "`calibrated` or `continuum`"],
        names_scene: true,
    },
    Case {
        file: "vdw_core_radius_too_large",
        fragments: &[
            "field `effects.vdw.core_radius` = 1.5",
            "in [0, 1.234708) nm",
        ],
        names_scene: true,
    },
    Case {
        file: "vdw_epsilon_without_sigma",
        fragments: &[
            "field `effects.vdw.sigma` = absent",
            "given together with epsilon",
        ],
        names_scene: true,
    },
    Case {
        file: "vdw_epsilon_with_alpha",
        fragments: &[
            "field `effects.vdw.epsilon` = given with alpha, beta or a",
            "either alpha, beta, a (per unit volume squared) or epsilon, sigma (per pair)",
        ],
        names_scene: true,
    },
    // Every range check of src/scene/validate.rs, one case each (tests/bad/README.md).
    Case {
        file: "generate_box_max_below_min",
        fragments: &[
            "field `network.generate.box_max` = [-20.0, 10.0, 1.0]",
            "greater than box_min in every component",
        ],
        names_scene: true,
    },
    Case {
        file: "generate_box_min_nan",
        fragments: &[
            "field `network.generate.box_min` = [-10.0, NaN, -1.0]",
            "three finite numbers",
        ],
        names_scene: true,
    },
    Case {
        file: "generate_gamma_negative",
        fragments: &[
            "field `network.generate.gamma` = -0.1",
            "a finite number >= 0",
        ],
        names_scene: true,
    },
    Case {
        file: "generate_gamma_step_zero",
        fragments: &[
            "field `network.generate.gamma_step` = 0",
            "a finite number > 0",
        ],
        names_scene: true,
    },
    Case {
        file: "generate_gamma_step_tiny",
        fragments: &[
            "field `network.generate.gamma_step` = 0.000",
            "at least γ/10⁶ = 3e-7",
        ],
        names_scene: true,
    },
    Case {
        file: "generate_n_max_zero",
        fragments: &["field `network.generate.n_max` = 0", "at least 1"],
        names_scene: true,
    },
    Case {
        file: "generate_seed_band_negative",
        fragments: &[
            "field `network.generate.seed_band` = -1",
            "a finite number > 0",
        ],
        names_scene: true,
    },
    Case {
        file: "generate_families_empty",
        fragments: &[
            "field `network.generate.families` = []",
            "at least one family",
        ],
        names_scene: true,
    },
    Case {
        file: "generate_family_direction",
        fragments: &[
            "field `network.generate.families[0].direction` = \"+w\"",
            "one of \"+x\", \"-x\", \"+y\", \"-y\", \"+z\", \"-z\"",
        ],
        names_scene: true,
    },
    Case {
        file: "generate_family_gamma_negative",
        fragments: &[
            "field `network.generate.families[0].gamma` = -1",
            "a finite number >= 0",
        ],
        names_scene: true,
    },
    Case {
        file: "generate_cut_half_width_zero",
        fragments: &[
            "field `network.generate.cut_half_width` = 0",
            "a finite number > 0",
        ],
        names_scene: true,
    },
    Case {
        file: "generate_min_fibre_nodes_zero",
        fragments: &["field `network.generate.min_fibre_nodes` = 0", "at least 1"],
        names_scene: true,
    },
    Case {
        file: "straight_fibres_empty",
        fragments: &["field `network.straight.fibres` = []", "at least one fibre"],
        names_scene: true,
    },
    Case {
        file: "straight_start_infinite",
        fragments: &[
            "field `network.straight.fibres[0].start` = [inf, 0.0, 0.0]",
            "three finite numbers",
        ],
        names_scene: true,
    },
    Case {
        file: "straight_shift_nan",
        fragments: &[
            "field `network.straight.fibres[0].shift` = NaN",
            "a finite number",
        ],
        names_scene: true,
    },
    Case {
        file: "straight_fibre_too_short",
        fragments: &[
            "field `network.straight.fibres[0].end` = [0.5, 0.0, 0.0]",
            "at least one spacing away from `start`",
        ],
        names_scene: true,
    },
    Case {
        file: "table_spacing_zero",
        fragments: &["field `network.table.spacing` = 0", "a finite number > 0"],
        names_scene: true,
    },
    Case {
        file: "material_youngs_zero",
        fragments: &["field `material.youngs_modulus` = 0", "a finite number > 0"],
        names_scene: true,
    },
    Case {
        file: "material_diameter_negative",
        fragments: &["field `material.diameter` = -1.2", "a finite number > 0"],
        names_scene: true,
    },
    Case {
        file: "material_density_infinite",
        fragments: &["field `material.density` = inf", "a finite number > 0"],
        names_scene: true,
    },
    Case {
        file: "material_horizon_negative",
        fragments: &["field `material.horizon` = -3", "a finite number > 0"],
        names_scene: true,
    },
    Case {
        file: "material_floor_negative",
        fragments: &[
            "field `material.bond_length_floor` = -0.5",
            "a finite number >= 0",
        ],
        names_scene: true,
    },
    Case {
        file: "breakage_without_bonds",
        fragments: &[
            "field `effects.breakage` = present",
            "used together with [effects.bonds]",
        ],
        names_scene: true,
    },
    Case {
        file: "breakage_critical_strain_zero",
        fragments: &[
            "field `effects.breakage.critical_strain` = 0",
            "a finite number > 0",
        ],
        names_scene: true,
    },
    Case {
        file: "contact_without_bonds",
        fragments: &[
            "field `effects.contact` = present",
            "used together with [effects.bonds]",
        ],
        names_scene: true,
    },
    Case {
        file: "contact_strain_positive",
        fragments: &["field `effects.contact.strain` = 0.1", "in [-0.99, 0]"],
        names_scene: true,
    },
    Case {
        file: "contact_strain_below_range",
        fragments: &["field `effects.contact.strain` = -1.5", "in [-0.99, 0]"],
        names_scene: true,
    },
    Case {
        file: "contact_stiffness_negative",
        fragments: &[
            "field `effects.contact.stiffness` = -10",
            "a finite number >= 0",
        ],
        names_scene: true,
    },
    Case {
        file: "vdw_alpha_zero",
        fragments: &["field `effects.vdw.alpha` = 0", "a finite number > 0"],
        names_scene: true,
    },
    Case {
        file: "vdw_beta_negative",
        fragments: &["field `effects.vdw.beta` = -1", "a finite number > 0"],
        names_scene: true,
    },
    Case {
        file: "vdw_a_zero",
        fragments: &["field `effects.vdw.a` = 0", "a finite number > 0"],
        names_scene: true,
    },
    Case {
        file: "vdw_strength_negative",
        fragments: &["field `effects.vdw.strength` = -100", "a finite number > 0"],
        names_scene: true,
    },
    Case {
        file: "vdw_skin_negative",
        fragments: &["field `effects.vdw.skin` = -1", "a finite number >= 0"],
        names_scene: true,
    },
    Case {
        file: "vdw_cutoff_negative",
        fragments: &["field `effects.vdw.cutoff` = -3", "a finite number > 0"],
        names_scene: true,
    },
    Case {
        file: "vdw_cutoff_below_lj_zero",
        fragments: &[
            "field `effects.vdw.cutoff` = 1.2",
            "above the LJ zero-force distance 1.234708 nm",
        ],
        names_scene: true,
    },
    Case {
        file: "crosslinks_without_bonds",
        fragments: &[
            "field `effects.crosslinks` = present",
            "used together with [effects.bonds]",
        ],
        names_scene: true,
    },
    Case {
        file: "crosslinks_contact_distance_zero",
        fragments: &[
            "field `effects.crosslinks.contact_distance` = 0",
            "a finite number > 0",
        ],
        names_scene: true,
    },
    Case {
        file: "crosslinks_fraction_above_one",
        fragments: &["field `effects.crosslinks.fraction` = 1.5", "in [0, 1]"],
        names_scene: true,
    },
    Case {
        file: "crosslinks_mean_negative",
        fragments: &[
            "field `effects.crosslinks.critical_strain_mean` = -0.3",
            "a finite number > 0",
        ],
        names_scene: true,
    },
    Case {
        file: "crosslinks_sd_negative",
        fragments: &[
            "field `effects.crosslinks.critical_strain_sd` = -0.1",
            "a finite number >= 0",
        ],
        names_scene: true,
    },
    Case {
        file: "loading_grip_width_zero",
        fragments: &["field `loading.grip_width` = 0", "a finite number > 0"],
        names_scene: true,
    },
    Case {
        file: "loading_velocity_negative",
        fragments: &["field `loading.velocity` = -1", "a finite number >= 0"],
        names_scene: true,
    },
    Case {
        file: "run_duration_zero",
        fragments: &["field `run.duration` = 0", "a finite number > 0"],
        names_scene: true,
    },
    Case {
        file: "run_dt_negative",
        fragments: &["field `run.dt` = -0.001", "a finite number > 0"],
        names_scene: true,
    },
    Case {
        file: "run_dt_above_duration",
        fragments: &["field `run.dt` = 0.02", "at most `run.duration`"],
        names_scene: true,
    },
    Case {
        file: "run_dt_fraction_above_one",
        fragments: &["field `run.dt_fraction` = 1.5", "in (0, 1]"],
        names_scene: true,
    },
    Case {
        file: "run_vdw_every_zero",
        fragments: &["field `run.vdw_every` = 0", "1 to 8 steps"],
        names_scene: true,
    },
    Case {
        file: "run_vdw_every_above_eight",
        fragments: &["field `run.vdw_every` = 9", "1 to 8 steps"],
        names_scene: true,
    },
    Case {
        file: "run_vdw_every_spectral",
        fragments: &[
            "field `run.vdw_every` = 2",
            "1 with `run.step_bound = \"spectral\"`",
        ],
        names_scene: true,
    },
    Case {
        file: "run_vdw_every_without_vdw",
        fragments: &[
            "field `run.vdw_every` = 2",
            "1 in a scene without `[effects.vdw]`",
        ],
        names_scene: true,
    },
    Case {
        file: "relax_step_factor_zero",
        fragments: &["field `relax.step_factor` = 0", "in (0, 10]"],
        names_scene: true,
    },
    Case {
        file: "relax_step_factor_above_ten",
        fragments: &["field `relax.step_factor` = 12", "in (0, 10]"],
        names_scene: true,
    },
    Case {
        file: "output_history_every_zero",
        fragments: &["field `output.history_every` = 0", "a finite number > 0"],
        names_scene: true,
    },
    Case {
        file: "output_vtk_every_negative",
        fragments: &["field `output.vtk_every` = -1", "a finite number >= 0"],
        names_scene: true,
    },
    Case {
        file: "output_checkpoint_every_negative",
        fragments: &[
            "field `output.checkpoint_every` = -1",
            "a finite number >= 0",
        ],
        names_scene: true,
    },
    Case {
        file: "output_vtk_times_beyond_duration",
        fragments: &["field `output.vtk_times[1]` = 5", "in [0, 0.01]"],
        names_scene: true,
    },
    Case {
        file: "output_lammps_dump_path",
        fragments: &[
            "field `output.lammps_dump` = \"../traj.lammpstrj\"",
            "a file name inside the output folder (no `/`)",
        ],
        names_scene: true,
    },
    Case {
        file: "output_lammps_dump_reserved",
        fragments: &[
            "field `output.lammps_dump` = \"history.csv\"",
            "other than history.csv, summary.json, run.pvd, checkpoint.bin, last_good.vtp, relax.csv, vtk",
        ],
        names_scene: true,
    },
    Case {
        file: "wrong_type_string_for_number",
        fragments: &[
            "line 4, column 11",
            "invalid type: string \"1.0\", expected f64",
        ],
        names_scene: true,
    },
    Case {
        file: "wrong_type_number_for_table",
        fragments: &[
            "line 3",
            "invalid type: integer `3`, expected struct Material",
        ],
        names_scene: true,
    },
    Case {
        file: "duplicate_key",
        fragments: &[
            "line 8",
            "duplicate key `youngs_modulus` in table `material`",
        ],
        names_scene: true,
    },
    Case {
        file: "duplicate_section",
        fragments: &["line 8", "duplicate key `material` in document root"],
        names_scene: true,
    },
    Case {
        file: "toml_syntax_error",
        fragments: &[
            "TOML parse error at line 6",
            "invalid array",
            "expected `]`",
        ],
        names_scene: true,
    },
    Case {
        file: "missing_version",
        fragments: &["missing field `version`"],
        names_scene: true,
    },
    Case {
        file: "missing_network",
        fragments: &["missing field `network`"],
        names_scene: true,
    },
    Case {
        file: "two_networks",
        fragments: &["line 3", "wanted exactly 1 element, more than 1 element"],
        names_scene: true,
    },
    Case {
        file: "empty_file",
        fragments: &["missing field `version`"],
        names_scene: true,
    },
    Case {
        file: "negative_seed",
        fragments: &[
            "line 3, column 8",
            "invalid value: integer `-1`, expected u64",
        ],
        names_scene: true,
    },
    Case {
        file: "material_youngs_in_pa",
        fragments: &[
            "field `material.youngs_modulus` = 1.5e9",
            "in [0.001, 1e7] MPa",
            "1.5e9 looks like Pa (1.5e9 Pa = 1500 MPa): the unit is MPa",
            "`allow_implausible = true`",
        ],
        names_scene: true,
    },
    Case {
        file: "material_diameter_in_metres",
        fragments: &[
            "field `material.diameter` = 1.2e-9",
            "looks like m (1.2e-9 m = 1.2 nm): the unit is nm",
        ],
        names_scene: true,
    },
    Case {
        file: "generate_spacing_in_metres",
        fragments: &[
            "field `network.generate.spacing` = 1e-9",
            "looks like m (1e-9 m = 1 nm): the unit is nm",
        ],
        names_scene: true,
    },
    Case {
        file: "table_in_metres",
        fragments: &[
            "field `network.table.spacing` = absent, so the nodes' mean segment 1.05e-9 nm",
            "looks like m",
            "or the coordinates are not in nm",
        ],
        names_scene: true,
    },
    Case {
        file: "table_segment_beyond_horizon",
        fragments: &[
            "fibre 0 has a segment of 4.5 nm between its nodes 1 and 2",
            "at [1, 0, 0] and 2 at [5.5, 0, 0]",
            "`material.horizon` = 3 nm",
        ],
        names_scene: true,
    },
    Case {
        file: "loading_grips_meet",
        fragments: &[
            "field `loading.grip_width` = 10",
            "less than half the network's extent along x (20 nm, so < 10 nm)",
        ],
        names_scene: true,
    },
];

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn corpus_and_table_agree() {
    let files: Vec<&str> = CASES.iter().map(|c| c.file).collect();
    assert_corpus_matches(&root().join("tests/bad"), ".toml", &files);
}

#[test]
fn every_bad_scene_is_refused_with_a_useful_message_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for c in CASES {
        let scene = format!("tests/bad/{}.toml", c.file);
        let out_dir = tmp.path().join(c.file);
        let out = perinet(
            root(),
            &["run", &scene, "--out", out_dir.to_str().unwrap(), "--quiet"],
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        let mut problems = Vec::new();
        if out.status.code() != Some(2) {
            problems.push(format!("exit code {:?}", out.status.code()));
        }
        if !stderr.starts_with("error: ") {
            problems.push("stderr does not start with `error: `".into());
        }
        if c.names_scene && !stderr.contains(&scene) {
            problems.push(format!("does not name {scene}"));
        }
        for frag in c.fragments {
            if !stderr.contains(frag) {
                problems.push(format!("missing {frag:?}"));
            }
        }
        if out_dir.exists() {
            problems.push("the --out folder was created".into());
        }
        if !problems.is_empty() {
            failures.push(format!("{}: {}\n{stderr}", c.file, problems.join("; ")));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The same over-large step runs when the scene says so, with a warning; the run then fails
/// its step check, keeps its outputs and exits with status 3.
#[test]
fn unstable_dt_runs_with_a_warning_when_allowed() {
    let tmp = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join("tests/bad/dt_above_bound.toml")).unwrap();
    assert!(
        text.trim_end().ends_with("dt = 0.5"),
        "[run] must be the last section"
    );
    let scene = tmp.path().join("allowed.toml");
    std::fs::write(&scene, format!("{text}allow_unstable_dt = true\n")).unwrap();
    let out = perinet(
        tmp.path(),
        &["run", "allowed.toml", "--out", "out", "--quiet"],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(
        stderr.contains("warning: time step 0.5 ns is above the stable bound"),
        "{stderr}"
    );
    assert!(
        stderr.contains("error: the run failed its checks (the time step was above a stable bound"),
        "{stderr}"
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(tmp.path().join("out/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["dt_ns"], 0.5);
    assert_eq!(summary["steps"], 2);
}
