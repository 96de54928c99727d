//! Accuracy versus cost (`perinet-study accuracy`): each accuracy knob swept on one reduced
//! RVE network; the error of what users care about (peak cut-plane force, work at the end)
//! against a reference that estimates the converged value, and the median wall time of
//! repeated runs.
//!
//! The reference of a discretisation knob (spacing, time step, cut-off) is the Richardson
//! extrapolation of its three finest settings with the observed order of convergence; when
//! the three are not monotone (or the order is implausible) it is the finest setting, with
//! its own error estimated by the difference to the next. Knobs whose exact setting is known
//! (no bond-length floor; any skin) use that setting. The default settings' errors, summed
//! over the knobs they carry, are the estimate ([`Estimate`]) that every study table shows as
//! an interval.
//!
//! The spectral step bound is swept apart ([`SpectralSweep`]): fractions of it against the
//! default Silling–Askari step, with errors against that run and against the dt knob's
//! converged reference. Every run is checked on its history as `perinet run` checks it
//! (energy balance, step bound); a run that fails is shown as failed, in the tables and the
//! figure, and no recommendation rests on it.
//!
//! To compare node spacings on the same geometry, the network is generated once at the finest
//! spacing and every coarser network resamples the same fibre polylines along their
//! arclength; regenerating at each Δ would give a different random network each time.

use crate::framework::{Ctx, Report};
use crate::plot::{save, Figure, Series};
use crate::scenes;
use crate::text::{list, pct, sci, table};
use nalgebra::Vector3;
use perinet::integrate::Simulation;
use perinet::io::atomic;
use perinet::model::Model;
use perinet::network::Network;
use perinet::scene::{LoadedScene, NetworkSource};
use perinet::{Error, Result, ENGINE};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// Runs per setting; the wall time reported is their median.
pub const REPEATS: usize = 3;
/// Richardson extrapolation is trusted for observed orders in this range (an order far
/// above the scheme's means the three finest settings have not yet settled).
pub const ORDER_RANGE: (f64, f64) = (0.5, 4.0);
/// A setting is recommended when it is within this relative error of the reference on both
/// peak force and work (the cheapest such setting).
pub const RECOMMEND_WITHIN: f64 = 0.02;
/// The name of the time-step knob (the spectral sweep's errors are against its reference).
const DT_KNOB: &str = "dt fraction";
/// The spectral sweep's name in `accuracy.csv` and the figure (its errors there: against the
/// Silling–Askari default in the CSV, against the converged values in the figure).
const SPECTRAL_KNOB: &str = "fraction of the spectral bound";
/// Multiple time stepping's knob: the vdW forces once every so many steps.
const VDW_EVERY_KNOB: &str = "steps per vdW step (r-RESPA)";
/// File of the estimate in the study folder.
pub const ESTIMATE_FILE: &str = "default_error.json";

/// The accuracy knobs of one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Setting {
    pub spacing: f64,
    pub horizon: f64,
    pub floor: f64,
    pub cutoff: f64,
    pub skin: f64,
    pub dt_fraction: f64,
    /// The step from the spectral bound (`run.step_bound = "spectral"`) instead of
    /// Silling–Askari's.
    #[serde(default)]
    pub spectral: bool,
    /// Steps of the other effects per vdW step (`run.vdw_every`, multiple time stepping).
    #[serde(default = "one")]
    pub vdw_every: u32,
}

fn one() -> u32 {
    1
}

impl Setting {
    /// The settings every study runs with: those of the S2 base scene.
    pub fn studies_default() -> Setting {
        let s = scenes::base(scenes::S2);
        let spacing = match &s.network {
            NetworkSource::Generate(g) => g.spacing,
            _ => unreachable!("the S2 scene generates its network"),
        };
        let vdw = s.effects.vdw.clone().unwrap_or_default();
        Setting {
            spacing,
            horizon: s.material.horizon,
            floor: s.material.bond_length_floor,
            cutoff: vdw.cutoff,
            skin: vdw.skin,
            dt_fraction: s.run.dt_fraction,
            spectral: s.run.step_bound == perinet::scene::StepBound::Spectral,
            vdw_every: s.run.vdw_every,
        }
    }
}

/// How a knob's reference is found.
#[derive(Debug, Clone, Copy)]
enum Kind {
    /// A discretisation: exact as h(value) → 0.
    Refine(fn(f64) -> f64),
    /// The model itself at this value.
    ExactAt(f64),
}

struct Knob {
    name: &'static str,
    values: Vec<f64>,
    default: f64,
    set: fn(&mut Setting, f64),
    kind: Kind,
    /// Whether the default's error under this knob is part of the carried estimate.
    carried: bool,
}

fn knobs(quick: bool) -> Vec<Knob> {
    let d = Setting::studies_default();
    let r2 = std::f64::consts::SQRT_2;
    let pick = |full: Vec<f64>, q: Vec<f64>| if quick { q } else { full };
    let spacings = pick(vec![0.5, 0.5 * r2, 1.0, r2, 2.0], vec![0.5, 0.5 * r2, 1.0]);
    vec![
        Knob {
            name: "spacing Δ at fixed horizon (nm)",
            values: spacings.clone(),
            default: d.spacing,
            set: |k, v| k.spacing = v,
            kind: Kind::Refine(|v| v),
            carried: true,
        },
        Knob {
            name: "spacing Δ with horizon 3Δ (nm)",
            values: spacings,
            default: d.spacing,
            set: |k, v| {
                k.horizon *= v / k.spacing;
                k.spacing = v;
            },
            kind: Kind::Refine(|v| v),
            carried: false,
        },
        Knob {
            name: DT_KNOB,
            values: pick(vec![0.1, 0.2, 0.4, 0.7, 0.95], vec![0.1, 0.2, 0.4, 0.7]),
            default: d.dt_fraction,
            set: |k, v| k.dt_fraction = v,
            kind: Kind::Refine(|v| v),
            carried: true,
        },
        Knob {
            name: "vdW cut-off (nm)",
            values: pick(vec![5.0, 4.0, 3.0, 2.5, 2.0], vec![5.0, 4.0, 3.0]),
            default: d.cutoff,
            set: |k, v| k.cutoff = v,
            kind: Kind::Refine(|v| 1.0 / v),
            carried: true,
        },
        Knob {
            name: "Verlet skin (nm)",
            values: pick(vec![0.25, 0.5, 1.0, 2.0], vec![0.5, 1.0]),
            default: d.skin,
            set: |k, v| k.skin = v,
            kind: Kind::ExactAt(pick(vec![0.25], vec![0.5])[0]),
            carried: true,
        },
        Knob {
            name: VDW_EVERY_KNOB,
            values: pick(vec![1.0, 2.0, 3.0, 4.0], vec![1.0, 2.0]),
            default: d.vdw_every as f64,
            set: |k, v| k.vdw_every = v as u32,
            kind: Kind::ExactAt(1.0),
            carried: false,
        },
        Knob {
            name: "bond length floor (nm)",
            values: pick(vec![0.0, 0.25, 0.5, 1.0], vec![0.0, 0.5]),
            default: d.floor,
            set: |k, v| k.floor = v,
            kind: Kind::ExactAt(0.0),
            carried: true,
        },
    ]
}

/// One measured setting of a knob.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Point {
    pub value: f64,
    pub nodes: usize,
    pub steps: u64,
    pub peak_force_pN: f64,
    pub work_zJ: f64,
    /// Median wall time of [`REPEATS`] runs (s), and every run's.
    pub wall_s: f64,
    pub walls_s: Vec<f64>,
    /// Relative errors against the knob's reference.
    pub peak_error: f64,
    pub work_error: f64,
    /// The smallest and largest step of the run (ns).
    #[serde(default)]
    pub dt_ns: (f64, f64),
    /// The run's own checks (energy balance, step bound), as its summary would give them.
    #[serde(default)]
    pub checks: Option<Checks>,
}

/// A run's checks as the page shows them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checks {
    pub valid: bool,
    pub failed: Vec<String>,
    /// Largest |energy residual| over the largest grip work.
    pub residual_over_grip_work: Option<f64>,
}

impl Point {
    /// The run's checks as a table cell: "passed", or "**failed**: why".
    fn checks_cell(&self) -> String {
        match &self.checks {
            None => "not checked".into(),
            Some(c) if c.valid => "passed".into(),
            Some(c) => format!("**failed**: {}", c.failed.join("; ")),
        }
    }

    /// Checked and passed.
    fn passed(&self) -> bool {
        self.checks.as_ref().is_some_and(|c| c.valid)
    }

    /// Checked and failed (a point from before runs were checked is neither).
    fn failed(&self) -> bool {
        self.checks.as_ref().is_some_and(|c| !c.valid)
    }

    /// The fastest and the slowest of the runs' wall times (the median for a point that
    /// kept none).
    fn wall_range(&self) -> (f64, f64) {
        if self.walls_s.is_empty() {
            return (self.wall_s, self.wall_s);
        }
        let w = self.walls_s.iter().copied();
        (
            w.clone().fold(f64::INFINITY, f64::min),
            w.fold(f64::NEG_INFINITY, f64::max),
        )
    }

    /// The median wall time with the range of the runs, e.g. "0.56 (0.55–0.58)".
    fn wall_cell(&self) -> String {
        let (fastest, slowest) = self.wall_range();
        format!("{:.2} ({fastest:.2}–{slowest:.2})", self.wall_s)
    }
}

/// How a reference value was obtained.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Basis {
    /// Richardson extrapolation from the three finest settings, with the observed order.
    Extrapolated { from: [f64; 3], order: f64 },
    /// The finest setting, with its own error estimated by the difference to the next.
    Finest { value: f64, own_error: f64 },
    /// The exact setting of the model.
    Exact { value: f64 },
}

impl Basis {
    /// The reference's own estimated error (zero for an extrapolation or an exact setting).
    pub fn own_error(&self) -> f64 {
        match self {
            Basis::Finest { own_error, .. } if own_error.is_finite() => *own_error,
            _ => 0.0,
        }
    }

    fn describe(&self) -> String {
        match self {
            Basis::Extrapolated { from, order } => format!(
                "extrapolated from {} with the observed order {order:.2}",
                list(&from.iter().map(|v| format!("{v:.4}")).collect::<Vec<_>>())
            ),
            Basis::Finest { value, own_error } => format!(
                "the finest setting {value:.4} (the three finest are not monotone, or their \
                 order is outside {}–{}), its own error estimated at {own_error:.2e} by the \
                 difference to the next",
                ORDER_RANGE.0, ORDER_RANGE.1
            ),
            Basis::Exact { value } => format!("the exact setting {value}"),
        }
    }
}

/// One knob swept: its points, references and the default's errors.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct KnobResult {
    pub name: String,
    pub default: f64,
    pub carried: bool,
    pub points: Vec<Point>,
    pub peak_reference: f64,
    pub work_reference: f64,
    pub peak_basis: Basis,
    pub work_basis: Basis,
    /// Errors of the default setting (None when the sweep does not contain it).
    pub default_peak_error: Option<f64>,
    pub default_work_error: Option<f64>,
}

/// The default settings' estimated discretisation error, carried into every study table.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Estimate {
    pub engine: String,
    pub quick: bool,
    pub setting: Setting,
    /// Relative errors of peak force and of work, summed over the carried knobs.
    pub peak: f64,
    pub work: f64,
    /// (knob, peak error, work error) of each carried knob.
    pub knobs: Vec<(String, f64, f64)>,
}

/// Which quantity an interval is for.
#[derive(Debug, Clone, Copy)]
pub enum Of {
    Peak,
    Work,
}

impl Estimate {
    /// Reads `default_error.json` (or the one in a study folder).
    pub fn read(path: &Path) -> Result<Estimate> {
        let p = if path.is_dir() {
            path.join(ESTIMATE_FILE)
        } else {
            path.to_path_buf()
        };
        let text = std::fs::read_to_string(&p).map_err(|e| {
            Error::Other(format!(
                "{}: {e}; run `perinet study accuracy --out DIR` first and pass \
                 --accuracy DIR",
                p.display()
            ))
        })?;
        serde_json::from_str(&text).map_err(|e| Error::Parse {
            path: p,
            message: format!("not an accuracy estimate: {e}"),
        })
    }

    pub fn of(&self, q: Of) -> f64 {
        match q {
            Of::Peak => self.peak,
            Of::Work => self.work,
        }
    }

    /// The sentence a study page shows beside its tables.
    pub fn note(e: Option<&Estimate>) -> String {
        let Some(e) = e else {
            return "Discretisation error: not estimated for this page (run `perinet study \
                    accuracy --out DIR` and pass `--accuracy DIR`)."
                .into();
        };
        let s = &e.setting;
        let other = if e.engine == ENGINE {
            String::new()
        } else {
            format!(
                " **It was estimated by another engine (`{}`); rerun the accuracy study.**",
                e.engine
            )
        };
        format!(
            "Discretisation error: at the studies' settings (Δ = {} nm, horizon {} nm, dt \
             fraction {}, vdW cut-off {} nm, bond-length floor {} nm) peak force and work are \
             estimated to be off their converged values by up to {} and {} (the accuracy study \
             on a reduced network{}, summed over {} knobs: `docs/accuracy.md`); the ± columns \
             carry it. Ratios of runs on one network share most of this error.{other}",
            s.spacing,
            s.horizon,
            s.dt_fraction,
            s.cutoff,
            s.floor,
            pct(e.peak),
            pct(e.work),
            if e.quick { ", quick version" } else { "" },
            e.knobs.len(),
        )
    }

    /// `x` with its discretisation interval, e.g. "8275.5 ± 670.3".
    pub fn pm(e: Option<&Estimate>, x: f64, q: Of, digits: usize) -> String {
        match e {
            Some(e) if x.is_finite() => {
                format!("{x:.digits$} ± {:.digits$}", (x * e.of(q)).abs())
            }
            _ => crate::text::num(x, digits),
        }
    }

    /// As [`Estimate::pm`] in engineering notation.
    pub fn pm_sci(e: Option<&Estimate>, x: f64, q: Of) -> String {
        match e {
            Some(e) if x.is_finite() => format!("{} ± {:.1e}", sci(x), (x * e.of(q)).abs()),
            _ => sci(x),
        }
    }
}

/// Richardson extrapolation from three settings h1 < h2 < h3 (h → 0 exact) with values f1,
/// f2, f3: the observed order p solves (f3 − f2)/(f2 − f1) = (h3^p − h2^p)/(h2^p − h1^p), and
/// the limit is f1 − (f2 − f1) h1^p / (h2^p − h1^p). None when the three are not monotone or
/// p falls outside [`ORDER_RANGE`].
pub fn richardson(h: [f64; 3], f: [f64; 3]) -> Option<(f64, f64)> {
    let q = (f[2] - f[1]) / (f[1] - f[0]);
    if !(q.is_finite() && q > 0.0) {
        return None;
    }
    let g = |p: f64| (h[2].powf(p) - h[1].powf(p)) / (h[1].powf(p) - h[0].powf(p));
    let (mut lo, mut hi) = ORDER_RANGE;
    if !(g(lo) <= q && q <= g(hi)) {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) < q {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let p = 0.5 * (lo + hi);
    let limit = f[0] - (f[1] - f[0]) * h[0].powf(p) / (h[1].powf(p) - h[0].powf(p));
    Some((limit, p))
}

/// The reference of one quantity over a knob's points.
fn reference(kind: Kind, values: &[f64], f: &[f64]) -> (f64, Basis) {
    match kind {
        Kind::ExactAt(v) => {
            let k = values.iter().position(|&x| x == v).unwrap_or(0);
            (f[k], Basis::Exact { value: values[k] })
        }
        Kind::Refine(h) => {
            let mut order: Vec<usize> = (0..values.len()).collect();
            order.sort_by(|&a, &b| h(values[a]).total_cmp(&h(values[b])));
            let finest = order[0];
            if order.len() >= 3 {
                let hs = [0, 1, 2].map(|i| h(values[order[i]]));
                let fs = [0, 1, 2].map(|i| f[order[i]]);
                if let Some((limit, p)) = richardson(hs, fs) {
                    return (
                        limit,
                        Basis::Extrapolated {
                            from: [0, 1, 2].map(|i| values[order[i]]),
                            order: p,
                        },
                    );
                }
            }
            let own_error = order
                .get(1)
                .map_or(f64::NAN, |&n| ((f[n] - f[finest]) / f[finest]).abs());
            (
                f[finest],
                Basis::Finest {
                    value: values[finest],
                    own_error,
                },
            )
        }
    }
}

/// Resamples a polyline at `spacing` along its arclength, starting at its first node.
pub fn resample(nodes: &[Vector3<f64>], spacing: f64) -> Vec<Vector3<f64>> {
    let mut out = vec![nodes[0]];
    let mut next = spacing; // arclength of the next node
    let mut s0 = 0.0; // arclength at the start of the current segment
    for w in nodes.windows(2) {
        let len = (w[1] - w[0]).norm();
        while next <= s0 + len + 1e-12 {
            let t = (next - s0) / len;
            out.push(w[0] + (w[1] - w[0]) * t);
            next += spacing;
        }
        s0 += len;
    }
    out
}

fn resampled(base: &Network, spacing: f64) -> Network {
    let fibres = (0..base.fibres())
        .map(|k| resample(&base.x0[base.fibre_range(k)], spacing))
        .collect();
    Network::from_fibres(fibres, spacing, Some(base.bounds))
}

/// The sizes of the reduced RVE: (box half-width, cut half-width, fibres per side,
/// duration ns, grip width nm).
fn sizes(quick: bool) -> (f64, f64, usize, f64, f64) {
    if quick {
        (60.0, 35.0, 4, 4.0, 8.0)
    } else {
        (100.0, 60.0, 8, 10.0, 15.0)
    }
}

/// The reduced RVE: the S2 construction scaled to a smaller box, generated at the finest
/// spacing.
fn base_network(seed: u64, quick: bool, spacing: f64) -> Result<Network> {
    let (half, cut, count, _, _) = sizes(quick);
    let text = format!(
        r#"version = 1
seed = {seed}
[network.generate]
box_min = [-{half}, -{half}, -2.5]
box_max = [{half}, {half}, 2.5]
spacing = {spacing:?}
gamma = 0.15
cut_half_width = {cut}
families = [ {{ direction = "+x", count = {count} }}, {{ direction = "+y", count = {count} }},
             {{ direction = "-x", count = {count} }}, {{ direction = "-y", count = {count} }} ]
"#
    );
    let ls = LoadedScene::from_str(&text, Path::new("<accuracy base network>"))?;
    perinet::model::build_network(&ls)
}

/// The physics of every run with one setting of the knobs.
fn scene_text(k: &Setting, duration: f64, grip: f64) -> String {
    format!(
        r#"version = 1
seed = 1
[network.table]
path = "resampled-network.csv"
spacing = {:?}
[material]
horizon = {:?}
bond_length_floor = {:?}
[effects.bonds]
[effects.breakage]
[effects.contact]
[effects.crosslinks]
[effects.vdw]
cutoff = {:?}
skin = {:?}
[loading]
mode = "biaxial"
velocity = 2.0
grip_width = {grip:?}
[run]
duration = {duration:?}
dt_fraction = {:?}
step_bound = "{}"{}
[output]
vtk = false
"#,
        k.spacing,
        k.horizon,
        k.floor,
        k.cutoff,
        k.skin,
        k.dt_fraction,
        if k.spectral {
            "spectral"
        } else {
            "silling_askari"
        },
        if k.vdw_every > 1 {
            format!("\nvdw_every = {}", k.vdw_every)
        } else {
            String::new()
        }
    )
}

/// One run in memory, as `perinet run` would run it but without its files.
struct Measured {
    nodes: usize,
    steps: u64,
    /// Peak F_x by the engine's definition over the history rows, and the work at the end.
    peak: f64,
    work: f64,
    wall: f64,
    checks: Checks,
    /// The step's range (ns) and the spectral rechecks (none under Silling–Askari).
    dt: (f64, f64),
    rechecks: u64,
}

/// Runs one scene on `net`, sampling a full history row at the scene's history times, and
/// checks the run on that history as its summary would.
fn measure(text: &str, net: Network) -> Result<Measured> {
    let ls = LoadedScene::from_str(text, Path::new("<accuracy scene>"))?;
    let started = Instant::now();
    let model = Model::from_network(&ls, net)?;
    let step = perinet::integrate::stable::choose(&ls, &model)?;
    let nodes = model.net.nodes();
    let every = ls.scene.output.history_every;
    let mut sim = Simulation::new(model, step);
    let mut h = perinet::measure::History::new(sim.columns());
    h.rows.push(sim.sample());
    // A step that follows the spectral bound changes the count of steps left.
    while sim.state.step < sim.time_step.steps {
        sim.step().map_err(|e| {
            Error::Other(format!("accuracy run went non-finite at step {}", e.step))
        })?;
        let end = sim.state.step == sim.time_step.steps;
        if sim.state.t >= h.rows.len() as f64 * every - 1e-12 || end {
            h.rows.push(sim.sample());
        }
    }
    let (t, f): (Vec<f64>, Vec<f64>) = h.rows.iter().map(|r| (r.time_ns, r.force_x_pN)).unzip();
    let peak = perinet::measure::peak(&t, &f).0;
    let c = perinet::integrate::driver::checks(&ls, &sim, &h);
    Ok(Measured {
        nodes,
        steps: sim.state.step,
        peak,
        work: sim.work.value,
        wall: started.elapsed().as_secs_f64(),
        checks: Checks {
            valid: c.valid,
            failed: c.failed,
            residual_over_grip_work: c.residual_over_grip_work,
        },
        dt: sim.watch.map_or((sim.dt, sim.dt), |w| (w.dt_min, w.dt_max)),
        rechecks: sim.watch.map_or(0, |w| w.rechecks),
    })
}

fn median(v: &[f64]) -> f64 {
    crate::stats::quantile(v, 0.5)
}

/// Total y-force of one straight 200 nm fibre on a parallel one d apart (pN), nodes Δ apart.
pub fn two_fibre_force(spacing: f64, d: f64) -> Result<f64> {
    let text = format!(
        r#"version = 1
[network.straight]
spacing = {spacing:?}
fibres = [ {{ start = [-100.0, 0.0, 0.0], end = [100.0, 0.0, 0.0] }}, {{ start = [-100.0, {d:?}, 0.0], end = [100.0, {d:?}, 0.0] }} ]
[effects.vdw]
cutoff = 5.0
[run]
dt = 0.001
"#
    );
    let ls = LoadedScene::from_str(&text, Path::new("<two fibres>"))?;
    let mut model = Model::build(&ls)?;
    let x = model.net.x0.clone();
    let mut f = vec![Vector3::zeros(); x.len()];
    model.forces(&x, &mut f);
    Ok((0..x.len())
        .filter(|&i| model.net.fibre[i] == 0)
        .map(|i| f[i].y)
        .sum())
}

/// The two-fibre vdW force at d = 3 nm against its finest spacing.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TwoFibre {
    pub reference_spacing: f64,
    pub reference_pN: f64,
    /// The reference's own error: its difference to the next-finer spacing.
    pub reference_error: f64,
    /// (Δ, force pN, relative error, median seconds of one evaluation).
    pub rows: Vec<(f64, f64, f64, f64)>,
}

#[allow(non_snake_case)]
pub fn two_fibre_sweep(quick: bool) -> Result<TwoFibre> {
    let (finer, reference_spacing) = (0.05, 0.1);
    let reference_pN = two_fibre_force(reference_spacing, 3.0)?;
    let reference_error = ((two_fibre_force(finer, 3.0)? - reference_pN) / reference_pN).abs();
    let spacings: &[f64] = if quick {
        &[2.0, 1.0]
    } else {
        &[2.0, 1.5, 1.0, 0.75, 0.5, 0.25]
    };
    let mut rows = Vec::new();
    for &d in spacings {
        let mut times = Vec::new();
        let mut f = 0.0;
        for _ in 0..REPEATS {
            let t0 = Instant::now();
            f = two_fibre_force(d, 3.0)?;
            times.push(t0.elapsed().as_secs_f64());
        }
        rows.push((
            d,
            f,
            ((f - reference_pN) / reference_pN).abs(),
            median(&times),
        ));
    }
    Ok(TwoFibre {
        reference_spacing,
        reference_pN,
        reference_error,
        rows,
    })
}

/// Everything the study measured.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct AccuracyData {
    pub engine: String,
    pub quick: bool,
    pub repeats: usize,
    /// (box half-width, cut half-width, fibres per side, duration, grip width).
    pub network: (f64, f64, usize, f64, f64),
    pub knobs: Vec<KnobResult>,
    /// The spectral step against Silling–Askari's (none in data from before it was swept).
    #[serde(default)]
    pub spectral: Option<SpectralSweep>,
    pub two_fibre: TwoFibre,
    pub estimate: Estimate,
    /// What this study would cost on the RVE itself (none in the quick form).
    #[serde(default)]
    pub rve: Option<RveCost>,
}

/// This study's price on the paper's RVE (the built-in S2 scene) instead of the reduced
/// network, at this study's own cost per node-step.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RveCost {
    /// The RVE's nodes and steps at the default settings.
    pub nodes: usize,
    pub steps: u64,
    /// Its node-steps over the reduced network's at the default settings.
    pub factor: f64,
    /// This study's run time (every repeat), and that times the factor (s).
    pub study_s: f64,
    pub rve_study_s: f64,
}

impl RveCost {
    /// The RVE's size at the built-in scene's defaults against the reduced default `point`,
    /// for a study that took `study_s`.
    fn of(default: &Point, study_s: f64) -> Result<RveCost> {
        let ls = LoadedScene::default_scene();
        let model = Model::build(&ls)?;
        let steps = perinet::integrate::stable::choose(&ls, &model)?.steps;
        let nodes = model.net.nodes();
        let factor = (nodes as f64 * steps as f64) / (default.nodes as f64 * default.steps as f64);
        Ok(RveCost {
            nodes,
            steps,
            factor,
            study_s,
            rve_study_s: factor * study_s,
        })
    }
}

/// One setting run [`REPEATS`] times on `base` resampled at its spacing: the point (errors
/// not yet known) and the last run's spectral rechecks.
fn run_setting(
    k: &Setting,
    value: f64,
    base: &Network,
    duration: f64,
    grip: f64,
) -> Result<(Point, u64)> {
    let text = scene_text(k, duration, grip);
    let mut walls = Vec::new();
    let mut last = None;
    for _ in 0..REPEATS {
        let m = measure(&text, resampled(base, k.spacing))?;
        walls.push(m.wall);
        last = Some(m);
    }
    let m = last.expect("REPEATS > 0");
    Ok((
        Point {
            value,
            nodes: m.nodes,
            steps: m.steps,
            peak_force_pN: m.peak,
            work_zJ: m.work,
            wall_s: median(&walls),
            walls_s: walls,
            peak_error: f64::NAN,
            work_error: f64::NAN,
            dt_ns: m.dt,
            checks: Some(m.checks),
        },
        m.rechecks,
    ))
}

/// The step from the spectral bound against the conservative Silling–Askari step, on the
/// same network at the default settings otherwise.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SpectralSweep {
    /// The Silling–Askari run at the default settings (dt fraction of that bound); its
    /// `peak_error` and `work_error` against the converged values.
    pub silling_askari: Point,
    /// Steps between the spectral runs' rechecks (`run.step_bound_recheck_every`).
    pub recheck_every: u64,
    /// The dt-fraction knob's references: the converged values under the step.
    pub converged_peak_pN: f64,
    pub converged_work_zJ: f64,
    /// One point per fraction of the spectral bound; `peak_error` and `work_error` against
    /// the Silling–Askari run.
    pub points: Vec<SpectralPoint>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SpectralPoint {
    pub point: Point,
    /// Relative errors against the converged values.
    pub converged_peak_error: f64,
    pub converged_work_error: f64,
    /// Spectral rechecks during the run (every `recheck_every` steps, or earlier when pairs
    /// change; the estimate that set the first step not counted).
    pub rechecks: u64,
}

/// Fractions of the spectral bound swept.
fn spectral_fractions(quick: bool) -> Vec<f64> {
    if quick {
        vec![0.5, 0.9]
    } else {
        vec![0.3, 0.5, 0.7, 0.9]
    }
}

fn spectral_sweep(
    quick: bool,
    base: &Network,
    done: &[(Setting, Point)],
    dt_knob: &KnobResult,
) -> Result<SpectralSweep> {
    let (_, _, _, duration, grip) = sizes(quick);
    let d = Setting::studies_default();
    let rel = |x: f64, r: f64| ((x - r) / r).abs();
    // Its value as the dt fraction (it was first run under another knob's name).
    let sa = done
        .iter()
        .find(|(k, _)| *k == d)
        .map(|(_, p)| Point {
            value: d.dt_fraction,
            peak_error: rel(p.peak_force_pN, dt_knob.peak_reference),
            work_error: rel(p.work_zJ, dt_knob.work_reference),
            ..p.clone()
        })
        .expect("every sweep holds the default");
    let mut points = Vec::new();
    for f in spectral_fractions(quick) {
        let k = Setting {
            dt_fraction: f,
            spectral: true,
            ..d
        };
        let (mut p, rechecks) = run_setting(&k, f, base, duration, grip)?;
        p.peak_error = rel(p.peak_force_pN, sa.peak_force_pN);
        p.work_error = rel(p.work_zJ, sa.work_zJ);
        points.push(SpectralPoint {
            converged_peak_error: rel(p.peak_force_pN, dt_knob.peak_reference),
            converged_work_error: rel(p.work_zJ, dt_knob.work_reference),
            point: p,
            rechecks,
        });
    }
    let recheck_every = LoadedScene::from_str(
        &scene_text(&d, duration, grip),
        Path::new("<accuracy scene>"),
    )?
    .scene
    .run
    .step_bound_recheck_every;
    Ok(SpectralSweep {
        silling_askari: sa,
        recheck_every,
        converged_peak_pN: dt_knob.peak_reference,
        converged_work_zJ: dt_knob.work_reference,
        points,
    })
}

/// Runs every knob's sweep (each distinct setting [`REPEATS`] times) and measures it.
pub fn measure_all(quick: bool) -> Result<AccuracyData> {
    let knobs = knobs(quick);
    let finest = knobs[0]
        .values
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let base = base_network(7, quick, finest)?;
    let (_, _, _, duration, grip) = sizes(quick);
    // Settings shared between knobs (the default is in every sweep) run once.
    let mut done: Vec<(Setting, Point)> = Vec::new();
    let mut results = Vec::new();
    for knob in &knobs {
        let mut points = Vec::new();
        for &value in &knob.values {
            let mut k = Setting::studies_default();
            (knob.set)(&mut k, value);
            if let Some((_, p)) = done.iter().find(|(s, _)| *s == k) {
                points.push(Point { value, ..p.clone() });
                continue;
            }
            let (p, _) = run_setting(&k, value, &base, duration, grip)?;
            done.push((k, p.clone()));
            points.push(p);
        }
        let peaks: Vec<f64> = points.iter().map(|p| p.peak_force_pN).collect();
        let works: Vec<f64> = points.iter().map(|p| p.work_zJ).collect();
        let (peak_reference, peak_basis) = reference(knob.kind, &knob.values, &peaks);
        let (work_reference, work_basis) = reference(knob.kind, &knob.values, &works);
        for p in points.iter_mut() {
            p.peak_error = ((p.peak_force_pN - peak_reference) / peak_reference).abs();
            p.work_error = ((p.work_zJ - work_reference) / work_reference).abs();
        }
        let at_default = points.iter().find(|p| p.value == knob.default);
        results.push(KnobResult {
            name: knob.name.into(),
            default: knob.default,
            carried: knob.carried,
            default_peak_error: at_default.map(|p| p.peak_error),
            default_work_error: at_default.map(|p| p.work_error),
            points,
            peak_reference,
            work_reference,
            peak_basis,
            work_basis,
        });
    }
    let carried: Vec<(String, f64, f64)> = results
        .iter()
        .filter(|k| k.carried)
        .filter_map(|k| {
            Some((
                k.name.clone(),
                k.default_peak_error? + k.peak_basis.own_error(),
                k.default_work_error? + k.work_basis.own_error(),
            ))
        })
        .collect();
    let estimate = Estimate {
        engine: ENGINE.into(),
        quick,
        setting: Setting::studies_default(),
        peak: carried.iter().map(|k| k.1).sum(),
        work: carried.iter().map(|k| k.2).sum(),
        knobs: carried,
    };
    let dt_knob = results
        .iter()
        .find(|k| k.name == DT_KNOB)
        .expect("the dt fraction is a knob");
    let spectral = spectral_sweep(quick, &base, &done, dt_knob)?;
    let study_s: f64 = done
        .iter()
        .map(|(_, p)| p)
        .chain(spectral.points.iter().map(|s| &s.point))
        .flat_map(|p| &p.walls_s)
        .sum();
    let rve = match done.iter().find(|(k, _)| *k == Setting::studies_default()) {
        Some((_, p)) if !quick => Some(RveCost::of(p, study_s)?),
        _ => None,
    };
    Ok(AccuracyData {
        engine: ENGINE.into(),
        quick,
        repeats: REPEATS,
        network: sizes(quick),
        knobs: results,
        spectral: Some(spectral),
        two_fibre: two_fibre_sweep(quick)?,
        estimate,
        rve,
    })
}

/// `accuracy.csv`: every point of every knob.
fn csv(data: &AccuracyData) -> String {
    let mut csv = String::from(
        "knob,value,nodes,steps,peak_force_pN,work_zJ,wall_s_median,peak_error,work_error,\
         checks_passed\n",
    );
    let spectral = data.spectral.iter().flat_map(|s| &s.points);
    let rows = data
        .knobs
        .iter()
        .flat_map(|k| k.points.iter().map(|p| (k.name.as_str(), p)))
        .chain(spectral.map(|q| (SPECTRAL_KNOB, &q.point)));
    for (name, p) in rows {
        let _ = writeln!(
            csv,
            "{},{:?},{},{},{:?},{:?},{:?},{:?},{:?},{}",
            name,
            p.value,
            p.nodes,
            p.steps,
            p.peak_force_pN,
            p.work_zJ,
            p.wall_s,
            p.peak_error,
            p.work_error,
            p.checks
                .as_ref()
                .map_or("", |c| if c.valid { "true" } else { "false" })
        );
    }
    csv
}

/// The log-log figure: error against median wall time per knob, without points of zero
/// error (a reference, or a knob that changes nothing); returns what it left out. The points
/// of runs that failed their checks are a knob's second series, marked invalid (crosses,
/// dashed).
fn pareto(data: &AccuracyData) -> (Figure, Vec<String>) {
    let mut fig = Figure {
        title: "Accuracy versus cost: the worse of peak-force and work error".into(),
        x_label: "median wall time of the run (s)".into(),
        y_label: "relative error against the reference".into(),
        log_x: true,
        log_y: true,
        ..Default::default()
    };
    let mut left_out = Vec::new();
    // (name, [(point, its error)]) of each knob, the spectral sweep's against the converged
    // values.
    let mut sweeps: Vec<(String, Vec<(&Point, f64)>)> = data
        .knobs
        .iter()
        .map(|k| {
            let pts = k.points.iter().map(|p| (p, p.peak_error.max(p.work_error)));
            (k.name.clone(), pts.collect())
        })
        .collect();
    if let Some(sp) = &data.spectral {
        let pts = sp.points.iter().map(|q| {
            let e = q.converged_peak_error.max(q.converged_work_error);
            (&q.point, e)
        });
        sweeps.push((format!("{SPECTRAL_KNOB} (vs converged)"), pts.collect()));
    }
    for (c, (name, points)) in sweeps.into_iter().enumerate() {
        let (mut good, mut failed) = (Vec::new(), Vec::new());
        for (p, e) in points {
            if e > 0.0 && p.failed() {
                failed.push((p.wall_s, e));
            } else if e > 0.0 {
                good.push((p.wall_s, e));
            } else {
                left_out.push(format!("{name} = {}", p.value));
            }
        }
        if !good.is_empty() {
            fig.series.push(Series::points(name.clone(), good, c));
        }
        if !failed.is_empty() {
            fig.series
                .push(Series::points(name, failed, c).invalid_if(true));
        }
    }
    // The legend takes the corner (upper right or lower left) that holds fewer points, in log
    // coordinates; the box it covers is about 40 % of the width and 25 % of the height.
    let all: Vec<(f64, f64)> = fig
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|&(x, y)| (x.ln(), y.ln())))
        .collect();
    let span = |v: &dyn Fn(&(f64, f64)) -> f64| {
        all.iter()
            .map(v)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            })
    };
    let ((x0, x1), (y0, y1)) = (span(&|p| p.0), span(&|p| p.1));
    let upper_right = all
        .iter()
        .filter(|p| p.0 > x0 + 0.6 * (x1 - x0) && p.1 > y0 + 0.75 * (y1 - y0))
        .count();
    let lower_left = all
        .iter()
        .filter(|p| p.0 < x0 + 0.4 * (x1 - x0) && p.1 < y0 + 0.25 * (y1 - y0))
        .count();
    fig.legend_lower_left = lower_left < upper_right;
    (fig, left_out)
}

/// The page, every sentence from `data`: one table per knob, the two-fibre table, the
/// recommendations by a stated rule, and the carried estimate. Returns (page, finding).
pub fn page(data: &AccuracyData, figure: Option<(&str, &[String])>) -> (String, String) {
    let (half, cut, count, duration, grip) = data.network;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Regenerate: `scripts/accuracy.sh` (`perinet study accuracy --out docs/accuracy`; \
         this page is also `docs/accuracy.md`). One reduced RVE network (the S2 construction, \
         {count} fibres per side in a {}-nm box cut at l = {cut} nm, generated once at the \
         finest spacing and resampled along each fibre for coarser Δ), biaxial at v0 = 2 \
         nm/ns for {duration} ns (grips {grip} nm), all effects on. Each setting ran {} \
         times; wall times are medians on a shared machine, to be read as ratios within a \
         table. Errors are relative to each knob's reference, which estimates the converged \
         value: a Richardson extrapolation of the three finest settings with the observed \
         order of convergence (trusted for orders {}–{}), else the finest setting with its \
         own error estimated by the difference to the next, or the exact setting where the \
         model has one.\n",
        2.0 * half,
        data.repeats,
        ORDER_RANGE.0,
        ORDER_RANGE.1
    );
    if let Some(r) = &data.rve {
        let _ = writeln!(
            s,
            "**Why not the RVE itself.** The paper's RVE (the built-in S2 scene: {} nodes, {} \
             steps at the default settings) is {:.0} times the reduced network's node-steps at \
             the defaults. This study's distinct settings took {} in all (every repeat; the \
             footer counts the default once per knob); at the same cost per node-step they \
             would take {} on the RVE.\n",
            r.nodes,
            r.steps,
            r.factor,
            crate::text::human_time(r.study_s),
            crate::text::human_time(r.rve_study_s),
        );
    }
    if let Some((fig, left_out)) = figure {
        let _ = writeln!(
            s,
            "![error against time]({fig})\n\n*Log-log; each knob's points joined in sweep \
             order; the runs that failed their checks are crosses on a dashed line, labelled \
             \"invalid run\". Left out (zero error: a reference, or a knob that changes no \
             number): {}.*\n",
            if left_out.is_empty() {
                "none".to_string()
            } else {
                list(left_out)
            }
        );
    }
    let mut recommend = Vec::new();
    for k in &data.knobs {
        let _ = writeln!(s, "## {}\n", k.name);
        let _ = writeln!(
            s,
            "Reference: peak force {:.1} pN, {}; work {} zJ, {}.\n",
            k.peak_reference,
            k.peak_basis.describe(),
            sci(k.work_reference),
            k.work_basis.describe()
        );
        let t_ref = k
            .points
            .iter()
            .find(|p| p.value == k.default)
            .map_or(f64::NAN, |p| p.wall_s);
        let rows: Vec<Vec<String>> = k
            .points
            .iter()
            .map(|p| {
                vec![
                    format!(
                        "{:.4}{}",
                        p.value,
                        if p.value == k.default {
                            " (default)"
                        } else {
                            ""
                        }
                    ),
                    p.nodes.to_string(),
                    p.steps.to_string(),
                    format!("{:.1}", p.peak_force_pN),
                    sci(p.work_zJ),
                    format!("{:.2e}", p.peak_error),
                    format!("{:.2e}", p.work_error),
                    p.wall_cell(),
                    format!("{:.2}", p.wall_s / t_ref),
                    p.checks_cell(),
                ]
            })
            .collect();
        s.push_str(&table(
            &[
                &k.name,
                "nodes",
                "steps",
                "peak F_x (pN)",
                "work (zJ)",
                "peak error",
                "work error",
                "wall (s), median (range)",
                "time / default",
                "run checks",
            ],
            &rows,
        ));
        s.push('\n');
        failed_note(&mut s, &k.points.iter().collect::<Vec<_>>());
        let ok = k
            .points
            .iter()
            .filter(|p| p.passed())
            .filter(|p| p.peak_error <= RECOMMEND_WITHIN && p.work_error <= RECOMMEND_WITHIN)
            .collect::<Vec<_>>();
        let ok = cheapest(
            &ok,
            |p| p,
            |p| p.value == k.default,
            |p| p.peak_error.max(p.work_error),
        );
        recommend.push(match ok {
            Some(p) => format!(
                "- **{}**: {:.4} ({:.2}× the default's time)",
                k.name,
                p.value,
                p.wall_s / t_ref
            ),
            None => format!(
                "- **{}**: no setting swept passes its checks within {} of the reference on \
                 both",
                k.name,
                pct(RECOMMEND_WITHIN)
            ),
        });
    }
    if let Some(sp) = &data.spectral {
        recommend.push(spectral_section(&mut s, sp));
    }
    let tf = &data.two_fibre;
    let _ = writeln!(
        s,
        "## Two-fibre vdW force (S1 geometry, d = 3 nm)\n\nReference: Δ = {} nm, {:.6} pN, \
         its own error {:.2e} (against Δ = half of it).\n",
        tf.reference_spacing, tf.reference_pN, tf.reference_error
    );
    let rows: Vec<Vec<String>> = tf
        .rows
        .iter()
        .map(|(d, f, e, t)| {
            vec![
                d.to_string(),
                format!("{f:.6}"),
                format!("{e:.2e}"),
                format!("{t:.4}"),
            ]
        })
        .collect();
    s.push_str(&table(
        &[
            "Δ (nm)",
            "F_y (pN)",
            "relative error",
            "median time of one evaluation (s)",
        ],
        &rows,
    ));
    let _ = writeln!(
        s,
        "\n## Recommended settings\n\nThe cheapest setting of each knob whose run passes its \
         checks within {} of its reference on both peak force and work (a rule, not a choice \
         by hand). A setting counts as cheaper than another only when each of its {} runs took \
         less time than each of the other's, so that the noise of short runs on a shared \
         machine does not decide; of the settings that no other is cheaper than, the default \
         when it is one, else the most accurate (the larger of its two errors):\n",
        pct(RECOMMEND_WITHIN),
        data.repeats
    );
    for r in recommend {
        let _ = writeln!(s, "{r}");
    }
    let e = &data.estimate;
    let largest = e
        .knobs
        .iter()
        .max_by(|a, b| a.1.max(a.2).total_cmp(&b.1.max(b.2)));
    let finding = format!(
        "**Finding.** At the settings every study runs with, peak force is estimated to be off \
         its converged value by {} and work by {} (summed over {} knobs){}. The study tables \
         carry these as ± intervals.",
        pct(e.peak),
        pct(e.work),
        e.knobs.len(),
        largest.map_or(String::new(), |k| format!(
            "; the largest share is from the knob \"{}\" ({} peak, {} work)",
            k.0,
            pct(k.1),
            pct(k.2)
        )),
    );
    let rows: Vec<Vec<String>> = e
        .knobs
        .iter()
        .map(|k| vec![k.0.clone(), pct(k.1), pct(k.2)])
        .collect();
    let _ = writeln!(
        s,
        "\n## The studies' discretisation error\n\nThe default setting's error under \
         each knob, plus the reference's own error where the reference is the finest setting:\n\n\
         {}\n{finding}",
        table(
            &[
                "knob",
                "peak error at the default",
                "work error at the default"
            ],
            &rows
        )
    );
    (s, finding)
}

/// Of the settings that qualify (each with its measured `point`), the one to recommend: a
/// setting is cheaper than another only when every run of it took less time than every run
/// of the other (their ranges do not overlap), so that timing noise does not decide. Of the
/// settings that no other is cheaper than, the default when it is one, else the one with the
/// least `error`, then the least median time. None when nothing qualifies.
fn cheapest<'a, T>(
    ok: &[&'a T],
    point: impl Fn(&T) -> &Point,
    is_default: impl Fn(&Point) -> bool,
    error: impl Fn(&T) -> f64,
) -> Option<&'a T> {
    let range = |s: &T| point(s).wall_range();
    let undominated: Vec<&T> = ok
        .iter()
        .copied()
        .filter(|p| !ok.iter().any(|q| range(q).1 < range(p).0))
        .collect();
    undominated
        .iter()
        .copied()
        .find(|p| is_default(point(p)))
        .or_else(|| {
            undominated.iter().copied().min_by(|a, b| {
                error(a)
                    .total_cmp(&error(b))
                    .then(point(a).wall_s.total_cmp(&point(b).wall_s))
            })
        })
}

/// A sentence under a table naming the runs that failed their checks, when any did.
fn failed_note(s: &mut String, points: &[&Point]) {
    let failed: Vec<String> = points
        .iter()
        .filter(|p| p.failed())
        .map(|p| format!("{:.4}", p.value))
        .collect();
    if !failed.is_empty() {
        let _ = writeln!(
            s,
            "**{} of {} settings failed their run checks** ({}): their numbers are shown, and \
             no recommendation rests on them.\n",
            failed.len(),
            points.len(),
            list(&failed)
        );
    }
}

/// The spectral step's section of the page; returns its line of the recommendations.
fn spectral_section(s: &mut String, sp: &SpectralSweep) -> String {
    let sa = &sp.silling_askari;
    let _ = writeln!(
        s,
        "## Step bound: spectral against Silling–Askari\n\nThe step from the spectral bound \
         (`run.step_bound = \"spectral\"`: 2/ω_max of M⁻¹K⁺ by Lanczos, rechecked every {} \
         steps and early when pairs change, the step following the dt fraction of it; \
         docs/physics.md, Time integration) at each fraction below, against the default \
         Silling–Askari step (dt fraction {}, step {} ns, {} steps, peak F_x {:.1} pN, work {} \
         zJ, {:.2} s). Errors against that run, and against the dt fraction knob's reference \
         (the converged value under the step: peak {:.1} pN, work {} zJ).\n",
        sp.recheck_every,
        sa.value,
        sci(sa.dt_ns.0),
        sa.steps,
        sa.peak_force_pN,
        sci(sa.work_zJ),
        sa.wall_s,
        sp.converged_peak_pN,
        sci(sp.converged_work_zJ),
    );
    let rows: Vec<Vec<String>> = sp
        .points
        .iter()
        .map(|q| {
            let p = &q.point;
            vec![
                format!("{:.2}", p.value),
                p.steps.to_string(),
                format!("{}–{}", sci(p.dt_ns.0), sci(p.dt_ns.1)),
                q.rechecks.to_string(),
                format!("{:.1}", p.peak_force_pN),
                sci(p.work_zJ),
                format!("{:.2e}", p.peak_error),
                format!("{:.2e}", p.work_error),
                format!("{:.2e}", q.converged_peak_error),
                format!("{:.2e}", q.converged_work_error),
                p.wall_cell(),
                format!("{:.2}", p.wall_s / sa.wall_s),
                p.checks_cell(),
            ]
        })
        .collect();
    s.push_str(&table(
        &[
            "fraction of the spectral bound",
            "steps",
            "step (ns), smallest–largest",
            "rechecks",
            "peak F_x (pN)",
            "work (zJ)",
            "peak error vs Silling–Askari",
            "work error vs Silling–Askari",
            "peak error vs converged",
            "work error vs converged",
            "wall (s), median (range)",
            "time / Silling–Askari",
            "run checks",
        ],
        &rows,
    ));
    s.push('\n');
    failed_note(s, &sp.points.iter().map(|q| &q.point).collect::<Vec<_>>());
    let ok = sp
        .points
        .iter()
        .filter(|q| q.point.passed())
        .filter(|q| {
            q.converged_peak_error <= RECOMMEND_WITHIN && q.converged_work_error <= RECOMMEND_WITHIN
        })
        .collect::<Vec<_>>();
    // The Silling–Askari default is not among the points: no default to stay with.
    let ok = cheapest(
        &ok,
        |q| &q.point,
        |_| false,
        |q| q.converged_peak_error.max(q.converged_work_error),
    );
    let _ = writeln!(
        s,
        "The Silling–Askari default is itself off the converged values by {:.2e} (peak) and \
         {:.2e} (work).\n",
        sa.peak_error, sa.work_error
    );
    match ok {
        Some(q) => format!(
            "- **spectral step bound**: fraction {:.2} of it ({:.2}× the Silling–Askari \
             default's time, {} against {} steps)",
            q.point.value,
            q.point.wall_s / sa.wall_s,
            q.point.steps,
            sa.steps
        ),
        None => format!(
            "- **spectral step bound**: no fraction swept passes its checks within {} of the \
             converged values on both",
            pct(RECOMMEND_WITHIN)
        ),
    }
}

/// The study as `perinet-study accuracy`: measures, plots, writes the CSV, the estimate and
/// the page.
pub fn report(ctx: &mut Ctx) -> Result<Report> {
    // In memory, not through the runner: each run on the runner's threads all the same.
    let quick = ctx.quick;
    let data = perinet::integrate::with_threads(ctx.runner.threads, || measure_all(quick))??;
    for k in &data.knobs {
        ctx.runs += k.points.len() * data.repeats;
        ctx.run_wall_s += k.points.iter().flat_map(|p| &p.walls_s).sum::<f64>();
    }
    for q in data.spectral.iter().flat_map(|s| &s.points) {
        ctx.runs += data.repeats;
        ctx.run_wall_s += q.point.walls_s.iter().sum::<f64>();
    }
    // Every repeat of a setting is the same run (the same bits), so checks alike.
    let points = data.knobs.iter().flat_map(|k| &k.points);
    let spectral = data
        .spectral
        .iter()
        .flat_map(|s| s.points.iter().map(|q| &q.point));
    ctx.invalid += points.chain(spectral).filter(|p| p.failed()).count() * data.repeats;
    atomic::write(&ctx.dir.join("accuracy.csv"), csv(&data).as_bytes())?;
    let est = serde_json::to_string_pretty(&data.estimate).expect("serialises");
    atomic::write(&ctx.dir.join(ESTIMATE_FILE), est.as_bytes())?;
    let (fig, left_out) = pareto(&data);
    save(&fig, &ctx.dir, "pareto")?;
    let (page, finding) = page(&data, Some(("pareto.png", &left_out)));
    Ok(Report {
        title: "Accuracy versus cost".into(),
        page,
        finding,
        results: serde_json::to_value(&data).expect("serialises"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn richardson_recovers_a_known_limit_and_order() {
        // f(h) = 2 + 3 h^1.5 at h = 0.5, 0.75, 1.2 (uneven ratios).
        let h = [0.5, 0.75, 1.2];
        let f = h.map(|h: f64| 2.0 + 3.0 * h.powf(1.5));
        let (limit, p) = richardson(h, f).unwrap();
        assert!(
            (limit - 2.0).abs() < 1e-9 && (p - 1.5).abs() < 1e-9,
            "{limit} {p}"
        );
        // Not monotone: no extrapolation.
        assert!(richardson(h, [1.0, 1.2, 1.1]).is_none());
    }

    /// A setting with a lower median but runs that overlap another's is not cheaper: the
    /// default stays, else the more accurate; one whose every run is faster is cheaper.
    #[test]
    fn cheapest_needs_every_run_faster() {
        let point = |value: f64, walls: [f64; 3], error: f64| Point {
            value,
            nodes: 10,
            steps: 10,
            peak_force_pN: 1.0,
            work_zJ: 1.0,
            wall_s: median(&walls),
            walls_s: walls.to_vec(),
            peak_error: error,
            work_error: 0.5 * error,
            dt_ns: (1.0, 1.0),
            checks: None,
        };
        let slow_default = point(1.0, [1.00, 1.05, 1.10], 0.010);
        let overlapping = point(2.0, [0.90, 0.95, 1.02], 0.015);
        let accurate = point(3.0, [0.97, 0.99, 1.04], 0.005);
        let faster = point(4.0, [0.60, 0.62, 0.99], 0.019);
        let default = |p: &Point| p.value == 1.0;
        let error = |p: &Point| p.peak_error.max(p.work_error);
        let pick = |ps: &[&Point], d: &dyn Fn(&Point) -> bool| {
            cheapest(ps, |p| p, d, error).map(|p| p.value)
        };
        // Overlapping ranges: the default, whatever the medians say.
        assert_eq!(pick(&[&slow_default, &overlapping], &default), Some(1.0));
        // No default among them: the more accurate of the two that tie.
        let none = |_: &Point| false;
        assert_eq!(pick(&[&overlapping, &accurate], &none), Some(3.0));
        // Every run of `faster` below every run of the default: the default is not kept.
        assert_eq!(pick(&[&slow_default, &faster], &default), Some(4.0));
        // `faster` is not below `accurate`'s fastest run (0.99 > 0.97): both stay in, and
        // the more accurate wins; the default, slower than `faster` throughout, is out.
        assert_eq!(
            pick(&[&slow_default, &accurate, &faster], &default),
            Some(3.0)
        );
        assert_eq!(pick(&[], &default), None);
    }
}
