//! The base scenes of the studies (the files under `scenes/`, embedded so that
//! `perinet-study` works from any folder), the overrides that make scene families from them
//! (seed, cut size, vdW strength, crosslink map and spread, the relaxation stage, the reduced
//! `--quick` versions).

use perinet::scene::{LoadedScene, NetworkSource, Scene};
use perinet::{Error, Result};
use std::path::Path;

macro_rules! base_scene {
    ($name:ident, $file:literal) => {
        pub const $name: (&str, &str) = ($file, include_str!(concat!("../../", $file)));
    };
}
base_scene!(S1, "scenes/s1_vdw_convergence.toml");
base_scene!(S2, "scenes/s2_biaxial_vdw.toml");
base_scene!(S4, "scenes/s4_biaxial_novdw.toml");
base_scene!(S5_VDW, "scenes/s5_uniaxial_vdw.toml");
base_scene!(S5_NOVDW, "scenes/s5_uniaxial_novdw.toml");
base_scene!(S6_A, "scenes/s6_case_a.toml");
base_scene!(S6_B, "scenes/s6_case_b.toml");
base_scene!(S6_C, "scenes/s6_case_c.toml");

/// Grip width of the paper's runs (nm): strain = 2 v0 t / (2 l − 2 w).
const GRIP: f64 = 30.0;
/// Half-width of the paper's RVE (nm).
pub const PAPER_L: f64 = crate::paper::RVE_L;
/// Half-width of the reduced networks of `--quick` and the tests (nm).
pub const QUICK_L: f64 = 80.0;

/// Parses an embedded base scene.
pub fn base(which: (&str, &str)) -> Scene {
    LoadedScene::from_str(which.1, Path::new(which.0))
        .unwrap_or_else(|e| panic!("built-in scene {} is invalid: {e}", which.0))
        .scene
}

pub fn to_toml(scene: &Scene) -> Result<String> {
    toml::to_string(scene).map_err(|e| Error::Other(format!("scene does not serialise: {e}")))
}

/// Effective length 2l − 2w between the grips (nm).
pub fn effective_length(l: f64) -> f64 {
    2.0 * l - 2.0 * GRIP
}

/// Cuts the network to [-l, l]² and scales every time of the scene (duration, snapshots)
/// by the ratio of effective lengths, so that the same times mean the same strains at the
/// same grip speed as in the paper's l = 200 runs (the strain rate is higher by that ratio).
pub fn resize(scene: &mut Scene, l: f64) {
    let NetworkSource::Generate(g) = &mut scene.network else {
        return;
    };
    let from = effective_length(g.cut_half_width.unwrap_or(PAPER_L));
    g.cut_half_width = Some(l);
    let k = effective_length(l) / from;
    scene.run.duration *= k;
    for t in scene.output.vtk_times.iter_mut() {
        *t *= k;
    }
}

/// The time scale of a resized scene relative to the paper's l = 200 run.
pub fn time_scale(l: f64) -> f64 {
    effective_length(l) / effective_length(PAPER_L)
}

/// vdW strength multiplier; None removes the effect.
pub fn set_vdw_strength(scene: &mut Scene, strength: Option<f64>) {
    match strength {
        None => scene.effects.vdw = None,
        Some(s) => {
            let v = scene.effects.vdw.get_or_insert_with(Default::default);
            v.strength = s;
        }
    }
}

/// Crosslinks: bonded fraction and the standard deviation of their critical strain as a
/// multiple of the fibre critical strain (the paper's "0.1" and "0.9").
pub fn set_crosslinks(scene: &mut Scene, fraction: f64, sd_rel: f64) {
    let sc = scene
        .effects
        .breakage
        .as_ref()
        .map_or(0.30, |b| b.critical_strain);
    let x = scene
        .effects
        .crosslinks
        .get_or_insert_with(Default::default);
    x.fraction = fraction;
    x.critical_strain_sd = sd_rel * sc;
}

pub use perinet::integrate::relax::Relax;

/// The relaxation of the map's relaxed runs: the engine's `[relax]` with its defaults (FIRE,
/// grips held, to its force tolerance).
pub fn relax() -> Relax {
    Relax::default()
}

/// `scene` with the relaxation stage `relax` before its loading (None: none).
pub fn with_relax(mut scene: Scene, relax: Option<&Relax>) -> Scene {
    scene.relax = relax.cloned();
    scene
}

/// The key of two runs that compute the same thing: the scene file without its title.
pub fn key(scene: &Scene) -> Result<String> {
    let mut s = scene.clone();
    s.title.clear();
    to_toml(&s)
}

/// The scene as the engine loads it (validated); `name` labels it in errors.
pub fn load(scene: &Scene, name: &str) -> Result<LoadedScene> {
    LoadedScene::from_str(&to_toml(scene)?, Path::new(name))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base_scenes_parse_and_round_trip() {
        for s in [S1, S2, S4, S5_VDW, S5_NOVDW, S6_A, S6_B, S6_C] {
            let sc = base(s);
            let again = load(&sc, s.0).expect("round trip");
            assert_eq!(to_toml(&again.scene).unwrap(), to_toml(&sc).unwrap());
        }
    }

    #[test]
    fn resize_keeps_strain_at_time() {
        let mut s = base(S5_VDW);
        resize(&mut s, 80.0);
        // 30 ns at l = 200 is 52.9 % strain; the resized duration reaches the same strain.
        let strain = 2.0 * 3.0 * s.run.duration / effective_length(80.0);
        assert!((strain - 2.0 * 3.0 * 30.0 / 340.0).abs() < 1e-12);
    }

    #[test]
    fn a_relaxed_scene_writes_its_section_and_keys_apart() {
        let s = base(S5_VDW);
        let relaxed = with_relax(s.clone(), Some(&relax()));
        let text = to_toml(&relaxed).unwrap();
        assert!(
            text.contains("[relax]") && text.contains("method = \"fire\""),
            "{text}"
        );
        assert_ne!(key(&s).unwrap(), key(&relaxed).unwrap());
        assert!(load(&relaxed, "relaxed").unwrap().scene.relax.is_some());
    }
}
