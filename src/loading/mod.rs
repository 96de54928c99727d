//! Loading (`[loading]`, paper §4.2): the boundary conditions, not forces. Nodes within
//! `grip_width` of a loaded face move with prescribed velocity ±v0 normal to that face (and,
//! with `clamped`, with their initial tangential velocity too). Prescribed components get zero
//! inverse mass in the integrator, so they keep their velocity exactly. The initial velocity
//! rises linearly from −v0 at the inner edge of one grip to +v0 at the inner edge of the
//! other, matching the grips so that no shock starts at their edges.

use crate::error::{Checker, Error, Result};
use crate::network::Network;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LoadMode {
    /// Grips at all four side faces.
    Biaxial,
    /// Grips at the faces normal to x only.
    Uniaxial,
    /// No grips.
    None,
}

impl LoadMode {
    /// Whether x and y are loaded.
    pub fn loaded(self) -> [bool; 2] {
        match self {
            LoadMode::Biaxial => [true, true],
            LoadMode::Uniaxial => [true, false],
            LoadMode::None => [false, false],
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GripConstraint {
    /// Only the velocity component normal to the gripped face is prescribed.
    Normal,
    /// All three components are prescribed (tangential ones as the initial profile).
    Clamped,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitialVelocity {
    /// Linear from −v0 at one grip to +v0 at the other, in each loaded direction.
    Linear,
    /// At rest (grips still move).
    Zero,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Loading {
    #[serde(default = "d_load_mode")]
    pub mode: LoadMode,
    /// Nodes within this distance (nm) of a loaded face belong to its grip.
    #[serde(default = "d_grip_width")]
    pub grip_width: f64,
    /// Grip speed v0 (nm/ns) of each face.
    #[serde(default = "d_one")]
    pub velocity: f64,
    #[serde(default = "d_initial_velocity")]
    pub initial_velocity: InitialVelocity,
    #[serde(default = "d_grip_constraint")]
    pub constraint: GripConstraint,
}

fn d_load_mode() -> LoadMode {
    LoadMode::None
}
fn d_grip_width() -> f64 {
    30.0
}
fn d_one() -> f64 {
    1.0
}
fn d_initial_velocity() -> InitialVelocity {
    InitialVelocity::Linear
}
fn d_grip_constraint() -> GripConstraint {
    GripConstraint::Normal
}

impl Default for Loading {
    fn default() -> Self {
        toml::from_str("").expect("defaults deserialize")
    }
}

impl Loading {
    pub fn validate(&self, c: &Checker) -> Result<()> {
        c.positive("loading.grip_width", self.grip_width)?;
        c.non_negative("loading.velocity", self.velocity)
    }
}

pub struct Grips {
    /// Gripped nodes and, per node, which components are prescribed (1) or free (0).
    pub nodes: Vec<u32>,
    pub mask: Vec<Vector3<f64>>,
    /// Grip speed v0 (nm/ns).
    pub speed: f64,
    /// Loaded directions (x, y).
    pub loaded: [bool; 2],
    /// Length between the grips' inner edges along x and along y (nm): the strain of each
    /// direction is 2 v0 t / its own length.
    pub effective_length: [f64; 2],
}

/// Grips, initial velocities and the per-component free mask (1 free, 0 prescribed).
pub struct LoadSetup {
    pub grips: Option<Grips>,
    pub velocity: Vec<Vector3<f64>>,
    pub free: Vec<Vector3<f64>>,
}

/// The grips, initial velocities and free mask of `net` under `load`.
pub fn setup(net: &Network, load: &Loading) -> LoadSetup {
    let n = net.nodes();
    let loaded = load.mode.loaded();
    let [lo, hi] = net.bounds;
    let w = load.grip_width;
    let v0 = load.velocity;
    let mut velocity = vec![Vector3::zeros(); n];
    if load.initial_velocity == InitialVelocity::Linear {
        for (p, v) in net.x0.iter().zip(velocity.iter_mut()) {
            for k in 0..2 {
                if loaded[k] {
                    let c = 0.5 * (lo[k] + hi[k]);
                    let inner = (0.5 * (hi[k] - lo[k]) - w).max(f64::MIN_POSITIVE);
                    v[k] = v0 * ((p[k] - c) / inner).clamp(-1.0, 1.0);
                }
            }
        }
    }
    let mut free = vec![Vector3::repeat(1.0); n];
    if !loaded[0] {
        return LoadSetup {
            grips: None,
            velocity,
            free,
        };
    }
    let mut nodes = Vec::new();
    let mut mask = Vec::new();
    for (i, p) in net.x0.iter().enumerate() {
        let mut m = Vector3::zeros();
        for k in 0..2 {
            if !loaded[k] {
                continue;
            }
            if p[k] <= lo[k] + w {
                m[k] = 1.0;
                velocity[i][k] = -v0;
            } else if p[k] >= hi[k] - w {
                m[k] = 1.0;
                velocity[i][k] = v0;
            }
        }
        if m != Vector3::zeros() {
            if load.constraint == GripConstraint::Clamped {
                m = Vector3::repeat(1.0);
            }
            nodes.push(i as u32);
            mask.push(m);
            free[i] = Vector3::repeat(1.0) - m;
        }
    }
    LoadSetup {
        grips: Some(Grips {
            nodes,
            mask,
            speed: v0,
            loaded,
            effective_length: [0, 1].map(|k| (hi[k] - lo[k]) - 2.0 * w),
        }),
        velocity,
        free,
    }
}

impl Grips {
    /// Power the grips put in (zJ/ns): the force they apply, minus the internal force on the
    /// prescribed components, times the prescribed velocity.
    pub fn power(&self, v: &[Vector3<f64>], f: &[Vector3<f64>]) -> f64 {
        self.nodes
            .iter()
            .zip(&self.mask)
            .map(|(&i, m)| -(f[i as usize].component_mul(m)).dot(&v[i as usize]))
            .sum()
    }

    /// Nominal strain along x, 2 v0 t / L_x (the `strain` column).
    pub fn strain(&self, t: f64) -> f64 {
        self.strain_along(0, t)
    }

    /// Nominal strain along x (k = 0) or y (k = 1): 2 v0 t over that direction's own length
    /// between the grips; None when the direction is not loaded.
    pub fn strain_in(&self, k: usize, t: f64) -> Option<f64> {
        self.loaded[k].then(|| self.strain_along(k, t))
    }

    fn strain_along(&self, k: usize, t: f64) -> f64 {
        2.0 * self.speed * t / self.effective_length[k]
    }

    /// Fraction of the nodes of a network of `nodes` nodes that the grips hold.
    pub fn gripped_fraction(&self, nodes: usize) -> f64 {
        self.nodes.len() as f64 / nodes.max(1) as f64
    }
}

/// Grips that meet: in a loaded direction the network must be longer than its two grips,
/// or nothing is left between them to stretch (and the strain divides by zero).
pub fn check(net: &Network, load: &Loading, scene: &std::path::Path) -> Result<()> {
    let loaded = load.mode.loaded();
    let [lo, hi] = net.bounds;
    for k in 0..2 {
        let extent = hi[k] - lo[k];
        if loaded[k] && extent - 2.0 * load.grip_width <= 0.0 {
            return Err(Error::Invalid {
                path: scene.to_path_buf(),
                field: "loading.grip_width".into(),
                value: load.grip_width.to_string(),
                allowed: format!(
                    "less than half the network's extent along {} ({extent} nm, so < {} nm):                      the two grips would meet and leave nothing between them to stretch",
                    ["x", "y"][k],
                    0.5 * extent
                ),
            });
        }
    }
    Ok(())
}
