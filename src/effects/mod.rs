//! The physical effects, one module each, and the one place they are registered.
//!
//! An effect owns its whole life: its scene section (`[effects.NAME]`, with its range checks),
//! its setup from that section, its force kernels, its share of the stable time step, its
//! energy, its part of the cut-plane force and its history columns, its checkpoint state, its
//! VTK point data and what it writes into a LAMMPS export. The engine sees effects only
//! through [`Effect`]; nothing in `integrate`, `measure`, `io` or the CLI names one.
//!
//! A scene builds only the effects it declares: without `[effects.vdw]` there is no vdW
//! effect (and so no neighbour structure); without `[effects.breakage]` the bond kernel is
//! compiled without break bookkeeping. Some sections modify another effect instead of adding
//! one: breakage and contact are compile-time variants of the bond kernel, crosslinks add
//! bonds to the shared bond table.
//!
//! **Adding an effect** = a new module here with its section type implementing
//! [`EffectSection`] (whose `build` returns the effect) and one line in [`register!`] below.

pub mod bending;
pub mod bonds;
pub mod breakage;
pub mod calibration;
pub mod contact;
pub mod crosslinks;
pub mod interchange;
pub mod lj;
pub mod vdw;

use crate::error::{Checker, Result};
use crate::material::Material;
use crate::network::topology::Topology;
use crate::network::Network;
use breakage::BreakState;
use interchange::{LammpsPart, LammpsSettings};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// What the model lends every effect: the reference network, node volumes and masses, the
/// shared bond table and, with breakage, its break state; during a time step also how the
/// nodes got to where they are.
#[derive(Clone, Copy)]
pub struct Ctx<'a> {
    pub net: &'a Network,
    pub volume: &'a [f64],
    pub mass: &'a [f64],
    pub topo: &'a Topology,
    pub breaks: Option<&'a BreakState>,
    pub motion: Option<Motion<'a>>,
}

/// The drift of the velocity-Verlet step that led to the positions being evaluated:
/// x(n) = x(n−1) + dt v(n−½), so x(n−1) = x − dt v. Effects that book energy at an
/// irreversible event use it to know the state before the step.
#[derive(Clone, Copy)]
pub struct Motion<'a> {
    /// Half-step velocities v(n−½) (nm/ns).
    pub velocity: &'a [Vector3<f64>],
    /// Time step (ns).
    pub dt: f64,
}

impl Motion<'_> {
    /// Position of node p before the step.
    #[inline]
    pub fn before(&self, x: &[Vector3<f64>], p: usize) -> Vector3<f64> {
        x[p] - self.velocity[p] * self.dt
    }

    /// Position of node p halfway through the step. A term that switches on (or off) at an
    /// evaluation has had half a kick of its force by then, so the energy it brings (or
    /// takes) with it over the step is, to second order in dt, its energy here.
    #[inline]
    pub fn midway(&self, x: &[Vector3<f64>], p: usize) -> Vector3<f64> {
        x[p] - self.velocity[p] * (0.5 * self.dt)
    }
}

/// What an effect's setup may read besides the [`Ctx`].
pub struct Setup<'a> {
    /// The scene file, for messages.
    pub path: &'a Path,
    pub material: &'a Material,
    pub sections: &'a Sections,
    pub seed: u64,
    pub ctx: Ctx<'a>,
}

/// An effect's state in a checkpoint: named arrays of exact numbers.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EffectState {
    pub floats: Vec<(String, Vec<f64>)>,
    pub counts: Vec<(String, Vec<u64>)>,
}

impl EffectState {
    pub fn float(&self, name: &str) -> Option<&[f64]> {
        self.floats
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }
    pub fn count(&self, name: &str) -> Option<&[u64]> {
        self.counts
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }
}

/// What an effect tells `perinet check`, and the start of `perinet run`, about the state a
/// run starts from: quantities only it can measure (keys with units, merged with the other
/// effects' under `initial`) and what the user should know before running.
#[derive(Debug, Clone, Default)]
pub struct Preflight {
    pub values: serde_json::Map<String, serde_json::Value>,
    pub warnings: Vec<String>,
}

/// A force-producing effect. Every method but `name`, `energy_column` and `add_forces` has a
/// default that does nothing, so an effect states only what it has.
pub trait Effect: std::any::Any + Send + Sync {
    /// Short name: the cut-force column `force_x_NAME_pN`, messages, checkpoint keys.
    fn name(&self) -> &'static str;

    /// History column of this effect's energy, e.g. `elastic_zJ`.
    fn energy_column(&self) -> &'static str;

    /// Brings state that depends on positions (neighbour lists) up to date before forces are
    /// evaluated at `x`. Returns true when the set of interacting pairs changed, so that the
    /// stable step must be checked again.
    fn update(&mut self, _x: &[Vector3<f64>], _ctx: &Ctx) -> bool {
        false
    }

    /// Rebuilds position-dependent structures at `x` now, stale or not (benchmarks time it);
    /// false if the effect has none.
    fn rebuild_now(&mut self, _x: &[Vector3<f64>], _ctx: &Ctx) -> bool {
        false
    }

    /// Adds this effect's force on every node at positions `x` to `forces` (pN). Bonds may
    /// break here (the bond kernel is the only writer of the break state).
    fn add_forces(&mut self, x: &[Vector3<f64>], ctx: &Ctx, forces: &mut [Vector3<f64>]);

    /// Called once every effect has added its forces: the breaks of this evaluation are final.
    fn after_forces(&mut self, _x: &[Vector3<f64>], _ctx: &Ctx) {}

    /// Adds each node's share of this effect's stiffness (pN/nm) to `k`: the sum over its
    /// terms of their largest tangent stiffness, for the Silling–Askari bound.
    fn add_stiffness(&self, _x: &[Vector3<f64>], _ctx: &Ctx, _k: &mut [f64]) {}

    /// As [`Effect::add_stiffness`] at the nodes `nodes` only: `k[a]` is node `nodes[a]`'s,
    /// the same bits. An effect that adds stiffness implements both
    /// (`tests/stiffness_at_nodes.rs` holds every effect of a full scene to it).
    fn add_stiffness_at(&self, _x: &[Vector3<f64>], _ctx: &Ctx, _nodes: &[u32], _k: &mut [f64]) {}

    /// The nodes whose interacting pairs the last [`Effect::update`] changed without
    /// changing them everywhere (it returned false): a list kept by searching some nodes'
    /// rows again. The stable step is checked again at these nodes.
    fn changed_nodes(&self) -> &[u32] {
        &[]
    }

    /// This effect's stiffness as an operator, for the spectral bound
    /// ([`crate::integrate::spectral`]): adds `K⁺ v` to `out`, where K⁺ is the Hessian of the
    /// effect's energy at `x` with every term's negative parts dropped (so K⁺ ≥ K, and the
    /// largest eigenvalue of M⁻¹K⁺ bounds that of M⁻¹K). Returns false when the effect has no
    /// such operator; the bound then adds the effect's Gershgorin share from
    /// [`Effect::add_stiffness`] (Weyl's inequality: λ_max(A + B) ≤ λ_max(A) + λ_max(B)).
    fn add_stiffness_product(
        &self,
        _x: &[Vector3<f64>],
        _ctx: &Ctx,
        _v: &[Vector3<f64>],
        _out: &mut [Vector3<f64>],
    ) -> bool {
        false
    }

    /// Energy stored in this effect at positions `x` (zJ).
    fn energy(&self, x: &[Vector3<f64>], ctx: &Ctx) -> f64;

    /// Energy that has left this effect's potential through irreversible events so far (zJ),
    /// for the energy balance (negative when events put energy in).
    fn released(&self, _ctx: &Ctx) -> f64 {
        0.0
    }

    /// Force that the material on the positive side of plane 0 (x = 0) or 1 (y = 0), by
    /// reference position, exerts on the negative side through this effect's terms (pN).
    fn cut_force(&self, _x: &[Vector3<f64>], _ctx: &Ctx, _plane: usize) -> Vector3<f64> {
        Vector3::zeros()
    }

    /// Names of this effect's counter columns in the history (e.g. `vdw_pairs`).
    fn counter_columns(&self) -> &'static [&'static str] {
        &[]
    }

    /// Current values of the counters, in the order of [`Effect::counter_columns`].
    fn counters(&self) -> Vec<u64> {
        Vec::new()
    }

    /// Quantities derived at setup, shown by `perinet check` and in the summary (keys are
    /// merged into one JSON object with the other effects').
    fn report(&self) -> serde_json::Map<String, serde_json::Value> {
        serde_json::Map::new()
    }

    /// The pre-flight of this effect at positions `x` (the start of a run), where `f` is the
    /// total force on every node (pN).
    fn preflight(&self, _x: &[Vector3<f64>], _f: &[Vector3<f64>], _ctx: &Ctx) -> Preflight {
        Preflight::default()
    }

    /// Per-node arrays for VTK frames (name, one value per node).
    fn point_data(&self, _x: &[Vector3<f64>], _ctx: &Ctx) -> Vec<(String, Vec<f64>)> {
        Vec::new()
    }

    /// State needed to continue a run exactly (beyond positions and the break state).
    fn save(&self) -> EffectState {
        EffectState::default()
    }

    /// Restores [`Effect::save`]d state; `x` are the positions of the restored step.
    fn restore(&mut self, _state: &EffectState, _x: &[Vector3<f64>], _ctx: &Ctx) -> Result<()> {
        Ok(())
    }

    /// Why a node this effect makes (nearly) infinitely stiff is so, and what to change: the
    /// end of a message that refuses a scene whose stable step is zero.
    fn stiffness_hint(&self) -> &'static str {
        "(nearly) infinitely stiff"
    }

    /// Whether this effect's force on node p is non-finite at `x` (to name the culprit when a
    /// run goes non-finite).
    fn blames(&self, _x: &[Vector3<f64>], _ctx: &Ctx, _p: usize) -> bool {
        false
    }

    /// What this effect writes into a LAMMPS data file and deck.
    fn lammps(&self, ctx: &Ctx, settings: &LammpsSettings) -> Result<LammpsPart>;
}

/// A section of the scene's `[effects]` table.
pub trait EffectSection {
    /// Range checks of the section; `all` is the whole table (for sections that need
    /// another).
    fn validate(&self, c: &Checker, all: &Sections) -> Result<()>;

    /// The effect this section adds, if it adds one (breakage, contact and crosslinks modify
    /// the bonds instead).
    fn build(&self, _setup: &Setup) -> Result<Option<Box<dyn Effect>>> {
        Ok(None)
    }

    /// Why a LAMMPS deck cannot carry this section, if it cannot.
    fn lammps_unsupported(&self) -> Option<&'static str> {
        None
    }

    /// Changes the section to what a LAMMPS deck can carry, saying what changed (None when
    /// nothing needs to).
    fn make_lammps_compatible(&mut self) -> Option<String> {
        None
    }
}

/// Declares the `[effects]` table: one optional section per line, in the order the effects
/// are built and evaluated (bonds first: they write the break state the others read).
macro_rules! register {
    ($($name:ident: $section:ty),* $(,)?) => {
        /// The scene's `[effects]` table: the sections a scene declares.
        #[derive(Debug, Clone, Default, Serialize, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct Sections {
            $(#[serde(default)] pub $name: Option<$section>,)*
        }

        impl Sections {
            /// Names of every section a scene may hold, in registration order.
            pub const NAMES: &'static [&'static str] = &[$(stringify!($name)),*];

            pub fn validate(&self, c: &Checker) -> Result<()> {
                $(if let Some(s) = &self.$name { s.validate(c, self)?; })*
                Ok(())
            }

            /// The effects the declared sections add, in registration order.
            pub fn build(&self, setup: &Setup) -> Result<Vec<Box<dyn Effect>>> {
                let mut out = Vec::new();
                $(if let Some(s) = &self.$name {
                    if let Some(e) = s.build(setup)? {
                        out.push(e);
                    }
                })*
                Ok(out)
            }

            /// Removes section `name`; false if there is no such section name.
            pub fn drop_section(&mut self, name: &str) -> bool {
                match name {
                    $(stringify!($name) => { self.$name = None; true })*
                    _ => false,
                }
            }

            /// Changes every declared section to what a LAMMPS deck can carry; what changed.
            pub fn make_lammps_compatible(&mut self) -> Vec<String> {
                let mut out = Vec::new();
                $(if let Some(w) = self.$name.as_mut().and_then(|s| s.make_lammps_compatible()) {
                    out.push(w);
                })*
                out
            }

            /// Declared sections a LAMMPS deck cannot carry, with the reason.
            pub fn lammps_unsupported(&self) -> Vec<(&'static str, &'static str)> {
                let mut out = Vec::new();
                $(if let Some(why) = self.$name.as_ref().and_then(|s| s.lammps_unsupported()) {
                    out.push((stringify!($name), why));
                })*
                out
            }
        }
    };
}

register! {
    bonds: bonds::BondsSection,
    breakage: breakage::Breakage,
    contact: contact::Contact,
    crosslinks: crosslinks::Crosslinks,
    vdw: vdw::VdwSection,
    bending: bending::Bending,
}

impl Sections {
    /// Sections that only modify bonds need `[effects.bonds]`.
    pub fn require_bonds(&self, c: &Checker, name: &str) -> Result<()> {
        if self.bonds.is_none() {
            Err(c.fail(
                &format!("effects.{name}"),
                "present",
                "used together with [effects.bonds]",
            ))
        } else {
            Ok(())
        }
    }
}

/// Deterministic parallel sum: fixed chunks whose partial sums are added in order, so the
/// result does not depend on the number of threads.
pub fn det_sum<F>(n: usize, term: F) -> f64
where
    F: Fn(usize) -> f64 + Sync,
{
    det_sums(n, |i| [term(i)])[0]
}

/// [`det_sum`] of `N` sums at once, read in one pass: each sum adds the same terms in the
/// same order as its own `det_sum` would, so each result is bitwise the same.
pub fn det_sums<const N: usize, F>(n: usize, term: F) -> [f64; N]
where
    F: Fn(usize) -> [f64; N] + Sync,
{
    use rayon::prelude::*;
    const CHUNK: usize = 4096;
    // `Sum for f64` starts from -0.0; so do these, for the same result on every input.
    let add = |mut acc: [f64; N], t: [f64; N]| {
        for (a, t) in acc.iter_mut().zip(t) {
            *a += t;
        }
        acc
    };
    let partial: Vec<[f64; N]> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            (c * CHUNK..((c + 1) * CHUNK).min(n))
                .map(&term)
                .fold([-0.0; N], add)
        })
        .collect();
    partial.into_iter().fold([-0.0; N], add)
}

/// Rayon chunk size for a per-node loop over some nodes' stiffness ([`Effect::add_stiffness_at`]):
/// each node reads its rows or bonds, a few hundred nanoseconds of work.
pub(crate) const MIN_LEN_NODES_AT: usize = 256;

/// Rayon chunk size for per-node and per-bond loops: large enough that scheduling does not
/// dominate the few nanoseconds of work per item.
pub(crate) const MIN_LEN: usize = 2048;

/// The stiffness of one central pair term acting on `w = v_p − v_q` (the difference of the
/// trial vector at its two nodes): `a (ê·w) ê + b (w − (ê·w) ê)`, with the axial stiffness
/// `a` and the transverse (geometric) stiffness `b` each clamped at zero, so the term's
/// matrix is positive semi-definite and at least its Hessian.
#[inline(always)]
pub(crate) fn pair_stiffness_product(
    d: Vector3<f64>,
    axial: f64,
    transverse: f64,
    w: Vector3<f64>,
) -> Vector3<f64> {
    let r2 = d.norm_squared();
    if r2 == 0.0 {
        return w * axial.max(0.0);
    }
    let along = d * (d.dot(&w) / r2);
    along * axial.max(0.0) + (w - along) * transverse.max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Each of `det_sums`' sums (and `det_sum`, its one-sum case) is bitwise the serial sum of
    /// fixed 4096-term chunks added in order, as `Iterator::sum` gives it, over several
    /// chunks, a partial last one, signed zeros and a range of magnitudes.
    #[test]
    fn det_sums_are_bitwise_the_chunked_serial_sum() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        for n in [0usize, 1, 4095, 4096, 4097, 20_000] {
            let t: Vec<[f64; 3]> = (0..n)
                .map(|i| {
                    let e = rng.gen_range(-30..30);
                    [
                        rng.gen_range(-1.0..1.0) * 2f64.powi(e),
                        if i % 7 == 0 { -0.0 } else { rng.gen() },
                        -0.0,
                    ]
                })
                .collect();
            let all = det_sums(n, |i| t[i]);
            for (k, got) in all.iter().enumerate() {
                let partial: Vec<f64> = t
                    .chunks(4096)
                    .map(|c| c.iter().map(|t| t[k]).sum())
                    .collect();
                let want: f64 = partial.iter().sum();
                assert_eq!(got.to_bits(), want.to_bits(), "n = {n}, sum {k}");
                let one = det_sum(n, |i| t[i][k]);
                assert_eq!(one.to_bits(), want.to_bits(), "det_sum, n = {n}, sum {k}");
            }
        }
    }
}
