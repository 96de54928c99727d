//! The typed reports behind the CLI's commands (`check`, `forces`, `generate`, `bench`): each
//! a library function returning what it measured; `cli.rs` only formats them.

mod bench;
mod check;

pub use bench::{bench, bench_run, BenchReport, EffectTiming, RunBenchReport};
pub use check::{check, CheckOptions, CheckReport, Estimate, Initial, Probe};

use crate::error::Result;
use crate::integrate::{stable, Simulation};
use crate::model::{self, Model};
use crate::network::Network;
use crate::scene::LoadedScene;
use nalgebra::Vector3;
use serde::Serialize;

/// `perinet forces`: per-node forces, energies and cut-plane forces at a uniform strain.
#[derive(Debug, Clone, Serialize)]
#[allow(non_snake_case)]
pub struct ForcesReport {
    /// Force on every node (pN) and its fibre.
    #[serde(skip)]
    pub forces: Vec<Vector3<f64>>,
    #[serde(skip)]
    pub fibre: Vec<u32>,
    /// Energy of each effect (history column name, zJ), and their sum.
    pub energies: Vec<(String, f64)>,
    pub total_zJ: f64,
    pub cut_force_x0_pN: [f64; 3],
    pub cut_force_y0_pN: [f64; 3],
    pub broken_bonds: usize,
    pub nodes: usize,
}

impl ForcesReport {
    /// The per-node table `node,fibre,fx_pN,fy_pN,fz_pN`.
    pub fn csv(&self) -> String {
        let mut csv = String::from("node,fibre,fx_pN,fy_pN,fz_pN\n");
        for (i, f) in self.forces.iter().enumerate() {
            csv.push_str(&format!(
                "{},{},{:?},{:?},{:?}\n",
                i, self.fibre[i], f.x, f.y, f.z
            ));
        }
        csv
    }

    /// The summary as JSON: each energy under its column name, then the rest.
    pub fn json(&self) -> serde_json::Value {
        let mut m = serde_json::Map::new();
        for (k, v) in &self.energies {
            m.insert(k.clone(), (*v).into());
        }
        if let serde_json::Value::Object(rest) = serde_json::to_value(self).expect("serialises") {
            m.extend(rest.into_iter().filter(|(k, _)| k != "energies"));
        }
        serde_json::Value::Object(m)
    }
}

/// Positions of a uniform strain (ε_xx, ε_yy) about the origin.
pub fn strained(x0: &[Vector3<f64>], (exx, eyy): (f64, f64)) -> Vec<Vector3<f64>> {
    x0.iter()
        .map(|p| Vector3::new(p.x * (1.0 + exx), p.y * (1.0 + eyy), p.z))
        .collect()
}

pub fn forces(scene: &LoadedScene, strain: Option<(f64, f64)>) -> Result<ForcesReport> {
    let mut model = Model::build(scene)?;
    let x = strained(&model.net.x0, strain.unwrap_or((0.0, 0.0)));
    let mut f = vec![Vector3::zeros(); x.len()];
    model.forces(&x, &mut f);
    let energies: Vec<(String, f64)> = model
        .effects
        .iter()
        .map(|e| e.energy_column().to_string())
        .zip(model.energies(&x))
        .collect();
    let cut = |plane: usize| -> [f64; 3] {
        let c = model
            .cut_forces(&x, plane)
            .into_iter()
            .fold(Vector3::zeros(), |a, b| a + b);
        [c.x, c.y, c.z]
    };
    Ok(ForcesReport {
        total_zJ: energies.iter().map(|e| e.1).sum(),
        cut_force_x0_pN: cut(0),
        cut_force_y0_pN: cut(1),
        broken_bonds: model.broken_counts().map_or(0, |b| b.0),
        nodes: x.len(),
        energies,
        fibre: model.net.fibre.clone(),
        forces: f,
    })
}

/// `perinet generate`: the network alone and its counts.
#[derive(Debug, Clone)]
pub struct GenerateReport {
    pub network: Network,
    pub crossovers: usize,
    pub bonds: usize,
    pub crosslink_bonds: usize,
    pub bonded_crossovers: usize,
}

pub fn generate(scene: &LoadedScene) -> Result<GenerateReport> {
    let net = model::build_network(scene)?;
    let crossovers = model::find_crossovers(scene, &net).len();
    let topo = model::build_topology(scene, &net)?;
    Ok(GenerateReport {
        crossovers,
        bonds: topo.len(),
        crosslink_bonds: topo.crosslink_bonds(),
        bonded_crossovers: topo.bonded.len(),
        network: net,
    })
}

/// The network of a scene at its reference state as one VTK frame.
pub fn write_network_vtp(scene: &LoadedScene, net: Network, path: &std::path::Path) -> Result<()> {
    let model = Model::from_network(scene, net)?;
    let step = stable::choose(scene, &model)?;
    let sim = Simulation::new(model, step);
    crate::integrate::driver::write_frame(&sim, path)
}
