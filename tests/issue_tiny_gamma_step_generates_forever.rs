//! Regression: Algorithm 1 retries a step that leaves the box with γ ← γ − b until γ reaches
//! 0, which is how a fibre ends at the far face. With `gamma_step = 1e-300`, γ − b rounds to
//! γ, γ never reaches 0 and `perinet check` spun forever on a one-fibre scene. The scene is
//! now refused (b must be at least γ/10⁶: at most 10⁶ retries per node, counting the largest
//! family γ); at that smallest allowed step the generator finishes.

mod common;

use perinet::model::Model;
use perinet::scene::LoadedScene;
use std::path::Path;

fn scene(step: f64) -> String {
    format!(
        "version = 1\n[network.generate]\nbox_min = [-10.0, -10.0, -1.0]\nbox_max = [10.0, 10.0, 1.0]\ngamma_step = {step:e}\nfamilies = [ {{ direction = \"+x\", count = 1, gamma = 0.3 }} ]\n[effects.bonds]\n[run]\nduration = 0.01\n"
    )
}

#[test]
fn a_gamma_step_that_cannot_lower_gamma_is_refused() {
    for step in [1e-300, 1e-17, 1e-8] {
        let e = LoadedScene::from_str(&scene(step), Path::new("g.toml")).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.starts_with("g.toml: field `network.generate.gamma_step`")
                && msg.contains("at least γ/10⁶ = 3e-7 (γ = 0.3"),
            "{msg}"
        );
    }
}

#[test]
fn the_smallest_allowed_gamma_step_finishes() {
    let ls = LoadedScene::from_str(&scene(3e-7), Path::new("g.toml")).unwrap();
    let m = Model::build(&ls).unwrap();
    assert!(m.net.nodes() >= 20, "{}", m.net.nodes());
}
