//! Every call the Python package makes into the perinet engine, and nothing else: plain Rust
//! in, plain Rust out, no PyO3. When the engine's API changes, this is the one file to adapt;
//! `lib.rs` only converts these types to Python.

use perinet::integrate::driver::{self, RunOptions};
use perinet::model::Model;
use perinet::scene::LoadedScene;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

pub use perinet::Error;
pub type Result<T> = std::result::Result<T, Error>;

/// Which Python exception an engine error becomes.
pub enum ErrorKind {
    /// The scene (its file, a field, its network, its time step): `perinet.SceneError`.
    Scene,
    /// The run was stopped by the caller (Ctrl-C, a raising callback).
    Stopped,
    /// Anything else that went wrong while running or writing: `perinet.RunError`.
    Run,
}

pub fn error_kind(e: &Error) -> ErrorKind {
    match e {
        Error::Parse { .. }
        | Error::Invalid { .. }
        | Error::Line { .. }
        | Error::UnstableStep { .. }
        | Error::Network(_) => ErrorKind::Scene,
        Error::Stopped { .. } => ErrorKind::Stopped,
        _ => ErrorKind::Run,
    }
}

/// The message `perinet` prints after `error: `, with the cause chain as the CLI prints it.
pub fn message(e: &Error) -> String {
    let mut msg = e.to_string();
    let mut src = std::error::Error::source(e);
    while let Some(s) = src {
        msg.push_str(&format!("\n  caused by: {s}"));
        src = s.source();
    }
    msg
}

/// A validated scene.
#[derive(Clone)]
pub struct Scene(LoadedScene);

pub fn load_file(path: &Path) -> Result<Scene> {
    LoadedScene::from_file(path).map(Scene)
}

/// `name` stands for the file in messages and anchors relative paths inside the scene.
pub fn load_str(text: &str, name: &Path) -> Result<Scene> {
    LoadedScene::from_str(text, name).map(Scene)
}

/// The built-in default scene of `perinet run` (S2) and its text.
pub fn default_scene() -> Scene {
    Scene(LoadedScene::default_scene())
}

pub fn default_scene_text() -> &'static str {
    perinet::scene::DEFAULT_SCENE
}

impl Scene {
    pub fn path(&self) -> String {
        self.0.path.display().to_string()
    }
    pub fn title(&self) -> String {
        self.0.scene.title.clone()
    }
    /// The scene as JSON (every field, defaults filled in).
    pub fn to_json(&self) -> String {
        serde_json::to_string(&self.0.scene).expect("a scene serialises")
    }
}

/// What `perinet check` prints: the pre-flight report, as JSON.
pub fn check(scene: &Scene) -> Result<String> {
    let opts = perinet::report::CheckOptions::default();
    let report = perinet::report::check(&scene.0, &opts)?;
    Ok(serde_json::to_string(&report).expect("the check report serialises"))
}

/// A history row as the progress callback sees it.
#[allow(non_snake_case)]
pub struct Progress {
    pub step: u64,
    pub steps: u64,
    pub time_ns: f64,
    pub strain: f64,
    pub force_x_pN: f64,
    pub force_y_pN: f64,
    pub broken_bonds: usize,
}

/// A history column: integers (counts, steps) or floats.
pub enum Column {
    Int(Vec<i64>),
    Float(Vec<f64>),
}

/// One VTK frame of a run, arrays flattened node by node (x, y, z).
pub struct Frame {
    pub time: f64,
    pub step: u64,
    pub positions: Vec<f64>,
    pub velocities: Vec<f64>,
    pub damage: Vec<f64>,
}

/// What a run leaves in its folder, read back.
pub struct RunOutput {
    pub summary_json: String,
    pub history: Vec<(String, Column)>,
    pub frames: Vec<Frame>,
}

/// Runs a scene into `out`, calling `on_row` at every history row; `Break(reason)` stops the
/// run there (the engine then returns `Error::Stopped`, having written what it has).
pub fn run(
    scene: &Scene,
    out: &Path,
    threads: usize,
    on_row: &mut (dyn FnMut(Progress) -> ControlFlow<String> + Send),
) -> Result<()> {
    let opts = RunOptions {
        out: out.to_path_buf(),
        threads,
        quiet: true,
        resume: false,
    };
    driver::run_controlled(&scene.0, &opts, &mut |sim| {
        let cut = sim.cut.normal();
        on_row(Progress {
            step: sim.state.step,
            steps: sim.time_step.steps,
            time_ns: sim.state.t,
            strain: sim.strain(),
            force_x_pN: cut[0],
            force_y_pN: cut[1],
            broken_bonds: sim.model.broken_counts().map_or(0, |b| b.0),
        })
    })
    .map(|_| ())
}

/// Reads `history.csv`, `summary.json` and the VTK frames of a run folder.
pub fn read_outputs(out: &Path) -> Result<RunOutput> {
    let read = |name: &str| {
        let p = out.join(name);
        std::fs::read_to_string(&p).map_err(|e| Error::io(p, e))
    };
    let summary_json = read("summary.json")?;
    let history = parse_history(&read("history.csv")?, &out.join("history.csv"))?;
    let frames = match std::fs::metadata(out.join("run.pvd")) {
        Ok(_) => read_frames(out)?,
        Err(_) => Vec::new(),
    };
    Ok(RunOutput {
        summary_json,
        history,
        frames,
    })
}

/// Columns of `history.csv`. Floats are written with a `.`, an exponent or as inf/NaN, so a
/// column whose every value parses as an integer is a column of counts.
fn parse_history(text: &str, path: &Path) -> Result<Vec<(String, Column)>> {
    let mut lines = text.lines();
    let bad = |line: usize, message: String| Error::Line {
        path: path.to_path_buf(),
        line,
        message,
    };
    let header: Vec<&str> = lines
        .next()
        .ok_or_else(|| bad(1, "empty history".into()))?
        .split(',')
        .collect();
    let mut cells: Vec<Vec<&str>> = vec![Vec::new(); header.len()];
    for (n, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != header.len() {
            return Err(bad(
                n + 2,
                format!("{} fields, header has {}", f.len(), header.len()),
            ));
        }
        for (c, v) in cells.iter_mut().zip(f) {
            c.push(v);
        }
    }
    header
        .iter()
        .zip(cells)
        .map(|(name, vals)| {
            let ints: Option<Vec<i64>> = vals.iter().map(|v| v.parse().ok()).collect();
            let col = match ints {
                Some(i) => Column::Int(i),
                None => Column::Float(
                    vals.iter()
                        .map(|v| {
                            v.parse().map_err(|_| {
                                bad(0, format!("column {name}: `{v}` is not a number"))
                            })
                        })
                        .collect::<Result<_>>()?,
                ),
            };
            Ok((name.to_string(), col))
        })
        .collect()
}

/// The frames listed in `run.pvd`, in time order, with positions, velocities and damage.
fn read_frames(out: &Path) -> Result<Vec<Frame>> {
    use vtkio::model::{Attribute, DataSet, Piece};
    let pvd = out.join("run.pvd");
    let text = std::fs::read_to_string(&pvd).map_err(|e| Error::io(&pvd, e))?;
    let attr = |line: &str, key: &str| -> Option<String> {
        let k = format!("{key}=\"");
        let a = line.find(&k)? + k.len();
        let b = line[a..].find('"')? + a;
        Some(line[a..b].to_string())
    };
    let mut frames = Vec::new();
    for line in text.lines().filter(|l| l.contains("<DataSet")) {
        let bad = |what: String| Error::Parse {
            path: pvd.clone(),
            message: what,
        };
        let time: f64 = attr(line, "timestep")
            .and_then(|t| t.parse().ok())
            .ok_or_else(|| bad(format!("no timestep in `{}`", line.trim())))?;
        let file: PathBuf = out
            .join(attr(line, "file").ok_or_else(|| bad(format!("no file in `{}`", line.trim())))?);
        let step = file
            .file_stem()
            .and_then(|s| s.to_str())
            .and_then(|s| s.strip_prefix("frame_"))
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| bad(format!("{}: not a frame_NNNNNN.vtp", file.display())))?;
        let vbad = |what: &str| Error::Parse {
            path: file.clone(),
            message: what.to_string(),
        };
        let vtk = vtkio::Vtk::import(&file).map_err(|e| vbad(&format!("vtkio: {e}")))?;
        let DataSet::PolyData { pieces, .. } = vtk.data else {
            return Err(vbad("not PolyData"));
        };
        let Some(Piece::Inline(p)) = pieces.into_iter().next() else {
            return Err(vbad("no inline piece"));
        };
        let positions: Vec<f64> = p
            .points
            .cast_into()
            .ok_or_else(|| vbad("points are not numbers"))?;
        let array = |name: &str| -> Result<Vec<f64>> {
            p.data
                .point
                .iter()
                .find_map(|a| match a {
                    Attribute::DataArray(d) if d.name == name => d.data.clone().cast_into(),
                    _ => None,
                })
                .ok_or_else(|| vbad(&format!("no point array `{name}`")))
        };
        frames.push(Frame {
            time,
            step,
            velocities: array("velocity")?,
            damage: array("damage")?,
            positions,
        });
    }
    frames.sort_by(|a, b| a.time.total_cmp(&b.time));
    Ok(frames)
}

/// What `perinet forces` computes: per-node forces at a uniform strain about the origin, and
/// (as JSON) the energy of each effect and the cut-plane forces.
pub struct Forces {
    /// Node by node (fx, fy, fz), pN.
    pub forces: Vec<f64>,
    pub fibre: Vec<u32>,
    pub json: String,
}

pub fn forces(scene: &Scene, strain: (f64, f64)) -> Result<Forces> {
    let r = perinet::report::forces(&scene.0, Some(strain))?;
    Ok(Forces {
        forces: r.forces.iter().flat_map(|v| [v.x, v.y, v.z]).collect(),
        fibre: r.fibre.clone(),
        json: r.json().to_string(),
    })
}

/// What `perinet export-lammps` writes into `out`: the data file, a deck (`"forces"` or
/// `"run"`) and the equivalent scene; returns the sizes and warnings as JSON.
pub fn export_lammps(
    scene: &Scene,
    out: &Path,
    deck: &str,
    strain: Option<(f64, f64)>,
    drop: &[String],
) -> Result<String> {
    use perinet::io::lammps::{self, DeckKind, ExportOptions};
    let deck = match deck {
        "forces" => DeckKind::Forces,
        "run" => DeckKind::Run,
        other => {
            return Err(Error::Invalid {
                path: out.to_path_buf(),
                field: "deck".into(),
                value: format!("{other:?}"),
                allowed: "\"forces\" or \"run\"".into(),
            })
        }
    };
    let mut ls = scene.0.clone();
    for d in drop {
        if !ls.scene.effects.drop_section(d) {
            return Err(Error::Invalid {
                path: ls.path.clone(),
                field: "drop".into(),
                value: format!("{d:?}"),
                allowed: format!(
                    "any of {}",
                    perinet::effects::Sections::NAMES
                        .iter()
                        .map(|n| format!("\"{n}\""))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            });
        }
    }
    let (ls, mut warnings) = lammps::compatible_scene(&ls);
    let model = Model::build(&ls)?;
    let mut opts = ExportOptions {
        deck,
        ..ExportOptions::default()
    };
    if let Some(strain) = strain {
        opts.positions = Some(perinet::report::strained(&model.net.x0, strain));
    }
    let e = lammps::export(&ls, &model, &opts)?;
    e.write(out)?;
    warnings.extend(e.warnings.iter().cloned());
    let st = &e.stats;
    Ok(serde_json::json!({
        "atoms": st.atoms,
        "atom_types": st.atom_types,
        "bonds": st.stat("bonds"),
        "bond_types": st.stat("bond types"),
        "break_fixes": st.stat("fix bond/break"),
        "steps": st.steps,
        "data": out.join(lammps::DATA_FILE),
        "deck": out.join(e.deck_name),
        "scene": out.join(lammps::SCENE_FILE),
        "warnings": warnings,
        "notes": e.notes,
    })
    .to_string())
}
