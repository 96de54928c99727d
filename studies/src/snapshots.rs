//! Pictures of the deformed network at the paper's snapshot times (as its Figs. 5, 7, 9, 10,
//! 12), drawn from the VTK frames a run wrote: top view (x, y) of every node, coloured by
//! damage (fraction of its bonds broken). PNG only: an SVG of 27k nodes per panel would be
//! megabytes of circles.

use perinet::{Error, Result};
use plotters::prelude::*;
use std::path::Path;

pub struct Frame {
    pub time: f64,
    pub xy: Vec<(f64, f64)>,
    pub damage: Vec<f64>,
}

pub(crate) fn bad(path: &Path, what: &str) -> Error {
    Error::Parse {
        path: path.to_path_buf(),
        message: what.to_string(),
    }
}

/// The frames of `run_dir/run.pvd`, in time order: (time, file).
pub fn frame_list(run_dir: &Path) -> Result<Vec<(f64, std::path::PathBuf)>> {
    let pvd = run_dir.join("run.pvd");
    let text = std::fs::read_to_string(&pvd).map_err(|e| Error::io(&pvd, e))?;
    let attr = |line: &str, key: &str| -> Option<String> {
        let k = format!("{key}=\"");
        let a = line.find(&k)? + k.len();
        let b = line[a..].find('"')? + a;
        Some(line[a..b].to_string())
    };
    let mut out = Vec::new();
    for line in text.lines().filter(|l| l.contains("<DataSet")) {
        let t = attr(line, "timestep").and_then(|t| t.parse::<f64>().ok());
        let f = attr(line, "file");
        if let (Some(t), Some(f)) = (t, f) {
            out.push((t, run_dir.join(f)));
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}

/// The one inline PolyData piece of a perinet frame.
pub fn read_piece(path: &Path) -> Result<vtkio::model::PolyDataPiece> {
    use vtkio::model::{DataSet, Piece};
    let vtk = vtkio::Vtk::import(path).map_err(|e| bad(path, &format!("vtkio: {e}")))?;
    let DataSet::PolyData { pieces, .. } = vtk.data else {
        return Err(bad(path, "not PolyData"));
    };
    let Some(Piece::Inline(p)) = pieces.into_iter().next() else {
        return Err(bad(path, "no inline piece"));
    };
    Ok(*p)
}

/// A named data array of `arrays` (a piece's point or cell data) as numbers.
pub fn array(arrays: &[vtkio::model::Attribute], name: &str) -> Option<Vec<f64>> {
    arrays.iter().find_map(|a| match a {
        vtkio::model::Attribute::DataArray(d) if d.name == name => d.data.clone().cast_into(),
        _ => None,
    })
}

/// A piece's point coordinates as numbers (x, y, z per point).
pub fn points(path: &Path, p: &vtkio::model::PolyDataPiece) -> Result<Vec<f64>> {
    p.points
        .clone()
        .cast_into::<f64>()
        .ok_or_else(|| bad(path, "points are not numbers"))
}

/// Reads node positions and damage from one frame.
pub fn read_frame(path: &Path, time: f64) -> Result<Frame> {
    let p = read_piece(path)?;
    let pts = points(path, &p)?;
    let damage = array(&p.data.point, "damage").unwrap_or_else(|| vec![0.0; pts.len() / 3]);
    Ok(Frame {
        time,
        xy: pts.chunks(3).map(|c| (c[0], c[1])).collect(),
        damage,
    })
}

/// The frames of a run nearest to the given times.
pub fn frames_at(run_dir: &Path, times: &[f64]) -> Result<Vec<Frame>> {
    let list = frame_list(run_dir)?;
    let mut out = Vec::new();
    for &t in times {
        if let Some((tt, f)) = list
            .iter()
            .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
        {
            out.push(read_frame(f, *tt)?);
        }
    }
    Ok(out)
}

fn damage_colour(d: f64) -> RGBColor {
    let t = (d / 0.5).clamp(0.0, 1.0);
    let mix = |a: f64, b: f64| (a + (b - a) * t).round() as u8;
    RGBColor(mix(40.0, 215.0), mix(70.0, 40.0), mix(160.0, 30.0))
}

/// Draws panels (label, frame) side by side in rows of `cols` into `dir/stem.png`.
pub fn render(
    panels: &[(String, &Frame)],
    cols: usize,
    title: &str,
    dir: &Path,
    stem: &str,
) -> Result<()> {
    crate::plot::register_font();
    let err = |e: &dyn std::fmt::Display| Error::Other(format!("snapshot plot: {e}"));
    let n = panels.len().max(1);
    let cols = cols.clamp(1, n);
    let rows = n.div_ceil(cols);
    let size = (420 * cols as u32, 420 * rows as u32 + 40);
    // One box for all panels: the 0.2-99.8 % range of every frame's x and y (fragments that
    // fly far would otherwise shrink the network to a dot).
    let mut xs: Vec<f64> = Vec::new();
    let mut ys: Vec<f64> = Vec::new();
    for (_, f) in panels {
        xs.extend(f.xy.iter().map(|p| p.0));
        ys.extend(f.xy.iter().map(|p| p.1));
    }
    xs.sort_by(|a, b| a.total_cmp(b));
    ys.sort_by(|a, b| a.total_cmp(b));
    let q = |v: &[f64], p: f64| {
        v.get(((v.len().max(1) - 1) as f64 * p) as usize)
            .copied()
            .unwrap_or(0.0)
    };
    let half = (q(&xs, 0.998) - q(&xs, 0.002))
        .max(q(&ys, 0.998) - q(&ys, 0.002))
        .max(1.0)
        * 0.55;
    let (cx, cy) = (
        0.5 * (q(&xs, 0.998) + q(&xs, 0.002)),
        0.5 * (q(&ys, 0.998) + q(&ys, 0.002)),
    );
    let path = dir.join(format!("{stem}.png"));
    let root = BitMapBackend::new(&path, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root
        .titled(title, ("sans-serif", 22))
        .map_err(|e| err(&e))?;
    let areas = root.split_evenly((rows, cols));
    for ((label, f), area) in panels.iter().zip(areas) {
        let mut chart = ChartBuilder::on(&area)
            .caption(label, ("sans-serif", 17))
            .margin(6)
            .x_label_area_size(22)
            .y_label_area_size(40)
            .build_cartesian_2d(cx - half..cx + half, cy - half..cy + half)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(5)
            .y_labels(5)
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(|e| err(&e))?;
        chart
            .draw_series(
                f.xy.iter()
                    .zip(&f.damage)
                    .map(|(&p, &d)| Circle::new(p, 1, damage_colour(d).filled())),
            )
            .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}
