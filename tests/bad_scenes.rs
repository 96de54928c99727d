//! A corpus of bad scenes (tests/bad/, see its README): each must be refused by `perinet run`
//! with exit code 2, a message naming the file, the field and the allowed values, and
//! nothing written to the `--out` folder.

mod common;

use common::*;
use std::collections::BTreeSet;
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
];

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn corpus_and_table_agree() {
    let on_disk: BTreeSet<String> = std::fs::read_dir(root().join("tests/bad"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter_map(|n| n.strip_suffix(".toml").map(str::to_string))
        .collect();
    let listed: BTreeSet<String> = CASES.iter().map(|c| c.file.to_string()).collect();
    assert_eq!(on_disk, listed);
    let readme = std::fs::read_to_string(root().join("tests/bad/README.md")).unwrap();
    for c in CASES {
        assert!(
            readme.contains(&format!("| {} |", c.file)),
            "{} not in README",
            c.file
        );
    }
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

/// The same over-large step runs when the scene says so, with a warning.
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
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("warning: time step 0.5 ns is above the stable bound"),
        "{stderr}"
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(tmp.path().join("out/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["dt_ns"], 0.5);
    assert_eq!(summary["steps"], 2);
}
