//! `perinet study ARGS` runs `perinet-study ARGS` from the folder of the running `perinet`
//! (the studies are a crate on top of the engine, so the engine cannot call them). Under
//! cargo (`CARGO` set) it first builds that binary with the profile of the running
//! executable (cargo makes that a no-op when it is current); without cargo a missing binary
//! is an error that says how to build it. The exit status of the study passes through.
//!
//! The tests run a copy of perinet from a temporary `TARGET/PROFILE` folder with a fake
//! `cargo` that records its arguments and "builds" a fake perinet-study script.

#![cfg(unix)]

use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A copy of perinet in `root/profile/`.
fn perinet_in(root: &Path, profile: &str) -> PathBuf {
    let dir = root.join(profile);
    std::fs::create_dir_all(&dir).unwrap();
    let exe = dir.join("perinet");
    if std::fs::hard_link(env!("CARGO_BIN_EXE_perinet"), &exe).is_err() {
        std::fs::copy(env!("CARGO_BIN_EXE_perinet"), &exe).unwrap();
    }
    exe
}

fn script(path: &Path, body: &str) {
    std::fs::write(path, format!("#!/bin/sh\n{body}\n")).unwrap();
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755)).unwrap();
}

/// A fake cargo: logs its arguments and writes a perinet-study that echoes its own and exits
/// with the status given as `--exit N`, else 0.
fn fake_cargo(root: &Path) -> (PathBuf, PathBuf) {
    let log = root.join("cargo.log");
    let cargo = root.join("fake-cargo");
    let study = r#"#!/bin/sh
echo "fake perinet-study: $*"
while [ $# -gt 0 ]; do [ "$1" = --exit ] && exit "$2"; shift; done
exit 0"#;
    script(
        &cargo,
        &format!(
            r#"echo "$*" >> '{log}'
target=""; profile=debug
while [ $# -gt 0 ]; do
  case "$1" in
    --target-dir) target="$2"; shift;;
    --release) profile=release;;
    --profile) profile="$2"; shift;;
  esac; shift
done
cat > "$target/$profile/perinet-study" <<'EOS'
{study}
EOS
chmod +x "$target/$profile/perinet-study""#,
            log = log.display()
        ),
    );
    (cargo, log)
}

/// perinet's CARGO_TARGET_TMPDIR sits on the target's file system, so hard links work.
fn scratch() -> tempfile::TempDir {
    tempfile::tempdir_in(env!("CARGO_TARGET_TMPDIR")).unwrap()
}

#[test]
fn builds_the_study_binary_under_cargo_in_the_running_profile_then_runs_it() {
    let root = scratch();
    let (cargo, log) = fake_cargo(root.path());
    for (profile, flags) in [
        (
            "release",
            "build --release -p perinet-studies --bin perinet-study",
        ),
        ("debug", "build -p perinet-studies --bin perinet-study"),
        (
            "fast",
            "build --profile fast -p perinet-studies --bin perinet-study",
        ),
    ] {
        let exe = perinet_in(root.path(), profile);
        let out = Command::new(&exe)
            .args(["study", "s1", "--quick", "--out", "x y"])
            .env("CARGO", &cargo)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert_eq!(
            String::from_utf8_lossy(&out.stdout).trim(),
            "fake perinet-study: s1 --quick --out x y"
        );
        let calls = std::fs::read_to_string(&log).unwrap();
        let last = calls.lines().last().unwrap();
        assert!(
            last.starts_with(&format!("{flags} --target-dir {}", root.path().display())),
            "{profile}: {last}"
        );
        assert!(
            last.contains("--manifest-path") && last.ends_with("Cargo.toml"),
            "{last}"
        );
    }
    // The study's exit status passes through; without cargo the built binary runs as it is.
    let exe = root.path().join("release/perinet");
    let out = Command::new(&exe)
        .args(["study", "map", "--exit", "3"])
        .env("CARGO", &cargo)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3));
    let before = std::fs::read_to_string(&log).unwrap().lines().count();
    let out = Command::new(&exe)
        .args(["study", "s2"])
        .env_remove("CARGO")
        .output()
        .unwrap();
    assert!(out.status.success());
    assert_eq!(
        String::from_utf8_lossy(&out.stdout).trim(),
        "fake perinet-study: s2"
    );
    assert_eq!(
        std::fs::read_to_string(&log).unwrap().lines().count(),
        before
    );
}

#[test]
fn without_cargo_a_missing_study_binary_is_an_error_that_says_how_to_build_it() {
    let root = scratch();
    let exe = perinet_in(root.path(), "release");
    let out = Command::new(&exe)
        .args(["study", "s1"])
        .env_remove("CARGO")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("perinet-study") && err.contains("cargo build --release"),
        "{err}"
    );
}

#[test]
fn perinet_help_lists_the_study_command() {
    let out = Command::new(env!("CARGO_BIN_EXE_perinet"))
        .arg("--help")
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&out.stdout);
    assert!(
        help.contains("study") && help.contains("perinet-study"),
        "{help}"
    );
}

#[test]
fn cli_is_well_formed() {
    use clap::CommandFactory;
    perinet::cli::Cli::command().debug_assert();
}
