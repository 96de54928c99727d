//! Build script: a digest of the engine's source (every file under `src/`, `Cargo.toml`,
//! `Cargo.lock`, and the built-in scene `scenes/s2_biaxial_vdw.toml` that `src/scene` compiles
//! in), so that every run's summary and every study's run cache can name the engine
//! that produced it (`perinet::ENGINE`). FNV-1a over the sorted paths and contents: stable
//! across machines and Rust versions.

use std::path::{Path, PathBuf};

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            files(&p, out);
        } else {
            out.push(p);
        }
    }
}

/// The scene `src/scene/mod.rs` compiles into the engine (`include_str!`).
const BUILT_IN_SCENE: &str = "scenes/s2_biaxial_vdw.toml";

fn main() {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let mut list = Vec::new();
    files(&root.join("src"), &mut list);
    list.push(root.join("Cargo.toml"));
    list.push(root.join("Cargo.lock"));
    list.push(root.join(BUILT_IN_SCENE));
    list.sort();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for p in &list {
        let rel = p
            .strip_prefix(&root)
            .unwrap_or(p)
            .to_string_lossy()
            .into_owned();
        let body = std::fs::read(p).unwrap_or_default();
        for b in rel.bytes().chain([0u8]).chain(body).chain([0u8]) {
            h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    println!("cargo:rustc-env=PERINET_SOURCE_DIGEST={h:016x}");
    println!("cargo:rerun-if-changed=src");
    println!("cargo:rerun-if-changed=Cargo.toml");
    println!("cargo:rerun-if-changed=Cargo.lock");
    println!("cargo:rerun-if-changed={BUILT_IN_SCENE}");
}
