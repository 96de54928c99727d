//! Figures of the studies, each written twice: SVG (vector, text as text) and PNG (bitmap).
//!
//! Text in the PNGs is drawn by plotters' `ab_glyph` rasteriser from DejaVu Sans, embedded
//! in the binary (`assets/fonts`, Bitstream Vera licence): no font-kit, no fontconfig, no
//! system font lookup, so a figure looks the same on every machine and in CI.

use perinet::{Error, Result};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
const SIZE: (u32, u32) = (900, 600);

pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded font is a valid TTF; failure here is a build defect.
        if plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_err() {
            panic!("embedded DejaVu Sans does not parse");
        }
    });
}

/// Colour of series k (a palette that stays distinct in print).
pub fn colour(k: usize) -> RGBColor {
    const P: [RGBColor; 8] = [
        RGBColor(0, 114, 178),
        RGBColor(213, 94, 0),
        RGBColor(0, 158, 115),
        RGBColor(204, 121, 167),
        RGBColor(86, 180, 233),
        RGBColor(230, 159, 0),
        RGBColor(0, 0, 0),
        RGBColor(120, 120, 120),
    ];
    P[k % P.len()]
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mark {
    Line,
    Points,
    LinePoints,
}

#[derive(Debug, Clone)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub mark: Mark,
    pub colour: usize,
    /// Symmetric y error bar of each point.
    pub err: Option<Vec<f64>>,
    /// Thin line (for many overlaid runs).
    pub thin: bool,
    /// The series comes from runs that failed their checks: drawn dashed (lines) or as
    /// crosses (points), and its label says so.
    pub invalid: bool,
}

impl Series {
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>, colour: usize) -> Self {
        Series {
            label: label.into(),
            points,
            mark: Mark::Line,
            colour,
            err: None,
            thin: false,
            invalid: false,
        }
    }
    pub fn points(label: impl Into<String>, points: Vec<(f64, f64)>, colour: usize) -> Self {
        Series {
            mark: Mark::LinePoints,
            ..Series::line(label, points, colour)
        }
    }
    /// Marks the series as coming from invalid runs (when `invalid`).
    pub fn invalid_if(mut self, invalid: bool) -> Self {
        if invalid {
            self.invalid = true;
            if !self.label.is_empty() {
                self.label.push_str(" (invalid run)");
            }
        }
        self
    }
}

#[derive(Debug, Clone, Default)]
pub struct Figure {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Plot log10(x) with labels in x.
    pub log_x: bool,
    /// Plot log10(y) with labels in y (points with y <= 0 are left out).
    pub log_y: bool,
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    /// Horizontal reference lines (e.g. ratio 1).
    pub hlines: Vec<f64>,
    /// Legend in the lower left instead of the upper right.
    pub legend_lower_left: bool,
}

fn err(e: impl std::fmt::Display) -> Error {
    Error::Other(format!("plot: {e}"))
}

fn bounds(fig: &Figure) -> ((f64, f64), (f64, f64)) {
    let tx = |x: f64| if fig.log_x { x.log10() } else { x };
    let ty = |y: f64| if fig.log_y { y.log10() } else { y };
    let mut xs = (f64::INFINITY, f64::NEG_INFINITY);
    let mut ys = (f64::INFINITY, f64::NEG_INFINITY);
    for s in &fig.series {
        for (k, &(x, y)) in s.points.iter().enumerate() {
            if !(tx(x).is_finite() && ty(y).is_finite()) {
                continue;
            }
            let e = s.err.as_ref().map_or(0.0, |e| e[k].abs());
            xs = (xs.0.min(tx(x)), xs.1.max(tx(x)));
            if fig.log_y {
                ys = (ys.0.min(ty(y)), ys.1.max(ty(y)));
            } else {
                ys = (ys.0.min(y - e), ys.1.max(y + e));
            }
        }
    }
    for &h in &fig.hlines {
        ys = (ys.0.min(ty(h)), ys.1.max(ty(h)));
    }
    if !xs.0.is_finite() {
        xs = (0.0, 1.0);
    }
    if !ys.0.is_finite() {
        ys = (0.0, 1.0);
    }
    let pad = |(a, b): (f64, f64), f: f64| {
        let w = if b > a { b - a } else { 1.0 };
        (a - f * w, b + f * w)
    };
    let x = fig
        .x_range
        .map(|(a, b)| (tx(a), tx(b)))
        .unwrap_or(pad(xs, 0.02));
    let y = fig
        .y_range
        .map(|(a, b)| (ty(a), ty(b)))
        .unwrap_or(pad(ys, 0.05));
    (x, y)
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, fig: &Figure) -> Result<()> {
    root.fill(&WHITE).map_err(err)?;
    let ((x0, x1), (y0, y1)) = bounds(fig);
    let mut chart = ChartBuilder::on(&root)
        .caption(&fig.title, ("sans-serif", 22))
        .margin(14)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    let (log_x, log_y) = (fig.log_x, fig.log_y);
    let fmt = |log: bool, v: f64| {
        if log {
            format!("{:.1e}", 10f64.powf(v))
        } else {
            // + 0.0 turns a rounded −0 into 0.
            format!("{}", (v * 1000.0).round() / 1000.0 + 0.0)
        }
    };
    let xfmt = move |v: &f64| fmt(log_x, *v);
    let yfmt = move |v: &f64| fmt(log_y, *v);
    let tx = move |x: f64| if log_x { x.log10() } else { x };
    let ty = move |y: f64| if log_y { y.log10() } else { y };
    chart
        .configure_mesh()
        .x_desc(&fig.x_label)
        .y_desc(&fig.y_label)
        .x_label_formatter(&xfmt)
        .y_label_formatter(&yfmt)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;
    for &h in &fig.hlines {
        chart
            .draw_series(LineSeries::new(
                vec![(x0, ty(h)), (x1, ty(h))],
                RGBColor(150, 150, 150).stroke_width(1),
            ))
            .map_err(err)?;
    }
    let mut any_label = false;
    for s in &fig.series {
        let c = colour(s.colour);
        let width = if s.thin { 1 } else { 2 };
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .map(|&(x, y)| (tx(x), ty(y)))
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect();
        if let (Some(e), false) = (&s.err, log_y) {
            let bars: Vec<_> = s
                .points
                .iter()
                .zip(e)
                .filter(|((x, y), e)| x.is_finite() && y.is_finite() && e.is_finite())
                .map(|(&(x, y), &e)| {
                    PathElement::new(vec![(tx(x), y - e), (tx(x), y + e)], c.stroke_width(2))
                })
                .collect();
            chart.draw_series(bars).map_err(err)?;
        }
        let marks = |chart: &mut ChartContext<DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>| {
            if s.invalid {
                chart
                    .draw_series(pts.iter().map(|&p| Cross::new(p, 5, c.stroke_width(2))))
                    .map(|_| ())
            } else {
                chart
                    .draw_series(pts.iter().map(|&p| Circle::new(p, 4, c.filled())))
                    .map(|_| ())
            }
        };
        let anno = match s.mark {
            Mark::Line | Mark::LinePoints => {
                if s.mark == Mark::LinePoints {
                    marks(&mut chart).map_err(err)?;
                }
                if s.invalid {
                    chart
                        .draw_series(DashedLineSeries::new(
                            pts.clone(),
                            6,
                            5,
                            c.stroke_width(width),
                        ))
                        .map_err(err)?
                } else {
                    chart
                        .draw_series(LineSeries::new(pts.clone(), c.stroke_width(width)))
                        .map_err(err)?
                }
            }
            Mark::Points => {
                marks(&mut chart).map_err(err)?;
                // An empty series carries the legend entry.
                chart
                    .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                    .map_err(err)?
            }
        };
        if !s.label.is_empty() {
            any_label = true;
            // The legend's sample as the series is drawn: solid, or dashed for an invalid
            // run (two strokes with a gap).
            let gap = if s.invalid { 4 } else { 0 };
            anno.label(&s.label).legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (8, 0)], c.stroke_width(3))
                    + PathElement::new(vec![(8 + gap, 0), (20, 0)], c.stroke_width(3))
            });
        }
    }
    if any_label {
        chart
            .configure_series_labels()
            .position(if fig.legend_lower_left {
                SeriesLabelPosition::LowerLeft
            } else {
                SeriesLabelPosition::UpperRight
            })
            .label_font(("sans-serif", 15))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(err)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

/// Writes `dir/stem.svg` and `dir/stem.png`.
pub fn save(fig: &Figure, dir: &Path, stem: &str) -> Result<()> {
    register_font();
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let svg = dir.join(format!("{stem}.svg"));
    draw(SVGBackend::new(&svg, SIZE).into_drawing_area(), fig)?;
    let png = dir.join(format!("{stem}.png"));
    draw(BitMapBackend::new(&png, SIZE).into_drawing_area(), fig)?;
    Ok(())
}

/// A table of values on a grid of categories, coloured about `centre` on a log scale.
#[derive(Debug, Clone, Default)]
pub struct Heatmap {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_ticks: Vec<String>,
    pub y_ticks: Vec<String>,
    /// values[row][col], rows along y.
    pub values: Vec<Vec<f64>>,
    /// Text in each cell (defaults to the value).
    pub text: Vec<Vec<String>>,
    pub centre: f64,
    /// Ratio to `centre` at which the colour saturates.
    pub saturate: f64,
}

fn heat_colour(v: f64, centre: f64, sat: f64) -> RGBColor {
    if !v.is_finite() || v <= 0.0 {
        return RGBColor(200, 200, 200);
    }
    let r = ((v / centre).ln() / sat.ln()).clamp(-1.0, 1.0);
    let mix = |a: u8, b: u8, t: f64| (a as f64 + (b as f64 - a as f64) * t).round() as u8;
    if r >= 0.0 {
        RGBColor(mix(255, 202, r), mix(255, 0, r), mix(255, 32, r))
    } else {
        RGBColor(mix(255, 5, -r), mix(255, 113, -r), mix(255, 176, -r))
    }
}

fn draw_heat<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, h: &Heatmap) -> Result<()> {
    root.fill(&WHITE).map_err(err)?;
    let nx = h.x_ticks.len();
    let ny = h.y_ticks.len();
    let mut chart = ChartBuilder::on(&root)
        .caption(&h.title, ("sans-serif", 22))
        .margin(14)
        .x_label_area_size(55)
        .y_label_area_size(80)
        .build_cartesian_2d(0f64..nx as f64, 0f64..ny as f64)
        .map_err(err)?;
    let xt = h.x_ticks.clone();
    let yt = h.y_ticks.clone();
    let tick = |ticks: &[String], v: f64| -> String {
        let i = (v - 0.5).round();
        if (v - 0.5 - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < ticks.len() {
            ticks[i as usize].clone()
        } else {
            String::new()
        }
    };
    let xf = |v: &f64| tick(&xt, *v);
    let yf = |v: &f64| tick(&yt, *v);
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(2 * nx + 1)
        .y_labels(2 * ny + 1)
        .x_desc(&h.x_label)
        .y_desc(&h.y_label)
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(err)?;
    let cell = |c: &mut ChartContext<DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
                i: usize,
                j: usize|
     -> Result<()> {
        let v = h.values[j][i];
        let col = heat_colour(v, h.centre, h.saturate);
        c.draw_series(std::iter::once(Rectangle::new(
            [(i as f64, j as f64), (i as f64 + 1.0, j as f64 + 1.0)],
            col.filled(),
        )))
        .map_err(err)?;
        let text = h
            .text
            .get(j)
            .and_then(|r| r.get(i))
            .cloned()
            .unwrap_or_else(|| format!("{v:.2}"));
        let style = TextStyle::from(("sans-serif", 15).into_font())
            .pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Center,
            ))
            .color(&BLACK);
        c.draw_series(std::iter::once(Text::new(
            text,
            (i as f64 + 0.5, j as f64 + 0.5),
            style,
        )))
        .map_err(err)?;
        Ok(())
    };
    for j in 0..ny {
        for i in 0..nx {
            cell(&mut chart, i, j)?;
        }
    }
    root.present().map_err(err)?;
    Ok(())
}

/// Writes `dir/stem.svg` and `dir/stem.png` of a heat map.
pub fn save_heatmap(h: &Heatmap, dir: &Path, stem: &str) -> Result<()> {
    register_font();
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let svg = dir.join(format!("{stem}.svg"));
    draw_heat(SVGBackend::new(&svg, SIZE).into_drawing_area(), h)?;
    let png = dir.join(format!("{stem}.png"));
    draw_heat(BitMapBackend::new(&png, SIZE).into_drawing_area(), h)?;
    Ok(())
}
