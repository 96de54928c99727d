//! Time integration: velocity Verlet over the model, with prescribed grip components held by
//! zero inverse mass, and the per-step measurements that need every step (cut forces for the
//! work integral, grip power for the energy balance).

pub mod driver;

use crate::error::{Error, Result};
use crate::io::checkpoint::Checkpoint;
use crate::measure::{CutForces, HistoryRow, Trapezoid};
use crate::model::Model;
use nalgebra::Vector3;
use rayon::prelude::*;

pub struct State {
    pub x: Vec<Vector3<f64>>,
    pub v: Vec<Vector3<f64>>,
    pub f: Vec<Vector3<f64>>,
    pub t: f64,
    pub step: u64,
}

/// Why a step failed: the first node whose force went non-finite and the effect behind it.
#[derive(Debug, Clone)]
pub struct NonFinite {
    pub step: u64,
    pub time: f64,
    pub node: usize,
    pub effect: String,
}

pub struct Simulation {
    pub model: Model,
    pub state: State,
    pub dt: f64,
    /// Per-component inverse mass, zero on prescribed components.
    inv_mass: Vec<Vector3<f64>>,
    pub cut: CutForces,
    pub work: Trapezoid,
    pub grip_work: Trapezoid,
    /// Energies at t = 0, for the balance.
    e0: Option<f64>,
    /// Lowest stable-step bound met at a neighbour-list rebuild (vdW pairs at their current
    /// distances), and the time it was met: contact that forms during a run can be stiffer
    /// than anything at the reference state.
    pub bound_seen: Option<(f64, f64)>,
}

impl Simulation {
    pub fn new(model: Model) -> Self {
        let n = model.net.nodes();
        let dt = model.derived.dt;
        let inv_mass = (0..n).map(|p| model.load.free[p] / model.mass[p]).collect();
        let state = State {
            x: model.net.x0.clone(),
            v: model.load.velocity.clone(),
            f: vec![Vector3::zeros(); n],
            t: 0.0,
            step: 0,
        };
        let mut sim = Simulation {
            model,
            state,
            dt,
            inv_mass,
            cut: CutForces::default(),
            work: Trapezoid::default(),
            grip_work: Trapezoid::default(),
            e0: None,
            bound_seen: None,
        };
        sim.compute_forces();
        sim.measure_step();
        sim
    }

    fn compute_forces(&mut self) {
        let (model, state) = (&mut self.model, &mut self.state);
        let before = model.vdw.as_ref().map_or(0, |v| v.rebuilds);
        model.forces(&state.x, &mut state.f);
        if model.vdw.as_ref().is_some_and(|v| v.rebuilds != before) {
            let b = crate::model::stable_bound(
                &model.mass,
                model.bonds.as_ref(),
                model.vdw.as_ref(),
                &state.x,
            );
            if let Some(b) = b {
                if self.bound_seen.is_none_or(|(seen, _)| b < seen) {
                    self.bound_seen = Some((b, state.t));
                }
            }
        }
    }

    /// Cut forces and the two integrals that need every step.
    fn measure_step(&mut self) {
        let cut = self.cut_forces();
        self.cut = cut;
        let m = &self.model;
        if let Some(g) = &m.load.grips {
            let n = cut.normal();
            let p = g.speed
                * (if g.loaded[0] { n[0] } else { 0.0 } + if g.loaded[1] { n[1] } else { 0.0 });
            self.work.push(self.dt, p);
            self.grip_work
                .push(self.dt, g.power(&self.state.v, &self.state.f));
        }
    }

    /// Cut-plane forces at the current state.
    fn cut_forces(&self) -> CutForces {
        let m = &self.model;
        let x = &self.state.x;
        let mut cut = CutForces::default();
        if let Some(b) = &m.bonds {
            cut.bond = [b.cut_force(x, 0), b.cut_force(x, 1)];
        }
        if let Some(vd) = &m.vdw {
            cut.vdw = [
                vd.cut_force(x, m.bonds.as_ref(), 0),
                vd.cut_force(x, m.bonds.as_ref(), 1),
            ];
        }
        cut
    }

    /// One velocity-Verlet step.
    pub fn step(&mut self) -> std::result::Result<(), NonFinite> {
        let dt = self.dt;
        {
            let State { x, v, f, .. } = &mut self.state;
            let inv = &self.inv_mass;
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
        self.compute_forces();
        if let Some(node) = self.first_non_finite() {
            return Err(NonFinite {
                step: self.state.step + 1,
                time: self.state.t + dt,
                node,
                effect: self.blame(node),
            });
        }
        {
            let State { v, f, .. } = &mut self.state;
            let inv = &self.inv_mass;
            v.par_iter_mut()
                .zip(f.par_iter())
                .zip(inv.par_iter())
                .with_min_len(crate::effects::MIN_LEN)
                .for_each(|((v, f), w)| *v += f.component_mul(w) * (0.5 * dt));
        }
        self.state.step += 1;
        self.state.t = self.state.step as f64 * dt;
        self.measure_step();
        Ok(())
    }

    fn first_non_finite(&self) -> Option<usize> {
        let bad = |p: &Vector3<f64>| !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite());
        if !self.state.f.par_iter().any(bad) && !self.state.x.par_iter().any(bad) {
            return None;
        }
        (0..self.state.f.len()).find(|&i| bad(&self.state.f[i]) || bad(&self.state.x[i]))
    }

    /// Which effect made node p's force non-finite.
    fn blame(&self, p: usize) -> String {
        let m = &self.model;
        if !self.state.x[p].iter().all(|c| c.is_finite()) {
            return "position (integration)".into();
        }
        if let Some(b) = &m.bonds {
            if b.incident(p)
                .any(|k| !b.force(k, &self.state.x).iter().all(|c| c.is_finite()))
            {
                return "bonds".into();
            }
        }
        if m.vdw.is_some() {
            return "vdw".into();
        }
        "unknown".into()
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

    /// A full history row at the current state (energies cost a pass over bonds and pairs).
    pub fn sample(&mut self) -> HistoryRow {
        let m = &self.model;
        let x = &self.state.x;
        let kinetic = self.kinetic_energy();
        let elastic = m.bonds.as_ref().map_or(0.0, |b| b.energy(x));
        let vdw = m
            .vdw
            .as_ref()
            .map_or(0.0, |vd| vd.energy(x, m.bonds.as_ref()));
        let released = m.bonds.as_ref().map_or(0.0, |b| b.released());
        let (broken, broken_xl) = m.bonds.as_ref().map_or((0, 0), |b| b.broken_counts());
        let total = kinetic + elastic + vdw + released;
        let e0 = *self.e0.get_or_insert(total);
        let n = self.cut.normal();
        HistoryRow {
            step: self.state.step,
            time_ns: self.state.t,
            strain: self.strain(),
            force_x_pN: n[0],
            force_y_pN: n[1],
            force_x_bond_pN: self.cut.bond[0].x,
            force_x_vdw_pN: self.cut.vdw[0].x,
            force_y_bond_pN: self.cut.bond[1].y,
            force_y_vdw_pN: self.cut.vdw[1].y,
            work_zJ: self.work.value,
            grip_work_zJ: self.grip_work.value,
            kinetic_zJ: kinetic,
            elastic_zJ: elastic,
            vdw_zJ: vdw,
            released_zJ: released,
            energy_residual_zJ: self.grip_work.value - (total - e0),
            broken_bonds: broken,
            broken_crosslinks: broken_xl,
            vdw_pairs: m.vdw.as_ref().map_or(0, |vd| vd.list_len() / 2),
            neighbour_rebuilds: m.vdw.as_ref().map_or(0, |vd| vd.rebuilds),
        }
    }

    /// Everything needed to continue this run exactly (see [`crate::io::checkpoint`]).
    pub fn checkpoint(
        &self,
        scene_digest: u64,
        rows: &[HistoryRow],
        frames: &[(f64, std::path::PathBuf)],
    ) -> Checkpoint {
        let arr = |v: &[Vector3<f64>]| v.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>();
        let m = &self.model;
        let (broken, released) = match m.bonds.as_ref().and_then(|b| b.breakage.as_ref()) {
            Some(br) => (
                (0..br.broken.len()).map(|b| br.is_broken(b)).collect(),
                (0..br.broken.len()).map(|b| br.released(b)).collect(),
            ),
            None => (Vec::new(), Vec::new()),
        };
        Checkpoint {
            format: crate::io::checkpoint::FORMAT,
            scene_digest,
            step: self.state.step,
            x: arr(&self.state.x),
            v: arr(&self.state.v),
            f: arr(&self.state.f),
            work: self.work.parts(),
            grip_work: self.grip_work.parts(),
            e0: self.e0,
            broken,
            released,
            vdw_x_build: m
                .vdw
                .as_ref()
                .map_or_else(Vec::new, |v| arr(v.build_positions())),
            vdw_rebuilds: m.vdw.as_ref().map_or(0, |v| v.rebuilds),
            rows: rows.to_vec(),
            frames: frames.to_vec(),
        }
    }

    /// Continues from a checkpoint of the same scene.
    pub fn restore(&mut self, c: &Checkpoint) -> Result<()> {
        let n = self.model.net.nodes();
        let nb = self
            .model
            .bonds
            .as_ref()
            .and_then(|b| b.breakage.as_ref())
            .map_or(0, |br| br.broken.len());
        let nv = if self.model.vdw.is_some() { n } else { 0 };
        if c.x.len() != n
            || c.v.len() != n
            || c.f.len() != n
            || c.broken.len() != nb
            || c.released.len() != nb
            || c.vdw_x_build.len() != nv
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
        self.state.step = c.step;
        self.state.t = c.step as f64 * self.dt;
        self.work = Trapezoid::from_parts(c.work);
        self.grip_work = Trapezoid::from_parts(c.grip_work);
        self.e0 = c.e0;
        let m = &mut self.model;
        if let Some(br) = m.bonds.as_ref().and_then(|b| b.breakage.as_ref()) {
            br.restore(&c.broken, &c.released);
        }
        if let Some(v) = m.vdw.as_mut() {
            v.restore(&vec(&c.vdw_x_build), c.vdw_rebuilds, m.bonds.as_ref());
        }
        self.cut = self.cut_forces();
        Ok(())
    }

    /// Displacement of every node from its reference position.
    pub fn displacement(&self) -> Vec<Vector3<f64>> {
        self.state
            .x
            .iter()
            .zip(&self.model.net.x0)
            .map(|(x, x0)| x - x0)
            .collect()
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
