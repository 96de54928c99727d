//! Bending stiffness (`[effects.bending]`, paper §3.4, option (a)): a three-body term at every
//! interior node of a fibre between its two neighbouring segments,
//! `E = K (θ − θ0)²` (LAMMPS `angle_style harmonic`), θ the angle at the node between the
//! segments to its neighbours, θ0 its reference value.
//!
//! Calibration. A fibre bent to uniform curvature 1/R stores E I L / (2 R²). With segments
//! l1, l2 either side of a node, the turning angle there is φ = π − θ ≈ κ (l1 + l2)/2, and the
//! node stands for the length (l1 + l2)/2 of the fibre, so ½ E I κ² (l1 + l2)/2 = K φ² gives
//! **K = E I / (l1 + l2)** (E I/(2Δ) at uniform spacing); the rigidity E I defaults to
//! E π d⁴/64 from the material. On nodes on a circular arc at arc spacing Δ the turning angle
//! is exactly Δ/R, so the n − 2 interior nodes store E I (n − 2) Δ / (2 R²): exact for the
//! length they stand for, converging to E I L/(2R²) as Δ → 0 (tests/bending.rs).
//!
//! A broken fibre bond removes the angle terms through it (as LAMMPS `fix bond/break` deletes
//! the angles of a broken bond). The term's stiffness enters the stable step.
//!
//! Forces: with a = x_prev − x_mid, b = x_next − x_mid and c = cos θ,
//! `F_prev = 2K(θ − θ0)/sin θ · (b/(|a||b|) − c a/|a|²)`, `F_next` likewise, and
//! `F_mid = −F_prev − F_next`. θ comes from atan2(|a × b|, a · b) and sin θ from |a × b|,
//! both accurate near a straight fibre, where acos and √(1 − c²) lose digits. At θ = π
//! exactly the direction of the force is undefined; a term there exerts none (for θ0 = π
//! its force vanishes there anyway).

use super::interchange::{DataSections, LammpsPart, LammpsSettings};
use super::{Ctx, Effect, EffectSection, Sections, Setup, MIN_LEN};
use crate::error::{Checker, Result};
use nalgebra::Vector3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::fmt::Write as _;

/// Name of bending's cut-force part (`force_x_bending_pN`).
pub const NAME: &str = "bending";

/// The angle law: the one LAMMPS 2021 has that is smooth at a straight fibre.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AngleLaw {
    /// E = K (θ − θ0)², LAMMPS `angle_style harmonic`.
    Harmonic,
}

/// `[effects.bending]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bending {
    #[serde(default = "d_law")]
    pub law: AngleLaw,
    /// Flexural rigidity E I (pN·nm², i.e. zJ·nm); default E π d⁴/64 of the material.
    #[serde(default)]
    pub rigidity: Option<f64>,
}

fn d_law() -> AngleLaw {
    AngleLaw::Harmonic
}

impl Default for Bending {
    fn default() -> Self {
        toml::from_str("").expect("defaults deserialize")
    }
}

impl EffectSection for Bending {
    fn validate(&self, c: &Checker, all: &Sections) -> Result<()> {
        all.require_bonds(c, "bending")?;
        if let Some(r) = self.rigidity {
            c.positive("effects.bending.rigidity", r)?;
        }
        Ok(())
    }

    fn build(&self, setup: &Setup) -> Result<Option<Box<dyn Effect>>> {
        let m = setup.material;
        let rigidity = self
            .rigidity
            .unwrap_or(m.youngs_modulus * m.second_moment());
        Ok(Some(Box::new(Angles::new(&setup.ctx, rigidity))))
    }
}

/// One angle term: its three nodes (the middle one `mid`), the two fibre bonds it spans,
/// K and θ0.
#[derive(Debug, Clone, Copy)]
struct Angle {
    prev: u32,
    mid: u32,
    next: u32,
    bond_prev: u32,
    bond_next: u32,
    k: f64,
    theta0: f64,
}

/// The angle terms of a network.
pub struct Angles {
    rigidity: f64,
    angles: Vec<Angle>,
    /// Index of the angle centred on each node (`NONE` for fibre ends).
    at: Vec<u32>,
    /// Forces of each angle on (prev, mid, next) at the last evaluation.
    force: Vec<[Vector3<f64>; 3]>,
    /// Angles with nodes on both sides of x = 0 and y = 0, with which of their nodes lie on
    /// the negative side.
    cross: [Vec<(u32, [bool; 3])>; 2],
    /// Energy the angles removed by broken bonds held when they went (zJ).
    removed: f64,
}

const NONE: u32 = u32::MAX;

/// θ, sin θ and cos θ at the middle of (a, b), and the unit-free gradient brackets
/// (b/(|a||b|) − c a/|a|², a/(|a||b|) − c b/|b|²).
#[inline(always)]
fn geometry(a: Vector3<f64>, b: Vector3<f64>) -> (f64, f64, [Vector3<f64>; 2]) {
    let (ra, rb) = (a.norm(), b.norm());
    let dot = a.dot(&b);
    let cross = a.cross(&b).norm();
    let theta = cross.atan2(dot);
    let s = cross / (ra * rb);
    let c = dot / (ra * rb);
    let ga = b / (ra * rb) - a * (c / (ra * ra));
    let gb = a / (ra * rb) - b * (c / (rb * rb));
    (theta, s, [ga, gb])
}

impl Angles {
    /// An angle at every interior node of every fibre whose two segments are bonds of the
    /// table, with K = E I/(l1 + l2) and θ0 from the reference positions.
    pub fn new(ctx: &Ctx, rigidity: f64) -> Self {
        let (net, topo) = (ctx.net, ctx.topo);
        let x = &net.x0;
        let mut angles = Vec::new();
        let mut at = vec![NONE; net.nodes()];
        for f in 0..net.fibres() {
            let r = net.fibre_range(f);
            for m in r.start + 1..r.end.saturating_sub(1) {
                let (p, n) = (m - 1, m + 1);
                let (Some(bp), Some(bn)) = (topo.between(p, m), topo.between(m, n)) else {
                    continue;
                };
                let (a, b) = (x[p] - x[m], x[n] - x[m]);
                if a.norm() == 0.0 || b.norm() == 0.0 {
                    continue;
                }
                let (theta0, _, _) = geometry(a, b);
                at[m] = angles.len() as u32;
                angles.push(Angle {
                    prev: p as u32,
                    mid: m as u32,
                    next: n as u32,
                    bond_prev: bp as u32,
                    bond_next: bn as u32,
                    k: rigidity / (a.norm() + b.norm()),
                    theta0,
                });
            }
        }
        let cross = [0, 1].map(|k| {
            angles
                .iter()
                .enumerate()
                .filter_map(|(i, a)| {
                    let neg = [a.prev, a.mid, a.next].map(|n| x[n as usize][k] < 0.0);
                    (neg.iter().any(|&s| s) && !neg.iter().all(|&s| s)).then_some((i as u32, neg))
                })
                .collect()
        });
        Angles {
            rigidity,
            force: vec![[Vector3::zeros(); 3]; angles.len()],
            angles,
            at,
            cross,
            removed: 0.0,
        }
    }

    pub fn len(&self) -> usize {
        self.angles.len()
    }

    pub fn is_empty(&self) -> bool {
        self.angles.is_empty()
    }

    /// The flexural rigidity E I these terms are calibrated to (pN·nm²).
    pub fn rigidity(&self) -> f64 {
        self.rigidity
    }

    /// Adds node p's share of the angles' stiffness (pN/nm) to `kp`: of the angle at p and
    /// of those at its neighbours along the fibre.
    fn node_stiffness(&self, x: &[Vector3<f64>], ctx: &Ctx, p: usize, kp: &mut f64) {
        let share = |a: &Angle| -> [f64; 3] {
            if !Self::intact(a, ctx) {
                return [0.0; 3];
            }
            let m = x[a.mid as usize];
            let ia = 1.0 / (x[a.prev as usize] - m).norm();
            let ib = 1.0 / (x[a.next as usize] - m).norm();
            let sum = 2.0 * (ia + ib);
            [a.k * ia * sum, a.k * (ia + ib) * sum, a.k * ib * sum]
        };
        let n = x.len();
        for (q, slot) in [(p.wrapping_sub(1), 2), (p, 1), (p + 1, 0)] {
            if q < n && self.at[q] != NONE {
                let a = &self.angles[self.at[q] as usize];
                if [a.prev, a.mid, a.next][slot] as usize == p {
                    *kp += share(a)[slot];
                }
            }
        }
    }

    /// Whether angle i still acts (both its bonds intact).
    #[inline(always)]
    fn intact(a: &Angle, ctx: &Ctx) -> bool {
        ctx.breaks.is_none_or(|state| {
            !state.is_broken(a.bond_prev as usize) && !state.is_broken(a.bond_next as usize)
        })
    }

    /// Forces of one angle on (prev, mid, next) at x.
    #[inline(always)]
    fn angle_force(a: &Angle, x: &[Vector3<f64>]) -> [Vector3<f64>; 3] {
        let m = x[a.mid as usize];
        let (theta, s, [ga, gb]) = geometry(x[a.prev as usize] - m, x[a.next as usize] - m);
        if s == 0.0 {
            return [Vector3::zeros(); 3];
        }
        let w = 2.0 * a.k * (theta - a.theta0) / s;
        let (fp, fnx) = (ga * w, gb * w);
        [fp, -(fp + fnx), fnx]
    }

    fn energy_of(a: &Angle, x: &[Vector3<f64>]) -> f64 {
        Self::energy_at(a, x[a.prev as usize], x[a.mid as usize], x[a.next as usize])
    }

    fn energy_at(a: &Angle, prev: Vector3<f64>, mid: Vector3<f64>, next: Vector3<f64>) -> f64 {
        let (theta, _, _) = geometry(prev - mid, next - mid);
        a.k * (theta - a.theta0) * (theta - a.theta0)
    }

    /// Angles the bonds broken by this evaluation removed (each once, and only if it was
    /// still acting before).
    fn removed_now(&self, fresh: &[u32], ctx: &Ctx) -> Vec<u32> {
        let breaks = ctx.breaks.expect("bonds broke");
        let is_fresh = |b: u32| fresh.binary_search(&b).is_ok();
        let mut out = Vec::new();
        for &b in fresh {
            let (i, j) = ctx.topo.pairs[b as usize];
            for m in [i, j] {
                let k = self.at[m as usize];
                if k == NONE {
                    continue;
                }
                let a = &self.angles[k as usize];
                let other = match (a.bond_prev == b, a.bond_next == b) {
                    (true, _) => a.bond_next,
                    (_, true) => a.bond_prev,
                    _ => continue,
                };
                let before = !breaks.is_broken(other as usize) || is_fresh(other);
                // Both bonds broke now: book the angle once, with the lower bond.
                if before && !(is_fresh(other) && other < b) {
                    out.push(k);
                }
            }
        }
        out
    }

    /// The forces angle `i` exerts (zero once removed), from the last evaluation.
    fn last(&self, i: u32) -> Option<&[Vector3<f64>; 3]> {
        (i != NONE).then(|| &self.force[i as usize])
    }
}

impl Effect for Angles {
    fn name(&self) -> &'static str {
        NAME
    }

    fn energy_column(&self) -> &'static str {
        "bending_zJ"
    }

    /// Every angle's forces into its own slot, then a gather per node in a fixed order (the
    /// angle before, at and after the node), so the sums do not depend on the threads.
    fn add_forces(&mut self, x: &[Vector3<f64>], ctx: &Ctx, forces: &mut [Vector3<f64>]) {
        let angles = &self.angles;
        self.force
            .par_iter_mut()
            .with_min_len(MIN_LEN)
            .zip(angles.par_iter())
            .for_each(|(f, a)| {
                *f = if Self::intact(a, ctx) {
                    Self::angle_force(a, x)
                } else {
                    [Vector3::zeros(); 3]
                };
            });
        let this = &*self;
        let n = forces.len();
        forces
            .par_iter_mut()
            .with_min_len(MIN_LEN)
            .enumerate()
            .for_each(|(p, fp)| {
                let before = if p > 0 { this.at[p - 1] } else { NONE };
                let after = if p + 1 < n { this.at[p + 1] } else { NONE };
                // The angle centred on p−1 has p as its `next` node, the one on p+1 as `prev`.
                if let Some(f) = this
                    .last(before)
                    .filter(|_| this.angles[before as usize].next as usize == p)
                {
                    *fp += f[2];
                }
                if let Some(f) = this.last(this.at[p]) {
                    *fp += f[1];
                }
                if let Some(f) = this
                    .last(after)
                    .filter(|_| this.angles[after as usize].prev as usize == p)
                {
                    *fp += f[0];
                }
            });
    }

    /// Gershgorin share of each node: for E = K(θ − θ0)² the Hessian near θ0 is
    /// 2K ∇θ ∇θᵀ with |∇_prev θ| = 1/|a|, |∇_next θ| = 1/|b|, |∇_mid θ| ≤ 1/|a| + 1/|b|; a node's
    /// share (half its row sum, as for a spring's k) is K |∇_p θ| Σ_q |∇_q θ|.
    /// An angle removed by a break takes its energy with it: book what it held over the step
    /// (at the step's midpoint, see `Motion::midway`).
    fn after_forces(&mut self, x: &[Vector3<f64>], ctx: &Ctx) {
        let Some(breaks) = ctx.breaks else { return };
        let fresh = breaks.fresh();
        if fresh.is_empty() {
            return;
        }
        for k in self.removed_now(&fresh, ctx) {
            let a = &self.angles[k as usize];
            let at = |p: u32| match &ctx.motion {
                Some(m) => m.midway(x, p as usize),
                None => x[p as usize],
            };
            self.removed += Self::energy_at(a, at(a.prev), at(a.mid), at(a.next));
        }
    }

    fn released(&self, _ctx: &Ctx) -> f64 {
        self.removed
    }

    fn save(&self) -> super::EffectState {
        super::EffectState {
            floats: vec![("removed".into(), vec![self.removed])],
            counts: Vec::new(),
        }
    }

    fn restore(
        &mut self,
        state: &super::EffectState,
        _x: &[Vector3<f64>],
        _ctx: &Ctx,
    ) -> Result<()> {
        self.removed = state
            .float("removed")
            .and_then(|v| v.first().copied())
            .ok_or_else(|| {
                crate::error::Error::Other(
                    "the checkpoint's bending state does not match this scene".into(),
                )
            })?;
        Ok(())
    }

    fn add_stiffness(&self, x: &[Vector3<f64>], ctx: &Ctx, k: &mut [f64]) {
        k.par_iter_mut()
            .with_min_len(MIN_LEN)
            .enumerate()
            .for_each(|(p, kp)| self.node_stiffness(x, ctx, p, kp));
    }

    fn add_stiffness_at(&self, x: &[Vector3<f64>], ctx: &Ctx, nodes: &[u32], k: &mut [f64]) {
        k.par_iter_mut()
            .zip(nodes.par_iter())
            .with_min_len(super::MIN_LEN_NODES_AT)
            .for_each(|(kp, &p)| self.node_stiffness(x, ctx, p as usize, kp));
    }

    fn energy(&self, x: &[Vector3<f64>], ctx: &Ctx) -> f64 {
        super::det_sum(self.len(), |i| {
            let a = &self.angles[i];
            if Self::intact(a, ctx) {
                Self::energy_of(a, x)
            } else {
                0.0
            }
        })
    }

    fn cut_force(&self, x: &[Vector3<f64>], ctx: &Ctx, plane: usize) -> Vector3<f64> {
        let mut f = Vector3::zeros();
        for &(i, neg) in &self.cross[plane] {
            let a = &self.angles[i as usize];
            if Self::intact(a, ctx) {
                let fa = Self::angle_force(a, x);
                for k in 0..3 {
                    if neg[k] {
                        f += fa[k];
                    }
                }
            }
        }
        f
    }

    fn report(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut m = serde_json::Map::new();
        m.insert("bending_rigidity_pN_nm2".into(), self.rigidity.into());
        m.insert("angles".into(), self.len().into());
        m
    }

    /// Energy of the angle at each node (zJ), to see where fibres bend.
    fn point_data(&self, x: &[Vector3<f64>], ctx: &Ctx) -> Vec<(String, Vec<f64>)> {
        let e = self
            .at
            .iter()
            .map(|&i| {
                if i == NONE {
                    return 0.0;
                }
                let a = &self.angles[i as usize];
                if Self::intact(a, ctx) {
                    Self::energy_of(a, x)
                } else {
                    0.0
                }
            })
            .collect();
        vec![("bending_zJ".into(), e)]
    }

    fn blames(&self, x: &[Vector3<f64>], ctx: &Ctx, p: usize) -> bool {
        [p.wrapping_sub(1), p, p + 1]
            .into_iter()
            .filter(|&q| q < self.at.len() && self.at[q] != NONE)
            .map(|q| &self.angles[self.at[q] as usize])
            .filter(|a| Self::intact(a, ctx))
            .any(|a| {
                Self::angle_force(a, x)
                    .iter()
                    .any(|f| !f.iter().all(|c| c.is_finite()))
            })
    }

    /// `angle_style harmonic`, E = K (θ − θ0)² with θ0 in degrees, one angle type per
    /// distinct (K, θ0) bit pattern; `fix bond/break` deletes the angles of a broken bond.
    fn lammps(&self, _ctx: &Ctx, _settings: &LammpsSettings) -> Result<LammpsPart> {
        let mut part = LammpsPart::default();
        if self.is_empty() {
            return Ok(part);
        }
        let mut type_of: HashMap<[u64; 2], u32> = HashMap::new();
        let mut coeffs = String::new();
        let mut list = String::new();
        for (i, a) in self.angles.iter().enumerate() {
            let deg = a.theta0.to_degrees();
            let next = type_of.len() as u32 + 1;
            let t = *type_of
                .entry([a.k.to_bits(), deg.to_bits()])
                .or_insert_with(|| {
                    let _ = writeln!(coeffs, "{next} {:?} {deg:?}", a.k);
                    next
                });
            let _ = writeln!(
                list,
                "{} {t} {} {} {}",
                i + 1,
                a.prev + 1,
                a.mid + 1,
                a.next + 1
            );
        }
        part.styles.push("angle_style     harmonic".into());
        part.energy = Some("eangle");
        part.data = DataSections {
            counts: vec![
                format!("{} angles", self.len()),
                format!("{} angle types", type_of.len()),
            ],
            coeffs: vec![("Angle Coeffs # harmonic".into(), coeffs)],
            topology: vec![("Angles".into(), list)],
        };
        part.stats = vec![("angles", self.len()), ("angle types", type_of.len())];
        Ok(part)
    }
}
