//! Assembles a scene into a model: the network, its bonds and the effects the scene declares,
//! with every derived quantity (micromodulus, node mass, stable time step) computed once.

use crate::effects::bonds::{micromodulus, Bonds, MicroModulus};
use crate::effects::contact::ContactLaw;
use crate::effects::grips::{self, LoadSetup};
use crate::effects::lj::LjLaw;
use crate::effects::vdw::Vdw;
use crate::error::{Error, Result};
use crate::network::topology::{self, BondKind, Topology};
use crate::network::{crossovers, generate, Network};
use crate::scene::{LoadedScene, NetworkSource};
use nalgebra::Vector3;

/// Quantities derived from the scene, shown by `perinet check` and in the summary.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Derived {
    /// Fibre cross-section A = π d²/4 (nm²).
    pub area: f64,
    /// Nominal node spacing Δ (nm).
    pub spacing: f64,
    /// Node volume V = A Δ (nm³).
    pub node_volume: f64,
    /// Node mass m = ρ V (ag).
    pub node_mass: f64,
    /// Micromodulus c and neighbours per side m = ⌊h/Δ⌋.
    pub micromodulus: Option<MicroModulus>,
    /// Stable time step bound (ns), Silling & Askari (2005) for this discrete system:
    /// min over nodes of sqrt(2 m_p / Σ_q k_pq), k_pq the largest tangent stiffness of each
    /// bond and vdW pair at the reference state. None when nothing is stiff.
    pub dt_bound: Option<f64>,
    /// Time step used (ns) and number of steps.
    pub dt: f64,
    pub steps: u64,
    /// Adhesion energy per length of two straight touching fibres (zJ/nm) over the fracture
    /// energy per length ½ E A s_c² (zJ/nm): the dimensionless vdW strength.
    pub vdw_adhesion_per_length: Option<f64>,
    pub fracture_energy_per_length: Option<f64>,
    pub vdw_strength_number: Option<f64>,
    pub counts: Counts,
}

#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct Counts {
    pub fibres: usize,
    pub nodes: usize,
    pub bonds: usize,
    pub fibre_bonds: usize,
    pub crosslink_bonds: usize,
    pub crossovers: Option<usize>,
    pub bonded_crossovers: usize,
    pub grip_nodes: usize,
    pub vdw_pairs: usize,
    pub grown_fibres: usize,
    pub kept_fibres: usize,
}

pub struct Model {
    pub net: Network,
    pub topo: Topology,
    pub volume: Vec<f64>,
    pub mass: Vec<f64>,
    pub bonds: Option<Bonds>,
    pub vdw: Option<Vdw>,
    pub load: LoadSetup,
    pub derived: Derived,
}

/// Most steps a run may take: 2^53, beyond which a step count is not exact in f64.
pub const MAX_STEPS: f64 = 9_007_199_254_740_992.0;

/// The network a scene describes.
pub fn build_network(ls: &LoadedScene) -> Result<Network> {
    let s = &ls.scene;
    let net = match &s.network {
        NetworkSource::Generate(g) => generate::generate(g, s.seed),
        NetworkSource::Straight(st) => generate::straight(st),
        NetworkSource::Table(t) => {
            let path = ls.resolve(&t.path);
            if let Err(e) = std::fs::metadata(&path) {
                return Err(Error::Invalid {
                    path: ls.path.clone(),
                    field: "network.table.path".into(),
                    value: format!("{:?}", t.path),
                    allowed: format!("a readable node table ({}: {e})", path.display()),
                });
            }
            crate::io::table::read(&path, t.spacing)?
        }
        NetworkSource::Lammps(l) => {
            let path = ls.resolve(&l.path);
            crate::io::lammps::read_network(&path, l.spacing)?
        }
    };
    if net.nodes() == 0 {
        return Err(Error::Network(format!(
            "{}: the network has no nodes (is the cut inside the box?)",
            ls.path.display()
        )));
    }
    crate::scene::check_horizon(&ls.path, s.material.horizon, net.spacing)?;
    Ok(net)
}

/// Crossovers of a network with the scene's contact distance (or the default).
pub fn find_crossovers(ls: &LoadedScene, net: &Network) -> Vec<crossovers::Crossover> {
    let s = &ls.scene;
    let d = s
        .effects
        .crosslinks
        .as_ref()
        .map(|x| x.contact_distance)
        .unwrap_or_else(|| crate::scene::Crosslinks::default().contact_distance);
    let join = (s.material.horizon / net.spacing).ceil() as usize + 1;
    crossovers::find(net, d, join)
}

/// Bond topology of a network under the scene.
pub fn build_topology(ls: &LoadedScene, net: &Network) -> Topology {
    let s = &ls.scene;
    let fibre_sc = s
        .effects
        .breakage
        .as_ref()
        .map_or(f64::INFINITY, |b| b.critical_strain);
    let xl = s
        .effects
        .crosslinks
        .as_ref()
        .map(|x| (x, find_crossovers(ls, net), fibre_sc, s.seed));
    if s.effects.bonds.is_none() {
        return Topology {
            pairs: vec![],
            r0: vec![],
            kind: vec![],
            crossover: vec![],
            crit: vec![],
            crossovers: xl.map(|x| x.1).unwrap_or_default(),
            bonded: vec![],
        };
    }
    topology::build(net, s.material.horizon, xl)
}

impl Model {
    pub fn build(ls: &LoadedScene) -> Result<Self> {
        let net = build_network(ls)?;
        Self::from_network(ls, net)
    }

    pub fn from_network(ls: &LoadedScene, net: Network) -> Result<Self> {
        let s = &ls.scene;
        let mat = &s.material;
        let area = std::f64::consts::PI * mat.diameter * mat.diameter / 4.0;
        let v = area * net.spacing;
        let n = net.nodes();
        let volume = vec![v; n];
        let mass = vec![mat.density * v; n];
        let topo = build_topology(ls, &net);
        let mm = s.effects.bonds.as_ref().map(|_| {
            micromodulus(
                mat.micromodulus,
                mat.influence,
                mat.youngs_modulus,
                area,
                net.spacing,
                mat.horizon,
                mat.bond_length_floor,
            )
        });
        let mut bonds = mm.map(|mm| {
            let crit = s.effects.breakage.as_ref().map(|b| {
                topo.crit
                    .iter()
                    .map(|c| c.unwrap_or(b.critical_strain))
                    .collect()
            });
            let contact = s.effects.contact.as_ref().map(|c| ContactLaw {
                strain: c.strain,
                stiffness: c.stiffness,
            });
            Bonds::new(
                &topo,
                &net.x0,
                &volume,
                mm.c,
                mat.influence,
                mat.horizon,
                mat.bond_length_floor,
                crit,
                contact,
            )
        });
        let mut vdw = s.effects.vdw.as_ref().map(|p| {
            let law = LjLaw::new(
                p.alpha,
                p.beta,
                p.a,
                p.strength,
                p.cutoff,
                p.core_radius,
                p.shift,
            );
            Vdw::new(
                law,
                p.skin,
                p.bonded_pairs,
                volume.clone(),
                net.fibre.clone(),
                &net.x0,
            )
        });
        if let (Some(vd), Some(b)) = (vdw.as_ref(), bonds.as_mut()) {
            if vd.rule == crate::scene::BondedPairs::ExcludeWhileBonded && b.breakage.is_some() {
                let vv = (0..b.len())
                    .map(|k| match b.kind[k] {
                        BondKind::Crosslink => {
                            let (i, j) = b.pairs[k];
                            volume[i as usize] * volume[j as usize]
                        }
                        BondKind::Fibre => 0.0,
                    })
                    .collect();
                b.set_handover(crate::effects::bonds::Handover { law: vd.law, vv });
            }
        }
        if let Some(vd) = vdw.as_mut() {
            vd.update(&net.x0, bonds.as_ref());
        }
        let load = grips::setup(&net, &s.loading);

        // Stable step at the reference state.
        let mut bound = f64::INFINITY;
        // The node that sets the bound, with its bond and vdW stiffness (for the message
        // when the bound leaves no usable step).
        let mut stiffest = (0, 0.0, 0.0);
        for (p, m) in mass.iter().enumerate() {
            let kb = bonds.as_ref().map_or(0.0, |b| b.node_stiffness(p));
            let kv = vdw.as_ref().map_or(0.0, |vd| vd.node_stiffness(&net.x0, p));
            let k = kb + kv;
            if k > 0.0 && (2.0 * m / k).sqrt() < bound {
                bound = (2.0 * m / k).sqrt();
                stiffest = (p, kb, kv);
            }
        }
        let dt_bound = bound.is_finite().then_some(bound);
        let dt = match (s.run.dt, dt_bound) {
            (Some(dt), Some(b)) if dt > b && !s.run.allow_unstable_dt => {
                return Err(Error::UnstableStep {
                    path: ls.path.clone(),
                    dt,
                    bound: b,
                });
            }
            (Some(dt), _) => dt,
            (None, Some(b)) => s.run.dt_fraction * b,
            (None, None) => {
                return Err(Error::Invalid {
                    path: ls.path.clone(),
                    field: "run.dt".into(),
                    value: "absent".into(),
                    allowed: "given: this scene has no bonds or vdW pairs to bound the step".into(),
                })
            }
        };
        let steps = (s.run.duration / dt - 1e-9).ceil().max(1.0);
        // A zero bound (a node of another fibre exactly on a node under raw LJ, or a
        // zero-length bond with no length floor, is infinitely stiff) gives dt = 0 and a run
        // that never ends; a bound of 1e-40 ns one that cannot. Past 2^53 steps the step
        // count is not even exact in f64. Refuse, and say which node is to blame.
        if steps.is_nan() || steps >= MAX_STEPS {
            let (p, kb, kv) = stiffest;
            let why = match (s.run.dt, dt_bound) {
                (None, Some(b)) => format!(
                    "; the stable bound is {b:e} ns because node {p} (fibre {}) is {}",
                    net.fibre[p],
                    if kb >= kv {
                        "(nearly) infinitely stiff through a bond of (nearly) zero length: raise `material.bond_length_floor`"
                    } else {
                        "(nearly) on a node of another fibre under raw LJ: set `effects.vdw.core_radius` > 0 or move the nodes apart"
                    }
                ),
                _ => String::new(),
            };
            return Err(Error::Invalid {
                path: ls.path.clone(),
                field: "run.dt".into(),
                value: format!("{dt:e} ns"),
                allowed: format!(
                    "large enough that `run.duration` takes fewer than 2^53 steps (it takes {steps:e}){why}"
                ),
            });
        }
        let steps = steps as u64;

        let (adh, frac, number) = match &s.effects.vdw {
            Some(_) => {
                let law = vdw.as_ref().unwrap().law;
                let adh = adhesion_per_length(&law, v, net.spacing);
                let sc = s
                    .effects
                    .breakage
                    .as_ref()
                    .map_or(crate::scene::Breakage::default().critical_strain, |b| {
                        b.critical_strain
                    });
                let frac = 0.5 * mat.youngs_modulus * area * sc * sc;
                (Some(adh), Some(frac), Some(adh / frac))
            }
            None => (None, None, None),
        };
        let counts = Counts {
            fibres: net.fibres(),
            nodes: n,
            bonds: topo.len(),
            fibre_bonds: topo.kind.iter().filter(|k| **k == BondKind::Fibre).count(),
            crosslink_bonds: topo.crosslink_bonds(),
            crossovers: s.effects.crosslinks.as_ref().map(|_| topo.crossovers.len()),
            bonded_crossovers: topo.bonded.len(),
            grip_nodes: load.grips.as_ref().map_or(0, |g| g.nodes.len()),
            vdw_pairs: vdw.as_ref().map_or(0, |vd| vd.list_len() / 2),
            grown_fibres: net.stats.grown,
            kept_fibres: net.stats.kept,
        };
        let derived = Derived {
            area,
            spacing: net.spacing,
            node_volume: v,
            node_mass: mat.density * v,
            micromodulus: mm,
            dt_bound,
            dt,
            steps,
            vdw_adhesion_per_length: adh,
            fracture_energy_per_length: frac,
            vdw_strength_number: number,
            counts,
        };
        Ok(Model {
            net,
            topo,
            volume,
            mass,
            bonds,
            vdw,
            load,
            derived,
        })
    }

    /// Total force on every node at positions `x` (pN), filling `forces`. Updates the vdW list
    /// and the break state as a time step would.
    pub fn forces(&mut self, x: &[Vector3<f64>], forces: &mut [Vector3<f64>]) {
        forces.iter_mut().for_each(|f| *f = Vector3::zeros());
        if let Some(vd) = self.vdw.as_mut() {
            vd.update(x, self.bonds.as_ref());
        }
        if let Some(b) = self.bonds.as_mut() {
            b.evaluate_into(x, forces);
        }
        if let Some(vd) = &self.vdw {
            vd.add_forces(x, self.bonds.as_ref(), forces);
        }
    }
}

/// The Silling–Askari bound at positions x (ns): min over nodes of sqrt(2 m_p / Σ_q k_pq), with
/// k_pq the largest tangent stiffness of each bond and the LJ curvature of each listed vdW pair
/// at its current distance. None when nothing is stiff.
pub fn stable_bound(
    mass: &[f64],
    bonds: Option<&Bonds>,
    vdw: Option<&Vdw>,
    x: &[Vector3<f64>],
) -> Option<f64> {
    use rayon::prelude::*;
    let bound = (0..mass.len())
        .into_par_iter()
        .map(|p| {
            let k = bonds.map_or(0.0, |b| b.node_stiffness(p))
                + vdw.map_or(0.0, |vd| vd.node_stiffness(x, p));
            if k > 0.0 {
                (2.0 * mass[p] / k).sqrt()
            } else {
                f64::INFINITY
            }
        })
        .reduce(|| f64::INFINITY, f64::min);
    bound.is_finite().then_some(bound)
}

/// Adhesion energy per unit length (zJ/nm, positive) of two parallel straight fibres of node
/// spacing Δ at their most favourable distance: the minimum over d of −Σ_k w(√(d² + (kΔ)²)) V²/Δ.
pub fn adhesion_per_length(law: &LjLaw, v: f64, spacing: f64) -> f64 {
    let per_node = |d: f64| -> f64 {
        let kmax = (law.cutoff / spacing).ceil() as i64 + 1;
        (-kmax..=kmax)
            .map(|k| law.energy((d * d + (k as f64 * spacing).powi(2)).sqrt()))
            .sum::<f64>()
            * v
            * v
    };
    let r0 = law.zero_force_distance();
    let mut best = 0.0f64;
    let mut d = 0.8 * r0;
    while d < law.cutoff {
        best = best.min(per_node(d));
        d += 1e-3;
    }
    -best / spacing
}
