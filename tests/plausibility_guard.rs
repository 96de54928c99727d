//! The guard against quantities given in the wrong unit (issue 13): an E, a diameter, a
//! spacing or a horizon orders of magnitude outside any fibre is refused, naming the likely
//! slip; `allow_implausible = true` accepts it on purpose. The refusals themselves are cases
//! of the bad-scene corpus (tests/bad/README.md); this file checks the switch, the slip named
//! and that every real scene passes.

mod common;

use perinet::scene::LoadedScene;
use std::path::Path;

fn fibre(material: &str, top: &str) -> String {
    format!(
        "version = 1\n{top}\n[network.straight]\nspacing = 1.0\nfibres = [ {{ start = [0.0, 0.0, 0.0], end = [10.0, 0.0, 0.0] }} ]\n[material]\n{material}\n[effects.bonds]\n"
    )
}

fn refusal(text: &str) -> String {
    LoadedScene::from_str(text, Path::new("s.toml"))
        .expect_err("refused")
        .to_string()
}

#[test]
fn the_likely_unit_slip_is_named() {
    for (material, slip) in [
        (
            "youngs_modulus = 1.5e9",
            "looks like Pa (1.5e9 Pa = 1500 MPa)",
        ),
        ("youngs_modulus = 2e7", "looks like Pa (2e7 Pa = 20 MPa)"),
        ("diameter = 1.2e-9", "looks like m (1.2e-9 m = 1.2 nm)"),
        ("diameter = 0.0012", "looks like µm (0.0012 µm = 1.2 nm)"),
        ("diameter = 1.2e-6", "looks like mm (1.2e-6 mm = 1.2 nm)"),
        ("horizon = 3e-9", "looks like m (3e-9 m = 3 nm)"),
    ] {
        let e = refusal(&fibre(material, ""));
        assert!(e.contains(slip), "{material}: {e}");
        assert!(e.contains("allow_implausible = true"), "{e}");
    }
    // Out of range with no slip that lands in it: the range alone.
    let e = refusal(&fibre("youngs_modulus = 1e30", ""));
    assert!(
        e.contains("in [0.001, 1e7] MPa, the range of any fibre;"),
        "{e}"
    );
    assert!(!e.contains("looks like"), "{e}");
}

#[test]
fn allow_implausible_accepts_it_on_purpose() {
    for material in [
        "youngs_modulus = 1.5e9",
        "diameter = 1.2e-9",
        "horizon = 3e5",
    ] {
        let text = fibre(material, "allow_implausible = true");
        let ls = LoadedScene::from_str(&text, Path::new("s.toml"))
            .unwrap_or_else(|e| panic!("{material}: {e}"));
        assert!(ls.scene.allow_implausible);
    }
    // Without the switch the scene serialises as before (the checkpoint digest is unchanged).
    let ls = LoadedScene::from_str(&fibre("", ""), Path::new("s.toml")).unwrap();
    let json = serde_json::to_string(&ls.scene).unwrap();
    assert!(!json.contains("allow_implausible"), "{json}");
}

#[test]
fn every_scene_in_the_repository_is_plausible() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            LoadedScene::from_file(&p).unwrap_or_else(|e| panic!("{e}"));
            n += 1;
        }
    }
    assert!(n >= 8, "{n} scenes");
}
