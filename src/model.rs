//! A scene assembled into a model: the network, node volumes and masses, the shared bond table
//! and break state, the effects the scene declares, and the loading. The time step is the
//! integrator's (`integrate::stable`).

use crate::effects::breakage::BreakState;
use crate::effects::{crosslinks, Ctx, Effect, Motion, Preflight, Setup};
use crate::error::Result;
use crate::loading::{self, LoadSetup};
use crate::network::crossovers::Crossover;
use crate::network::topology::{self, BondKind, Topology};
use crate::network::Network;
use crate::scene::{check_horizon, LoadedScene};
use nalgebra::Vector3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Quantities derived from the scene, shown by `perinet check` and in the summary. Every
/// key names its unit (`dt_bound_ns`); the old unitless keys are still read (aliases), so
/// older summaries parse.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Derived {
    /// Fibre cross-section A = π d²/4 (nm²).
    #[serde(rename = "area_nm2", alias = "area")]
    pub area: f64,
    /// Nominal node spacing Δ (nm).
    #[serde(rename = "spacing_nm", alias = "spacing")]
    pub spacing: f64,
    /// Node volume V = A Δ (nm³).
    #[serde(rename = "node_volume_nm3", alias = "node_volume")]
    pub node_volume: f64,
    /// Node mass m = ρ V (ag).
    #[serde(rename = "node_mass_ag", alias = "node_mass")]
    pub node_mass: f64,
    /// Stable time step bound (ns), Silling & Askari (2005) for this discrete system:
    /// min over nodes of sqrt(2 m_p / Σ_q k_pq), k_pq the largest tangent stiffness of each
    /// term at the reference state. None when nothing is stiff.
    #[serde(rename = "dt_bound_ns", alias = "dt_bound")]
    pub dt_bound: Option<f64>,
    /// Time step used (ns) and number of steps.
    #[serde(rename = "dt_ns", alias = "dt")]
    pub dt: f64,
    pub steps: u64,
    /// Length between the grips' inner edges along x and y (nm), by which each direction's
    /// strain is measured; None where a direction is not loaded.
    #[serde(default)]
    pub effective_length_x_nm: Option<f64>,
    #[serde(default)]
    pub effective_length_y_nm: Option<f64>,
    /// Share of the nodes the grips hold.
    #[serde(default)]
    pub gripped_fraction: f64,
    pub counts: Counts,
    /// What each effect reports (micromodulus, vdW strength number, ...), merged.
    #[serde(flatten)]
    pub effects: serde_json::Map<String, serde_json::Value>,
    /// What the network source did not use or changed (`Network::notes`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

impl Derived {
    /// An effect's report in its own type (fields it does not name are ignored).
    pub fn effect_report<T: serde::de::DeserializeOwned>(&self) -> Option<T> {
        serde_json::from_value(serde_json::Value::Object(self.effects.clone())).ok()
    }
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Counts {
    pub fibres: usize,
    pub nodes: usize,
    pub bonds: usize,
    pub fibre_bonds: usize,
    pub crosslink_bonds: usize,
    pub crossovers: Option<usize>,
    pub bonded_crossovers: usize,
    pub grip_nodes: usize,
    pub grown_fibres: usize,
    pub kept_fibres: usize,
}

pub struct Model {
    pub net: Network,
    /// Fibre cross-section A (nm²).
    pub area: f64,
    pub volume: Vec<f64>,
    pub mass: Vec<f64>,
    /// The bond table every effect shares, and its break state when breakage is on.
    pub topo: Topology,
    pub breaks: Option<BreakState>,
    /// The scene's effects, in evaluation order.
    pub effects: Vec<Box<dyn Effect>>,
    pub load: LoadSetup,
    /// Whether the scene declares crosslinks (so crossovers were looked for).
    crosslinks: bool,
    /// Seconds spent in each effect's list upkeep (`update`) and forces, in effect order.
    pub clocks: Vec<EffectClock>,
}

/// Where an effect's time went (s).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct EffectClock {
    pub upkeep_s: f64,
    pub forces_s: f64,
}

/// The network a scene describes, checked against the horizon.
pub fn build_network(scene: &LoadedScene) -> Result<Network> {
    let s = &scene.scene;
    let net = s
        .network
        .build(s.seed, &scene.path, s.material.horizon, &|rel: &str| {
            scene.resolve(rel)
        })?;
    // A spacing the file's coordinates give (no `spacing` in the scene) is guarded too:
    // coordinates in metres give segments of 1e-9 nm.
    if !s.allow_implausible
        && s.network
            .validate(&crate::error::Checker { path: &scene.path })?
            .is_none()
    {
        let field = format!("{}.spacing", crate::scene::network_field(&s.network));
        let c = crate::error::Checker { path: &scene.path };
        crate::material::LENGTH
            .check(&c, &field, net.spacing)
            .map_err(|e| match e {
                crate::Error::Invalid {
                    path,
                    field,
                    value,
                    allowed,
                } => crate::Error::Invalid {
                    path,
                    field,
                    value: format!("absent, so the nodes' mean segment {value} nm"),
                    allowed: format!("{allowed} (or the coordinates are not in nm)"),
                },
                e => e,
            })?;
    }
    check_horizon(&scene.path, s.material.horizon, net.spacing)?;
    Ok(net)
}

/// Crossovers of a network with the scene's contact distance (or the default).
pub fn find_crossovers(scene: &LoadedScene, net: &Network) -> Vec<Crossover> {
    let s = &scene.scene;
    let d = s
        .effects
        .crosslinks
        .as_ref()
        .map(|x| x.contact_distance)
        .unwrap_or_else(|| crosslinks::Crosslinks::default().contact_distance);
    crosslinks::find_crossovers(net, d, s.material.horizon)
}

/// Bond table of a network under the scene: fibre bonds with `[effects.bonds]`, and the
/// crosslink bonds of the bonded crossovers with `[effects.crosslinks]`; or the bonds the
/// network source gives (`network::lammps_data`, `bonds = "file"`).
pub fn build_topology(scene: &LoadedScene, net: &Network) -> Result<Topology> {
    if let Some(given) = &net.given_bonds {
        return crate::network::lammps_data::given_topology(scene, net, given);
    }
    Ok(horizon_topology(scene, net))
}

/// Bond table by the horizon and crosslink rules.
fn horizon_topology(scene: &LoadedScene, net: &Network) -> Topology {
    let s = &scene.scene;
    let h = s.material.horizon;
    let found = s
        .effects
        .crosslinks
        .as_ref()
        .map(|_| find_crossovers(scene, net))
        .unwrap_or_default();
    let (Some(_), crosslinks) = (&s.effects.bonds, &s.effects.crosslinks) else {
        return Topology::empty(net.nodes(), found);
    };
    let fibre = topology::fibre_bonds(net, h);
    let Some(x) = crosslinks else {
        return Topology::assemble(net, fibre, vec![], found, vec![]);
    };
    let bonded = crosslinks::select_bonded(found.len(), x.fraction, s.seed);
    let xbonds = crosslinks::bonds(net, h, &found, &bonded);
    let mut topo = Topology::assemble(net, fibre, xbonds, found, bonded);
    let fibre_sc = s
        .effects
        .breakage
        .as_ref()
        .map_or(f64::INFINITY, |b| b.critical_strain);
    x.assign_critical_strains(&mut topo, fibre_sc, s.seed);
    topo
}

impl Model {
    pub fn build(scene: &LoadedScene) -> Result<Self> {
        let net = build_network(scene)?;
        Self::from_network(scene, net)
    }

    pub fn from_network(scene: &LoadedScene, net: Network) -> Result<Self> {
        let s = &scene.scene;
        let area = s.material.area();
        let v = area * net.spacing;
        let n = net.nodes();
        let volume = vec![v; n];
        let mass = net
            .mass
            .clone()
            .unwrap_or_else(|| vec![s.material.density * v; n]);
        let topo = build_topology(scene, &net)?;
        let breaks = s
            .effects
            .breakage
            .as_ref()
            .filter(|_| s.effects.bonds.is_some())
            .map(|b| BreakState::new(&topo, b));
        loading::check(&net, &s.loading, &scene.path)?;
        let load = loading::setup(&net, &s.loading);
        let mut model = Model {
            net,
            area,
            volume,
            mass,
            topo,
            breaks,
            effects: Vec::new(),
            load,
            crosslinks: s.effects.crosslinks.is_some(),
            clocks: Vec::new(),
        };
        let setup = Setup {
            path: &scene.path,
            material: &s.material,
            sections: &s.effects,
            seed: s.seed,
            ctx: model.ctx(),
        };
        let effects = s.effects.build(&setup)?;
        model.clocks = vec![EffectClock::default(); effects.len()];
        model.effects = effects;
        let x0 = model.net.x0.clone();
        let (ctx, effects) = model.parts();
        for e in effects.iter_mut() {
            e.update(&x0, &ctx);
        }
        Ok(model)
    }

    /// What the effects may read.
    pub fn ctx(&self) -> Ctx<'_> {
        Ctx {
            net: &self.net,
            volume: &self.volume,
            mass: &self.mass,
            topo: &self.topo,
            breaks: self.breaks.as_ref(),
            motion: None,
        }
    }

    /// The effects beside what they may read, to call them mutably.
    pub fn parts(&mut self) -> (Ctx<'_>, &mut [Box<dyn Effect>]) {
        (
            Ctx {
                net: &self.net,
                volume: &self.volume,
                mass: &self.mass,
                topo: &self.topo,
                breaks: self.breaks.as_ref(),
                motion: None,
            },
            &mut self.effects,
        )
    }

    /// The effect called `name` (see [`Effect::name`]).
    pub fn effect(&self, name: &str) -> Option<&dyn Effect> {
        self.effects
            .iter()
            .find(|e| e.name() == name)
            .map(|e| e.as_ref())
    }

    /// The effect of concrete type `T`, if the scene has it (tests and diagnostics look
    /// inside an effect; the engine never does).
    pub fn get<T: Effect>(&self) -> Option<&T> {
        self.effects
            .iter()
            .find_map(|e| (e.as_ref() as &dyn std::any::Any).downcast_ref::<T>())
    }

    /// As [`Model::get`], mutably.
    pub fn get_mut<T: Effect>(&mut self) -> Option<&mut T> {
        self.effects
            .iter_mut()
            .find_map(|e| (e.as_mut() as &mut dyn std::any::Any).downcast_mut::<T>())
    }

    /// Total force on every node at positions `x` (pN), filling `forces`: neighbour lists
    /// are brought up to date and bonds break as in a time step. Returns whether any effect's
    /// set of interacting pairs changed.
    pub fn forces(&mut self, x: &[Vector3<f64>], forces: &mut [Vector3<f64>]) -> bool {
        self.forces_after(x, None, forces)
    }

    /// As [`Model::forces`] within a time step whose drift `motion` led to `x`.
    pub fn forces_after(
        &mut self,
        x: &[Vector3<f64>],
        motion: Option<Motion>,
        forces: &mut [Vector3<f64>],
    ) -> bool {
        self.forces_of(x, motion, forces, |_| true, true)
    }

    /// As [`Model::forces_after`] for the effects `pick` names only, into `forces` (multiple
    /// time stepping evaluates the vdW forces apart from the others). `fast`: the evaluation
    /// of the effects that break bonds, which starts a break evaluation and runs every
    /// effect's `after_forces` (an effect that follows the breaks, as vdW does, sees each
    /// evaluation's); otherwise only the picked effects' upkeep and forces run.
    pub fn forces_of(
        &mut self,
        x: &[Vector3<f64>],
        motion: Option<Motion>,
        forces: &mut [Vector3<f64>],
        pick: impl Fn(&str) -> bool,
        fast: bool,
    ) -> bool {
        use std::time::Instant;
        forces
            .par_iter_mut()
            .with_min_len(crate::effects::MIN_LEN)
            .for_each(|f| *f = Vector3::zeros());
        let clocks = &mut self.clocks;
        let ctx = Ctx {
            net: &self.net,
            volume: &self.volume,
            mass: &self.mass,
            topo: &self.topo,
            breaks: self.breaks.as_ref(),
            motion,
        };
        let effects = &mut self.effects;
        if let Some(state) = ctx.breaks.filter(|_| fast) {
            state.begin_evaluation();
        }
        let mut changed = false;
        for (e, c) in effects.iter_mut().zip(clocks.iter_mut()) {
            if pick(e.name()) {
                let t = Instant::now();
                changed |= e.update(x, &ctx);
                c.upkeep_s += t.elapsed().as_secs_f64();
            }
        }
        for (e, c) in effects.iter_mut().zip(clocks.iter_mut()) {
            let t = Instant::now();
            if pick(e.name()) {
                e.add_forces(x, &ctx, forces);
            }
            if fast {
                e.after_forces(x, &ctx);
            }
            c.forces_s += t.elapsed().as_secs_f64();
        }
        changed
    }

    /// The nodes at which the last force evaluation's upkeep changed interacting pairs
    /// without changing them everywhere (see [`crate::effects::Effect::changed_nodes`]),
    /// increasing.
    pub fn changed_nodes(&self) -> Vec<u32> {
        let mut nodes: Vec<u32> = self
            .effects
            .iter()
            .flat_map(|e| e.changed_nodes().iter().copied())
            .collect();
        nodes.sort_unstable();
        nodes.dedup();
        nodes
    }

    /// Energy of each effect at positions `x` (zJ), in effect order.
    pub fn energies(&self, x: &[Vector3<f64>]) -> Vec<f64> {
        let ctx = self.ctx();
        self.effects.iter().map(|e| e.energy(x, &ctx)).collect()
    }

    /// Energy that irreversible events have taken out of the potentials so far (zJ).
    pub fn released(&self) -> f64 {
        let ctx = self.ctx();
        self.effects.iter().map(|e| e.released(&ctx)).sum()
    }

    /// Cut-plane force through each effect's terms at `x`, plane 0 (x = 0) or 1 (y = 0).
    pub fn cut_forces(&self, x: &[Vector3<f64>], plane: usize) -> Vec<Vector3<f64>> {
        let ctx = self.ctx();
        self.effects
            .iter()
            .map(|e| e.cut_force(x, &ctx, plane))
            .collect()
    }

    /// (broken bonds, broken crosslink bonds), when breakage is on.
    pub fn broken_counts(&self) -> Option<(usize, usize)> {
        self.breaks
            .as_ref()
            .map(|state| state.broken_counts(&self.topo))
    }

    /// Fraction of each node's bonds that are broken (zero without breakage).
    pub fn damage(&self) -> Vec<f64> {
        match &self.breaks {
            Some(state) => state.damage(&self.topo),
            None => vec![0.0; self.net.nodes()],
        }
    }

    /// What a user should know before running from positions `x` with total forces `f`: the
    /// effects' pre-flights (values merged) and warnings about the network and the grips.
    pub fn preflight(&self, x: &[Vector3<f64>], f: &[Vector3<f64>]) -> Preflight {
        let ctx = self.ctx();
        let mut out = Preflight::default();
        for e in &self.effects {
            let p = e.preflight(x, f, &ctx);
            out.values.extend(p.values);
            out.warnings.extend(p.warnings);
        }
        out.warnings.extend(self.network_warnings());
        out
    }

    /// A nominal spacing the nodes do not have, and grips that hold most of the network.
    fn network_warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        let net = &self.net;
        if let Some(seg) = net.mean_segment_length() {
            let off = net.spacing / seg - 1.0;
            if off.abs() > 0.01 {
                // A data file may give the masses (`Masses`) and the bonds' spring constants
                // (`bonds = "file"`); then Δ does not enter them.
                let mass = if net.mass.is_some() {
                    "the masses are the file's `Masses`".to_string()
                } else {
                    format!("mass per length ρ A Δ/{seg:.6} nm")
                };
                let stiffness = if self.topo.spring.is_some() {
                    "the bonds' spring constants are the file's"
                } else {
                    "the stiffness is calibrated on the actual bonds"
                };
                w.push(format!(
                    "the node volumes V = A Δ use the spacing Δ = {} nm, but the fibres' mean \
                     segment is {seg:.6} nm: each node holds {:.1} % {} material than the length \
                     of fibre it stands for ({mass}); {stiffness} either way",
                    net.spacing,
                    100.0 * off.abs(),
                    if off < 0.0 { "less" } else { "more" }
                ));
            }
        }
        if let Some(g) = &self.load.grips {
            let fraction = g.gripped_fraction(net.nodes());
            let [lo, hi] = net.bounds;
            let short: Vec<String> = (0..2)
                .filter(|&k| g.loaded[k] && g.effective_length[k] < 0.5 * (hi[k] - lo[k]))
                .map(|k| {
                    format!(
                        "{} nm of {} nm along {}",
                        g.effective_length[k],
                        hi[k] - lo[k],
                        ["x", "y"][k]
                    )
                })
                .collect();
            if fraction > 0.5 || !short.is_empty() {
                w.push(format!(
                    "the grips hold {:.1} % of the nodes ({} of {}){}: most of the network is \
                     moved, not stretched; a narrower `loading.grip_width` leaves more between \
                     the grips",
                    100.0 * fraction,
                    g.nodes.len(),
                    net.nodes(),
                    if short.is_empty() {
                        String::new()
                    } else {
                        format!(", and leave only {} between them", short.join(" and "))
                    }
                ));
            }
        }
        w
    }

    /// Counts and effect reports for `perinet check` and the summary, with the time step.
    pub fn derived(&self, dt_bound: Option<f64>, dt: f64, steps: u64) -> Derived {
        let t = &self.topo;
        let counts = Counts {
            fibres: self.net.fibres(),
            nodes: self.net.nodes(),
            bonds: t.len(),
            fibre_bonds: t.kind.iter().filter(|k| **k == BondKind::Fibre).count(),
            crosslink_bonds: t.crosslink_bonds(),
            crossovers: self.crosslinks.then_some(t.crossovers.len()),
            bonded_crossovers: t.bonded.len(),
            grip_nodes: self.load.grips.as_ref().map_or(0, |g| g.nodes.len()),
            grown_fibres: self.net.stats.grown,
            kept_fibres: self.net.stats.kept,
        };
        let mut effects = serde_json::Map::new();
        for e in &self.effects {
            effects.extend(e.report());
        }
        let (v, m) = (self.volume.first(), self.mass.first());
        let grips = self.load.grips.as_ref();
        let length = |k: usize| grips.filter(|g| g.loaded[k]).map(|g| g.effective_length[k]);
        Derived {
            area: self.area,
            spacing: self.net.spacing,
            node_volume: v.copied().unwrap_or(0.0),
            node_mass: m.copied().unwrap_or(0.0),
            dt_bound,
            dt,
            steps,
            effective_length_x_nm: length(0),
            effective_length_y_nm: length(1),
            gripped_fraction: grips.map_or(0.0, |g| g.gripped_fraction(self.net.nodes())),
            counts,
            effects,
            notes: self.net.notes.clone(),
        }
    }
}
