//! LAMMPS reads the dump perinet writes (issue 12): Debian's `lmp` (29 Sep 2021) `rerun`s the
//! trajectory of a fracturing run on the network of `perinet export-lammps`, and dumps what
//! it read with 17 significant digits. Every frame comes back with the same timestep, and
//! every atom with the same position and velocity bit for bit, and the molecule and type of
//! the exported data file. The frames are the VTK frames: same steps, same positions.
//!
//! A missing `lmp` is a failure, not a skip (scripts/test.sh installs it).

mod common;

use common::*;
use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

const SCENE: &str = r#"
[effects.bonds]
[effects.breakage]
[effects.crosslinks]
[effects.vdw]
[loading]
mode = "biaxial"
velocity = 10.0
grip_width = 5.0
[run]
duration = 1.2
[output]
history_every = 0.05
vtk_every = 0.2
lammps_dump = "traj.lammpstrj"
"#;

/// One frame of a dump: timestep and per atom id the remaining columns as text.
struct Frame {
    step: u64,
    columns: Vec<String>,
    atoms: BTreeMap<u64, Vec<String>>,
}

fn parse_dump(path: &Path) -> Vec<Frame> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    let mut lines = text.lines();
    let mut frames = Vec::new();
    while let Some(l) = lines.next() {
        assert_eq!(l, "ITEM: TIMESTEP", "{path:?}");
        let step = lines.next().unwrap().trim().parse().unwrap();
        assert_eq!(lines.next(), Some("ITEM: NUMBER OF ATOMS"));
        let n: usize = lines.next().unwrap().trim().parse().unwrap();
        assert!(lines.next().unwrap().starts_with("ITEM: BOX BOUNDS"));
        for _ in 0..3 {
            lines.next().unwrap();
        }
        let header = lines.next().unwrap();
        let columns: Vec<String> = header
            .strip_prefix("ITEM: ATOMS ")
            .unwrap()
            .split(' ')
            .map(str::to_string)
            .collect();
        let mut atoms = BTreeMap::new();
        for _ in 0..n {
            let f: Vec<String> = lines
                .next()
                .unwrap()
                .split_whitespace()
                .map(str::to_string)
                .collect();
            assert_eq!(f.len(), columns.len());
            atoms.insert(f[0].parse().unwrap(), f);
        }
        frames.push(Frame {
            step,
            columns,
            atoms,
        });
    }
    frames
}

fn col(f: &Frame, name: &str) -> usize {
    f.columns
        .iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no column {name} in {:?}", f.columns))
}

fn bits(s: &str) -> u64 {
    s.parse::<f64>()
        .unwrap_or_else(|_| panic!("not a number: {s}"))
        .to_bits()
}

#[test]
fn lammps_reruns_the_dump_and_reads_the_exact_positions() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("scene.toml"), small_network(3, SCENE)).unwrap();
    perinet_ok(d, &["run", "scene.toml", "--out", "run", "--quiet"]);
    perinet_ok(d, &["export-lammps", "scene.toml", "--out", "lmp"]);
    std::fs::write(
        d.join("lmp/in.rerun"),
        "units           nano\n\
         atom_style      molecular\n\
         boundary        s s s\n\
         bond_style      harmonic\n\
         read_data       data.perinet\n\
         neighbor        1.0 bin\n\
         dump            back all custom 1 back.dump id mol type x y z vx vy vz\n\
         dump_modify     back format float %.17g sort id\n\
         rerun           ../run/traj.lammpstrj dump x y z vx vy vz box yes\n",
    )
    .unwrap();
    let out = Command::new("lmp")
        .args(["-in", "in.rerun", "-log", "log.lammps", "-screen", "none"])
        .current_dir(d.join("lmp"))
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot run `lmp` ({e}): install Debian's lammps (scripts/test.sh does)")
        });
    assert!(
        out.status.success(),
        "LAMMPS failed: {}\n{}",
        String::from_utf8_lossy(&out.stderr),
        std::fs::read_to_string(d.join("lmp/log.lammps")).unwrap_or_default()
    );

    let ours = parse_dump(&d.join("run/traj.lammpstrj"));
    let back = parse_dump(&d.join("lmp/back.dump"));
    assert!(ours.len() >= 5, "{} frames", ours.len());
    assert_eq!(
        ours.iter().map(|f| f.step).collect::<Vec<_>>(),
        back.iter().map(|f| f.step).collect::<Vec<_>>(),
        "timesteps LAMMPS read"
    );
    let n = ours[0].atoms.len();
    let mut moved = 0;
    for (a, b) in ours.iter().zip(&back) {
        assert_eq!(a.atoms.len(), n);
        assert_eq!(b.atoms.len(), n, "step {}: atoms LAMMPS read", a.step);
        for (id, fa) in &a.atoms {
            let fb = &b.atoms[id];
            for name in ["mol", "type"] {
                assert_eq!(
                    fa[col(a, name)],
                    fb[col(b, name)],
                    "step {} atom {id} {name}",
                    a.step
                );
            }
            for name in ["x", "y", "z", "vx", "vy", "vz"] {
                let (va, vb) = (&fa[col(a, name)], &fb[col(b, name)]);
                assert_eq!(
                    bits(va),
                    bits(vb),
                    "step {} atom {id} {name}: {va} vs {vb}",
                    a.step
                );
            }
            if fa[col(a, "x")] != ours[0].atoms[id][col(a, "x")] {
                moved += 1;
            }
        }
    }
    assert!(moved > n, "the atoms hardly moved: the test did not test");

    // The dump's frames are the VTK frames: same steps, same positions.
    let vtk = vtk_read(&d.join("run/run.pvd"));
    let datasets = vtk["datasets"].as_array().unwrap();
    assert_eq!(datasets.len(), ours.len());
    for (ds, f) in datasets.iter().zip(&ours) {
        let file = ds["file"].as_str().unwrap();
        assert!(
            file.ends_with(&format!("frame_{:06}.vtp", f.step)),
            "{file}"
        );
        let pts = vtk_f64(&ds["points"]);
        for (id, fa) in &f.atoms {
            let i = (*id as usize - 1) * 3;
            for (k, name) in ["x", "y", "z"].iter().enumerate() {
                assert_eq!(
                    pts[i + k].to_bits(),
                    bits(&fa[col(f, name)]),
                    "atom {id} {name}"
                );
            }
        }
    }
}
