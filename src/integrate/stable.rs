//! The stable time step: Silling & Askari (2005) for this discrete system,
//! `Δt ≤ min_p sqrt(2 m_p / Σ_q k_pq)`, with each node's stiffness summed over every effect's
//! terms (their largest tangent stiffness), and the policy that turns it into the step of a
//! run (a fraction of the bound, or the scene's `dt`, refused above the bound).

use crate::error::{Error, Result};
use crate::model::Model;
use crate::scene::{LoadedScene, StepBound};
use nalgebra::Vector3;
use rayon::prelude::*;

/// Most steps a run may take: 2^53, beyond which a step count is not exact in f64.
pub const MAX_STEPS: f64 = 9_007_199_254_740_992.0;

/// The step of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeStep {
    /// Which bound sets the step.
    pub kind: StepBound,
    /// That bound at the reference state (ns); None when nothing is stiff.
    pub bound: Option<f64>,
    /// The Silling–Askari bound at the reference state (ns), whichever bound sets the step.
    pub silling_askari: Option<f64>,
    /// The spectral estimate at the reference state, when it sets the step.
    pub spectral: Option<super::spectral::Estimate>,
    /// The step at the start (ns).
    pub dt: f64,
    /// Steps to `duration` at the current step (a spectral run that changes its step
    /// updates it).
    pub steps: u64,
    /// Simulated time of the run (ns).
    pub duration: f64,
    /// The fraction of the bound the step follows, when the step follows the bound (no
    /// `run.dt`, spectral bound); None when the step is fixed.
    pub follow: Option<f64>,
    /// The fraction of a lower Silling–Askari bound met during the run that the step drops
    /// to (`run.step_follows_bound`, no `run.dt`); None when the step never drops.
    pub lower: Option<f64>,
    /// Steps between spectral rechecks.
    pub recheck_every: u64,
    /// Steps of the other effects per vdW step (`run.vdw_every`, multiple time stepping);
    /// `dt` and `steps` are then the outer steps', `dt / vdw_every` the bound's.
    pub vdw_every: u32,
    /// Under multiple time stepping, the Silling–Askari bound of the vdW forces alone at the
    /// reference state (ns): the outer step's.
    pub vdw_bound: Option<f64>,
}

impl TimeStep {
    /// The step of the effects the stable bound is for: `dt`, or its share under multiple
    /// time stepping.
    pub fn inner(&self, dt: f64) -> f64 {
        dt / self.vdw_every as f64
    }
}

/// Per-component inverse mass of a model at its reference state, zero on prescribed
/// components.
pub fn inverse_mass(model: &Model) -> Vec<Vector3<f64>> {
    (0..model.net.nodes())
        .map(|p| model.load.free[p] / model.mass[p])
        .collect()
}

/// Per-node stiffness (pN/nm) of every effect at positions `x`.
pub fn node_stiffness(model: &Model, x: &[Vector3<f64>]) -> Vec<f64> {
    node_stiffness_of(model, x, |_| true)
}

/// Per-node stiffness (pN/nm) of the effects `pick` names, at positions `x`.
fn node_stiffness_of(model: &Model, x: &[Vector3<f64>], pick: impl Fn(&str) -> bool) -> Vec<f64> {
    let ctx = model.ctx();
    let mut k = vec![0.0; x.len()];
    for e in model.effects.iter().filter(|e| pick(e.name())) {
        e.add_stiffness(x, &ctx, &mut k);
    }
    k
}

/// The bound at positions `x` (ns) and the node that sets it; None when nothing is stiff.
pub fn bound_at(model: &Model, x: &[Vector3<f64>]) -> Option<(f64, usize)> {
    bound_of(model, x, |_| true)
}

/// The effects multiple time stepping steps once per outer step (`run.vdw_every`): vdW.
pub fn slow(name: &str) -> bool {
    name == crate::effects::vdw::NAME
}

/// The Silling–Askari bound of the vdW forces alone at `x` (ns), and the node that sets it:
/// the outer step's under multiple time stepping.
pub fn vdw_bound_at(model: &Model, x: &[Vector3<f64>]) -> Option<(f64, usize)> {
    bound_of(model, x, slow)
}

/// The bound of the effects `pick` names where a force evaluation's upkeep changed
/// interacting pairs: everywhere after a full build of a list (`everywhere`), at `nodes`
/// otherwise; None when there are none or nothing is stiff there.
pub fn bound_where(
    model: &Model,
    x: &[Vector3<f64>],
    everywhere: bool,
    nodes: &[u32],
    pick: impl Fn(&str) -> bool,
) -> Option<(f64, usize)> {
    if everywhere {
        bound_of(model, x, pick)
    } else if nodes.is_empty() {
        None
    } else {
        bound_at_nodes_of(model, x, nodes, pick)
    }
}

/// The number of steps of `dt` that cover `duration` (at least one; a last step that would
/// overshoot by less than 1e-9 of a step is not taken).
pub fn steps_for(duration: f64, dt: f64) -> f64 {
    (duration / dt - 1e-9).ceil().max(1.0)
}

fn bound_of(
    model: &Model,
    x: &[Vector3<f64>],
    pick: impl Fn(&str) -> bool,
) -> Option<(f64, usize)> {
    let k = node_stiffness_of(model, x, pick);
    let (b, p) = k
        .par_iter()
        .zip(model.mass.par_iter())
        .enumerate()
        .map(|(p, (&k, &m))| {
            let b = if k > 0.0 {
                (2.0 * m / k).sqrt()
            } else {
                f64::INFINITY
            };
            (b, p)
        })
        .reduce(
            || (f64::INFINITY, usize::MAX),
            |a, b| {
                if b.0 < a.0 || (b.0 == a.0 && b.1 < a.1) {
                    b
                } else {
                    a
                }
            },
        );
    b.is_finite().then_some((b, p))
}

/// The bound at positions `x` over the nodes `nodes` only (ns), and the node that sets it;
/// None when nothing is stiff there. The same per node as [`bound_at`].
pub fn bound_at_nodes(model: &Model, x: &[Vector3<f64>], nodes: &[u32]) -> Option<(f64, usize)> {
    bound_at_nodes_of(model, x, nodes, |_| true)
}

fn bound_at_nodes_of(
    model: &Model,
    x: &[Vector3<f64>],
    nodes: &[u32],
    pick: impl Fn(&str) -> bool,
) -> Option<(f64, usize)> {
    let ctx = model.ctx();
    let mut k = vec![0.0; nodes.len()];
    for e in model.effects.iter().filter(|e| pick(e.name())) {
        e.add_stiffness_at(x, &ctx, nodes, &mut k);
    }
    let mut best = (f64::INFINITY, usize::MAX);
    for (&k, &p) in k.iter().zip(nodes) {
        let p = p as usize;
        if k > 0.0 {
            let b = (2.0 * model.mass[p] / k).sqrt();
            if b < best.0 || (b == best.0 && p < best.1) {
                best = (b, p);
            }
        }
    }
    best.0.is_finite().then_some(best)
}

/// The effect contributing most stiffness at node p (for messages).
fn stiffest_effect(model: &Model, x: &[Vector3<f64>], p: usize) -> Option<usize> {
    let ctx = model.ctx();
    let mut best = None;
    let mut top = 0.0;
    for (i, e) in model.effects.iter().enumerate() {
        let mut k = vec![0.0; x.len()];
        e.add_stiffness(x, &ctx, &mut k);
        if k[p] > top {
            top = k[p];
            best = Some(i);
        }
    }
    best
}

/// The time step of a scene's run: `run.dt` (refused above the bound unless
/// `allow_unstable_dt`), else `run.dt_fraction` of the bound at the reference state, the
/// bound `run.step_bound` names.
pub fn choose(scene: &LoadedScene, model: &Model) -> Result<TimeStep> {
    let r = &scene.run;
    let found = bound_at(model, &model.net.x0);
    let silling_askari = found.map(|f| f.0);
    let spectral = (r.step_bound == StepBound::Spectral)
        .then(|| super::spectral::estimate(model, &model.net.x0, &inverse_mass(model)));
    let bound = match spectral {
        Some(e) => e.bound_ns.is_finite().then_some(e.bound_ns),
        None => silling_askari,
    };
    let dt = match (r.dt, bound) {
        (Some(dt), Some(b)) if dt > b && !r.allow_unstable_dt => {
            return Err(Error::UnstableStep {
                path: scene.path.clone(),
                dt,
                bound: b,
                kind: r.step_bound.name(),
            });
        }
        (Some(dt), _) => dt,
        (None, Some(b)) => r.dt_fraction * b,
        (None, None) => {
            return Err(Error::Invalid {
                path: scene.path.clone(),
                field: "run.dt".into(),
                value: "absent".into(),
                allowed: "given: this scene has nothing stiff to bound the step".into(),
            })
        }
    };
    // Multiple time stepping: the step above is the inner one, the run's steps the outer
    // ones of `vdw_every` inner steps, held by the vdW forces' own bound.
    let k = r.vdw_every.max(1);
    let vdw_bound = (k > 1)
        .then(|| vdw_bound_at(model, &model.net.x0).map(|b| b.0))
        .flatten();
    let dt_inner = dt;
    let dt = dt_inner * k as f64;
    if let Some(b) = vdw_bound.filter(|&b| dt > b && !r.allow_unstable_dt) {
        return Err(Error::Invalid {
            path: scene.path.clone(),
            field: "run.vdw_every".into(),
            value: k.to_string(),
            allowed: format!(
                "at most {} here: the outer step {dt} ns ({k} steps of {dt_inner} ns) is above \
                 the vdW forces' stable bound {b} ns at the reference state (or set \
                 `run.allow_unstable_dt = true` to run anyway)",
                ((b / dt_inner).floor() as u64).max(1)
            ),
        });
    }
    let steps = steps_for(r.duration, dt);
    // A zero bound (a node of another fibre exactly on a node under raw LJ, or a zero-length
    // bond with no length floor, is infinitely stiff) gives dt = 0 and a run that never ends;
    // a bound of 1e-40 ns one that cannot. Past 2^53 steps the step count is not even exact in
    // f64. Refuse, and say which node is to blame.
    if steps.is_nan() || steps >= MAX_STEPS {
        let why = match (r.dt, found) {
            (None, Some((b, p))) => {
                let hint = stiffest_effect(model, &model.net.x0, p)
                    .map_or("", |e| model.effects[e].stiffness_hint());
                format!(
                    "; the stable bound is {b:e} ns because node {p} (fibre {}) is {hint}",
                    model.net.fibre[p]
                )
            }
            _ => String::new(),
        };
        return Err(Error::Invalid {
            path: scene.path.clone(),
            field: "run.dt".into(),
            value: format!("{dt:e} ns"),
            allowed: format!(
                "large enough that `run.duration` takes fewer than 2^53 steps (it takes {steps:e}){why}"
            ),
        });
    }
    Ok(TimeStep {
        kind: r.step_bound,
        bound,
        silling_askari,
        spectral,
        dt,
        steps: steps as u64,
        duration: r.duration,
        follow: (r.dt.is_none() && spectral.is_some()).then_some(r.dt_fraction),
        lower: (r.dt.is_none() && spectral.is_none() && r.step_follows_bound)
            .then_some(r.dt_fraction),
        recheck_every: r.step_bound_recheck_every,
        vdw_every: k,
        vdw_bound,
    })
}
