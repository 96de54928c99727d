//! The run cache trusts only this engine: a finished run is reused when its scene matches
//! and its summary names `perinet::ENGINE`; a run from another engine, or from before runs
//! named their engine, is rerun with a note or refused, and a sibling study's identical run
//! from another engine is never copied.

use perinet::scene::Scene;
use perinet_studies::run::{Origin, Runner, StalePolicy};
use perinet_studies::scenes;

/// A small uniaxial scene (l = 40 nm, no vdW): a fraction of a second.
fn job() -> Scene {
    let mut s = scenes::base(scenes::S5_NOVDW);
    scenes::resize(&mut s, 40.0);
    s.output.vtk = false;
    s
}

/// Rewrites the engine named in a run folder's summary (None: removes the field).
fn set_engine(dir: &std::path::Path, engine: Option<&str>) {
    let p = dir.join("summary.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    match engine {
        Some(e) => v["engine"] = e.into(),
        None => {
            v.as_object_mut().unwrap().remove("engine");
        }
    }
    std::fs::write(&p, serde_json::to_string(&v).unwrap()).unwrap();
}

#[test]
fn runs_of_another_engine_are_rerun_or_refused_never_reused() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("study/run");
    let runner = Runner::default();
    let first = runner.run(&job(), &dir, "run").unwrap();
    assert_eq!(first.origin, Origin::Ran);
    assert_eq!(first.summary.engine, perinet::ENGINE);
    assert!(first.lateral.as_ref().is_some_and(|l| !l.is_empty()));
    assert_eq!(
        runner.run(&job(), &dir, "run").unwrap().origin,
        Origin::Cached
    );

    set_engine(&dir, Some("perinet 0.0.1+src.0000000000000000"));
    let refuse = Runner {
        stale: StalePolicy::Refuse,
        ..Runner::default()
    };
    let e = refuse.run(&job(), &dir, "run").unwrap_err().to_string();
    assert!(
        e.contains("perinet 0.0.1+src.0000000000000000") && e.contains(perinet::ENGINE),
        "{e}"
    );
    let again = runner.run(&job(), &dir, "run").unwrap();
    match &again.origin {
        Origin::Rerun(why) => assert!(why.contains("perinet 0.0.1"), "{why}"),
        o => panic!("reused a run of another engine: {o:?}"),
    }
    assert_eq!(again.summary.engine, perinet::ENGINE);
    // Bit-identical to the first run: the engine is deterministic.
    assert_eq!(again.history, first.history);

    set_engine(&dir, None);
    match runner.run(&job(), &dir, "run").unwrap().origin {
        Origin::Rerun(why) => assert!(why.contains("names no engine"), "{why}"),
        o => panic!("reused a run that names no engine: {o:?}"),
    }

    // A sibling study folder with the same job: copied when it is this engine's run...
    let sharing = Runner {
        share_roots: vec![root.path().to_path_buf()],
        ..Runner::default()
    };
    let copy = sharing
        .run(&job(), &root.path().join("other/run"), "run")
        .unwrap();
    assert_eq!(copy.origin, Origin::Copied(dir.clone()));
    // ...and never when it is another engine's.
    set_engine(&dir, Some("perinet 0.0.1+src.0000000000000000"));
    let fresh = sharing
        .run(&job(), &root.path().join("third/run"), "run")
        .unwrap();
    assert!(
        !matches!(fresh.origin, Origin::Copied(ref p) if *p == dir),
        "{:?}",
        fresh.origin
    );
}

#[test]
fn a_copy_of_a_copy_finds_the_frames_and_names_them_relatively() {
    let root = tempfile::tempdir().unwrap();
    let mut s = job();
    s.output.vtk = true;
    let original = root.path().join("a/run");
    let sharing = Runner {
        share_roots: vec![root.path().to_path_buf()],
        ..Runner::default()
    };
    assert_eq!(
        sharing.run(&s, &original, "run").unwrap().origin,
        Origin::Ran
    );
    assert!(original.join("run.pvd").exists());
    // b copies a; then, with a's summary hidden from the search, c can only copy b.
    let b = root.path().join("b/run");
    assert_eq!(
        sharing.run(&s, &b, "run").unwrap().origin,
        Origin::Copied(original.clone())
    );
    std::fs::rename(original.join("summary.json"), original.join("hidden")).unwrap();
    let c = sharing.run(&s, &root.path().join("c/run"), "run").unwrap();
    assert_eq!(c.origin, Origin::Copied(b.clone()));
    std::fs::rename(original.join("hidden"), original.join("summary.json")).unwrap();
    let frames = c.frames_dir();
    assert!(frames.join("run.pvd").exists(), "{}", frames.display());
    assert_eq!(
        std::fs::canonicalize(&frames).unwrap(),
        std::fs::canonicalize(&original).unwrap()
    );
    // The note names the frames' folder relative to the copy, so a moved tree still works.
    let note = std::fs::read_to_string(root.path().join("c/run/reused_from.json")).unwrap();
    assert!(note.contains("\"../../a/run\""), "{note}");
    let moved = tempfile::tempdir().unwrap();
    let to = moved.path().join("tree");
    std::fs::rename(root.path(), &to).unwrap_or_else(|_| panic!("cannot move the tree"));
    assert!(perinet_studies::run::frames_dir(&to.join("c/run"))
        .join("run.pvd")
        .exists());
}
