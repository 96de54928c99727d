//! The cells of every VTK frame are the intact material (issue 12): read back with the real
//! VTK library after fracture, no polyline segment spans a broken fibre bond, every intact
//! crosslink bond is a line of its own, and the number of fibre pieces rises as bonds break.
//!
//! The expected cells come from replaying the same scene in-process (results do not depend on
//! the thread count) and asking the bonds themselves at each frame's step.

mod common;

use perinet::integrate::driver::{self, RunOptions};
use perinet::integrate::Simulation;
use perinet::network::topology::BondKind;
use serde_json::Value;
use std::collections::BTreeSet;

/// A small wavy network torn apart biaxially in about 200 steps.
fn scene() -> String {
    common::small_network(
        3,
        r#"
[effects.bonds]
[effects.breakage]
[effects.contact]
[effects.crosslinks]
[loading]
mode = "biaxial"
velocity = 10.0
grip_width = 5.0
[run]
duration = 1.2
[output]
history_every = 0.05
vtk_every = 0.2
"#,
    )
}

fn ids(v: &Value) -> Vec<usize> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap() as usize)
        .collect()
}

/// Step of a frame from its file name `frame_NNNNNN.vtp`.
fn step_of(file: &str) -> u64 {
    let name = std::path::Path::new(file)
        .file_stem()
        .unwrap()
        .to_str()
        .unwrap();
    name.strip_prefix("frame_").unwrap().parse().unwrap()
}

#[test]
fn vtk_cells_are_the_intact_bonds_after_fracture() {
    let ls = common::scene(&scene());
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    driver::run(
        &ls,
        &RunOptions {
            out: out.clone(),
            threads: 2,
            quiet: true,
            resume: false,
        },
    )
    .unwrap();
    let json = common::vtk_read(&out.join("run.pvd"));
    let frames = json["datasets"].as_array().unwrap();
    assert!(frames.len() >= 5, "{} frames", frames.len());

    let mut sim = Simulation::from_scene(&ls).unwrap();
    let horizon = ls.scene.material.horizon;
    let fibres = sim.model.net.fibres();
    let mut pieces_seen = Vec::new();
    let mut broken_fibre_bonds_seen = Vec::new();
    for ds in frames {
        let step = step_of(ds["file"].as_str().unwrap());
        while sim.state.step < step {
            sim.step().unwrap();
        }
        let b = &sim.model.topo;
        let breaks = sim.model.breaks.as_ref().unwrap();
        let x = &sim.state.x;
        let n = x.len();
        let kind = ids(&ds["cell_arrays"]["kind"]["values"]);
        let fibre = ids(&ds["cell_arrays"]["fibre"]["values"]);
        let verts: Vec<Vec<usize>> = ds["verts"].as_array().unwrap().iter().map(ids).collect();
        let lines: Vec<Vec<usize>> = ds["lines"].as_array().unwrap().iter().map(ids).collect();
        assert_eq!(kind.len(), verts.len() + lines.len(), "one kind per cell");
        assert_eq!(fibre.len(), kind.len(), "one fibre id per cell");

        let mut segments = BTreeSet::new();
        let mut crosslinks = BTreeSet::new();
        for (c, cell) in verts.iter().chain(&lines).enumerate() {
            match kind[c] {
                0 => {
                    assert!(cell
                        .iter()
                        .all(|&p| sim.model.net.fibre[p] as usize == fibre[c]));
                    for w in cell.windows(2) {
                        assert_eq!(w[1], w[0] + 1, "a polyline runs along its fibre");
                        let k = b
                            .between(w[0], w[1])
                            .unwrap_or_else(|| panic!("step {step}: segment {w:?} has no bond"));
                        assert!(
                            !breaks.is_broken(k),
                            "step {step}: segment {w:?} drawn across a broken bond"
                        );
                        segments.insert((w[0], w[1]));
                    }
                }
                1 => {
                    assert_eq!(cell.len(), 2, "a crosslink is a two-point line");
                    crosslinks.insert((cell[0], cell[1]));
                }
                k => panic!("unknown cell kind {k}"),
            }
            // The issue's symptom: lines across the specimen between pieces that flew apart.
            for w in cell.windows(2) {
                let len = (x[w[1]] - x[w[0]]).norm();
                assert!(
                    len <= 1.3 * horizon,
                    "step {step}: segment {w:?} is {len} nm"
                );
            }
        }
        // Every intact bond is drawn, and only those.
        let mut want_segments = BTreeSet::new();
        let mut want_crosslinks = BTreeSet::new();
        let mut broken_next = 0;
        for (k, &(i, j)) in b.pairs.iter().enumerate() {
            let (i, j) = (i as usize, j as usize);
            match b.kind[k] {
                BondKind::Fibre if j == i + 1 => {
                    if breaks.is_broken(k) {
                        broken_next += 1;
                    } else {
                        want_segments.insert((i, j));
                    }
                }
                BondKind::Crosslink if !breaks.is_broken(k) => {
                    want_crosslinks.insert((i, j));
                }
                _ => {}
            }
        }
        assert_eq!(segments, want_segments, "step {step}: fibre segments");
        assert_eq!(crosslinks, want_crosslinks, "step {step}: crosslink lines");
        // Each broken bond to the next node cuts one more piece off its fibre.
        let pieces = kind.iter().filter(|&&k| k == 0).count();
        assert_eq!(pieces, fibres + broken_next, "step {step}: fibre pieces");
        assert!(ds["num_points"].as_u64() == Some(n as u64));
        pieces_seen.push(pieces);
        broken_fibre_bonds_seen.push(broken_next);
    }
    assert!(
        pieces_seen.windows(2).all(|w| w[0] <= w[1]),
        "fibre pieces per frame: {pieces_seen:?}"
    );
    assert_eq!(pieces_seen[0], fibres, "the first frame has whole fibres");
    assert!(
        *broken_fibre_bonds_seen.last().unwrap() >= 10,
        "the run did not fracture the fibres (broken bonds to the next node per frame: \
         {broken_fibre_bonds_seen:?}); the test did not test"
    );
    assert!(pieces_seen.last() > pieces_seen.first(), "{pieces_seen:?}");
}
