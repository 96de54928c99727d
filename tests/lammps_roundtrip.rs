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
        assert_eq!(
            a.mass, b.mass,
            "{case}: node masses (from the file's Masses)"
        );
        // What the import does not use is named by `check` (the exported velocities here).
        let probe = perinet::report::CheckOptions { probe_steps: 0 };
        let notes = perinet::report::check(&back, &probe).unwrap().derived.notes;
        assert!(
            notes.iter().any(|n| n.contains("`Velocities`")),
            "{case}: {notes:?}"
        );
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
fn contact_is_exported_as_bond_tables() {
    let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("validation/cases/i_contact.toml");
    let ls = LoadedScene::from_file(&src).unwrap();
    let (ok, warnings) = lammps::compatible_scene(&ls);
    assert!(ok.scene.effects.contact.is_some() && warnings.is_empty());
    let m = Model::build(&ok).unwrap();
    let e = lammps::export(&ok, &m, &ExportOptions::default()).unwrap();
    assert!(
        e.deck.contains("bond_style      table linear"),
        "{}",
        e.deck
    );
    let tables = e.stats.stat("bond tables");
    assert!(tables > 0 && e.files.len() == tables);
    // every table holds the onset and r0 as points, and its lines are N long
    let (name, text) = &e.files[0];
    assert!(name.starts_with("bond_tables/") && text.contains("\nN 1001 EQ "));
    // The data file keeps the harmonic coefficients; the deck swaps in the tables after
    // read_data, and a scene reading the file's bonds adds the same contact branch.
    assert!(e.data.contains("Bond Coeffs # harmonic"));
    let (read, swap) = (
        e.deck.find("read_data").unwrap(),
        e.deck.find("bond_style      table").unwrap(),
    );
    assert!(read < swap && e.deck.find("bond_style      harmonic").unwrap() < read);
}

/// Binned types: fewer, every coefficient within the tolerance, and the scene the export writes
/// reads the binned bonds back (`bonds = "file"`), so perinet runs exactly the binned deck.
#[test]
fn binned_types_are_within_tolerance_and_read_back() {
    use perinet::effects::interchange::bonds::{assign_types, binned_laws, exact_laws};
    let dir = tempfile::tempdir().unwrap();
    let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("validation/cases/d_breakage.toml");
    let ls = LoadedScene::from_file(&src).unwrap();
    let m = Model::build(&ls).unwrap();
    let b = m.get::<Bonds>().unwrap();
    let tol = 1e-2;
    let exact = exact_laws(b, &m.topo);
    let binned = binned_laws(b, &m.topo, &m.ctx(), ls.material.bond_length_floor, tol);
    for (e, n) in exact.iter().zip(&binned) {
        assert!((e.k - n.k).abs() <= tol * e.k * (1.0 + 1e-12));
        assert!((e.r0 - n.r0).abs() <= tol * e.r0 * (1.0 + 1e-12));
    }
    let (te, tb) = (
        assign_types(&exact, &m.topo).types.len(),
        assign_types(&binned, &m.topo).types.len(),
    );
    assert!(tb < te / 2, "{tb} binned types of {te}");
    let opts = ExportOptions {
        deck: DeckKind::Run,
        bin_tolerance: Some(tol),
        ..Default::default()
    };
    let e = lammps::export(&ls, &m, &opts).unwrap();
    assert_eq!(e.stats.stat("bond types"), tb);
    assert!(e
        .notes
        .iter()
        .any(|n| n.contains("binned at relative tolerance")));
    e.write(dir.path()).unwrap();
    assert!(e.scene.contains("bonds = \"file\""), "{}", e.scene);
    let back = LoadedScene::from_file(&dir.path().join(lammps::SCENE_FILE)).unwrap();
    let r = Model::build(&back).unwrap();
    let rb = r.get::<Bonds>().unwrap();
    assert_eq!(r.topo.pairs, m.topo.pairs);
    for (k, law) in binned.iter().enumerate() {
        assert_eq!(rb.stiffness(k), 2.0 * law.k, "bond {k}: k = 2K of its type");
        assert_eq!(r.topo.r0[k], law.r0);
        assert_eq!(
            r.topo.r0[k] + rb.critical_stretch(&r.topo, k),
            law.rmax.unwrap(),
            "bond {k}: the deck's critical length"
        );
    }
    // With the contact branch too (tables in the deck, harmonic coefficients in the file).
    let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("validation/cases/i_contact.toml");
    let lc = LoadedScene::from_file(&src).unwrap();
    let mc = Model::build(&lc).unwrap();
    let out = dir.path().join("contact");
    lammps::export(&lc, &mc, &opts)
        .unwrap()
        .write(&out)
        .unwrap();
    let back = LoadedScene::from_file(&out.join(lammps::SCENE_FILE)).unwrap();
    let rc = Model::build(&back).unwrap();
    assert_eq!(rc.topo.len(), mc.topo.len());
    assert!(rc.get::<Bonds>().unwrap().contact().is_some());
    // A bad tolerance is refused with the allowed range.
    let bad = ExportOptions {
        bin_tolerance: Some(0.7),
        ..Default::default()
    };
    let err = lammps::export(&ls, &m, &bad).err().unwrap().to_string();
    assert!(
        err.contains("--bin-tolerance") && err.contains("(0, 0.5)"),
        "{err}"
    );
}

/// A vdW rule a deck cannot carry is replaced by the nearest one it can, with a warning:
/// S2 has vdW with crosslinks and breakage, and `fix bond/break` switches LJ on at a break,
/// not once the pair has separated. Its contact branch is exported (bond tables), not dropped.
#[test]
fn the_lj_rule_for_broken_crosslinks_becomes_exclude_while_bonded() {
    let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/s2_biaxial_vdw.toml");
    let ls = LoadedScene::from_file(&src).unwrap();
    assert!(ls.scene.effects.contact.is_some());
    let (ok, warnings) = lammps::compatible_scene(&ls);
    assert!(ok.scene.effects.contact.is_some());
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].contains("became \"exclude_while_bonded\""),
        "{warnings:?}"
    );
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
        "--bin-tolerance",
        "1e-3",
        "--bond-table-points",
        "501",
        "--pair-table-points",
        "20001",
    ]);
    assert!(cli.is_ok(), "{:?}", cli.err());
}
