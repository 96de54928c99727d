//! A corpus of bad node tables (tests/bad_tables/, see its README): each, read through a
//! `[network.table]` scene by `perinet run`, must be refused with exit code 2, a message
//! naming the table file, the line and what is wrong, and nothing written.

mod common;

use common::*;
use std::path::Path;

struct Case {
    file: &'static str,
    fragments: &'static [&'static str],
}

const CASES: &[Case] = &[
    Case {
        file: "wrong_header",
        fragments: &["line 1", "header is `id,x,y,z`; expected `fibre,x,y,z`"],
    },
    Case {
        file: "header_missing_column",
        fragments: &["line 1", "header is `fibre,x,y`; expected `fibre,x,y,z`"],
    },
    Case {
        file: "wrong_field_count",
        fragments: &["line 3", "3 fields; expected 4 (fibre,x,y,z)"],
    },
    Case {
        file: "trailing_comma",
        fragments: &["line 3", "5 fields; expected 4 (fibre,x,y,z)"],
    },
    Case {
        file: "not_a_number",
        fragments: &["line 3", "x = `zz` is not a number"],
    },
    Case {
        file: "fibre_not_an_integer",
        fragments: &["line 3", "fibre `A` is not an integer"],
    },
    Case {
        file: "nan_coordinate",
        fragments: &["line 3", "x = NaN is not finite"],
    },
    Case {
        file: "inf_coordinate",
        fragments: &["line 3", "y = inf is not finite"],
    },
    Case {
        file: "non_contiguous_fibre",
        fragments: &[
            "line 6",
            "fibre 0 appears again after other fibres; its nodes must be consecutive",
        ],
    },
    Case {
        file: "repeated_node",
        fragments: &["line 4", "node repeats the previous node of fibre 0"],
    },
    Case {
        file: "empty_file",
        fragments: &["line 1", "empty file; expected the header `fibre,x,y,z`"],
    },
    Case {
        file: "only_header",
        fragments: &["line 1", "no nodes after the header"],
    },
    Case {
        file: "header_then_blank_lines",
        fragments: &["line 1", "no nodes after the header"],
    },
    Case {
        file: "huge_coordinates",
        fragments: &["the mean segment length is inf nm: coordinates too large to compute with"],
    },
    Case {
        file: "no_segment_no_spacing",
        fragments: &[
            "field `network.table.spacing` = absent",
            "given when no fibre has two nodes",
        ],
    },
];

fn dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_tables")
}

#[test]
fn corpus_and_table_agree() {
    let files: Vec<&str> = CASES.iter().map(|c| c.file).collect();
    assert_corpus_matches(&dir(), ".csv", &files);
}

#[test]
fn every_bad_table_is_refused_naming_file_and_line_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for c in CASES {
        let table = dir().join(format!("{}.csv", c.file));
        let scene = tmp.path().join(format!("{}.toml", c.file));
        std::fs::write(
            &scene,
            format!(
                "version = 1\n[network.table]\npath = {:?}\n[effects.bonds]\n[run]\nduration = 0.01\n",
                table.to_str().unwrap()
            ),
        )
        .unwrap();
        let out_dir = tmp.path().join(format!("out_{}", c.file));
        let out = perinet(
            tmp.path(),
            &[
                "run",
                scene.to_str().unwrap(),
                "--out",
                out_dir.to_str().unwrap(),
                "--quiet",
            ],
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        let mut problems = Vec::new();
        if out.status.code() != Some(2) {
            problems.push(format!("exit code {:?}", out.status.code()));
        }
        if !stderr.starts_with(&format!("error: {}: ", table.display())) {
            problems.push("stderr does not start with `error: <table file>: `".into());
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
