//! Running one job of a study into its own folder and reading its typed results back.
//!
//! A run folder holds the exact scene it ran (`scene.toml`, runnable with `perinet run`), the
//! driver's `history.csv`, `summary.json` (which names the engine and its checks) and VTK
//! frames, and for runs loaded along one axis `lateral.csv`. A finished folder is reused only
//! when its scene is the one to run *and* its summary names this engine
//! (`perinet::ENGINE`); a run from another engine, or from before engines named themselves,
//! is rerun with a note ([`StalePolicy::Rerun`]) or refused ([`StalePolicy::Refuse`]), never
//! reused silently. An identical finished run of this engine in a sibling study folder is
//! copied instead of run again (S4's vdW run is S2's l = 200 run).

use crate::measures;
use crate::scenes;
use perinet::integrate::driver::{self, RunOptions, Summary};
use perinet::integrate::Simulation;
use perinet::io::atomic;
use perinet::measure::History;
use perinet::scene::{LoadMode, Scene};
use perinet::{Error, Result, ENGINE};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

const SCENE_FILE: &str = "scene.toml";
const SUMMARY_FILE: &str = "summary.json";
const HISTORY_FILE: &str = "history.csv";
const KEY_FILE: &str = "scene.key";
pub const LATERAL_FILE: &str = "lateral.csv";
/// Where a copied run came from (its VTK frames stay there).
pub const REUSED_FILE: &str = "reused_from.json";

/// What to do with a finished run that another engine produced.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum StalePolicy {
    /// Run it again with this engine (and say so).
    #[default]
    Rerun,
    /// Stop with an error naming the run and both engines.
    Refuse,
}

/// How a run's results came to be in its folder.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum Origin {
    /// Run now.
    Ran,
    /// Run now because the cached run was from another engine (why).
    Rerun(String),
    /// A finished run of this engine already in the folder.
    Cached,
    /// Copied from a finished identical run of this engine in another folder.
    Copied(PathBuf),
}

/// When a run's energy residual reached half its largest |value|, and the run's end (ns).
pub type HalfTime = (f64, f64);

/// `reused_from.json`: the folder a copied run came from.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ReusedFrom {
    pub from: PathBuf,
    pub engine: String,
    pub note: String,
}

/// One row of `lateral.csv`: the lateral measure of a uniaxial run at a history row.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LateralRow {
    pub time_ns: f64,
    pub strain: f64,
    pub median_abs_y_nm: f64,
    pub y_p05_nm: f64,
    pub y_p95_nm: f64,
    pub span_nm: f64,
    /// span(t)/span(0) − 1: negative is contraction.
    pub lateral_strain: f64,
    pub median_abs_y_ratio: f64,
}

impl LateralRow {
    const HEADER: &'static str =
        "time_ns,strain,median_abs_y_nm,y_p05_nm,y_p95_nm,span_nm,lateral_strain,median_abs_y_ratio";

    fn fields(&self) -> [f64; 8] {
        [
            self.time_ns,
            self.strain,
            self.median_abs_y_nm,
            self.y_p05_nm,
            self.y_p95_nm,
            self.span_nm,
            self.lateral_strain,
            self.median_abs_y_ratio,
        ]
    }

    pub fn to_csv(rows: &[LateralRow]) -> String {
        let mut s = format!("{}\n", Self::HEADER);
        for r in rows {
            let f: Vec<String> = r.fields().iter().map(|v| format!("{v:?}")).collect();
            s.push_str(&f.join(","));
            s.push('\n');
        }
        s
    }

    pub fn read(path: &Path) -> Result<Vec<LateralRow>> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let mut lines = text.lines().enumerate();
        let bad = |line: usize, message: String| Error::Line {
            path: path.to_path_buf(),
            line,
            message,
        };
        match lines.next() {
            Some((_, h)) if h.trim() == Self::HEADER => {}
            other => {
                return Err(bad(
                    1,
                    format!(
                        "header `{}`; expected `{}`",
                        other.map_or("", |o| o.1),
                        Self::HEADER
                    ),
                ))
            }
        }
        let mut rows = Vec::new();
        for (n, line) in lines.filter(|(_, l)| !l.trim().is_empty()) {
            let v: Vec<f64> = line
                .split(',')
                .map(|f| f.trim().parse::<f64>())
                .collect::<std::result::Result<_, _>>()
                .map_err(|_| bad(n + 1, format!("`{line}` is not 8 numbers")))?;
            let [time_ns, strain, median_abs_y_nm, y_p05_nm, y_p95_nm, span_nm, lateral_strain, median_abs_y_ratio] =
                v[..]
            else {
                return Err(bad(n + 1, format!("{} fields; the header has 8", v.len())));
            };
            rows.push(LateralRow {
                time_ns,
                strain,
                median_abs_y_nm,
                y_p05_nm,
                y_p95_nm,
                span_nm,
                lateral_strain,
                median_abs_y_ratio,
            });
        }
        Ok(rows)
    }
}

/// The lateral measure of a uniaxial run, sampled at every history row by the driver's
/// observer: the y positions of the free (ungripped) nodes whose reference x lies in the
/// middle third of the specimen (a material band away from the grips).
#[derive(Default)]
struct Lateral {
    rows: Vec<LateralRow>,
    band: Vec<u32>,
    first: Option<(f64, f64)>,
}

impl Lateral {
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
        ys.sort_by(f64::total_cmp);
        let q = |p: f64| ys[((ys.len() - 1) as f64 * p).round() as usize];
        let mut abs: Vec<f64> = ys.iter().map(|y| y.abs()).collect();
        abs.sort_by(f64::total_cmp);
        let med = abs[abs.len() / 2];
        let (p05, p95) = (q(0.05), q(0.95));
        let span = p95 - p05;
        let (span0, med0) = *self.first.get_or_insert((span, med));
        self.rows.push(LateralRow {
            time_ns: sim.state.t,
            strain: sim.strain(),
            median_abs_y_nm: med,
            y_p05_nm: p05,
            y_p95_nm: p95,
            span_nm: span,
            lateral_strain: span / span0 - 1.0,
            median_abs_y_ratio: med / med0,
        });
    }
}

/// One finished run of a study, with the engine's typed results.
#[derive(Debug, Clone)]
pub struct RunResult {
    pub name: String,
    pub dir: PathBuf,
    pub scene: Scene,
    pub history: History,
    pub summary: Summary,
    /// `lateral.csv` for runs loaded along x only.
    pub lateral: Option<Vec<LateralRow>>,
    pub origin: Origin,
}

/// The vdW effect's part of the engine's derived report.
#[derive(Debug, Clone, Copy, Deserialize, Serialize)]
pub struct VdwNumbers {
    /// Adhesion energy per length of two straight touching fibres (zJ/nm).
    #[serde(
        rename = "vdw_adhesion_per_length_zJ_per_nm",
        alias = "vdw_adhesion_per_length"
    )]
    pub vdw_adhesion_per_length: f64,
    /// ½ E A s_c² (zJ/nm).
    #[serde(
        rename = "fracture_energy_per_length_zJ_per_nm",
        alias = "fracture_energy_per_length"
    )]
    pub fracture_energy_per_length: f64,
    /// Their ratio: the dimensionless vdW strength.
    pub vdw_strength_number: f64,
}

impl RunResult {
    pub fn valid(&self) -> bool {
        self.summary.checks.valid
    }
    /// Wall time of the run itself (s), from its summary (also when it was reused).
    pub fn wall_s(&self) -> f64 {
        self.summary.wall_s
    }
    pub fn reused(&self) -> bool {
        matches!(self.origin, Origin::Cached | Origin::Copied(_))
    }
    pub fn time(&self) -> Vec<f64> {
        self.history.time()
    }
    pub fn force_x(&self) -> Vec<f64> {
        self.history.series(|r| r.force_x_pN)
    }
    pub fn force_y(&self) -> Vec<f64> {
        self.history.series(|r| r.force_y_pN)
    }
    pub fn peak_x(&self) -> (f64, f64) {
        measures::peak(&self.time(), &self.force_x())
    }
    pub fn peak_y(&self) -> (f64, f64) {
        measures::peak(&self.time(), &self.force_y())
    }
    /// Paper Eq. 8 at time t (the engine's `work_zJ`), None past the end of the run.
    pub fn work_at(&self, t: f64) -> Option<f64> {
        measures::interp(&self.time(), &self.history.series(|r| r.work_zJ), t)
    }
    /// When the energy residual first reached half its largest |value| (ns), and the run's
    /// end: a residual from a start-up transient is there early. None without a residual.
    pub fn residual_half_time(&self) -> Option<HalfTime> {
        let rows = &self.history.rows;
        let largest = rows
            .iter()
            .fold(0.0f64, |a, r| a.max(r.energy_residual_zJ.abs()));
        if largest == 0.0 {
            return None;
        }
        let end = rows.last()?.time_ns;
        rows.iter()
            .find(|r| r.energy_residual_zJ.abs() >= 0.5 * largest)
            .map(|r| (r.time_ns, end))
    }
    pub fn work_end(&self) -> f64 {
        self.history.rows.last().map_or(f64::NAN, |r| r.work_zJ)
    }
    /// The two terms of paper Eq. 8 at every row: v0∫F_x dt and v0∫F_y dt.
    pub fn work_axes(&self) -> (Vec<f64>, Vec<f64>) {
        let (t, v0) = (self.time(), self.scene.loading.velocity);
        (
            perinet::measure::work_of(&t, &self.force_x(), v0),
            perinet::measure::work_of(&t, &self.force_y(), v0),
        )
    }
    /// When the smoothed F_x first falls below `frac` of its peak after the peak.
    pub fn failure_time(&self, frac: f64) -> Option<f64> {
        measures::failure_time(&self.time(), &self.force_x(), frac)
    }
    /// Broken bonds at time t (interpolated).
    pub fn broken_at(&self, t: f64) -> f64 {
        let b: Vec<f64> = self
            .history
            .broken_bonds()
            .iter()
            .map(|&b| b as f64)
            .collect();
        measures::interp(&self.time(), &b, t).unwrap_or(f64::NAN)
    }
    pub fn broken_end(&self) -> usize {
        self.summary.broken_bonds
    }
    pub fn broken_crosslinks_end(&self) -> usize {
        self.summary.broken_crosslinks
    }
    /// The x-cut part of the vdW effect, if the run has vdW.
    pub fn vdw_part_x(&self) -> Option<Vec<f64>> {
        self.history.part(perinet::effects::vdw::NAME, 0)
    }
    /// Largest |vdW part of F_x| up to time `until`, over the peak F_x (0 without vdW).
    pub fn vdw_share(&self, until: f64) -> f64 {
        let Some(v) = self.vdw_part_x() else {
            return 0.0;
        };
        let m = self
            .time()
            .iter()
            .zip(v)
            .filter(|(t, _)| **t <= until)
            .map(|(_, f)| f.abs())
            .fold(0.0, f64::max);
        m / self.peak_x().0
    }
    /// The engine's vdW numbers (adhesion, fracture energy per length, their ratio).
    pub fn vdw_numbers(&self) -> Option<VdwNumbers> {
        self.summary.derived.effect_report::<VdwNumbers>()
    }
    pub fn kept_fibres(&self) -> usize {
        self.summary.derived.counts.kept_fibres
    }
    /// The lateral measure at time t, interpolated.
    pub fn lateral_at(&self, t: f64, get: fn(&LateralRow) -> f64) -> f64 {
        let Some(rows) = &self.lateral else {
            return f64::NAN;
        };
        let ts: Vec<f64> = rows.iter().map(|r| r.time_ns).collect();
        let ys: Vec<f64> = rows.iter().map(get).collect();
        measures::interp(&ts, &ys, t).unwrap_or(f64::NAN)
    }
    /// The lateral strain at the last row and the strain there.
    pub fn lateral_end(&self) -> (f64, f64) {
        self.lateral
            .as_ref()
            .and_then(|r| r.last())
            .map_or((f64::NAN, f64::NAN), |r| (r.lateral_strain, r.strain))
    }
    /// Where the run's VTK frames are: its folder, or the folder it was copied from.
    pub fn frames_dir(&self) -> PathBuf {
        frames_dir(&self.dir)
    }
}

/// Where a run folder's VTK frames are: the folder, or the one `reused_from.json` names
/// (relative to the folder, or absolute as older studies wrote it), followed along a chain
/// of copies of copies.
pub fn frames_dir(run_dir: &Path) -> PathBuf {
    let mut dir = run_dir.to_path_buf();
    for _ in 0..8 {
        if dir.join("run.pvd").exists() {
            break;
        }
        let Some(from) = std::fs::read_to_string(dir.join(REUSED_FILE))
            .ok()
            .and_then(|t| serde_json::from_str::<ReusedFrom>(&t).ok())
            .map(|r| dir.join(r.from))
        else {
            break;
        };
        dir = from;
    }
    dir
}

/// Why the finished run in `dir` cannot be reused by this engine, or None if it can.
pub fn stale_reason(dir: &Path) -> Option<String> {
    match Summary::read(&dir.join(SUMMARY_FILE)) {
        Err(e) => Some(format!(
            "its summary.json names no engine (written before runs named their engine, or not \
             a perinet summary: {e})"
        )),
        Ok(s) if s.engine != ENGINE => Some(format!("it ran on {}, this is {ENGINE}", s.engine)),
        Ok(_) => None,
    }
}

/// Options every study run shares.
#[derive(Debug, Clone, Default)]
pub struct Runner {
    /// Worker threads per run (0: one per core).
    pub threads: usize,
    /// Print a line per run.
    pub verbose: bool,
    /// Folders whose `*/*/scene.key` are searched for a finished run of the same job.
    pub share_roots: Vec<PathBuf>,
    pub stale: StalePolicy,
}

const SHARED: [&str; 4] = [HISTORY_FILE, SUMMARY_FILE, LATERAL_FILE, "relax.csv"];

impl Runner {
    /// A finished run of this engine with the same key under the share roots.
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
                    if p == dir || !p.join(SUMMARY_FILE).exists() {
                        continue;
                    }
                    if std::fs::read_to_string(p.join(KEY_FILE)).is_ok_and(|k| k == key)
                        && stale_reason(&p).is_none()
                    {
                        return Some(p);
                    }
                }
            }
        }
        None
    }

    /// Runs `scene` into `dir`, or reuses a finished identical run of this engine.
    pub fn run(&self, scene: &Scene, dir: &Path, name: &str) -> Result<RunResult> {
        let text = scenes::to_toml(scene)?;
        let key = scenes::key(scene)?;
        let uniaxial = scene.loading.mode == LoadMode::Uniaxial;
        let scene_file = dir.join(SCENE_FILE);
        let finished = std::fs::read_to_string(&scene_file).is_ok_and(|t| t == text)
            && dir.join(SUMMARY_FILE).exists()
            && (!uniaxial || dir.join(LATERAL_FILE).exists());
        let stale = finished.then(|| stale_reason(dir)).flatten();
        let origin = match (&stale, finished) {
            (None, true) => Origin::Cached,
            (Some(why), _) if self.stale == StalePolicy::Refuse => {
                return Err(Error::Other(format!(
                    "{}: the cached run cannot be reused: {why}; rerun it (--stale rerun) or \
                     delete the folder",
                    dir.display()
                )))
            }
            (Some(why), _) => {
                eprintln!("note: rerunning {name}: {why}");
                self.execute(scene, dir, name, uniaxial)?;
                Origin::Rerun(why.clone())
            }
            (None, false) => match self.find_shared(&key, dir) {
                Some(src) => {
                    copy_run(&src, dir)?;
                    Origin::Copied(src)
                }
                None => {
                    self.execute(scene, dir, name, uniaxial)?;
                    Origin::Ran
                }
            },
        };
        atomic::write(&scene_file, text.as_bytes())?;
        atomic::write(&dir.join(KEY_FILE), key.as_bytes())?;
        let result = read_run(dir, name, scene.clone(), uniaxial, origin)?;
        if self.verbose {
            eprintln!(
                "  {name}: {} {:.1} s{}{}",
                dir.display(),
                result.wall_s(),
                if result.reused() { " (reused)" } else { "" },
                if result.valid() { "" } else { " INVALID" }
            );
        }
        Ok(result)
    }

    fn execute(&self, scene: &Scene, dir: &Path, name: &str, uniaxial: bool) -> Result<()> {
        let loaded = scenes::load(scene, &dir.join(SCENE_FILE).display().to_string())?;
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        // A fresh run: nothing of an earlier run in this folder may survive it (frames of
        // other step numbers, a checkpoint of another scene, a note that it was copied).
        for f in [
            SUMMARY_FILE,
            REUSED_FILE,
            LATERAL_FILE,
            "relax.csv",
            "run.pvd",
            "last_good.vtp",
            driver::CHECKPOINT,
            "reused_from.txt",
        ] {
            let _ = std::fs::remove_file(dir.join(f));
        }
        let _ = std::fs::remove_dir_all(dir.join("vtk"));
        let mut lat = Lateral::default();
        let opts = RunOptions {
            out: dir.to_path_buf(),
            threads: self.threads,
            quiet: true,
            resume: false,
        };
        let res = if uniaxial {
            driver::run_observed(&loaded, &opts, &mut |s| lat.observe(s))
        } else {
            driver::run(&loaded, &opts)
        };
        if uniaxial {
            atomic::write(
                &dir.join(LATERAL_FILE),
                LateralRow::to_csv(&lat.rows).as_bytes(),
            )?;
        }
        // A run that stopped non-finite keeps its partial history and a summary whose checks
        // say so; the study marks it invalid.
        if let Err(e) = res {
            if !dir.join(SUMMARY_FILE).exists() {
                return Err(e);
            }
            eprintln!("warning: {name}: {e}");
        }
        Ok(())
    }
}

fn copy_run(src: &Path, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    // The frames are in `src`; none of an earlier run here may pass for them.
    for f in [
        "run.pvd",
        "reused_from.txt",
        "last_good.vtp",
        driver::CHECKPOINT,
    ] {
        let _ = std::fs::remove_file(dir.join(f));
    }
    let _ = std::fs::remove_dir_all(dir.join("vtk"));
    for f in SHARED {
        let _ = std::fs::remove_file(dir.join(f));
        if src.join(f).exists() {
            std::fs::copy(src.join(f), dir.join(f)).map_err(|e| Error::io(dir.join(f), e))?;
        }
    }
    // Named relative to this folder, so that a moved or committed tree still resolves it,
    // and at the folder that holds the frames when `src` is itself a copy.
    let note = ReusedFrom {
        from: PathBuf::from(crate::framework::relative(dir, &frames_dir(src))),
        engine: ENGINE.to_string(),
        note: "the same scene (up to its title) ran there on this engine; its history, summary, \
               lateral measure and relaxation history were copied here, its VTK frames are \
               there"
            .into(),
    };
    let json = serde_json::to_string_pretty(&note).expect("serialises");
    atomic::write(&dir.join(REUSED_FILE), json.as_bytes())
}

/// Reads the typed results of a finished run folder.
pub fn read_run(
    dir: &Path,
    name: &str,
    scene: Scene,
    uniaxial: bool,
    origin: Origin,
) -> Result<RunResult> {
    let summary_file = dir.join(SUMMARY_FILE);
    let summary = Summary::read(&summary_file)?;
    let history = History::read(&dir.join(HISTORY_FILE))?;
    let lateral = if uniaxial {
        Some(LateralRow::read(&dir.join(LATERAL_FILE))?)
    } else {
        None
    };
    Ok(RunResult {
        name: name.to_string(),
        dir: dir.to_path_buf(),
        scene,
        history,
        summary,
        lateral,
        origin,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lateral_rows_round_trip_and_refuse_other_headers() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("lateral.csv");
        let rows = vec![LateralRow {
            time_ns: 0.1 + 0.2,
            strain: 1.0 / 3.0,
            median_abs_y_nm: 1.0,
            y_p05_nm: -2.0,
            y_p95_nm: 2.0,
            span_nm: 4.0,
            lateral_strain: -0.25,
            median_abs_y_ratio: 0.9,
        }];
        std::fs::write(&p, LateralRow::to_csv(&rows)).unwrap();
        assert_eq!(LateralRow::read(&p).unwrap(), rows);
        std::fs::write(&p, "time,strain\n1,2\n").unwrap();
        let e = LateralRow::read(&p).unwrap_err().to_string();
        assert!(e.contains("line 1") && e.contains("expected"), "{e}");
    }
}
