//! The run loop of `perinet run`: steps the simulation, writes `history.csv`, VTK frames with
//! their `.pvd` series and `summary.json`, and shows progress. All checks that can fail on
//! user input happen before the output folder is touched.

use super::Simulation;
use crate::error::{Error, NonFinite, Result};
use crate::io::{atomic, checkpoint, dump, vtk};
use crate::measure::History;
use crate::model::Derived;
use crate::scene::LoadedScene;
use serde::{Deserialize, Serialize};
use std::io::IsTerminal;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// File name of the checkpoint inside the output folder.
pub const CHECKPOINT: &str = "checkpoint.bin";

#[derive(Debug, Clone)]
pub struct RunOptions {
    pub out: PathBuf,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// No progress bar.
    pub quiet: bool,
    /// Continue from `out/checkpoint.bin` when there is one.
    pub resume: bool,
}

/// What the spectral rechecks of a run found and did.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct StepCourseSummary {
    pub rechecks: u64,
    pub lanczos_iterations: u64,
    /// Times the step followed the bound to a new value, and its range.
    pub dt_changes: u64,
    pub dt_min_ns: f64,
    pub dt_max_ns: f64,
    pub dt_end_ns: f64,
    /// The largest step / bound a recheck found after a step (above 1: the run's step bound
    /// check fails).
    pub largest_overrun: Option<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[allow(non_snake_case)] // unit suffixes name the columns: force_x_pN, work_zJ
pub struct Summary {
    /// The engine that ran (crate version and source digest, [`crate::ENGINE`]).
    pub engine: String,
    /// Whether the run passed its own checks (energy balance, step bound, finite).
    pub checks: crate::measure::RunChecks,
    pub title: String,
    pub scene: String,
    pub threads: usize,
    pub steps: u64,
    /// The run's step (ns): under multiple time stepping the outer one.
    pub dt_ns: f64,
    /// Under multiple time stepping (`run.vdw_every` > 1): steps of the other effects per
    /// vdW step, their step (the one the bounds below are for), and the vdW forces' own
    /// bound at the reference state and the lowest met (the outer step's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vdw_every: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt_inner_ns: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt_bound_vdw_ns: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt_bound_vdw_lowest_ns: Option<f64>,
    pub dt_bound_ns: Option<f64>,
    /// Lowest bound met during the run (when an effect's pairs changed) and when (ns).
    pub dt_bound_lowest_ns: Option<f64>,
    pub dt_bound_lowest_time_ns: Option<f64>,
    /// The bound behind the step (`run.step_bound`): `dt_bound_ns` and the lowest are that
    /// bound's.
    pub step_bound: String,
    /// The Silling–Askari bound at the reference state, whichever bound sets the step.
    pub dt_bound_silling_askari_ns: Option<f64>,
    /// The step's course under the spectral bound.
    pub step_course: Option<StepCourseSummary>,
    /// Set when the time step was above a stable bound, at the start or during the run.
    pub warning: Option<String>,
    /// What the pre-flight warned about at the start (the same lines `perinet check` gives
    /// before its timed steps), also printed on stderr.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub setup_warnings: Vec<String>,
    pub simulated_ns: f64,
    pub wall_s: f64,
    pub steps_per_s: f64,
    pub ns_per_node_step: f64,
    /// Peak forces: the largest value of the history's cut force after the centred moving
    /// average of half-width `peak_smoothing_ns` ([`crate::measure::peak`], as the studies
    /// take it), and when; `max_force_*` are the raw largest samples.
    pub peak_force_x_pN: f64,
    pub peak_force_x_time_ns: f64,
    pub peak_force_y_pN: f64,
    pub peak_force_y_time_ns: f64,
    #[serde(default)]
    pub peak_smoothing_ns: f64,
    #[serde(default)]
    pub max_force_x_pN: f64,
    #[serde(default)]
    pub max_force_y_pN: f64,
    pub final_force_x_pN: f64,
    pub final_force_y_pN: f64,
    pub work_end_zJ: f64,
    pub grip_work_end_zJ: f64,
    pub energy_residual_end_zJ: f64,
    pub broken_bonds: usize,
    pub broken_crosslinks: usize,
    /// The effects' counters at the end (e.g. `neighbour_rebuilds`), merged.
    #[serde(flatten)]
    pub counters: std::collections::BTreeMap<String, u64>,
    pub vtk_frames: usize,
    /// The files this run wrote in its output folder (the VTK frames as `vtk/`).
    #[serde(default)]
    pub outputs: Vec<String>,
    /// Step of the checkpoint this run continued from, if it resumed.
    pub resumed_from_step: Option<u64>,
    /// Where the wall time went.
    pub timing: Timing,
    /// What the relaxation before loading did (`[relax]`); its history is `relax.csv`.
    #[serde(default)]
    pub relax: Option<super::relax::RelaxSummary>,
    pub stopped: Option<String>,
    pub derived: Derived,
}

impl Summary {
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        serde_json::from_str(&text).map_err(|e| Error::Parse {
            path: path.to_path_buf(),
            message: format!("not a perinet summary: {e}"),
        })
    }
}

/// Where a run's wall time went (s). The effects' list upkeep and forces are measured inside
/// the force evaluation; `other_s` is what no clock covers (progress, scheduling).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    pub total_s: f64,
    /// Per effect: list upkeep and forces.
    pub effects: Vec<EffectTiming>,
    pub integrate_s: f64,
    pub measure_s: f64,
    pub bound_s: f64,
    /// Writing history, frames, dumps and checkpoints.
    pub output_s: f64,
    pub relax_s: f64,
    pub other_s: f64,
}

/// One effect's time (s).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EffectTiming {
    pub name: String,
    /// Keeping position-dependent structures (neighbour lists) up to date.
    pub upkeep_s: f64,
    pub forces_s: f64,
}

impl Timing {
    fn of(sim: &Simulation, total_s: f64, output_s: f64) -> Self {
        let effects: Vec<EffectTiming> = sim
            .model
            .effects
            .iter()
            .zip(&sim.model.clocks)
            .map(|(e, c)| EffectTiming {
                name: e.name().to_string(),
                upkeep_s: c.upkeep_s,
                forces_s: c.forces_s,
            })
            .collect();
        let c = sim.clock;
        let relax_s = sim.relaxed.as_ref().map_or(0.0, |r| r.wall_s);
        let covered: f64 = effects.iter().map(|e| e.upkeep_s + e.forces_s).sum::<f64>()
            + c.integrate_s
            + c.measure_s
            + c.bound_s
            + output_s
            + relax_s;
        Timing {
            total_s,
            effects,
            integrate_s: c.integrate_s,
            measure_s: c.measure_s,
            bound_s: c.bound_s,
            output_s,
            relax_s,
            other_s: (total_s - covered).max(0.0),
        }
    }
}

/// Steps at which something is written, on the current piece of the step's course (from
/// `anchor`, the step where the current step began).
struct Schedule {
    anchor: u64,
    dt: f64,
    history_every: u64,
    vtk_every: u64,
    vtk_steps: Vec<u64>,
    vtk: bool,
    checkpoint_every: u64,
}

impl Schedule {
    fn new(scene: &LoadedScene, sim: &Simulation) -> Self {
        let o = &scene.output;
        let (dt, steps) = (sim.dt, sim.time_step.steps);
        let (anchor, anchor_t) = sim
            .watch
            .as_ref()
            .map_or((0, 0.0), |w| (w.anchor_step, w.anchor_t));
        let to_steps = |t: f64| ((t / dt).round() as u64).min(steps);
        // A frame time is the first step at or after it, by the rule that sets the step
        // count (integrate::stable): `vtk_times = [duration]` is then the last step, not the
        // one before. Times before this piece were due on the one before.
        let at_time =
            |t: f64| (anchor + ((t - anchor_t) / dt - 1e-9).ceil().max(0.0) as u64).min(steps);
        let mut vtk_steps: Vec<u64> = o
            .vtk_times
            .iter()
            .filter(|&&t| anchor == 0 || t > anchor_t + 1e-9 * dt)
            .map(|&t| at_time(t))
            .collect();
        vtk_steps.sort_unstable();
        vtk_steps.dedup();
        Schedule {
            anchor,
            dt,
            history_every: to_steps(o.history_every).max(1),
            vtk_every: if o.vtk_every > 0.0 {
                to_steps(o.vtk_every).max(1)
            } else {
                0
            },
            vtk_steps,
            vtk: o.vtk,
            checkpoint_every: if o.checkpoint_every > 0.0 {
                to_steps(o.checkpoint_every).max(1)
            } else {
                0
            },
        }
    }
    fn checkpoint(&self, step: u64, last: u64) -> bool {
        self.checkpoint_every > 0
            && step < last
            && (step - self.anchor).is_multiple_of(self.checkpoint_every)
    }
    fn history(&self, step: u64, last: u64) -> bool {
        (step - self.anchor).is_multiple_of(self.history_every) || step == last
    }
    fn vtk(&self, step: u64, last: u64) -> bool {
        self.vtk && self.frame(step, last)
    }
    /// A frame is due (VTK when `output.vtk`, the LAMMPS dump when `output.lammps_dump`).
    fn frame(&self, step: u64, last: u64) -> bool {
        step == 0
            || step == last
            || (self.vtk_every > 0 && (step - self.anchor).is_multiple_of(self.vtk_every))
            || self.vtk_steps.binary_search(&step).is_ok()
    }
}

struct Writer {
    out: PathBuf,
    history: History,
    frames: Vec<(f64, PathBuf)>,
    dump: Option<dump::DumpWriter>,
    /// Seconds spent writing.
    output_s: std::cell::Cell<f64>,
}

impl Writer {
    /// Runs `write`, adding its time to the output clock.
    fn timed<T>(&self, write: impl FnOnce() -> T) -> T {
        let t = Instant::now();
        let out = write();
        self.output_s
            .set(self.output_s.get() + t.elapsed().as_secs_f64());
        out
    }

    fn new(out: &Path, history: History, vtk: bool) -> Result<Self> {
        let dir = if vtk {
            out.join("vtk")
        } else {
            out.to_path_buf()
        };
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        Ok(Writer {
            out: out.to_path_buf(),
            history,
            frames: Vec::new(),
            dump: None,
            output_s: std::cell::Cell::new(0.0),
        })
    }

    fn flush_history(&self) -> Result<()> {
        self.timed(|| {
            atomic::write(
                &self.out.join("history.csv"),
                self.history.to_csv().as_bytes(),
            )
        })
    }

    fn frame(&mut self, sim: &Simulation, name: &str, in_series: bool) -> Result<()> {
        let path = if in_series {
            self.out.join("vtk").join(name)
        } else {
            self.out.join(name)
        };
        self.timed(|| write_frame(sim, &path))?;
        if in_series {
            self.frames.push((sim.state.t, path));
            self.timed(|| vtk::write_pvd(&self.out.join("run.pvd"), &self.frames))?;
        }
        Ok(())
    }

    /// Appends the current state to the LAMMPS dump, if the scene has one.
    fn dump(&mut self, sim: &Simulation) -> Result<()> {
        let t = Instant::now();
        if let Some(d) = self.dump.as_mut() {
            write_dump(sim, d)?;
        }
        self.output_s
            .set(self.output_s.get() + t.elapsed().as_secs_f64());
        Ok(())
    }
}

/// Writes the current state of a simulation as one `.vtp`.
pub fn write_frame(sim: &Simulation, path: &Path) -> Result<()> {
    let m = &sim.model;
    let damage = m.damage();
    let ctx = m.ctx();
    let extra: Vec<(String, Vec<f64>)> = m
        .effects
        .iter()
        .flat_map(|e| e.point_data(&sim.state.x, &ctx))
        .collect();
    let intact = intact_bonds(m);
    let frame = vtk::VtkFrame {
        time: sim.state.t,
        positions: &sim.state.x,
        reference: &m.net.x0,
        velocity: &sim.state.v,
        force: &sim.state.f,
        damage: &damage,
        fibre: &m.net.fibre,
        extra: &extra,
        intact: intact.as_ref().map(|(next, crosslinks)| vtk::Intact {
            next_intact: next,
            crosslinks,
        }),
    };
    vtk::write_vtp(path, &m.net.offsets, &frame)
}

/// Per node, whether its fibre bond to the next node is intact, and the node pairs of the
/// intact crosslink bonds: what a frame's cells follow.
type IntactBonds = (Vec<bool>, Vec<(u32, u32)>);

/// The intact bonds of the model (None without bonds: whole fibres are drawn).
fn intact_bonds(m: &crate::model::Model) -> Option<IntactBonds> {
    use crate::network::topology::BondKind;
    let t = &m.topo;
    if t.is_empty() {
        return None;
    }
    let intact = |k: usize| m.breaks.as_ref().is_none_or(|b| !b.is_broken(k));
    let n = m.net.nodes();
    let next = (0..n)
        .map(|i| {
            i + 1 < n
                && t.between(i, i + 1)
                    .is_some_and(|k| t.kind[k] == BondKind::Fibre && intact(k))
        })
        .collect();
    let crosslinks = (0..t.len())
        .filter(|&k| t.kind[k] == BondKind::Crosslink && intact(k))
        .map(|k| t.pairs[k])
        .collect();
    Some((next, crosslinks))
}

/// Opens the scene's LAMMPS dump in `out`: new, or cut back to the frames up to the step a
/// resumed run continues from.
fn open_dump(
    scene: &LoadedScene,
    out: &Path,
    resume: Option<u64>,
) -> Result<Option<dump::DumpWriter>> {
    let Some(name) = &scene.output.lammps_dump else {
        return Ok(None);
    };
    let path = out.join(name);
    Ok(Some(match resume {
        Some(step) => dump::DumpWriter::resume(&path, step)?,
        None => dump::DumpWriter::create(&path)?,
    }))
}

/// Appends the current state to the LAMMPS dump.
fn write_dump(sim: &Simulation, w: &mut dump::DumpWriter) -> Result<()> {
    let m = &sim.model;
    let damage = m.damage();
    let mol: Vec<u32> = m.net.fibre.iter().map(|f| f + 1).collect();
    w.append(&dump::DumpFrame {
        step: sim.state.step,
        bounds: dump::bounds(m.net.bounds, &sim.state.x),
        mol: &mol,
        atom_type: &dump::atom_types(&m.volume, &m.mass),
        x: &sim.state.x,
        v: &sim.state.v,
        f: &sim.state.f,
        damage: &damage,
    })
}

/// Removes what an earlier run left in `out` that this run would write (never anything
/// else): its history, summary, checkpoint, last good state, relaxation history, LAMMPS
/// dump, `run.pvd` and the
/// `vtk/frame_NNNNNN.vtp` frames (and `vtk/` itself when that empties it). Otherwise the old
/// frames of a longer run would stay beside the new `run.pvd`.
fn clear_outputs(scene: &LoadedScene, out: &Path) -> Result<()> {
    let mut files: Vec<PathBuf> = [
        "history.csv",
        "summary.json",
        "run.pvd",
        CHECKPOINT,
        "last_good.vtp",
        "relax.csv",
    ]
    .iter()
    .map(|f| out.join(f))
    .collect();
    files.extend(scene.output.lammps_dump.iter().map(|d| out.join(d)));
    let vtk = out.join("vtk");
    if let Ok(entries) = std::fs::read_dir(&vtk) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            let frame = name
                .strip_prefix("frame_")
                .and_then(|n| n.strip_suffix(".vtp"))
                .is_some_and(|n| n.len() == 6 && n.bytes().all(|b| b.is_ascii_digit()));
            if frame && e.file_type().is_ok_and(|t| t.is_file()) {
                files.push(e.path());
            }
        }
    }
    for f in &files {
        match std::fs::remove_file(f) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(Error::io(f, e)),
            _ => {}
        }
    }
    // Only if now empty: a folder holding anything else is left as it is.
    let _ = std::fs::remove_dir(&vtk);
    Ok(())
}

/// The files a run wrote, as `summary.json` lists them and the CLI prints them.
fn written(scene: &LoadedScene, writer: &Writer, out: &Path) -> Vec<String> {
    let mut files = vec!["history.csv".to_string(), "summary.json".to_string()];
    if !writer.frames.is_empty() {
        files.push("run.pvd".into());
        files.push("vtk/".into());
    }
    files.extend(scene.output.lammps_dump.iter().cloned());
    for f in ["relax.csv", CHECKPOINT, "last_good.vtp"] {
        if out.join(f).exists() {
            files.push(f.to_string());
        }
    }
    files
}

/// The progress bar's rate: whole steps per second (indicatif's `{per_sec}` prints
/// `1,505.1321/s`).
pub fn rate_text(per_sec: f64) -> String {
    if per_sec.is_finite() && per_sec >= 10.0 {
        format!("{per_sec:.0} steps/s")
    } else if per_sec.is_finite() {
        format!("{per_sec:.1} steps/s")
    } else {
        "- steps/s".into()
    }
}

fn progress(steps: u64, quiet: bool) -> indicatif::ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(steps);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} steps  {rate}  ETA {eta}  {msg}",
        )
        .expect("valid template")
        .with_key(
            "rate",
            |state: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                let _ = w.write_str(&rate_text(state.per_sec()));
            },
        ),
    );
    bar
}

/// Runs a scene to completion and writes its outputs into `opts.out`.
pub fn run(scene: &LoadedScene, opts: &RunOptions) -> Result<Summary> {
    run_observed(scene, opts, &mut |_| {})
}

/// As [`run`], and calls `observer` with the simulation at every history row (t = 0
/// included), for measurements a study adds without touching the engine (e.g. the lateral
/// contraction of S5).
pub fn run_observed(
    scene: &LoadedScene,
    opts: &RunOptions,
    observer: &mut (dyn FnMut(&Simulation) + Send),
) -> Result<Summary> {
    run_controlled(scene, opts, &mut |sim| {
        observer(sim);
        ControlFlow::Continue(())
    })
}

/// As [`run_observed`], and the observer decides at every history row whether the run goes
/// on (progress reports, Ctrl-C in Python). `ControlFlow::Break(reason)` stops the run at
/// that row: it writes its history, a checkpoint when the scene asks for checkpoints (so
/// `--resume` continues from there), and a summary whose `stopped` gives the reason and the
/// step, then returns [`Error::Stopped`].
pub fn run_controlled(
    scene: &LoadedScene,
    opts: &RunOptions,
    observer: &mut (dyn FnMut(&Simulation) -> ControlFlow<String> + Send),
) -> Result<Summary> {
    super::with_threads(opts.threads, || run_in_pool(scene, opts, observer))?
}

/// The checkpoint to resume from, if asked and present, checked against the scene.
fn saved_state(
    scene: &LoadedScene,
    opts: &RunOptions,
    digest: u64,
) -> Result<Option<checkpoint::Checkpoint>> {
    if !(opts.resume && opts.out.join(CHECKPOINT).exists()) {
        return Ok(None);
    }
    let c = checkpoint::read(&opts.out.join(CHECKPOINT))?;
    if c.scene_digest != digest {
        return Err(Error::Other(format!(
            "{}: the checkpoint in {} is of another scene; remove it or choose another --out",
            scene.path.display(),
            opts.out.display()
        )));
    }
    Ok(Some(c))
}

/// How a run loop ended before its last step.
enum Halt {
    /// A force evaluation went non-finite.
    NonFinite(NonFinite),
    /// The observer stopped the run, for this reason.
    Stopped(String),
}

fn run_in_pool(
    scene: &LoadedScene,
    opts: &RunOptions,
    observer: &mut (dyn FnMut(&Simulation) -> ControlFlow<String> + Send),
) -> Result<Summary> {
    let mut sim = Simulation::from_scene(scene)?;
    let dt = sim.time_step.inner(sim.dt);
    if let Some(b) = sim.time_step.bound.filter(|&b| dt > b) {
        eprintln!("warning: time step {dt} ns is above the stable bound {b} ns (allow_unstable_dt = true)");
    }
    let setup_warnings = sim.model.preflight(&sim.state.x, &sim.state.f).warnings;
    for w in &setup_warnings {
        eprintln!("warning: {w}");
    }
    let digest =
        checkpoint::digest(&serde_json::to_string(&scene.scene).expect("scene serialises"));
    let saved = saved_state(scene, opts, digest)?;
    if saved.is_none() {
        clear_outputs(scene, &opts.out)?;
    }
    let mut writer = Writer::new(&opts.out, History::new(sim.columns()), scene.output.vtk)?;
    writer.dump = open_dump(scene, &opts.out, saved.as_ref().map(|c| c.step))?;
    let started = Instant::now();
    let resumed_from_step = saved.as_ref().map(|c| c.step);
    let mut halt = None;
    match saved {
        Some(c) => {
            sim.restore(&c)?;
            writer.history = c.history;
            writer.frames = c.frames;
        }
        None => {
            if let Some(r) = &scene.relax {
                let (done, csv) = super::relax::relax(&mut sim, r, scene.loading.grip_width);
                atomic::write(&opts.out.join("relax.csv"), csv.as_bytes())?;
                sim.relaxed = Some(done);
            }
            let first = sim.sample();
            halt = observer(&sim).break_value().map(Halt::Stopped);
            writer.history.rows.push(first);
            if Schedule::new(scene, &sim).vtk(0, sim.time_step.steps) {
                writer.frame(&sim, "frame_000000.vtp", true)?;
            }
            writer.dump(&sim)?;
        }
    }
    if halt.is_none() {
        halt = step_loop(&mut sim, &mut writer, scene, observer, digest, opts)?;
    }
    let wall = started.elapsed().as_secs_f64();
    writer.flush_history()?;
    // A stop at the last step is a finished run.
    let steps = sim.time_step.steps;
    let halt = halt.filter(|h| matches!(h, Halt::NonFinite(_)) || sim.state.step < steps);
    let mut summary = summarise(scene, &sim, &writer, wall, resumed_from_step, halt.as_ref());
    summary.setup_warnings = setup_warnings;
    summary.outputs = written(scene, &writer, &opts.out);
    if let Some(w) = &summary.warning {
        eprintln!("warning: {w}");
    }
    let json = serde_json::to_string_pretty(&summary).expect("summary serialises");
    atomic::write(&opts.out.join("summary.json"), json.as_bytes())?;
    match halt {
        Some(Halt::NonFinite(failure)) => Err(Error::NonFinite {
            failure,
            saved: opts.out.join("last_good.vtp"),
        }),
        Some(Halt::Stopped(reason)) => Err(Error::Stopped {
            reason,
            step: sim.state.step,
            time: sim.state.t,
        }),
        None => Ok(summary),
    }
}

/// Steps to the end, writing rows, frames, dump frames and checkpoints on schedule; returns
/// why it stopped early, if it did.
fn step_loop(
    sim: &mut Simulation,
    writer: &mut Writer,
    scene: &LoadedScene,
    observer: &mut (dyn FnMut(&Simulation) -> ControlFlow<String> + Send),
    digest: u64,
    opts: &RunOptions,
) -> Result<Option<Halt>> {
    let mut schedule = Schedule::new(scene, sim);
    let bar = progress(sim.time_step.steps, opts.quiet);
    bar.set_position(sim.state.step);
    let mut halt = None;
    while halt.is_none() && sim.state.step < sim.time_step.steps {
        // A step that changed (under the spectral bound) moves the schedule's steps; the
        // outputs of the step where it changed were due on the piece that step ended.
        if sim.dt != schedule.dt {
            schedule = Schedule::new(scene, sim);
            bar.set_length(sim.time_step.steps);
        }
        if let Err(nf) = sim.step() {
            writer.frame(sim, "last_good.vtp", false)?;
            halt = Some(Halt::NonFinite(nf));
            break;
        }
        let (s, steps) = (sim.state.step, sim.time_step.steps);
        if schedule.history(s, steps) {
            let row = sim.sample();
            halt = observer(sim).break_value().map(Halt::Stopped);
            bar.set_position(s);
            bar.set_message(format!(
                "strain {:.3}  broken {}",
                row.strain,
                row.broken.map_or(0, |b| b.0)
            ));
            writer.history.rows.push(row);
        }
        if schedule.vtk(s, steps) {
            writer.frame(sim, &format!("frame_{s:06}.vtp"), true)?;
            writer.flush_history()?;
        }
        if schedule.frame(s, steps) {
            writer.dump(sim)?;
        }
        // A stopped run leaves a checkpoint (when the scene keeps them) to resume from.
        let stopped = halt.is_some() && schedule.checkpoint_every > 0 && s < steps;
        if schedule.checkpoint(s, steps) || stopped {
            writer.flush_history()?;
            writer.timed(|| {
                let c = sim.checkpoint(digest, &writer.history, &writer.frames);
                checkpoint::write(&opts.out.join(CHECKPOINT), &c)
            })?;
        }
    }
    bar.finish_and_clear();
    Ok(halt)
}

/// The warning of a run whose step was above a stable bound: from the start (an explicit
/// `run.dt` over the bound, run because `allow_unstable_dt`), or from when an effect's
/// interacting pairs changed and the bound fell below the step (vdW contact forming), with
/// the setting that would have avoided it.
fn step_warning(scene: &LoadedScene, sim: &Simulation) -> Option<String> {
    // The step the bounds are for: under multiple time stepping the inner one.
    let dt = sim.time_step.inner(sim.dt);
    if let Some(w) = vdw_step_warning(sim) {
        return Some(w);
    }
    let at_start = sim.time_step.bound.filter(|&b| dt > b);
    let later = sim.bound_seen.filter(|&(b, _)| dt > b);
    let lowest = match (sim.time_step.bound, sim.bound_seen) {
        (Some(r), Some((b, _))) => r.min(b),
        (Some(r), None) => r,
        (None, Some((b, _))) => b,
        (None, None) => f64::INFINITY,
    };
    let fell = |b: f64, t: f64| {
        format!(
            "the bound fell to {b} ns at t = {t} ns when an effect's interacting pairs changed \
             (vdW contact forming during the run)"
        )
    };
    if let Some(r) = at_start {
        let then = later
            .filter(|&(b, _)| b < r)
            .map_or(String::new(), |(b, t)| format!(", and {}", fell(b, t)));
        return Some(format!(
            "the time step {dt} ns (`run.dt`) was above the stable bound {r} ns from the start \
             (t = 0){then}; it ran only because `run.allow_unstable_dt = true`: lower `run.dt` \
             to at most {lowest} ns"
        ));
    }
    if let Some(w) = sim
        .watch
        .as_ref()
        .filter(|_| sim.time_step.spectral.is_some())
    {
        return w.overrun.map(|(ratio, b, t)| match sim.time_step.follow {
            Some(_) => format!(
                "the time step was {ratio:.3} times the spectral stable bound {b} ns found at \
                 t = {t} ns: the bound fell between rechecks faster than the step followed it; \
                 lower `run.step_bound_recheck_every` or `run.dt_fraction`"
            ),
            None => format!(
                "the time step {dt} ns was {ratio:.3} times the spectral stable bound {b} ns \
                 found at t = {t} ns; lower `run.dt` to at most {b} ns"
            ),
        });
    }
    // Under Silling–Askari with the step following the bound: a bound below the step of its
    // time, though above the step it fell to later.
    let (b, t, dt) = match (later, sim.watch.and_then(|w| w.overrun)) {
        (Some((b, t)), _) => (b, t, dt),
        (None, Some((ratio, b, t))) => (b, t, ratio * b),
        (None, None) => return None,
    };
    let advice = match (scene.run.dt, sim.time_step.lower) {
        (Some(_), _) => format!("lower `run.dt` to at most {b} ns"),
        (None, None) => format!(
            "lower `run.dt_fraction` to at most {:.4}",
            scene.run.dt_fraction * b / dt
        ),
        (None, Some(_)) => format!(
            "the step follows the bound only at its rechecks: lower \
             `run.step_bound_recheck_every` (now {}), or lower `run.dt_fraction` to at most {:.4}",
            scene.run.step_bound_recheck_every,
            scene.run.dt_fraction * b / dt
        ),
    };
    Some(format!(
        "the time step {dt} ns was above the stable bound {b} ns met during the run: {}; {advice}",
        fell(b, t)
    ))
}

/// Under multiple time stepping: the warning of a run whose outer step was above the vdW
/// forces' own bound, at the start (`run.allow_unstable_dt`) or met during the run.
fn vdw_step_warning(sim: &Simulation) -> Option<String> {
    let (dt, k) = (sim.dt, sim.time_step.vdw_every);
    if k <= 1 {
        return None;
    }
    let at_start = sim
        .time_step
        .vdw_bound
        .filter(|&b| dt > b)
        .map(|b| (b, 0.0));
    let later = sim.vdw_bound_seen.filter(|&(b, _)| dt > b);
    // The lower of the two (the one at the start when they are equal).
    let (b, t) = [at_start, later]
        .into_iter()
        .flatten()
        .min_by(|a, b| a.0.total_cmp(&b.0))?;
    Some(format!(
        "the outer step {dt} ns ({k} steps of {} ns, `run.vdw_every`) was above the vdW forces' \
         stable bound {b} ns met at t = {t} ns; lower `run.vdw_every` to at most {}",
        sim.time_step.inner(dt),
        ((b / sim.time_step.inner(dt)).floor() as u64).max(1)
    ))
}

/// The summary of a run that has ended (finished or stopped by `failure`).
fn summarise(
    scene: &LoadedScene,
    sim: &Simulation,
    writer: &Writer,
    wall: f64,
    resumed_from_step: Option<u64>,
    halt: Option<&Halt>,
) -> Summary {
    let warning = step_warning(scene, sim);
    let h = &writer.history;
    let last = h.rows.last().expect("row at t = 0");
    let forces = ForcePeaks::of(h);
    let done = sim.state.step;
    let (broken, broken_xl) = last.broken.unwrap_or((0, 0));
    let checks = run_checks(h, sim, warning.is_some(), halt);
    Summary {
        engine: crate::ENGINE.to_string(),
        checks,
        title: scene.title.clone(),
        scene: scene.path.display().to_string(),
        threads: rayon::current_num_threads(),
        steps: done,
        dt_ns: sim.dt,
        vdw_every: (sim.time_step.vdw_every > 1).then_some(sim.time_step.vdw_every),
        dt_inner_ns: (sim.time_step.vdw_every > 1).then(|| sim.time_step.inner(sim.dt)),
        dt_bound_vdw_ns: sim.time_step.vdw_bound,
        dt_bound_vdw_lowest_ns: sim.vdw_bound_seen.map(|b| b.0),
        dt_bound_ns: sim.time_step.bound,
        dt_bound_lowest_ns: sim.bound_seen.map(|b| b.0),
        dt_bound_lowest_time_ns: sim.bound_seen.map(|b| b.1),
        step_bound: sim.time_step.kind.name().to_string(),
        dt_bound_silling_askari_ns: sim.time_step.silling_askari,
        step_course: step_course(sim),
        warning,
        setup_warnings: Vec::new(),
        simulated_ns: sim.state.t,
        wall_s: wall,
        steps_per_s: done as f64 / wall,
        ns_per_node_step: wall * 1e9 / (done.max(1) as f64 * sim.model.net.nodes() as f64),
        peak_force_x_pN: forces.x.0,
        peak_force_x_time_ns: forces.x.1,
        peak_force_y_pN: forces.y.0,
        peak_force_y_time_ns: forces.y.1,
        peak_smoothing_ns: crate::measure::PEAK_SMOOTHING_NS,
        max_force_x_pN: forces.max_x,
        max_force_y_pN: forces.max_y,
        final_force_x_pN: last.force_x_pN,
        final_force_y_pN: last.force_y_pN,
        work_end_zJ: last.work_zJ,
        grip_work_end_zJ: last.grip_work_zJ,
        energy_residual_end_zJ: last.energy_residual_zJ,
        broken_bonds: broken as usize,
        broken_crosslinks: broken_xl as usize,
        counters: end_counters(h),
        vtk_frames: writer.frames.len(),
        outputs: Vec::new(),
        resumed_from_step,
        timing: Timing::of(sim, wall, writer.output_s.get()),
        relax: sim.relaxed.clone(),
        stopped: halt.map(|h| stop_reason(h, sim)),
        derived: sim.derived(),
    }
}

/// The effects' counters in the last row of `h`, by name.
fn end_counters(h: &History) -> std::collections::BTreeMap<String, u64> {
    let last = h.rows.last().expect("row at t = 0");
    h.columns
        .counters
        .iter()
        .cloned()
        .zip(last.counters.iter().copied())
        .collect()
}

/// The cut-plane forces of a run's history: the peaks (smoothed, [`crate::measure::peak`])
/// and the raw largest samples.
struct ForcePeaks {
    /// Peak force in x and when (pN, ns).
    x: (f64, f64),
    /// Peak force in y and when (pN, ns).
    y: (f64, f64),
    max_x: f64,
    max_y: f64,
}

impl ForcePeaks {
    /// The peaks and largest samples of the cut-plane forces of `h`.
    fn of(h: &History) -> Self {
        let t = h.time();
        let fx = h.series(|r| r.force_x_pN);
        let fy = h.series(|r| r.force_y_pN);
        let max = |f: &[f64]| f.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        ForcePeaks {
            x: crate::measure::peak(&t, &fx),
            y: crate::measure::peak(&t, &fy),
            max_x: max(&fx),
            max_y: max(&fy),
        }
    }
}

/// The checks a run's summary gives (energy balance, step bound, finite, relaxation), for a
/// run that a study drives step by step in memory, on the history `h` it sampled
/// ([`Simulation::sample`] at its rows).
pub fn checks(scene: &LoadedScene, sim: &Simulation, h: &History) -> crate::measure::RunChecks {
    run_checks(h, sim, step_warning(scene, sim).is_some(), None)
}

/// The run's own checks on its history `h` (energy balance, step bound, finite), failed too
/// when the relaxation before loading did not converge.
fn run_checks(
    h: &History,
    sim: &Simulation,
    step_above_bound: bool,
    halt: Option<&Halt>,
) -> crate::measure::RunChecks {
    let non_finite = matches!(halt, Some(Halt::NonFinite(_)));
    let mut checks = crate::measure::RunChecks::of(h, step_above_bound, non_finite);
    if let Some(r) = sim.relaxed.as_ref().filter(|r| !r.converged) {
        checks.fail(format!(
            "the relaxation did not converge in {} steps (largest force {:.3e} pN)",
            r.steps, r.max_force_pN
        ));
    }
    checks
}

/// The step's course under the spectral bound, when the step was watched.
fn step_course(sim: &Simulation) -> Option<StepCourseSummary> {
    sim.watch.map(|w| StepCourseSummary {
        rechecks: w.rechecks,
        lanczos_iterations: w.lanczos_iterations,
        dt_changes: w.changes,
        dt_min_ns: w.dt_min,
        dt_max_ns: w.dt_max,
        dt_end_ns: sim.dt,
        largest_overrun: w.overrun.map(|o| o.0),
    })
}

/// Why the run stopped early, as the summary states it.
fn stop_reason(halt: &Halt, sim: &Simulation) -> String {
    match halt {
        Halt::NonFinite(nf) => format!(
            "non-finite force at step {} (t = {} ns), node {}, {}",
            nf.step, nf.time, nf.node, nf.effect
        ),
        Halt::Stopped(reason) => format!(
            "{reason} at step {} of {} (t = {} ns)",
            sim.state.step, sim.time_step.steps, sim.state.t
        ),
    }
}
