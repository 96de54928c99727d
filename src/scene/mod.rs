//! Scene files: the serde schema, loading with clear errors, range validation and the
//! built-in scenes. Each section's type lives with its owner (network, material, effects,
//! loading); the names are re-exported here so that a scene reads as one schema.

mod schema;
mod validate;
pub(crate) use validate::{check_horizon, network_field};

pub use crate::effects::bending::Bending;
pub use crate::effects::bonds::BondsSection;
pub use crate::effects::breakage::Breakage;
pub use crate::effects::contact::Contact;
pub use crate::effects::crosslinks::{Crosslinks, DrawPer, NegativeDraw};
pub use crate::effects::vdw::{BondedPairs, VdwSection};
pub use crate::effects::Sections as Effects;
pub use crate::integrate::relax::{Relax, RelaxHold, RelaxMethod};
pub use crate::loading::{GripConstraint, InitialVelocity, LoadMode, Loading};
pub use crate::material::{Influence, Material, Micromodulus};
pub use crate::network::generate::{Family, Generate};
pub use crate::network::lammps_data::LammpsData;
pub use crate::network::source::NetworkSource;
pub use crate::network::straight::{Straight, StraightFibre};
pub use crate::network::table::Table;
pub use schema::*;

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// The default scene of `perinet run` with no argument: the paper's biaxial RVE run (S2).
pub const DEFAULT_SCENE: &str = include_str!("../../scenes/s2_biaxial_vdw.toml");
/// How the default scene is named in messages.
pub const DEFAULT_SCENE_NAME: &str = "<built-in scene scenes/s2_biaxial_vdw.toml>";

/// A validated scene and the file it came from (relative paths inside resolve against it).
#[derive(Debug, Clone)]
pub struct LoadedScene {
    pub scene: Scene,
    pub path: PathBuf,
}

impl std::ops::Deref for LoadedScene {
    type Target = Scene;
    fn deref(&self) -> &Scene {
        &self.scene
    }
}

impl LoadedScene {
    /// Reads, parses and validates a scene file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::from_str(&text, path)
    }

    /// Parses and validates scene text; `path` names it in errors and anchors relative paths.
    pub fn from_str(text: &str, path: &Path) -> Result<Self> {
        let scene: Scene = toml::from_str(text).map_err(|e| Error::Parse {
            path: path.to_path_buf(),
            message: format!("not a valid scene: {}", e.to_string().trim_end()),
        })?;
        validate::validate(&scene, path)?;
        Ok(LoadedScene {
            scene,
            path: path.to_path_buf(),
        })
    }

    /// The built-in default scene.
    pub fn default_scene() -> Self {
        Self::from_str(DEFAULT_SCENE, Path::new(DEFAULT_SCENE_NAME))
            .expect("the built-in scene is valid")
    }

    /// Resolves a path written in the scene relative to the scene file's folder.
    pub fn resolve(&self, rel: &str) -> PathBuf {
        let p = Path::new(rel);
        if p.is_absolute() {
            return p.to_path_buf();
        }
        match self.path.parent() {
            Some(dir) => dir.join(p),
            None => p.to_path_buf(),
        }
    }
}
