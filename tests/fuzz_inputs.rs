//! Property tests (proptest) over the two readers of user input: the scene parser
//! (`LoadedScene::from_str`, then `Model::build` on what validates and is small) and the
//! node-table reader (`io::table::parse`). On arbitrary text and on mutated real inputs —
//! a line deleted or duplicated, a number replaced by any f64 (NaN, ±inf, negative, huge,
//! subnormal), a key renamed — they must never panic, and every error must name the file.
//!
//! Case counts are modest (a few hundred per property) so the file runs in seconds.

mod common;

use perinet::model::Model;
use perinet::scene::{LoadedScene, NetworkSource, Scene};
use proptest::prelude::*;
use proptest::sample::Index;
use std::path::Path;

const SCENE: &str = "fuzz/scene.toml";
const TABLE: &str = "fuzz/nodes.csv";

/// Scenes to mutate: the real paper scene and small ones the tests use.
fn bases() -> Vec<String> {
    vec![
        perinet::scene::DEFAULT_SCENE.to_string(),
        common::small_network(
            1,
            "[effects.bonds]\n[effects.breakage]\n[effects.contact]\n[effects.crosslinks]\nfraction = 0.5\ncritical_strain_sd = 0.03\n[effects.vdw]\n[loading]\nmode = \"biaxial\"\ngrip_width = 5.0\n[run]\nduration = 1.0\n[output]\nvtk_times = [0.5]\n",
        ),
        common::straight(
            1.0,
            &[
                ([0.0, 0.0, 0.0], [20.0, 0.0, 0.0], 0.0),
                ([0.0, -5.0, 1.0], [0.0, 5.0, 1.0], 0.5),
            ],
            "[material]\nhorizon = 3.0\nbond_length_floor = 0.5\n[effects.bonds]\n[effects.vdw]\ncutoff = 3.0\ncore_radius = 1.0\n[loading]\nmode = \"uniaxial\"\ngrip_width = 2.0\nvelocity = 3.0\n[run]\nduration = 2.0\ndt_fraction = 0.5\n",
        ),
    ]
}

/// An f64 as TOML writes it.
fn toml_f64(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{v:?}")
    }
}

/// Replaces the first number after `=` (or the first number at all) in `line` by `new`.
fn replace_number(line: &str, new: &str) -> Option<String> {
    let start = line.find('=').map_or(0, |i| i + 1);
    let b = line.as_bytes();
    let is_num = |c: u8| c.is_ascii_digit() || b".eE+-".contains(&c);
    let mut i = start;
    while i < b.len() {
        if b[i].is_ascii_digit() || (b[i] == b'-' && i + 1 < b.len() && b[i + 1].is_ascii_digit()) {
            let mut j = i;
            while j < b.len() && is_num(b[j]) {
                j += 1;
            }
            return Some(format!("{}{new}{}", &line[..i], &line[j..]));
        }
        i += 1;
    }
    None
}

#[derive(Debug, Clone)]
enum Mutation {
    DeleteLine(Index),
    DuplicateLine(Index),
    Number(Index, f64),
    Integer(Index, i64),
    RenameKey(Index, String),
    Insert(Index, String),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<Index>().prop_map(Mutation::DeleteLine),
        any::<Index>().prop_map(Mutation::DuplicateLine),
        (any::<Index>(), any::<f64>()).prop_map(|(i, v)| Mutation::Number(i, v)),
        (any::<Index>(), prop_oneof![any::<i64>(), -3i64..3])
            .prop_map(|(i, v)| Mutation::Integer(i, v)),
        (any::<Index>(), "[a-z_]{1,16}").prop_map(|(i, k)| Mutation::RenameKey(i, k)),
        (any::<Index>(), "[ -~]{0,30}").prop_map(|(i, s)| Mutation::Insert(i, s)),
    ]
}

fn mutate(text: &str, muts: &[Mutation]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for m in muts {
        if lines.is_empty() {
            break;
        }
        match m {
            Mutation::DeleteLine(i) => {
                lines.remove(i.index(lines.len()));
            }
            Mutation::DuplicateLine(i) => {
                let k = i.index(lines.len());
                lines.insert(k, lines[k].clone());
            }
            Mutation::Number(i, v) => {
                let k = i.index(lines.len());
                if let Some(l) = replace_number(&lines[k], &toml_f64(*v)) {
                    lines[k] = l;
                }
            }
            Mutation::Integer(i, v) => {
                let k = i.index(lines.len());
                if let Some(l) = replace_number(&lines[k], &v.to_string()) {
                    lines[k] = l;
                }
            }
            Mutation::RenameKey(i, key) => {
                let k = i.index(lines.len());
                if let Some(eq) = lines[k].find('=') {
                    lines[k] = format!("{key} {}", &lines[k][eq..]);
                }
            }
            Mutation::Insert(i, s) => {
                let k = i.index(lines.len() + 1);
                lines.insert(k, s.clone());
            }
        }
    }
    lines.join("\n") + "\n"
}

/// Whether building the model is cheap enough for a property test: at most a few thousand
/// nodes, a horizon of at most 10 spacings, a short vdW reach and crossover distance.
fn small(s: &Scene) -> bool {
    let (nodes, spacing) = match &s.network {
        NetworkSource::Generate(g) => {
            let extent = (0..3)
                .map(|k| g.box_max[k] - g.box_min[k])
                .fold(0.0, f64::max);
            // A fibre crosses the box in about extent/spacing steps only while its walk is
            // nearly straight; with a large γ it wanders until n_max (a γ = 2 walk in a 40 nm
            // box makes 2,000-node fibres), so such a walk counts at n_max nodes.
            let gamma = g
                .families
                .iter()
                .filter_map(|f| f.gamma)
                .fold(g.gamma, f64::max);
            let walk = if gamma <= 0.5 {
                extent / g.spacing + 2.0
            } else {
                f64::INFINITY
            };
            let per = (g.n_max as f64).min(walk);
            let count: f64 = g.families.iter().map(|f| f.count as f64).sum();
            (count * per, g.spacing)
        }
        NetworkSource::Straight(st) => {
            let n: f64 = st
                .fibres
                .iter()
                .map(|f| {
                    let l: f64 = (0..3).map(|k| (f.end[k] - f.start[k]).powi(2)).sum();
                    l.sqrt() / st.spacing + 2.0
                })
                .sum();
            (n, st.spacing)
        }
        _ => (0.0, 1.0),
    };
    let vdw_ok = s
        .effects
        .vdw
        .as_ref()
        .is_none_or(|v| v.cutoff + v.skin <= 6.0);
    let xl_ok = s
        .effects
        .crosslinks
        .as_ref()
        .is_none_or(|x| x.contact_distance <= 5.0);
    nodes <= 3000.0 && s.material.horizon / spacing <= 10.0 && vdw_ok && xl_ok
}

fn check_scene_text(text: &str) -> Result<(), TestCaseError> {
    match LoadedScene::from_str(text, Path::new(SCENE)) {
        Err(e) => {
            let msg = e.to_string();
            prop_assert!(msg.contains(SCENE), "error does not name the file: {msg}");
        }
        Ok(ls) => {
            if small(&ls.scene) {
                if let Err(e) = Model::build(&ls) {
                    let msg = e.to_string();
                    prop_assert!(
                        msg.contains(SCENE),
                        "build error does not name the file: {msg}"
                    );
                }
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn scene_parser_survives_arbitrary_text(text in "\\PC{0,300}") {
        check_scene_text(&text)?;
    }

    #[test]
    fn scene_parser_survives_toml_like_text(
        lines in prop::collection::vec(
            prop_oneof![
                "\\[[a-z_.]{1,24}\\]",
                "[a-z_]{1,16} = -?[0-9.e+-]{1,10}",
                "[a-z_]{1,16} = \"[ -~]{0,10}\"",
                "[a-z_]{1,16} = \\[[0-9., ]{0,20}\\]",
                Just("version = 1".to_string()),
            ],
            0..20,
        )
    ) {
        check_scene_text(&lines.join("\n"))?;
    }

    #[test]
    fn mutated_real_scenes_are_parsed_built_or_refused_naming_the_file(
        base in 0usize..3,
        muts in prop::collection::vec(mutation(), 1..4),
    ) {
        let text = mutate(&bases()[base], &muts);
        check_scene_text(&text)?;
    }
}

// ---------------------------------------------------------------------------------------
// Node tables

const VALID_TABLE: &str = "fibre,x,y,z\n0,0,0,0\n0,1,0,0\n0,2,0.1,0\n0,3,0,0\n1,1.5,-1,0.5\n1,1.5,0,0.5\n1,1.5,1,0.5\n2,5,5,5\n";

fn check_table(text: &str) -> Result<(), TestCaseError> {
    match perinet::network::table::parse(text, Path::new(TABLE), None) {
        Err(e) => {
            let msg = e.to_string();
            prop_assert!(msg.contains(TABLE), "error does not name the file: {msg}");
        }
        Ok(net) => {
            prop_assert!(net.nodes() > 0);
            prop_assert!(net.x0.iter().all(|p| p.iter().all(|c| c.is_finite())));
            prop_assert!(
                net.spacing.is_finite() && net.spacing > 0.0,
                "spacing {}",
                net.spacing
            );
        }
    }
    Ok(())
}

#[derive(Debug, Clone)]
enum TableMutation {
    DeleteLine(Index),
    DuplicateLine(Index),
    SwapLines(Index, Index),
    Field(Index, Index, String),
}

fn table_mutation() -> impl Strategy<Value = TableMutation> {
    let field = prop_oneof![
        any::<f64>().prop_map(|v| format!("{v}")),
        any::<f64>().prop_map(|v| format!("{v:e}")),
        any::<i64>().prop_map(|v| v.to_string()),
        Just("NaN".to_string()),
        Just("-inf".to_string()),
        Just(String::new()),
        "[ -~]{0,8}",
    ];
    prop_oneof![
        any::<Index>().prop_map(TableMutation::DeleteLine),
        any::<Index>().prop_map(TableMutation::DuplicateLine),
        (any::<Index>(), any::<Index>()).prop_map(|(a, b)| TableMutation::SwapLines(a, b)),
        (any::<Index>(), any::<Index>(), field).prop_map(|(l, f, s)| TableMutation::Field(l, f, s)),
    ]
}

fn mutate_table(muts: &[TableMutation]) -> String {
    let mut lines: Vec<String> = VALID_TABLE.lines().map(str::to_string).collect();
    for m in muts {
        if lines.is_empty() {
            break;
        }
        let n = lines.len();
        match m {
            TableMutation::DeleteLine(i) => {
                lines.remove(i.index(n));
            }
            TableMutation::DuplicateLine(i) => {
                let k = i.index(n);
                lines.insert(k, lines[k].clone());
            }
            TableMutation::SwapLines(a, b) => lines.swap(a.index(n), b.index(n)),
            TableMutation::Field(l, f, s) => {
                let k = l.index(n);
                let mut fields: Vec<String> = lines[k].split(',').map(str::to_string).collect();
                let j = f.index(fields.len());
                fields[j] = s.clone();
                lines[k] = fields.join(",");
            }
        }
    }
    lines.join("\n") + "\n"
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn table_reader_survives_arbitrary_text(text in "\\PC{0,300}") {
        check_table(&text)?;
    }

    #[test]
    fn table_reader_survives_csv_like_text(text in "(fibre,x,y,z\n)?([0-9eE.,+\\-a-z ]{0,20}\n){0,12}") {
        check_table(&text)?;
    }

    #[test]
    fn mutated_valid_tables_are_read_or_refused_naming_the_file(
        muts in prop::collection::vec(table_mutation(), 1..4),
    ) {
        check_table(&mutate_table(&muts))?;
    }
}

/// The mutator really produces the hard values: a NaN, an infinity and a huge number each
/// reach the scene parser and are refused by name.
#[test]
fn mutator_reaches_the_range_checks() {
    let base = &bases()[2];
    let line = base.lines().position(|l| l.starts_with("horizon")).unwrap();
    let n = base.lines().count();
    for (v, shown) in [
        (f64::NAN, "NaN"),
        (f64::INFINITY, "inf"),
        (-1e300, "-1000000"),
    ] {
        let mut lines: Vec<String> = base.lines().map(str::to_string).collect();
        lines[line] = replace_number(&lines[line], &toml_f64(v)).unwrap();
        assert_eq!(lines.len(), n);
        let e = LoadedScene::from_str(&lines.join("\n"), Path::new(SCENE)).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("field `material.horizon` = ") && msg.contains(shown),
            "{msg}"
        );
    }
}
