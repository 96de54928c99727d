//! Export then import: the `scene.toml` that `export-lammps` writes reads the network back
//! from `data.perinet` and must rebuild the same model bit for bit (positions, fibres, faces,
//! spacing, bonds, spring constants, critical strains). Needs no LAMMPS.

use perinet::effects::bonds::Bonds;
use perinet::integrate::stable::choose;
use perinet::io::lammps::{self, DeckKind, ExportOptions};
use perinet::model::Model;
use perinet::scene::LoadedScene;
use std::path::PathBuf;

#[test]
fn exported_scene_rebuilds_the_same_model() {
    let dir = tempfile::tempdir().unwrap();
    for case in ["a_bonded", "d_breakage"] {
        let src = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("validation/cases")
            .join(format!("{case}.toml"));
        let (ls, _) = lammps::compatible_scene(&LoadedScene::from_file(&src).unwrap());
        let a = Model::build(&ls).unwrap();
        let out = dir.path().join(case);
        let opts = ExportOptions {
            deck: DeckKind::Run,
            ..Default::default()
        };
        lammps::export(&ls, &a, &opts).unwrap().write(&out).unwrap();
        let back = LoadedScene::from_file(&out.join(lammps::SCENE_FILE)).unwrap();
        let b = Model::build(&back).unwrap();
        assert_eq!(a.net.x0, b.net.x0, "{case}: positions");
        assert_eq!(a.net.fibre, b.net.fibre, "{case}: fibres");
        assert_eq!(a.net.offsets, b.net.offsets);
        assert_eq!(a.net.bounds, b.net.bounds, "{case}: specimen faces");
        assert_eq!(a.net.spacing.to_bits(), b.net.spacing.to_bits());
        assert_eq!(a.topo.pairs, b.topo.pairs, "{case}: bonds");
        assert_eq!(a.topo.crit, b.topo.crit, "{case}: critical strains");
        let (ba, bb) = (a.get::<Bonds>().unwrap(), b.get::<Bonds>().unwrap());
        let k = |m: &Bonds| (0..m.len()).map(|i| m.stiffness(i)).collect::<Vec<f64>>();
        assert_eq!(k(ba), k(bb));
        assert_eq!(
            a.load.velocity, b.load.velocity,
            "{case}: initial velocities"
        );
        let (sa, sb) = (choose(&ls, &a).unwrap(), choose(&back, &b).unwrap());
        assert_eq!(sa.dt.to_bits(), sb.dt.to_bits());
        assert_eq!(sa.steps, sb.steps);
    }
}

#[test]
fn contact_is_refused_unless_dropped() {
    let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/s2_biaxial_vdw.toml");
    let ls = LoadedScene::from_file(&src).unwrap();
    assert!(ls.scene.effects.contact.is_some());
    let (ok, warnings) = lammps::compatible_scene(&ls);
    assert!(ok.scene.effects.contact.is_none());
    // S2 also has vdW with crosslinks and breakage: fix bond/break switches LJ on at a break.
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    assert!(warnings
        .iter()
        .any(|w| w.contains("[effects.contact] dropped")));
    assert!(warnings
        .iter()
        .any(|w| w.contains("became \"exclude_while_bonded\"")));
    assert_eq!(
        ok.scene.effects.vdw.as_ref().unwrap().bonded_pairs,
        perinet::scene::BondedPairs::ExcludeWhileBonded
    );
}

#[test]
fn breakage_beyond_the_fix_limit_is_refused_with_the_reason() {
    let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("validation/cases/d_breakage.toml");
    let ls = LoadedScene::from_file(&src).unwrap();
    let m = Model::build(&ls).unwrap();
    let opts = ExportOptions {
        deck: DeckKind::Run,
        max_break_types: 10,
        ..Default::default()
    };
    let e = lammps::export(&ls, &m, &opts)
        .err()
        .expect("refused")
        .to_string();
    assert!(
        e.contains("fix bond/break") && e.contains("--drop breakage"),
        "{e}"
    );
}

#[test]
fn cli_declares_export_lammps() {
    use clap::CommandFactory;
    perinet::cli::Cli::command().debug_assert();
    let cli = <perinet::cli::Cli as clap::Parser>::try_parse_from([
        "perinet",
        "export-lammps",
        "s.toml",
        "--out",
        "d",
        "--deck",
        "run",
        "--strain",
        "0.01,0",
        "--drop",
        "breakage,contact",
    ]);
    assert!(cli.is_ok(), "{:?}", cli.err());
}
