//! Time integration: velocity Verlet over the model, with prescribed grip components held by
//! zero inverse mass, and the per-step measurements that need every step (cut forces for the
//! work integral, grip power for the energy balance). The stable step is in [`stable`], the
//! run loop that writes files in [`driver`].

pub mod driver;
pub mod relax;
pub mod spectral;
pub mod stable;

use crate::error::{Error, NonFinite, Result};
use crate::io::checkpoint::Checkpoint;
use crate::measure::{Columns, CutForces, History, HistoryRow, Trapezoid};
use crate::model::{Derived, Model};
use crate::scene::LoadedScene;
use nalgebra::Vector3;
use rayon::prelude::*;
use stable::TimeStep;

pub struct State {
    pub x: Vec<Vector3<f64>>,
    pub v: Vec<Vector3<f64>>,
    pub f: Vec<Vector3<f64>>,
    pub t: f64,
    pub step: u64,
}

pub struct Simulation {
    pub model: Model,
    pub state: State,
    pub dt: f64,
    pub time_step: TimeStep,
    /// Per-component inverse mass, zero on prescribed components.
    inv_mass: Vec<Vector3<f64>>,
    /// The cut-plane forces: after every step across the planes of the loaded directions,
    /// at history rows (and so for an observer of them) across both.
    pub cut: CutForces,
    pub work: Trapezoid,
    pub grip_work: Trapezoid,
    /// Energies at t = 0, for the balance.
    e0: Option<f64>,
    /// Lowest stable-step bound met when an effect's pairs changed (vdW contact that forms
    /// during a run can be stiffer than anything at the reference state), and when.
    pub bound_seen: Option<(f64, f64)>,
    /// What the relaxation before loading did, if there was one.
    pub relaxed: Option<relax::RelaxSummary>,
    /// The step's course when it can change: under the spectral bound, and under
    /// Silling–Askari once the step has dropped to a bound met (`run.step_follows_bound`).
    pub watch: Option<StepWatch>,
    /// Seconds spent outside the effects: integration, measurement, stable-bound rechecks.
    pub clock: StepClock,
    /// Under multiple time stepping (`run.vdw_every` > 1; empty otherwise): the forces of
    /// every effect but vdW at the current positions, and the vdW forces at the positions
    /// of the last outer step's end (the same positions at a step's end). `state.f` is
    /// their sum.
    f_fast: Vec<Vector3<f64>>,
    f_slow: Vec<Vector3<f64>>,
    /// Under multiple time stepping, the lowest bound of the vdW forces alone met when their
    /// pairs changed, and when (ns): the outer step's.
    pub vdw_bound_seen: Option<(f64, f64)>,
}

/// Where a simulation's own time went (s); the effects keep theirs in `Model::clocks`.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StepClock {
    /// Velocity-Verlet updates.
    pub integrate_s: f64,
    /// Cut-plane forces and integrals every step, history samples.
    pub measure_s: f64,
    /// Stable-bound rechecks when an effect's pairs changed, and spectral rechecks.
    pub bound_s: f64,
}

/// The course of a run's step under the spectral bound: rechecks, and the step following the
/// bound. The step is piecewise constant: `t = anchor_t + (step − anchor_step) dt`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StepWatch {
    /// Step and time where the current step began.
    pub anchor_step: u64,
    pub anchor_t: f64,
    /// Step of the next recheck.
    pub next: u64,
    /// The Silling–Askari bound at the last recheck: a pair change that lowers it by more
    /// than [`EARLY_RECHECK`] brings the next recheck forward.
    pub gershgorin: f64,
    pub rechecks: u64,
    pub lanczos_iterations: u64,
    /// Times the step changed, and its range (ns).
    pub changes: u64,
    pub dt_min: f64,
    pub dt_max: f64,
    /// The largest overrun: a step above the bound a recheck found at its end (the bound fell
    /// between rechecks), as (dt / bound, bound, t).
    pub overrun: Option<(f64, f64, f64)>,
}

/// Keeps the lowest bound met and when (ns).
fn note_bound(seen: &mut Option<(f64, f64)>, b: f64, t: f64) {
    if seen.is_none_or(|(lowest, _)| b < lowest) {
        *seen = Some((b, t));
    }
}

/// A pair change that lowers the Silling–Askari bound by more than this fraction since the
/// last spectral recheck brings the next one forward.
pub const EARLY_RECHECK: f64 = 0.05;

/// Under Silling–Askari, the step drops to the scene's fraction of a bound met once that is
/// this much below the step (so that a bound wandering by a fraction of a percent does not
/// change the step every few steps).
pub const STEP_DOWN: f64 = 0.02;

/// A step follows the bound down at once, up only when the bound allows this much more (so
/// that noise in the estimate does not change it every recheck).
pub const STEP_UP: f64 = 1.25;

impl Simulation {
    /// A scene's model at its reference state with the scene's time step.
    pub fn from_scene(scene: &LoadedScene) -> Result<Self> {
        let model = Model::build(scene)?;
        let step = stable::choose(scene, &model)?;
        Ok(Simulation::new(model, step))
    }

    pub fn new(model: Model, time_step: TimeStep) -> Self {
        let n = model.net.nodes();
        let inv_mass = stable::inverse_mass(&model);
        let watch = time_step.spectral.map(|e| StepWatch {
            anchor_step: 0,
            anchor_t: 0.0,
            next: time_step.recheck_every,
            gershgorin: time_step.silling_askari.unwrap_or(f64::INFINITY),
            rechecks: 0,
            lanczos_iterations: e.iterations as u64,
            changes: 0,
            dt_min: time_step.dt,
            dt_max: time_step.dt,
            overrun: None,
        });
        let state = State {
            x: model.net.x0.clone(),
            v: model.load.velocity.clone(),
            f: vec![Vector3::zeros(); n],
            t: 0.0,
            step: 0,
        };
        let parts = model.effects.len();
        let mut sim = Simulation {
            model,
            state,
            dt: time_step.dt,
            time_step,
            inv_mass,
            cut: CutForces {
                parts: vec![[Vector3::zeros(); 2]; parts],
            },
            work: Trapezoid::default(),
            grip_work: Trapezoid::default(),
            e0: None,
            bound_seen: None,
            relaxed: None,
            watch,
            clock: StepClock::default(),
            f_fast: Vec::new(),
            f_slow: Vec::new(),
            vdw_bound_seen: None,
        };
        if sim.time_step.vdw_every > 1 {
            sim.f_fast = vec![Vector3::zeros(); n];
            sim.f_slow = vec![Vector3::zeros(); n];
        }
        sim.compute_forces(false);
        sim.measure_step();
        sim
    }

    /// What `perinet check` and the summary report.
    pub fn derived(&self) -> Derived {
        let s = &self.time_step;
        self.model.derived(s.bound, s.dt, s.steps)
    }

    /// Forces at the current positions; `stepped` when a drift of this step led there.
    /// Under multiple time stepping the fast and the slow parts apart, and their sum.
    fn compute_forces(&mut self, stepped: bool) {
        if self.time_step.vdw_every > 1 {
            self.fast_forces(stepped.then_some(self.dt));
            self.slow_forces();
            self.sum_forces();
            return;
        }
        let (model, state) = (&mut self.model, &mut self.state);
        let motion = stepped.then_some(crate::effects::Motion {
            velocity: &state.v,
            dt: self.dt,
        });
        let everywhere = model.forces_after(&state.x, motion, &mut state.f);
        self.pairs_changed(everywhere);
    }

    /// Multiple time stepping: the forces of every effect but vdW into `f_fast`, within a
    /// step of `dt` (None: not after a drift). Every effect's `after_forces` runs (vdW
    /// follows the breaks of each evaluation).
    fn fast_forces(&mut self, dt: Option<f64>) {
        let (model, state) = (&mut self.model, &mut self.state);
        let motion = dt.map(|dt| crate::effects::Motion {
            velocity: &state.v,
            dt,
        });
        model.forces_of(
            &state.x,
            motion,
            &mut self.f_fast,
            |n| !stable::slow(n),
            true,
        );
    }

    /// Multiple time stepping: the vdW forces into `f_slow` (their list brought up to date),
    /// and the bound where their pairs changed.
    fn slow_forces(&mut self) {
        let (model, state) = (&mut self.model, &mut self.state);
        let everywhere = model.forces_of(&state.x, None, &mut self.f_slow, stable::slow, false);
        let nodes = self.pairs_changed(everywhere);
        let t = std::time::Instant::now();
        let x = &self.state.x;
        if let Some((b, _)) = stable::bound_where(&self.model, x, everywhere, &nodes, stable::slow)
        {
            note_bound(&mut self.vdw_bound_seen, b, self.state.t);
        }
        self.clock.bound_s += t.elapsed().as_secs_f64();
    }

    /// `state.f` = `f_fast` + `f_slow`.
    fn sum_forces(&mut self) {
        let t = std::time::Instant::now();
        let (fast, slow) = (&self.f_fast, &self.f_slow);
        self.state
            .f
            .par_iter_mut()
            .zip(fast.par_iter())
            .zip(slow.par_iter())
            .with_min_len(crate::effects::MIN_LEN)
            .for_each(|((f, a), b)| *f = a + b);
        self.clock.integrate_s += t.elapsed().as_secs_f64();
    }

    /// After a force evaluation whose upkeep changed interacting pairs (`everywhere` after a
    /// full build of a list; else at [`Model::changed_nodes`], if any): the bound there,
    /// noted, and under the spectral bound an early recheck when it fell. Returns the nodes
    /// where the pairs changed (none after a full build: there, everywhere).
    fn pairs_changed(&mut self, everywhere: bool) -> Vec<u32> {
        let (model, state) = (&mut self.model, &mut self.state);
        // Where the interacting pairs changed, the bound there (everywhere after a full
        // build of a list, at the nodes whose rows were searched again otherwise).
        let t = std::time::Instant::now();
        let nodes = if everywhere {
            Vec::new()
        } else {
            model.changed_nodes()
        };
        let bound = stable::bound_where(model, &state.x, everywhere, &nodes, |_| true);
        self.clock.bound_s += t.elapsed().as_secs_f64();
        if let Some((b, _)) = bound {
            match &mut self.watch {
                // Under the spectral bound the Silling–Askari one only says when to look.
                Some(w) if self.time_step.spectral.is_some() => {
                    if b < (1.0 - EARLY_RECHECK) * w.gershgorin {
                        w.next = w.next.min(state.step + 1);
                    }
                }
                // The step follows the bound only at the fixed rechecks ([`Self::recheck`]),
                // so that it never depends on when a list happened to change.
                _ => note_bound(&mut self.bound_seen, b, state.t),
            }
        }
        nodes
    }

    /// Under Silling–Askari with the step following the bound down: a bound `b` whose
    /// fraction is more than [`STEP_DOWN`] below the step makes the step drop to that
    /// fraction from here (not below a thousandth of the first step: see [`Self::recheck`]),
    /// and a bound met below the step in use is an overrun.
    fn follow_down(&mut self, b: f64) {
        let Some(fraction) = self.time_step.lower else {
            return;
        };
        // The bound is the inner step's under multiple time stepping.
        let k = self.time_step.vdw_every as f64;
        let inner = self.time_step.inner(self.dt);
        if fraction * b >= (1.0 - STEP_DOWN) * inner {
            return;
        }
        let target = (fraction * b).max(1e-3 * self.time_step.inner(self.time_step.dt));
        if target >= inner {
            return;
        }
        let (step, t, dt) = (self.state.step, self.state.t, self.dt);
        let w = self.watch.get_or_insert(StepWatch {
            anchor_step: step,
            anchor_t: t,
            next: u64::MAX,
            gershgorin: f64::INFINITY,
            rechecks: 0,
            lanczos_iterations: 0,
            changes: 0,
            dt_min: dt,
            dt_max: dt,
            overrun: None,
        });
        // The step only falls, so a bound met below the step in use now was below the step in
        // use when it was met: the step was above it until here.
        if let Some((b, when)) = self.bound_seen.filter(|&(b, _)| b < inner) {
            let ratio = inner / b;
            if w.overrun.is_none_or(|(r, _, _)| ratio > r) {
                w.overrun = Some((ratio, b, when));
            }
        }
        self.new_piece(target * k);
    }

    /// The step becomes `target` from the current step on: the course of the step gets a new
    /// piece, and the step count is what is left of the duration at it.
    fn new_piece(&mut self, target: f64) {
        let (step, t) = (self.state.step, self.state.t);
        let w = self.watch.as_mut().expect("a step that changes is watched");
        w.anchor_step = step;
        w.anchor_t = t;
        w.changes += 1;
        w.dt_min = w.dt_min.min(target);
        w.dt_max = w.dt_max.max(target);
        self.dt = target;
        let left = ((self.time_step.duration - t) / target - 1e-9)
            .ceil()
            .max(0.0);
        self.time_step.steps = step + left.min(stable::MAX_STEPS) as u64;
    }

    /// Under Silling–Askari with the step following the bound: the bound everywhere every
    /// `step_bound_recheck_every` steps (the checks where pairs changed only report: the
    /// step's course is a function of the state at fixed steps, whatever the neighbour lists
    /// did).
    fn recheck_silling_askari(&mut self) {
        let every = self.time_step.recheck_every.max(1);
        if self.time_step.lower.is_none() || !self.state.step.is_multiple_of(every) {
            return;
        }
        let clock = std::time::Instant::now();
        if let Some((b, _)) = stable::bound_at(&self.model, &self.state.x) {
            note_bound(&mut self.bound_seen, b, self.state.t);
            self.follow_down(b);
        }
        self.clock.bound_s += clock.elapsed().as_secs_f64();
    }

    /// The spectral recheck when one is due: the bound at the current state, an overrun if
    /// the step just taken was above it, and the step following it when it may.
    /// At the `start` of the loading it always runs, and finds no overrun (no step was taken
    /// at the state it looks at).
    fn recheck(&mut self, start: bool) {
        if self.time_step.spectral.is_none() {
            if !start {
                self.recheck_silling_askari();
            }
            return;
        }
        let Some(w) = self.watch.as_mut() else {
            return;
        };
        if !start && self.state.step < w.next {
            return;
        }
        let clock = std::time::Instant::now();
        let e = spectral::estimate(&self.model, &self.state.x, &self.inv_mass);
        let gershgorin =
            stable::bound_at(&self.model, &self.state.x).map_or(f64::INFINITY, |b| b.0);
        let (t, dt) = (self.state.t, self.dt);
        w.next = self.state.step + self.time_step.recheck_every;
        w.gershgorin = gershgorin;
        w.rechecks += 1;
        w.lanczos_iterations += e.iterations as u64;
        let b = e.bound_ns;
        if b.is_finite() {
            note_bound(&mut self.bound_seen, b, t);
            if !start && dt > b && w.overrun.is_none_or(|(r, _, _)| dt / b > r) {
                w.overrun = Some((dt / b, b, t));
            }
        }
        if let Some(fraction) = self.time_step.follow {
            // Not below a thousandth of the first step: a bound that falls so far (coincident
            // nodes under raw LJ) is an overrun the summary reports, not a run without end.
            let target = (fraction * b)
                .max(1e-3 * self.time_step.dt)
                .min(self.time_step.duration);
            if target < dt || target > STEP_UP * dt {
                self.new_piece(target);
            }
        }
        self.clock.bound_s += clock.elapsed().as_secs_f64();
    }

    /// Cut forces and the two integrals that need every step.
    fn measure_step(&mut self) {
        let t = std::time::Instant::now();
        self.measure_cut(self.planes_every_step());
        if let Some(g) = &self.model.load.grips {
            let n = self.cut.normal();
            let p = g.speed
                * (if g.loaded[0] { n[0] } else { 0.0 } + if g.loaded[1] { n[1] } else { 0.0 });
            self.work.push(self.dt, p);
            self.grip_work
                .push(self.dt, g.power(&self.state.v, &self.state.f));
        }
        self.clock.measure_s += t.elapsed().as_secs_f64();
    }

    /// Per-component inverse mass (zero on prescribed components).
    pub fn inv_mass(&self) -> &[Vector3<f64>] {
        &self.inv_mass
    }

    /// One velocity-Verlet step of `dt` without measuring (relaxation).
    pub(crate) fn verlet(&mut self, dt: f64) {
        let saved = self.dt;
        self.dt = dt;
        self.drift();
        self.compute_forces(true);
        self.kick();
        self.dt = saved;
    }

    /// Makes the current positions the start of the loading: the scene's initial velocities,
    /// t = 0, fresh integrals and energy reference.
    pub(crate) fn start_loading(&mut self) {
        self.state.v = self.model.load.velocity.clone();
        self.state.t = 0.0;
        self.state.step = 0;
        self.compute_forces(false);
        if self.time_step.spectral.is_some() {
            self.recheck(true);
        } else if let Some((b, _)) = stable::bound_at(&self.model, &self.state.x) {
            note_bound(&mut self.bound_seen, b, 0.0);
            self.follow_down(b);
        }
        self.work = Trapezoid::default();
        self.grip_work = Trapezoid::default();
        self.e0 = None;
        self.measure_step();
        // The relaxation's time is its own (`RelaxSummary::wall_s`): the clocks start here.
        self.clock = StepClock::default();
        self.model
            .clocks
            .iter_mut()
            .for_each(|c| *c = Default::default());
    }

    /// First half kick and drift of a velocity-Verlet step.
    fn drift(&mut self) {
        let t = std::time::Instant::now();
        let State { x, v, f, .. } = &mut self.state;
        drift_by(x, v, f, &self.inv_mass, self.dt);
        self.clock.integrate_s += t.elapsed().as_secs_f64();
    }

    /// Second half kick.
    fn kick(&mut self) {
        let t = std::time::Instant::now();
        let State { v, f, .. } = &mut self.state;
        kick_by(v, f, &self.inv_mass, self.dt);
        self.clock.integrate_s += t.elapsed().as_secs_f64();
    }

    /// The time at `step` on the current piece of the step's course.
    fn time_at(&self, step: u64) -> f64 {
        match &self.watch {
            Some(w) => w.anchor_t + (step - w.anchor_step) as f64 * self.dt,
            None => step as f64 * self.dt,
        }
    }

    /// One outer step of multiple time stepping (r-RESPA, Tuckerman, Berne & Martyna 1992):
    /// half a kick of the whole step by the vdW forces, `vdw_every` velocity-Verlet steps of
    /// the other effects, the vdW forces at the new positions, their second half kick.
    fn outer_step(&mut self) -> std::result::Result<(), NonFinite> {
        let (big, k) = (self.dt, self.time_step.vdw_every);
        let h = self.time_step.inner(big);
        let t = std::time::Instant::now();
        kick_by(&mut self.state.v, &self.f_slow, &self.inv_mass, big);
        self.clock.integrate_s += t.elapsed().as_secs_f64();
        for _ in 0..k {
            let t = std::time::Instant::now();
            let State { x, v, .. } = &mut self.state;
            drift_by(x, v, &self.f_fast, &self.inv_mass, h);
            self.clock.integrate_s += t.elapsed().as_secs_f64();
            self.fast_forces(Some(h));
            let t = std::time::Instant::now();
            kick_by(&mut self.state.v, &self.f_fast, &self.inv_mass, h);
            self.clock.integrate_s += t.elapsed().as_secs_f64();
        }
        self.slow_forces();
        self.sum_forces();
        self.finite_after(big)?;
        let t = std::time::Instant::now();
        kick_by(&mut self.state.v, &self.f_slow, &self.inv_mass, big);
        self.clock.integrate_s += t.elapsed().as_secs_f64();
        Ok(())
    }

    /// One velocity-Verlet step of every effect.
    fn verlet_step(&mut self) -> std::result::Result<(), NonFinite> {
        self.drift();
        self.compute_forces(true);
        self.finite_after(self.dt)?;
        self.kick();
        Ok(())
    }

    /// The error of a force evaluation `dt` into the current step that left a node's force
    /// or position non-finite.
    fn finite_after(&self, dt: f64) -> std::result::Result<(), NonFinite> {
        match self.first_non_finite() {
            None => Ok(()),
            Some(node) => Err(NonFinite {
                step: self.state.step + 1,
                time: self.state.t + dt,
                node,
                effect: self.blame(node),
            }),
        }
    }

    /// One velocity-Verlet step (under multiple time stepping, one outer step).
    pub fn step(&mut self) -> std::result::Result<(), NonFinite> {
        if self.time_step.vdw_every > 1 {
            self.outer_step()?;
        } else {
            self.verlet_step()?;
        }
        self.state.step += 1;
        self.state.t = self.time_at(self.state.step);
        self.measure_step();
        self.recheck(false);
        Ok(())
    }

    fn first_non_finite(&self) -> Option<usize> {
        let bad = |p: &Vector3<f64>| !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite());
        let (f, x) = (&self.state.f, &self.state.x);
        if !f
            .par_iter()
            .zip(x.par_iter())
            .with_min_len(crate::effects::MIN_LEN)
            .any(|(f, x)| bad(f) || bad(x))
        {
            return None;
        }
        (0..self.state.f.len()).find(|&i| bad(&self.state.f[i]) || bad(&self.state.x[i]))
    }

    /// Which effect made node p's force non-finite.
    fn blame(&self, p: usize) -> String {
        if !self.state.x[p].iter().all(|c| c.is_finite()) {
            return "position (integration)".into();
        }
        let ctx = self.model.ctx();
        self.model
            .effects
            .iter()
            .find(|e| e.blames(&self.state.x, &ctx, p))
            .map_or_else(|| "unknown".into(), |e| e.name().to_string())
    }

    pub fn kinetic_energy(&self) -> f64 {
        let (v, m) = (&self.state.v, &self.model.mass);
        crate::effects::det_sum(v.len(), |i| 0.5 * m[i] * v[i].norm_squared())
    }

    pub fn strain(&self) -> f64 {
        self.model
            .load
            .grips
            .as_ref()
            .map_or(0.0, |g| g.strain(self.state.t))
    }

    /// The history columns of this model.
    pub fn columns(&self) -> Columns {
        let e = &self.model.effects;
        Columns {
            strain_y: self.model.load.grips.as_ref().is_some_and(|g| g.loaded[1]),
            parts: e.iter().map(|e| e.name().to_string()).collect(),
            energies: e.iter().map(|e| e.energy_column().to_string()).collect(),
            breakage: self.model.breaks.is_some(),
            counters: e
                .iter()
                .flat_map(|e| e.counter_columns().iter().map(|c| c.to_string()))
                .collect(),
        }
    }

    /// A full history row at the current state (energies cost a pass over every term).
    pub fn sample(&mut self) -> HistoryRow {
        let t = std::time::Instant::now();
        let row = self.row();
        self.clock.measure_s += t.elapsed().as_secs_f64();
        row
    }

    fn row(&mut self) -> HistoryRow {
        self.measure_cut(self.planes_every_step().map(|every| !every));
        let m = &self.model;
        let x = &self.state.x;
        let kinetic = self.kinetic_energy();
        let energies = m.energies(x);
        let released = m.released();
        let total = energies.iter().fold(kinetic, |a, e| a + e) + released;
        let e0 = *self.e0.get_or_insert(total);
        let n = self.cut.normal();
        HistoryRow {
            step: self.state.step,
            time_ns: self.state.t,
            strain: self.strain(),
            strain_y: m
                .load
                .grips
                .as_ref()
                .and_then(|g| g.strain_in(1, self.state.t)),
            force_x_pN: n[0],
            force_y_pN: n[1],
            parts_x_pN: self.cut.parts.iter().map(|p| p[0].x).collect(),
            parts_y_pN: self.cut.parts.iter().map(|p| p[1].y).collect(),
            work_zJ: self.work.value,
            grip_work_zJ: self.grip_work.value,
            kinetic_zJ: kinetic,
            energies_zJ: energies,
            released_zJ: released,
            energy_residual_zJ: self.grip_work.value - (total - e0),
            broken: m.broken_counts().map(|(b, x)| (b as u64, x as u64)),
            counters: m.effects.iter().flat_map(|e| e.counters()).collect(),
        }
    }

    /// Everything needed to continue this run exactly (see [`crate::io::checkpoint`]).
    pub fn checkpoint(
        &self,
        scene_digest: u64,
        history: &History,
        frames: &[(f64, std::path::PathBuf)],
    ) -> Checkpoint {
        let arr = |v: &[Vector3<f64>]| v.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>();
        let m = &self.model;
        let (broken, released) = m.breaks.as_ref().map(|b| b.save()).unwrap_or_default();
        Checkpoint {
            format: crate::io::checkpoint::FORMAT,
            scene_digest,
            step: self.state.step,
            x: arr(&self.state.x),
            v: arr(&self.state.v),
            f: arr(&self.state.f),
            f_fast: arr(&self.f_fast),
            f_slow: arr(&self.f_slow),
            vdw_bound_seen: self.vdw_bound_seen,
            work: self.work.parts(),
            grip_work: self.grip_work.parts(),
            e0: self.e0,
            bound_seen: self.bound_seen,
            step_course: Some(crate::io::checkpoint::StepCourse {
                dt: self.dt,
                steps: self.time_step.steps,
                watch: self.watch,
            }),
            relax: self.relaxed.clone(),
            broken,
            released,
            effects: m
                .effects
                .iter()
                .map(|e| (e.name().to_string(), e.save()))
                .collect(),
            history: history.clone(),
            frames: frames.to_vec(),
        }
    }

    /// Continues from a checkpoint of the same scene.
    pub fn restore(&mut self, c: &Checkpoint) -> Result<()> {
        let n = self.model.net.nodes();
        let nb = self.model.breaks.as_ref().map_or(0, |b| b.len());
        let names: Vec<&str> = self.model.effects.iter().map(|e| e.name()).collect();
        let saved: Vec<&str> = c.effects.iter().map(|(n, _)| n.as_str()).collect();
        if c.x.len() != n
            || c.v.len() != n
            || c.f.len() != n
            || c.f_fast.len() != self.f_fast.len()
            || c.f_slow.len() != self.f_slow.len()
            || c.broken.len() != nb
            || c.released.len() != nb
            || names != saved
        {
            return Err(Error::Other(
                "the checkpoint does not match this scene's network".into(),
            ));
        }
        let vec = |v: &[[f64; 3]]| {
            v.iter()
                .map(|p| Vector3::new(p[0], p[1], p[2]))
                .collect::<Vec<_>>()
        };
        self.state.x = vec(&c.x);
        self.state.v = vec(&c.v);
        self.state.f = vec(&c.f);
        self.f_fast = vec(&c.f_fast);
        self.f_slow = vec(&c.f_slow);
        self.vdw_bound_seen = c.vdw_bound_seen;
        self.state.step = c.step;
        if let Some(saved) = &c.step_course {
            self.dt = saved.dt;
            self.time_step.steps = saved.steps;
            self.watch = saved.watch;
        }
        self.state.t = self.time_at(c.step);
        self.work = Trapezoid::from_parts(c.work);
        self.grip_work = Trapezoid::from_parts(c.grip_work);
        self.e0 = c.e0;
        self.bound_seen = c.bound_seen;
        self.relaxed = c.relax.clone();
        if let Some(state) = self.model.breaks.as_ref() {
            state.restore(&c.broken, &c.released);
        }
        let x = self.state.x.clone();
        let (ctx, effects) = self.model.parts();
        for (e, (_, state)) in effects.iter_mut().zip(&c.effects) {
            e.restore(state, &x, &ctx)?;
        }
        self.measure_cut([true; 2]);
        Ok(())
    }

    /// The cut planes measured after every step: those normal to a loaded direction, whose
    /// force the work integral takes at every step. The others (F_y under uniaxial loading,
    /// both without grips) are measured when a history row reads them: the same bits, since
    /// a cut force depends on the state alone, at the cost of the rows only.
    fn planes_every_step(&self) -> [bool; 2] {
        self.model
            .load
            .grips
            .as_ref()
            .map_or([false; 2], |g| g.loaded)
    }

    /// The cut forces across `planes` (x = 0, y = 0) at the current state, without touching
    /// the integrals. With both planes, each effect's two forces are found on the two sides
    /// of a `rayon::join`: each is still its own sum in its own fixed order, so the bits do
    /// not depend on the threads (biaxial loading measures both at every step).
    fn measure_cut(&mut self, planes: [bool; 2]) {
        let ctx = self.model.ctx();
        let x = &self.state.x;
        for (part, e) in self.cut.parts.iter_mut().zip(&self.model.effects) {
            if planes == [true; 2] {
                (part[0], part[1]) =
                    rayon::join(|| e.cut_force(x, &ctx, 0), || e.cut_force(x, &ctx, 1));
                continue;
            }
            for (plane, _) in planes.iter().enumerate().filter(|(_, &on)| on) {
                part[plane] = e.cut_force(x, &ctx, plane);
            }
        }
    }
}

/// Runs a closure in a rayon pool of `threads` threads (0 = rayon's default).
pub fn with_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> Result<T> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Other(format!("cannot start {threads} threads: {e}")))?;
    Ok(pool.install(f))
}

/// The first half kick and the drift of a velocity-Verlet step of `dt` by the forces `f`.
fn drift_by(
    x: &mut [Vector3<f64>],
    v: &mut [Vector3<f64>],
    f: &[Vector3<f64>],
    inv: &[Vector3<f64>],
    dt: f64,
) {
    x.par_iter_mut()
        .zip(v.par_iter_mut())
        .zip(f.par_iter())
        .zip(inv.par_iter())
        .with_min_len(crate::effects::MIN_LEN)
        .for_each(|(((x, v), f), w)| {
            *v += f.component_mul(w) * (0.5 * dt);
            *x += *v * dt;
        });
}

/// Half a kick of `dt` by the forces `f` (velocity Verlet's, or under multiple time stepping
/// the fast or the slow part's).
fn kick_by(v: &mut [Vector3<f64>], f: &[Vector3<f64>], inv: &[Vector3<f64>], dt: f64) {
    v.par_iter_mut()
        .zip(f.par_iter())
        .zip(inv.par_iter())
        .with_min_len(crate::effects::MIN_LEN)
        .for_each(|((v, f), w)| *v += f.component_mul(w) * (0.5 * dt));
}
