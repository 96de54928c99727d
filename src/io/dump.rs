//! LAMMPS text dump trajectories (`output.lammps_dump`), the format OVITO and LAMMPS itself
//! (`read_dump`, `rerun`) read. One file, one frame per VTK time:
//!
//! ```text
//! ITEM: TIMESTEP
//! 4019
//! ITEM: NUMBER OF ATOMS
//! 26735
//! ITEM: BOX BOUNDS ss ss ss
//! -200.0 200.0
//! ...
//! ITEM: ATOMS id mol type x y z vx vy vz fx fy fz damage
//! 1 1 1 -187.25 3.5 0.25 0.0 -0.93 0.0 1.5 -2.25 0.0 0.0
//! ```
//!
//! Atom ids are node indices + 1, `mol` the fibre + 1 and `type` the atom type, exactly as in
//! the data file `perinet export-lammps` writes; units nano (nm, nm/ns, pN); `damage` is the
//! fraction of a node's bonds broken. The box is the specimen's faces grown to hold every
//! node, shrink-wrapped (`ss`) as in the exported decks. Floats are in shortest round-trip
//! form: reading a value back gives the exact double.
//!
//! Append-safe: each frame is written with one `write` and synced before the run goes on, and
//! a run resumed from a checkpoint first cuts the file back to the frames at or before the
//! checkpoint's step ([`DumpWriter::resume`]), dropping any frame written after it and any
//! frame a kill tore in half. So a killed and resumed run leaves the same file, byte for
//! byte, as a run never interrupted. This module knows nothing of the engine: callers hand it
//! plain slices in a [`DumpFrame`].

use crate::error::{Error, Result};
use nalgebra::Vector3;
use std::fmt::Write as _;
use std::fs::{File, OpenOptions};
use std::io::{Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// The header line of the per-atom columns.
pub const COLUMNS: &str = "ITEM: ATOMS id mol type x y z vx vy vz fx fy fz damage";

/// One frame of the trajectory.
pub struct DumpFrame<'a> {
    /// Time step number (LAMMPS `TIMESTEP`).
    pub step: u64,
    /// Box lower and upper corner (nm).
    pub bounds: [Vector3<f64>; 2],
    /// Molecule id (fibre + 1) and atom type per node.
    pub mol: &'a [u32],
    pub atom_type: &'a [u32],
    /// Positions (nm), velocities (nm/ns), forces (pN), damage.
    pub x: &'a [Vector3<f64>],
    pub v: &'a [Vector3<f64>],
    pub f: &'a [Vector3<f64>],
    pub damage: &'a [f64],
}

/// Atom types as `perinet export-lammps` numbers them: one per distinct (volume, mass), in
/// order of first appearance, from 1.
pub fn atom_types(volume: &[f64], mass: &[f64]) -> Vec<u32> {
    let mut seen: Vec<(u64, u64)> = Vec::new();
    volume
        .iter()
        .zip(mass)
        .map(|(v, m)| {
            let key = (v.to_bits(), m.to_bits());
            let t = seen.iter().position(|k| *k == key).unwrap_or_else(|| {
                seen.push(key);
                seen.len() - 1
            });
            t as u32 + 1
        })
        .collect()
}

/// The box of a frame: `faces` grown to hold every position.
pub fn bounds(faces: [Vector3<f64>; 2], x: &[Vector3<f64>]) -> [Vector3<f64>; 2] {
    x.iter().fold(faces, |[lo, hi], p| [lo.inf(p), hi.sup(p)])
}

/// The text of one frame.
pub fn frame_text(fr: &DumpFrame) -> std::result::Result<String, String> {
    let n = fr.x.len();
    for (name, len) in [
        ("mol", fr.mol.len()),
        ("type", fr.atom_type.len()),
        ("v", fr.v.len()),
        ("f", fr.f.len()),
        ("damage", fr.damage.len()),
    ] {
        if len != n {
            return Err(format!("{name} has {len} values for {n} atoms"));
        }
    }
    let mut s = String::with_capacity(200 + 230 * n);
    let [lo, hi] = fr.bounds;
    let _ = write!(
        s,
        "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS ss ss ss\n{:?} {:?}\n{:?} {:?}\n{:?} {:?}\n{COLUMNS}\n",
        fr.step, lo.x, hi.x, lo.y, hi.y, lo.z, hi.z
    );
    for i in 0..n {
        let (x, v, f) = (fr.x[i], fr.v[i], fr.f[i]);
        let _ = writeln!(
            s,
            "{} {} {} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?}",
            i + 1,
            fr.mol[i],
            fr.atom_type[i],
            x.x,
            x.y,
            x.z,
            v.x,
            v.y,
            v.z,
            f.x,
            f.y,
            f.z,
            fr.damage[i]
        );
    }
    Ok(s)
}

/// Appends frames to a dump file.
pub struct DumpWriter {
    path: PathBuf,
    file: File,
}

impl DumpWriter {
    /// Starts a new dump at `path` (an existing file is replaced).
    pub fn create(path: &Path) -> Result<Self> {
        let file = File::create(path).map_err(|e| Error::io(path, e))?;
        Ok(DumpWriter {
            path: path.to_path_buf(),
            file,
        })
    }

    /// Continues the dump of a run resumed at `step`: keeps the complete frames whose
    /// timestep is at most `step` and cuts off everything after them.
    pub fn resume(path: &Path, step: u64) -> Result<Self> {
        let text = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        let keep = kept_length(&text, step).map_err(|message| Error::Parse {
            path: path.to_path_buf(),
            message: format!("cannot continue this LAMMPS dump: {message}"),
        })?;
        let mut file = OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(|e| Error::io(path, e))?;
        let io = |e| Error::io(path, e);
        file.set_len(keep as u64).map_err(io)?;
        file.seek(SeekFrom::End(0)).map_err(io)?;
        file.sync_all().map_err(io)?;
        Ok(DumpWriter {
            path: path.to_path_buf(),
            file,
        })
    }

    /// Appends one frame, synced to disk before this returns.
    pub fn append(&mut self, frame: &DumpFrame) -> Result<()> {
        let text =
            frame_text(frame).map_err(|m| Error::Other(format!("{}: {m}", self.path.display())))?;
        let io = |e| Error::io(&self.path, e);
        self.file.write_all(text.as_bytes()).map_err(io)?;
        self.file.sync_data().map_err(io)
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Bytes of `text` to keep when resuming at `step`: every complete frame up to the first one
/// whose timestep is above `step` or that is cut short.
fn kept_length(text: &[u8], step: u64) -> std::result::Result<usize, String> {
    let mut pos = 0;
    let mut frame = 0;
    while pos < text.len() {
        let start = pos;
        let mut lines = Lines { text, pos };
        if lines.next() != Some(b"ITEM: TIMESTEP".as_slice()) {
            // Only the tail of a torn frame may fail to start with the header.
            return if lines.pos >= text.len() && !text.ends_with(b"\n") {
                Ok(start)
            } else {
                Err(format!(
                    "frame {} (byte {start}) does not start with `ITEM: TIMESTEP`",
                    frame + 1
                ))
            };
        }
        let Some(t) = lines.next().and_then(parse_u64) else {
            return Ok(start);
        };
        if t > step {
            return Ok(start);
        }
        if lines.next() != Some(b"ITEM: NUMBER OF ATOMS".as_slice()) {
            return Ok(start);
        }
        let Some(n) = lines.next().and_then(parse_u64) else {
            return Ok(start);
        };
        // Box header, three bound lines, column header, n atoms.
        for _ in 0..5 + n {
            if lines.next().is_none() {
                return Ok(start);
            }
        }
        pos = lines.pos;
        frame += 1;
    }
    Ok(pos)
}

fn parse_u64(line: &[u8]) -> Option<u64> {
    std::str::from_utf8(line).ok()?.trim().parse().ok()
}

/// Complete lines (ending in `\n`) of a byte buffer, from `pos`.
struct Lines<'a> {
    text: &'a [u8],
    pos: usize,
}

impl<'a> Iterator for Lines<'a> {
    type Item = &'a [u8];
    fn next(&mut self) -> Option<&'a [u8]> {
        let rest = &self.text[self.pos..];
        let end = rest.iter().position(|&b| b == b'\n');
        match end {
            Some(k) => {
                self.pos += k + 1;
                Some(&rest[..k])
            }
            None => {
                self.pos = self.text.len();
                None
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame_of(step: u64, x: &[Vector3<f64>]) -> String {
        let n = x.len();
        let v: Vec<Vector3<f64>> = x.iter().map(|p| p * -0.5).collect();
        let f: Vec<Vector3<f64>> = x.iter().map(|p| p * 1e-7).collect();
        let mol: Vec<u32> = (0..n as u32).map(|i| i / 2 + 1).collect();
        let ty = vec![1; n];
        let damage: Vec<f64> = (0..n).map(|i| i as f64 / 3.0).collect();
        frame_text(&DumpFrame {
            step,
            bounds: bounds([Vector3::zeros(), Vector3::repeat(1.0)], x),
            mol: &mol,
            atom_type: &ty,
            x,
            v: &v,
            f: &f,
            damage: &damage,
        })
        .unwrap()
    }

    fn points() -> Vec<Vector3<f64>> {
        vec![
            Vector3::new(0.1, -2.5, 1.0 / 3.0),
            Vector3::new(1e-300, 7.0, -0.0),
            Vector3::new(123456.789, 0.2, 3.0),
        ]
    }

    #[test]
    fn a_frame_holds_the_lammps_items_and_exact_floats() {
        let text = frame_of(42, &points());
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines[0..4],
            ["ITEM: TIMESTEP", "42", "ITEM: NUMBER OF ATOMS", "3"]
        );
        assert_eq!(lines[4], "ITEM: BOX BOUNDS ss ss ss");
        assert_eq!(lines[5], "0.0 123456.789");
        assert_eq!(lines[6], "-2.5 7.0");
        assert_eq!(lines[7], "0.0 3.0");
        assert_eq!(lines[8], COLUMNS);
        assert_eq!(lines.len(), 12);
        let atom: Vec<&str> = lines[9].split(' ').collect();
        assert_eq!(atom.len(), 13);
        assert_eq!(atom[0..3], ["1", "1", "1"]);
        // Every float reads back to the same bits.
        assert_eq!(
            atom[5].parse::<f64>().unwrap().to_bits(),
            (1.0f64 / 3.0).to_bits()
        );
        assert_eq!(lines[10].split(' ').nth(3).unwrap(), "1e-300");
        assert_eq!(atom[12], "0.0");
        assert_eq!(lines[11].split(' ').nth(1).unwrap(), "2");
    }

    #[test]
    fn mismatched_lengths_are_an_error() {
        let x = points();
        let e = frame_text(&DumpFrame {
            step: 0,
            bounds: [Vector3::zeros(); 2],
            mol: &[1, 1],
            atom_type: &[1; 3],
            x: &x,
            v: &x,
            f: &x,
            damage: &[0.0; 3],
        })
        .unwrap_err();
        assert_eq!(e, "mol has 2 values for 3 atoms");
    }

    #[test]
    fn types_follow_volume_and_mass_in_order_of_appearance() {
        assert_eq!(
            atom_types(&[1.0, 1.0, 2.0, 1.0, 2.0], &[3.0, 4.0, 3.0, 3.0, 3.0]),
            [1, 2, 3, 1, 3]
        );
    }

    #[test]
    fn resume_keeps_the_frames_up_to_the_step_and_drops_torn_tails() {
        let x = points();
        let frames: Vec<String> = [0, 10, 20, 30].iter().map(|&s| frame_of(s, &x)).collect();
        let all = frames.concat();
        let upto = |k: usize| frames[..k].concat().len();
        let b = all.as_bytes();
        assert_eq!(kept_length(b, 25), Ok(upto(3)));
        assert_eq!(kept_length(b, 30), Ok(b.len()));
        assert_eq!(kept_length(b, 0), Ok(upto(1)));
        // A frame torn anywhere is dropped, whatever its step.
        for cut in [1, 15, 40, upto(1) + 60, b.len() - 1] {
            let torn = &b[..cut];
            let want = frames.iter().scan(0, |n, f| {
                *n += f.len();
                Some(*n)
            });
            let complete = want.take_while(|&end| end <= cut).last().unwrap_or(0);
            assert_eq!(kept_length(torn, 1000), Ok(complete), "cut at {cut}");
        }
        assert_eq!(kept_length(b"", 5), Ok(0));
        assert!(kept_length(b"hello\nworld\n", 5).is_err());
    }

    #[test]
    fn resume_cuts_the_file_and_appends_after_the_kept_frames() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("traj.lammpstrj");
        let x = points();
        let mut w = DumpWriter::create(&path).unwrap();
        let write = |w: &mut DumpWriter, step: u64| {
            let n = x.len();
            w.append(&DumpFrame {
                step,
                bounds: [Vector3::zeros(); 2],
                mol: &vec![1; n],
                atom_type: &vec![1; n],
                x: &x,
                v: &x,
                f: &x,
                damage: &vec![0.0; n],
            })
            .unwrap();
        };
        for s in [0, 10, 20] {
            write(&mut w, s);
        }
        drop(w);
        let full = std::fs::read(&path).unwrap();
        // Kill mid-frame after step 20 was written, checkpoint at 15: resume keeps 0 and 10.
        let mut f = OpenOptions::new().append(true).open(&path).unwrap();
        f.write_all(b"ITEM: TIMESTEP\n30\nITEM: NUMB").unwrap();
        drop(f);
        let mut w = DumpWriter::resume(&path, 15).unwrap();
        write(&mut w, 20);
        drop(w);
        assert_eq!(std::fs::read(&path).unwrap(), full);
        let e = DumpWriter::resume(&dir.path().join("missing"), 0)
            .err()
            .unwrap();
        assert!(e.to_string().contains("missing"), "{e}");
    }
}
