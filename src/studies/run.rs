//! Running one scene of a study into its own folder, reading its history back, and the
//! numbers the studies take from a history (peak force, work at a time, saw-tooth peaks,
//! lateral contraction).
//!
//! A run folder holds the exact scene it ran (`scene.toml`, runnable with `perinet run`),
//! the driver's `history.csv`, `summary.json` and VTK frames, and for runs loaded along one
//! axis `lateral.csv`. A folder whose `scene.toml` matches the scene to run and that has a
//! finished `summary.json` is not run again, so an interrupted `perinet study` resumes.

use crate::error::{Error, Result};
use crate::integrate::driver::{self, RunOptions};
use crate::integrate::Simulation;
use crate::io::atomic;
use crate::scene::{LoadMode, Scene};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The columns of `history.csv` the studies use, by name.
#[derive(Debug, Clone, Default)]
pub struct History {
    pub cols: HashMap<String, Vec<f64>>,
}

impl History {
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .unwrap_or("")
            .split(',')
            .map(|s| s.trim().to_string())
            .collect();
        let mut cols: Vec<Vec<f64>> = vec![Vec::new(); header.len()];
        for (n, line) in lines.enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            for (k, f) in line.split(',').enumerate().take(header.len()) {
                let v: f64 = f.trim().parse().map_err(|_| Error::Line {
                    path: path.to_path_buf(),
                    line: n + 2,
                    message: format!("`{f}` is not a number"),
                })?;
                cols[k].push(v);
            }
        }
        Ok(History {
            cols: header.into_iter().zip(cols).collect(),
        })
    }

    pub fn col(&self, name: &str) -> &[f64] {
        self.cols.get(name).map_or(&[], |v| v.as_slice())
    }
    pub fn time(&self) -> &[f64] {
        self.col("time_ns")
    }
    pub fn len(&self) -> usize {
        self.time().len()
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    pub fn last(&self, name: &str) -> f64 {
        self.col(name).last().copied().unwrap_or(f64::NAN)
    }
    /// Column `name` against time, as points.
    pub fn series(&self, name: &str, scale: f64) -> Vec<(f64, f64)> {
        self.time()
            .iter()
            .zip(self.col(name))
            .map(|(&t, &v)| (t, v * scale))
            .collect()
    }
    /// Linear interpolation of `name` at time t; None past the end of the run.
    pub fn at(&self, name: &str, t: f64) -> Option<f64> {
        interp(self.time(), self.col(name), t)
    }
}

pub fn interp(ts: &[f64], ys: &[f64], t: f64) -> Option<f64> {
    if ts.is_empty() || t > *ts.last()? + 1e-9 || t < ts[0] {
        return None;
    }
    let k = ts.partition_point(|&x| x < t);
    if k == 0 {
        return Some(ys[0]);
    }
    if k >= ts.len() {
        return ys.last().copied();
    }
    let (t0, t1) = (ts[k - 1], ts[k]);
    let w = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
    Some(ys[k - 1] + w * (ys[k] - ys[k - 1]))
}

/// Centred moving average over `half` samples on each side.
pub fn smooth(y: &[f64], half: usize) -> Vec<f64> {
    (0..y.len())
        .map(|i| {
            let a = i.saturating_sub(half);
            let b = (i + half + 1).min(y.len());
            y[a..b].iter().sum::<f64>() / (b - a) as f64
        })
        .collect()
}

/// Half-width (samples) of the smoothing behind "peak force": ±0.5 ns at 0.1 ns rows.
pub const SMOOTH_HALF: usize = 5;

/// Peak force: the largest value of the force history after a ±0.5 ns moving average (the
/// raw 0.1 ns samples carry elastic-wave ringing), with its time.
pub fn peak(t: &[f64], f: &[f64]) -> (f64, f64) {
    let s = smooth(f, SMOOTH_HALF);
    s.iter()
        .zip(t)
        .fold((f64::NEG_INFINITY, 0.0), |(b, tb), (&v, &tt)| {
            if v > b {
                (v, tt)
            } else {
                (b, tb)
            }
        })
}

/// Saw-tooth peaks: maxima of the smoothed force that rise at least `frac`·peak above the
/// preceding trough and are followed by a drop of at least `frac`·peak (a hysteresis count,
/// so ringing below the threshold is not counted). The main peak counts as one.
pub fn sawtooth_peaks(f: &[f64], frac: f64) -> usize {
    let s = smooth(f, SMOOTH_HALF);
    let top = s.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if top.is_nan() || top <= 0.0 {
        return 0;
    }
    let d = frac * top;
    let mut count = 0;
    let mut rising = true;
    let mut trough = s.first().copied().unwrap_or(0.0).min(0.0);
    let mut hi = f64::NEG_INFINITY;
    let mut lo = f64::INFINITY;
    for &v in &s {
        if rising {
            hi = hi.max(v);
            if hi - trough >= d && hi - v >= d {
                count += 1;
                rising = false;
                lo = v;
            }
        } else {
            lo = lo.min(v);
            if v - lo >= d {
                rising = true;
                trough = lo;
                hi = v;
            }
        }
    }
    count
}

/// v0 ∫ F dt by the trapezoidal rule over the history rows (zJ).
pub fn work_of(t: &[f64], f: &[f64], v0: f64) -> Vec<f64> {
    let mut w = vec![0.0; t.len()];
    for k in 1..t.len() {
        w[k] = w[k - 1] + 0.5 * (t[k] - t[k - 1]) * (f[k] + f[k - 1]) * v0;
    }
    w
}

/// One finished run of a study.
#[derive(Debug, Clone)]
pub struct RunResult {
    pub name: String,
    pub dir: PathBuf,
    pub history: History,
    /// `lateral.csv` columns for runs loaded along x only.
    pub lateral: Option<History>,
    pub summary: serde_json::Value,
    /// Wall time of the run itself (s), from its summary (also when it was reused).
    pub wall_s: f64,
    pub reused: bool,
}

impl RunResult {
    pub fn summary_f64(&self, path: &[&str]) -> f64 {
        let mut v = &self.summary;
        for p in path {
            v = &v[*p];
        }
        v.as_f64().unwrap_or(f64::NAN)
    }
    pub fn fibres(&self) -> usize {
        self.summary_f64(&["derived", "counts", "fibres"]) as usize
    }
    pub fn peak_x(&self) -> (f64, f64) {
        peak(self.history.time(), self.history.col("force_x_pN"))
    }
    pub fn peak_y(&self) -> (f64, f64) {
        peak(self.history.time(), self.history.col("force_y_pN"))
    }
}

/// Lateral measure of a uniaxial run, sampled at every history row: the y positions of the
/// free (ungripped) nodes whose reference x lies in the middle third of the specimen.
#[derive(Default)]
struct Lateral {
    text: String,
    band: Vec<u32>,
    first: Option<(f64, f64)>,
}

impl Lateral {
    const HEADER: &'static str =
        "time_ns,strain,median_abs_y_nm,y_p05_nm,y_p95_nm,span_nm,lateral_strain,median_abs_y_ratio";

    fn observe(&mut self, sim: &Simulation) {
        let m = &sim.model;
        if self.band.is_empty() {
            let [lo, hi] = m.net.bounds;
            let third = (hi.x - lo.x) / 6.0;
            let c = 0.5 * (lo.x + hi.x);
            let gripped: std::collections::HashSet<u32> = m
                .load
                .grips
                .as_ref()
                .map(|g| g.nodes.iter().copied().collect())
                .unwrap_or_default();
            self.band = (0..m.net.nodes() as u32)
                .filter(|&i| (m.net.x0[i as usize].x - c).abs() <= third && !gripped.contains(&i))
                .collect();
        }
        let mut ys: Vec<f64> = self
            .band
            .iter()
            .map(|&i| sim.state.x[i as usize].y)
            .collect();
        if ys.is_empty() {
            return;
        }
        ys.sort_by(|a, b| a.total_cmp(b));
        let q = |p: f64| ys[((ys.len() - 1) as f64 * p).round() as usize];
        let mut abs: Vec<f64> = ys.iter().map(|y| y.abs()).collect();
        abs.sort_by(|a, b| a.total_cmp(b));
        let med = abs[abs.len() / 2];
        let (p05, p95) = (q(0.05), q(0.95));
        let span = p95 - p05;
        let (span0, med0) = *self.first.get_or_insert((span, med));
        self.text.push_str(&format!(
            "{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?}\n",
            sim.state.t,
            sim.strain(),
            med,
            p05,
            p95,
            span,
            span / span0 - 1.0,
            med / med0
        ));
    }
}

/// Options every study run shares.
#[derive(Debug, Clone)]
pub struct Runner {
    pub threads: usize,
    /// Print a line per run.
    pub verbose: bool,
    /// Folders whose `*/*/scene.key` are searched for a finished run of the same scene
    /// (another study's run of the same physics, e.g. S4's vdW run is S2's l = 200 run).
    pub share_roots: Vec<PathBuf>,
}

/// The scene without its title: two runs with equal keys compute the same thing.
fn key_of(scene: &Scene) -> Result<String> {
    let mut s = scene.clone();
    s.title.clear();
    super::scenes::to_toml(&s)
}

const SHARED: [&str; 3] = ["history.csv", "summary.json", "lateral.csv"];

impl Runner {
    fn find_shared(&self, key: &str, dir: &Path) -> Option<PathBuf> {
        for root in &self.share_roots {
            let Ok(studies) = std::fs::read_dir(root) else {
                continue;
            };
            for st in studies.flatten() {
                let Ok(runs) = std::fs::read_dir(st.path()) else {
                    continue;
                };
                for r in runs.flatten() {
                    let p = r.path();
                    if p == dir || !p.join("summary.json").exists() {
                        continue;
                    }
                    if std::fs::read_to_string(p.join("scene.key")).is_ok_and(|k| k == key) {
                        return Some(p);
                    }
                }
            }
        }
        None
    }
}

impl Runner {
    /// Runs `scene` into `dir` (or reuses a finished identical run there).
    pub fn run(&self, scene: &Scene, dir: &Path, name: &str) -> Result<RunResult> {
        let text = super::scenes::to_toml(scene)?;
        let scene_file = dir.join("scene.toml");
        let summary_file = dir.join("summary.json");
        let uniaxial = scene.loading.mode == LoadMode::Uniaxial;
        let same = std::fs::read_to_string(&scene_file).is_ok_and(|t| t == text)
            && summary_file.exists()
            && (!uniaxial || dir.join("lateral.csv").exists());
        let key = key_of(scene)?;
        let mut reused = same;
        if !same {
            if let Some(src) = self.find_shared(&key, dir) {
                std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
                for f in SHARED {
                    if src.join(f).exists() {
                        std::fs::copy(src.join(f), dir.join(f))
                            .map_err(|e| Error::io(dir.join(f), e))?;
                    }
                }
                let note = format!(
                    "The same scene (up to its title) ran in {}; its history, summary and \
                     lateral measure were copied here, its VTK frames are there.\n",
                    src.display()
                );
                atomic::write(&dir.join("reused_from.txt"), note.as_bytes())?;
                atomic::write(&dir.join("scene.key"), key.as_bytes())?;
                atomic::write(&scene_file, text.as_bytes())?;
                reused = true;
            }
        }
        if !reused {
            let ls = super::scenes::load(scene, &scene_file.display().to_string())?;
            std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
            let _ = std::fs::remove_file(&summary_file);
            let mut lat = Lateral::default();
            let opts = RunOptions {
                out: dir.to_path_buf(),
                threads: self.threads,
                quiet: true,
                resume: false,
            };
            let res = if uniaxial {
                driver::run_observed(&ls, &opts, &mut |s| lat.observe(s))
            } else {
                driver::run(&ls, &opts)
            };
            if uniaxial {
                let body = format!("{}\n{}", Lateral::HEADER, lat.text);
                atomic::write(&dir.join("lateral.csv"), body.as_bytes())?;
            }
            // A run that stopped non-finite keeps its partial history; the study reports it.
            if let Err(e) = res {
                if !summary_file.exists() {
                    return Err(e);
                }
                eprintln!("warning: {name}: {e}");
            }
            atomic::write(&scene_file, text.as_bytes())?;
            atomic::write(&dir.join("scene.key"), key.as_bytes())?;
        }
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(&summary_file).map_err(|e| Error::io(&summary_file, e))?,
        )
        .map_err(|e| Error::Parse {
            path: summary_file.clone(),
            message: e.to_string(),
        })?;
        let history = History::read(&dir.join("history.csv"))?;
        let lateral = if uniaxial {
            Some(History::read(&dir.join("lateral.csv"))?)
        } else {
            None
        };
        let wall_s = summary["wall_s"].as_f64().unwrap_or(f64::NAN);
        if self.verbose {
            eprintln!(
                "  {name}: {} {:.1} s{}",
                dir.display(),
                wall_s,
                if reused { " (reused)" } else { "" }
            );
        }
        Ok(RunResult {
            name: name.to_string(),
            dir: dir.to_path_buf(),
            history,
            lateral,
            summary,
            wall_s,
            reused,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sawtooth_counts_separated_peaks_only() {
        // Two clear peaks (1.0 and 0.8) separated by a drop to 0.2, plus ringing of 2 %.
        let f: Vec<f64> = (0..400)
            .map(|k| {
                let t = k as f64 / 100.0;
                let base =
                    (-(t - 1.0).powi(2) * 8.0).exp() + 0.8 * (-(t - 3.0).powi(2) * 8.0).exp();
                base + 0.02 * (k as f64 * 2.0).sin()
            })
            .collect();
        assert_eq!(sawtooth_peaks(&f, 0.1), 2);
        let one: Vec<f64> = (0..200).map(|k| (k as f64 / 50.0).sin().max(0.0)).collect();
        assert_eq!(sawtooth_peaks(&one, 0.1), 1);
    }

    #[test]
    fn interp_and_work() {
        let t = [0.0, 1.0, 2.0];
        assert_eq!(interp(&t, &[0.0, 2.0, 4.0], 1.5), Some(3.0));
        assert_eq!(interp(&t, &[0.0, 2.0, 4.0], 2.5), None);
        let w = work_of(&t, &[1.0, 1.0, 1.0], 2.0);
        assert_eq!(w, vec![0.0, 2.0, 4.0]);
    }
}
