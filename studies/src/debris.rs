//! Which vdW pairs carry the cut-plane force in a frame of a run, where they sit now, and
//! whether their nodes still hang from a grip.
//!
//! The cut-plane force (paper Eq. 8) sums every bond and vdW pair whose two nodes started on
//! the two sides of x = 0, by reference position x0 = x − u, whatever they are attached to
//! now. After failure, that can include pieces no bond connects to either grip (debris).
//!
//! This module reads one VTK frame: positions, displacements, fibres and the intact cells.
//! It finds the pairs of nodes of different fibres, one on each side, within the scene's
//! cut-off. It sums their LJ force on the node of the negative side with the scene's law and
//! node volume.
//!
//! The sum is an estimate:
//! - Intact crosslinks are excluded, as the engine excludes them.
//! - A frame does not say which broken crosslinks' pairs `exclude_until_separated` still
//!   excludes, so those pairs are counted.
//!
//! The page sets the sum beside the engine's own vdW part of F_x at the same time, so the
//! reader sees how close the estimate is.
//!
//! A node "hangs from a grip" when intact bonds (fibre pieces and crosslinks, the frame's
//! cells) connect it to a node that started within `grip_width` of a loaded face. The faces
//! are taken at the extremes of the reference positions.

use crate::snapshots;
use crate::snapshots::bad;
use perinet::effects::lj::LjLaw;
use perinet::Result;
use serde::{Deserialize, Serialize};
use std::collections::{HashMap, HashSet};
use std::path::Path;

/// A pair counts as "at the plane" when its midpoint lies this close to x = 0 now (nm).
pub const NEAR_PLANE_NM: f64 = 10.0;

/// The vdW pairs across the reference plane x0 = 0 in one frame.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct CutPairs {
    pub time_ns: f64,
    /// Pairs within the cut-off, and their LJ force on the negative-side nodes (x, pN).
    pub pairs: usize,
    pub force_x_pN: f64,
    /// Of them, the repulsive ones (LJ pushing the pair apart).
    pub repulsive_pairs: usize,
    pub repulsive_force_x_pN: f64,
    /// The pairs' midpoints now: lowest and highest x (nm); None without pairs.
    pub mid_x_nm: Option<(f64, f64)>,
    /// Pairs whose midpoint is within [`NEAR_PLANE_NM`] of x = 0 now.
    pub near_plane_pairs: usize,
    /// Pairs both of whose nodes hang from a grip, and their force.
    pub gripped_pairs: usize,
    pub gripped_force_x_pN: f64,
    /// The engine's vdW part of F_x in the history row nearest the frame.
    pub engine_vdw_x_pN: Option<f64>,
}

/// What one frame holds for this analysis.
struct FrameData {
    x: Vec<[f64; 3]>,
    x0: Vec<[f64; 3]>,
    fibre: Vec<u32>,
    /// Point pairs of the intact crosslinks.
    crosslinks: Vec<(usize, usize)>,
    /// Point lists of every intact cell (fibre pieces and crosslinks).
    cells: Vec<Vec<usize>>,
}

fn read(path: &Path) -> Result<FrameData> {
    let p = snapshots::read_piece(path)?;
    let triples =
        |v: Vec<f64>| -> Vec<[f64; 3]> { v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect() };
    let x = triples(snapshots::points(path, &p)?);
    let point = |name: &str| snapshots::array(&p.data.point, name);
    let u = triples(point("displacement").ok_or_else(|| bad(path, "no `displacement`"))?);
    let fibre: Vec<u32> = point("fibre")
        .ok_or_else(|| bad(path, "no `fibre`"))?
        .into_iter()
        .map(|f| f as u32)
        .collect();
    if u.len() != x.len() || fibre.len() != x.len() {
        return Err(bad(path, "point arrays of different lengths"));
    }
    let kind =
        snapshots::array(&p.data.cell, "kind").ok_or_else(|| bad(path, "no cell array `kind`"))?;
    let mut cells: Vec<Vec<usize>> = Vec::new();
    let verts = p.verts.map(|v| v.into_xml()).unwrap_or_default();
    let n_verts = verts.1.len();
    cells.extend(verts.0.iter().map(|&i| vec![i as usize]));
    let (conn, ends) = p.lines.map(|v| v.into_xml()).unwrap_or_default();
    let mut crosslinks = Vec::new();
    let mut start = 0usize;
    for (k, &end) in ends.iter().enumerate() {
        if end as usize > conn.len() || (end as usize) < start {
            return Err(bad(path, "line offsets outside their connectivity"));
        }
        let ids: Vec<usize> = conn[start..end as usize]
            .iter()
            .map(|&i| i as usize)
            .collect();
        start = end as usize;
        if kind.get(n_verts + k) == Some(&1.0) && ids.len() == 2 {
            crosslinks.push((ids[0].min(ids[1]), ids[0].max(ids[1])));
        }
        cells.push(ids);
    }
    if cells.iter().flatten().any(|&i| i >= x.len()) {
        return Err(bad(path, "a cell names a point the frame does not have"));
    }
    let x0 = x
        .iter()
        .zip(&u)
        .map(|(a, b)| [a[0] - b[0], a[1] - b[1], a[2] - b[2]])
        .collect();
    Ok(FrameData {
        x,
        x0,
        fibre,
        crosslinks,
        cells,
    })
}

fn root(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// Per node: whether intact bonds connect it to a grip node (`loaded`: which of x, y have
/// grips).
fn gripped(f: &FrameData, grip_width: f64, loaded: [bool; 2]) -> Vec<bool> {
    let n = f.x.len();
    let mut parent: Vec<usize> = (0..n).collect();
    for c in &f.cells {
        for w in c.windows(2) {
            let (a, b) = (root(&mut parent, w[0]), root(&mut parent, w[1]));
            parent[a] = b;
        }
    }
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in &f.x0 {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let mut anchored = vec![false; n];
    for i in 0..n {
        let p = f.x0[i];
        if (0..2).any(|k| loaded[k] && (p[k] <= lo[k] + grip_width || p[k] >= hi[k] - grip_width)) {
            let r = root(&mut parent, i);
            anchored[r] = true;
        }
    }
    (0..n).map(|i| anchored[root(&mut parent, i)]).collect()
}

/// The pairs across x0 = 0 in the frame at `path` (time `time_ns`), with the scene's LJ law
/// `law` for nodes of volume `volume`; `engine_vdw_x_pN` is the history's value to set beside.
#[allow(non_snake_case)]
pub fn cut_pairs(
    path: &Path,
    time_ns: f64,
    law: &LjLaw,
    volume: f64,
    grip_width: f64,
    loaded: [bool; 2],
    engine_vdw_x_pN: Option<f64>,
) -> Result<CutPairs> {
    let f = read(path)?;
    let held = gripped(&f, grip_width, loaded);
    let excluded: HashSet<(usize, usize)> = f.crosslinks.iter().copied().collect();
    let rc = law.cutoff;
    let key = |p: &[f64; 3]| {
        (
            (p[0] / rc).floor() as i64,
            (p[1] / rc).floor() as i64,
            (p[2] / rc).floor() as i64,
        )
    };
    let mut cells: HashMap<(i64, i64, i64), Vec<usize>> = HashMap::new();
    for (j, p) in f.x.iter().enumerate() {
        if f.x0[j][0] >= 0.0 {
            cells.entry(key(p)).or_default().push(j);
        }
    }
    let v2 = volume * volume;
    let mut out = CutPairs {
        time_ns,
        pairs: 0,
        force_x_pN: 0.0,
        repulsive_pairs: 0,
        repulsive_force_x_pN: 0.0,
        mid_x_nm: None,
        near_plane_pairs: 0,
        gripped_pairs: 0,
        gripped_force_x_pN: 0.0,
        engine_vdw_x_pN,
    };
    for (i, xi) in f.x.iter().enumerate() {
        if f.x0[i][0] >= 0.0 {
            continue;
        }
        let (cx, cy, cz) = key(xi);
        for d in 0..27i64 {
            let c = (cx + d % 3 - 1, cy + (d / 3) % 3 - 1, cz + d / 9 - 1);
            for &j in cells.get(&c).map_or(&[][..], |v| v.as_slice()) {
                if f.fibre[i] == f.fibre[j] || excluded.contains(&(i.min(j), i.max(j))) {
                    continue;
                }
                let xj = f.x[j];
                let dx = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
                let r = (dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2]).sqrt();
                if r > rc || r == 0.0 {
                    continue;
                }
                let de = law.de_dr(r);
                let fx = -de * v2 * dx[0] / r;
                out.pairs += 1;
                out.force_x_pN += fx;
                if de < 0.0 {
                    out.repulsive_pairs += 1;
                    out.repulsive_force_x_pN += fx;
                }
                let mid = 0.5 * (xi[0] + xj[0]);
                out.mid_x_nm = Some(match out.mid_x_nm {
                    None => (mid, mid),
                    Some((a, b)) => (a.min(mid), b.max(mid)),
                });
                if mid.abs() <= NEAR_PLANE_NM {
                    out.near_plane_pairs += 1;
                }
                if held[i] && held[j] {
                    out.gripped_pairs += 1;
                    out.gripped_force_x_pN += fx;
                }
            }
        }
    }
    Ok(out)
}

/// [`cut_pairs`] for every frame of the run in `run_dir` from `from_ns` on; empty when the
/// run has no frames there (e.g. a copy of committed results, which keep none).
pub fn after(run: &crate::run::RunResult, from_ns: f64) -> Result<Vec<CutPairs>> {
    let Some(vdw) = run.scene.effects.vdw.as_ref() else {
        return Ok(Vec::new());
    };
    let list = match snapshots::frame_list(&run.frames_dir()) {
        Ok(l) => l,
        Err(_) => return Ok(Vec::new()),
    };
    let volume = run.summary.derived.node_volume;
    let law = vdw.law(volume);
    let loaded = run.scene.loading.mode.loaded();
    let part = run.history.columns.parts.iter().position(|p| p == "vdw");
    let mut out = Vec::new();
    for (t, file) in list.into_iter().filter(|(t, _)| *t >= from_ns) {
        let engine = part.and_then(|j| {
            run.history
                .rows
                .iter()
                .min_by(|a, b| (a.time_ns - t).abs().total_cmp(&(b.time_ns - t).abs()))
                .map(|r| r.parts_x_pN[j])
        });
        out.push(cut_pairs(
            &file,
            t,
            &law,
            volume,
            run.scene.loading.grip_width,
            [loaded[0], loaded[1]],
            engine,
        )?);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use perinet::io::vtk::{write_vtp, Intact, VtkFrame};

    /// A fibre: its nodes' reference and current positions, and whether its bonds are intact.
    type Fibre = (Vec<[f64; 3]>, Vec<[f64; 3]>, bool);

    /// Writes a frame of fibres given as (reference, current) node positions, with the bonds
    /// along each fibre intact where `joined`, and `crosslinks` intact.
    fn frame(dir: &Path, fibres: &[Fibre], crosslinks: &[(u32, u32)]) -> std::path::PathBuf {
        let mut offsets = vec![0];
        let (mut x, mut reference, mut fibre, mut next) = (vec![], vec![], vec![], vec![]);
        for (k, (x0, now, joined)) in fibres.iter().enumerate() {
            for (a, b) in x0.iter().zip(now) {
                x.push(Vector3::from(*b));
                reference.push(Vector3::from(*a));
                fibre.push(k as u32);
                next.push(*joined);
            }
            offsets.push(x.len());
        }
        let zero = vec![Vector3::zeros(); x.len()];
        let path = dir.join("frame.vtp");
        write_vtp(
            &path,
            &offsets,
            &VtkFrame {
                time: 1.0,
                positions: &x,
                reference: &reference,
                velocity: &zero,
                force: &zero,
                damage: &vec![0.0; x.len()],
                fibre: &fibre,
                intact: Some(Intact {
                    next_intact: &next,
                    crosslinks,
                }),
                extra: &[],
            },
        )
        .unwrap();
        path
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
    }

    fn law() -> LjLaw {
        LjLaw::new(1.0, 1.0, 1.1, 1.0, 3.0, 1.0, false)
    }

    /// The x force on node `i` (at `a`) from a node at `b`, straight from the law.
    fn fx(a: [f64; 3], b: [f64; 3], v: f64) -> f64 {
        let d = Vector3::from(a) - Vector3::from(b);
        -law().de_dr(d.norm()) * v * v * d.x / d.norm()
    }

    #[test]
    fn counts_pairs_by_where_they_started_and_not_the_crosslinked_one() {
        let dir = tempfile::tempdir().unwrap();
        // Fibre 0 started left of x = 0, fibre 1 right of it, fibre 2 left again; all three
        // now lie far right of the plane, side by side. Fibre 3 spans the box (its ends set
        // the grips) and is far from the others.
        let a = [[50.0, 0.0, 0.0], [51.0, 0.0, 0.0]];
        let b = [[50.5, 1.2, 0.0], [51.5, 1.2, 0.0]];
        let c = [[50.0, -1.2, 0.0], [51.0, -1.2, 0.0]];
        let fibres = vec![
            (vec![[-5.0, 0.0, 0.0], [-4.0, 0.0, 0.0]], a.to_vec(), true),
            (vec![[4.0, 1.0, 0.0], [5.0, 1.0, 0.0]], b.to_vec(), true),
            (vec![[-5.0, 2.0, 0.0], [-4.0, 2.0, 0.0]], c.to_vec(), true),
            (
                vec![[-40.0, 9.0, 0.0], [40.0, 9.0, 0.0]],
                vec![[-40.0, 30.0, 0.0], [40.0, 30.0, 0.0]],
                false,
            ),
        ];
        // Intact crosslink between node 1 (fibre 0) and node 3 (fibre 1).
        let path = frame(dir.path(), &fibres, &[(1, 3)]);
        let v = 1.13;
        let got = cut_pairs(&path, 1.0, &law(), v, 2.0, [true, false], Some(-1.0)).unwrap();
        // Across the plane: fibre 0 and fibre 2 (left) against fibre 1 (right), less the
        // crosslinked pair (1, 3); fibres 0 and 2 are on the same side, fibre 3 too far.
        let want = fx(a[0], b[0], v)
            + fx(a[0], b[1], v)
            + fx(a[1], b[0], v)
            + fx(c[0], b[0], v)
            + fx(c[0], b[1], v)
            + fx(c[1], b[0], v)
            + fx(c[1], b[1], v);
        assert_eq!(got.pairs, 7);
        assert!(close(got.force_x_pN, want), "{} vs {want}", got.force_x_pN);
        assert!(got.force_x_pN != 0.0);
        assert_eq!(got.near_plane_pairs, 0);
        let (lo, hi) = got.mid_x_nm.unwrap();
        assert!(close(lo, 50.25) && close(hi, 51.25), "{lo} {hi}");
        // Only fibre 3 started within 2 nm of the faces x0 = ±40: nothing across the plane
        // hangs from a grip.
        assert_eq!(got.gripped_pairs, 0);
        assert_eq!(got.engine_vdw_x_pN, Some(-1.0));
        let counted = [
            (a[0], b[0]),
            (a[0], b[1]),
            (a[1], b[0]),
            (c[0], b[0]),
            (c[0], b[1]),
            (c[1], b[0]),
            (c[1], b[1]),
        ];
        let repulsive = counted
            .iter()
            .filter(|(p, q)| law().de_dr((Vector3::from(*p) - Vector3::from(*q)).norm()) < 0.0)
            .count();
        assert_eq!(got.repulsive_pairs, repulsive);
    }

    #[test]
    fn a_piece_bonded_to_a_grip_node_is_gripped_and_a_broken_one_is_not() {
        let dir = tempfile::tempdir().unwrap();
        // Fibre 0 runs from the left face to x0 = -1, fibre 1 from x0 = 1 to the right face;
        // their inner ends now touch across the plane. With the fibres' bonds intact both
        // inner nodes hang from a grip; with them broken, neither does.
        for joined in [true, false] {
            let fibres = vec![
                (
                    vec![[-20.0, 0.0, 0.0], [-1.0, 0.0, 0.0]],
                    vec![[-20.0, 0.0, 0.0], [-0.6, 0.0, 0.0]],
                    joined,
                ),
                (
                    vec![[1.0, 0.0, 0.0], [20.0, 0.0, 0.0]],
                    vec![[0.6, 0.0, 0.0], [20.0, 0.0, 0.0]],
                    joined,
                ),
            ];
            let path = frame(dir.path(), &fibres, &[]);
            let got = cut_pairs(&path, 1.0, &law(), 1.0, 2.0, [true, false], None).unwrap();
            assert_eq!(got.pairs, 1);
            assert_eq!(got.near_plane_pairs, 1);
            assert!(
                got.force_x_pN < 0.0,
                "a repulsive pair pushes the left node left"
            );
            assert_eq!(got.repulsive_pairs, 1);
            assert_eq!(got.gripped_pairs, usize::from(joined));
        }
    }
}
