//! The command line: argument parsing (clap) and the commands, each returning a Result that
//! `main` turns into an exit code.

use crate::error::{Error, Result};
use crate::integrate::driver::{self, RunOptions};
use crate::integrate::with_threads;
use crate::io::lammps::{self, DeckKind, ExportOptions};
use crate::io::{atomic, table};
use crate::model::Model;
use crate::report::{self, CheckOptions};
use crate::scene::LoadedScene;
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};

#[derive(Debug, Parser)]
#[command(
    name = "perinet",
    version,
    about = "Peridynamics of nanofibre networks with van der Waals forces"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scene: history.csv, summary.json and VTK frames in the output folder. A run
    /// that fails its own checks (energy balance, step bound) keeps them and exits with 3.
    Run {
        /// Scene file (TOML); without one, the built-in paper run S2 (biaxial RVE with vdW).
        scene: Option<PathBuf>,
        /// Output folder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Worker threads (0: one per core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Continue from OUT/checkpoint.bin if present (see `output.checkpoint_every`).
        #[arg(long)]
        resume: bool,
    },
    /// Generate the network alone and write it as .vtp or as a node-table .csv.
    Generate {
        /// Scene file (TOML) whose `[network.*]` section is generated.
        scene: PathBuf,
        /// File to write: `.vtp` (VTK PolyData) or `.csv` (a node table `fibre,x,y,z`).
        #[arg(long)]
        out: PathBuf,
    },
    /// Per-node forces at the reference state or at a uniform strain, without time stepping.
    Forces {
        /// Scene file (TOML).
        scene: PathBuf,
        /// CSV file of per-node forces to write (`node,fibre,fx_pN,fy_pN,fz_pN`).
        #[arg(long)]
        out: PathBuf,
        /// Uniform strain EXX,EYY applied about the origin.
        #[arg(long, value_parser = parse_strain)]
        strain: Option<(f64, f64)>,
    },
    /// The pre-flight of a scene: validate it, print what follows from it and the state the
    /// run starts from, time a few steps for an estimate of the wall time, and warn about
    /// anything that looks wrong (JSON on stdout, warnings on stderr).
    Check {
        /// Scene file (TOML); without one, the built-in paper run S2 (as `run` takes).
        scene: Option<PathBuf>,
        /// Steps to time and to watch for bonds breaking at the start (0: none).
        #[arg(long, default_value_t = CheckOptions::default().probe_steps)]
        probe_steps: u64,
        /// Worker threads (0: one per core), as for `run`.
        #[arg(long, default_value_t = 0)]
        threads: usize,
    },
    /// Run one of the paper's studies (s1 … s6, map, all) or the accuracy study: pages,
    /// figures and runs. The studies are their own program, `perinet-study`, which this runs
    /// with the same arguments (`perinet study --help` lists them).
    #[command(disable_help_flag = true)]
    Study {
        /// The study and its options, passed to `perinet-study` unchanged.
        #[arg(trailing_var_arg = true, allow_hyphen_values = true, num_args = 0..)]
        args: Vec<std::ffi::OsString>,
    },
    /// Time the force kernels on a scene (default: the built-in S2 network).
    Bench {
        /// Scene file (TOML); without one, the built-in paper run S2.
        scene: Option<PathBuf>,
        /// Steps per repetition.
        #[arg(long, default_value_t = 200)]
        steps: u64,
        /// Repetitions; the median is reported.
        #[arg(long, default_value_t = 5)]
        repeat: usize,
        /// Worker threads.
        #[arg(long, default_value_t = 1)]
        threads: usize,
        /// Time a whole run instead (to its end, `--repeat` times, in a scratch folder): the
        /// medians of its wall time and of each phase of its time breakdown.
        #[arg(long)]
        run: bool,
    },
    /// Export a scene to LAMMPS: data file, input deck and the equivalent perinet scene.
    ExportLammps {
        /// Scene file (TOML) to export.
        scene: PathBuf,
        /// Output folder (created): data.perinet, in.forces or in.run, scene.toml.
        #[arg(long)]
        out: PathBuf,
        /// `forces`: zero steps, per-atom forces and energies; `run`: the full scene.
        #[arg(long, value_enum, default_value_t = DeckArg::Forces)]
        deck: DeckArg,
        /// Uniform strain EXX,EYY about the origin applied to the written positions.
        #[arg(long, value_parser = parse_strain)]
        strain: Option<(f64, f64)>,
        /// Run deck: steps (default: the scene's duration / dt).
        #[arg(long)]
        steps: Option<u64>,
        /// Run deck: trajectory dump interval in steps (default: the history interval).
        #[arg(long)]
        dump_every: Option<u64>,
        /// Run deck: history interval in steps (default: the history interval).
        #[arg(long)]
        thermo_every: Option<u64>,
        /// Run deck: dump the surviving bonds with every trajectory frame.
        #[arg(long)]
        dump_bonds: bool,
        /// Effect sections to remove from the scene before exporting, e.g. `breakage,vdw`.
        #[arg(long, value_delimiter = ',', value_parser = parse_section)]
        drop: Vec<String>,
        /// Refuse breakage that needs more `fix bond/break` commands than this.
        #[arg(long, default_value_t = 4096)]
        max_break_types: usize,
        /// Bin the bond coefficients (K, r0, critical strain) into types at this relative
        /// tolerance, e.g. 1e-3, so that breakage needs fewer `fix bond/break` commands; prints
        /// the number of types and the force and energy error the binning causes.
        #[arg(long)]
        bin_tolerance: Option<f64>,
        /// Points of each bond table (contact branch, `bond_style table`).
        #[arg(long, default_value_t = lammps::BOND_TABLE_POINTS)]
        bond_table_points: usize,
        /// Points of the vdW pair table (capped LJ core, `pair_style table`).
        #[arg(long, default_value_t = lammps::PAIR_TABLE_POINTS)]
        pair_table_points: usize,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DeckArg {
    Forces,
    Run,
}

/// An `[effects.NAME]` section name.
fn parse_section(s: &str) -> std::result::Result<String, String> {
    let names = crate::effects::Sections::NAMES;
    if names.contains(&s) {
        Ok(s.to_string())
    } else {
        Err(format!(
            "`{s}` is not an effect; one of {}",
            names.join(", ")
        ))
    }
}

fn parse_strain(s: &str) -> std::result::Result<(f64, f64), String> {
    let parts: Vec<&str> = s.split(',').collect();
    let bad = || format!("`{s}`: expected EXX,EYY, two finite numbers, e.g. 0.01,0");
    if parts.len() != 2 {
        return Err(bad());
    }
    let a: f64 = parts[0].trim().parse().map_err(|_| bad())?;
    let b: f64 = parts[1].trim().parse().map_err(|_| bad())?;
    if !(a.is_finite() && b.is_finite()) {
        return Err(bad());
    }
    Ok((a, b))
}

fn load(scene: Option<&Path>) -> Result<LoadedScene> {
    match scene {
        Some(p) => LoadedScene::from_file(p),
        None => Ok(LoadedScene::default_scene()),
    }
}

pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Run {
            scene,
            out,
            threads,
            quiet,
            resume,
        } => run_scene(
            scene.as_deref(),
            RunOptions {
                out,
                threads,
                quiet,
                resume,
            },
        ),
        Command::Generate { scene, out } => generate(&scene, &out),
        Command::Forces { scene, out, strain } => forces(&scene, &out, strain),
        Command::Check {
            scene,
            probe_steps,
            threads,
        } => {
            let loaded = load(scene.as_deref())?;
            with_threads(threads, || check(&loaded, CheckOptions { probe_steps }))?
        }
        Command::Study { args } => study(&args),
        Command::Bench {
            scene,
            steps,
            repeat,
            threads,
            run,
        } => {
            let loaded = load(scene.as_deref())?;
            if run {
                with_threads(threads, || bench_run(&loaded, repeat))?
            } else {
                with_threads(threads, || bench(&loaded, steps, repeat))?
            }
        }
        Command::ExportLammps {
            scene,
            out,
            deck,
            strain,
            steps,
            dump_every,
            thermo_every,
            dump_bonds,
            drop,
            max_break_types,
            bin_tolerance,
            bond_table_points,
            pair_table_points,
        } => {
            let opts = ExportOptions {
                deck: match deck {
                    DeckArg::Forces => DeckKind::Forces,
                    DeckArg::Run => DeckKind::Run,
                },
                positions: None,
                steps,
                dump_every,
                thermo_every,
                dump_bonds,
                max_break_types,
                bin_tolerance,
                bond_table_points,
                pair_table_points,
            };
            export_lammps(&scene, &out, strain, &drop, opts)
        }
    }
}

fn run_scene(scene: Option<&Path>, opts: RunOptions) -> Result<()> {
    let loaded = load(scene)?;
    let s = driver::run(&loaded, &opts)?;
    println!(
        "{} steps of {:.4e} ns in {:.2} s ({:.0} steps/s, {:.1} ns per node-step, {} threads)",
        s.steps, s.dt_ns, s.wall_s, s.steps_per_s, s.ns_per_node_step, s.threads
    );
    println!(
        "peak F_x {:.2} pN at {:.2} ns, peak F_y {:.2} pN at {:.2} ns (±{} ns average), work {:.4e} zJ, broken bonds {}",
        s.peak_force_x_pN,
        s.peak_force_x_time_ns,
        s.peak_force_y_pN,
        s.peak_force_y_time_ns,
        s.peak_smoothing_ns,
        s.work_end_zJ,
        s.broken_bonds
    );
    let c = &s.checks;
    let residual = c.residual_over_grip_work.map_or_else(String::new, |r| {
        format!(": energy residual {:.3} % of the grip work", 100.0 * r)
    });
    if c.valid {
        println!("checks passed{residual}");
    } else {
        println!("checks FAILED: {}", c.failed.join("; "));
    }
    let files: Vec<String> = s
        .outputs
        .iter()
        .filter(|f| f.as_str() != "vtk/")
        .map(|f| match f.as_str() {
            "run.pvd" => format!("run.pvd ({} VTK frames)", s.vtk_frames),
            _ => f.clone(),
        })
        .collect();
    println!("wrote {}/{}", opts.out.display(), files.join(", "));
    if c.valid {
        Ok(())
    } else {
        Err(Error::ChecksFailed {
            failed: c.failed.join("; "),
            out: opts.out.clone(),
        })
    }
}

/// `perinet study ARGS`. The studies are a crate on top of the engine (`studies/`,
/// `perinet-studies`), so the engine cannot call them; it runs their binary `perinet-study`
/// from the folder of this executable, with the same arguments and exit status. Under cargo
/// (`cargo run -- study …`, which sets `CARGO`) it is built first with the profile of this
/// executable, so it is there and as current as perinet (cargo rebuilds only what changed);
/// otherwise a missing one is an error that says how to build it.
fn study(args: &[std::ffi::OsString]) -> Result<()> {
    let exe = std::env::current_exe()
        .map_err(|e| Error::Other(format!("cannot locate the running perinet: {e}")))?;
    let dir = exe.parent().unwrap_or(Path::new("."));
    let bin = dir.join(format!("perinet-study{}", std::env::consts::EXE_SUFFIX));
    match std::env::var_os("CARGO") {
        Some(cargo) => build_study(Path::new(&cargo), dir, bin.exists())?,
        None if !bin.exists() => {
            return Err(Error::Other(format!(
                "`perinet study` runs `perinet-study`, which is not beside {}; build it \
                     with `cargo build --release` in the perinet workspace (it builds perinet \
                     and perinet-study), or `cargo build --release -p perinet-studies`, or \
                     install it with `cargo install --path studies`",
                exe.display()
            )))
        }
        None => {}
    }
    let status = std::process::Command::new(&bin)
        .args(args)
        .status()
        .map_err(|e| Error::io(&bin, e))?;
    if !status.success() {
        // perinet-study has printed its own error; pass its exit status on unchanged.
        std::process::exit(status.code().unwrap_or(1));
    }
    Ok(())
}

/// Builds `perinet-study` into `dir` (`TARGET/PROFILE`) with `cargo`, in the profile whose
/// folder `dir` is: `debug` is the dev profile, `release` `--release`, any other its name.
fn build_study(cargo: &Path, dir: &Path, exists: bool) -> Result<()> {
    let mut cmd = std::process::Command::new(cargo);
    cmd.arg("build");
    match dir.file_name().and_then(|n| n.to_str()) {
        Some("debug") => {}
        Some("release") => {
            cmd.arg("--release");
        }
        Some(profile) => {
            cmd.args(["--profile", profile]);
        }
        None => {}
    }
    cmd.args(["-p", "perinet-studies", "--bin", "perinet-study"]);
    if let Some(target) = dir.parent() {
        cmd.arg("--target-dir").arg(target);
    }
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml");
    if manifest.exists() {
        cmd.arg("--manifest-path").arg(&manifest);
    }
    if !exists {
        eprintln!("perinet-study is not built yet; building it: {cmd:?}");
    }
    let status = cmd.status().map_err(|e| Error::io(cargo, e))?;
    if !status.success() {
        return Err(Error::Other(format!(
            "building perinet-study failed ({status}): {cmd:?}"
        )));
    }
    Ok(())
}

fn export_lammps(
    scene: &Path,
    out: &Path,
    strain: Option<(f64, f64)>,
    drop: &[String],
    mut opts: ExportOptions,
) -> Result<()> {
    let mut loaded = LoadedScene::from_file(scene)?;
    for d in drop {
        loaded.scene.effects.drop_section(d);
    }
    let (loaded, warnings) = lammps::compatible_scene(&loaded);
    let model = Model::build(&loaded)?;
    if let Some(strain) = strain {
        opts.positions = Some(report::strained(&model.net.x0, strain));
    }
    let mut e = lammps::export(&loaded, &model, &opts)?;
    e.warnings.splice(0..0, warnings);
    e.write(out)?;
    for w in &e.warnings {
        eprintln!("warning: {w}");
    }
    for n in &e.notes {
        println!("note: {n}");
    }
    let st = &e.stats;
    let parts: String = st
        .parts
        .iter()
        .map(|(what, n)| format!(", {n} {what}"))
        .collect();
    println!("{} atoms ({} types){parts}", st.atoms, st.atom_types);
    println!(
        "wrote {dir}/{}, {dir}/{}, {dir}/{}; run it with: cd {dir} && lmp -in {}",
        lammps::DATA_FILE,
        e.deck_name,
        lammps::SCENE_FILE,
        e.deck_name,
        dir = out.display()
    );
    Ok(())
}

fn generate(scene: &Path, out: &Path) -> Result<()> {
    let loaded = LoadedScene::from_file(scene)?;
    let ext = out.extension().and_then(|e| e.to_str()).unwrap_or("");
    if !matches!(ext, "csv" | "vtp") {
        return Err(Error::Invalid {
            path: out.to_path_buf(),
            field: "--out".into(),
            value: format!("{:?}", out.display().to_string()),
            allowed: "a file ending in .vtp or .csv".into(),
        });
    }
    let r = report::generate(&loaded)?;
    let net = &r.network;
    if ext == "csv" {
        atomic::write(out, table::to_csv(net).as_bytes())?;
    } else {
        report::write_network_vtp(&loaded, net.clone(), out)?;
    }
    println!(
        "fibres: {} (grown {}, kept after the cut {})",
        net.fibres(),
        net.stats.grown,
        net.stats.kept
    );
    println!("nodes: {}", net.nodes());
    println!(
        "bonds: {} ({} along fibres, {} crosslink)",
        r.bonds,
        r.bonds - r.crosslink_bonds,
        r.crosslink_bonds
    );
    println!("crossovers: {}", r.crossovers);
    println!("bonded crossovers: {}", r.bonded_crossovers);
    println!("wrote {}", out.display());
    Ok(())
}

fn forces(scene: &Path, out: &Path, strain: Option<(f64, f64)>) -> Result<()> {
    let loaded = LoadedScene::from_file(scene)?;
    let r = report::forces(&loaded, strain)?;
    atomic::write(out, r.csv().as_bytes())?;
    println!("{}", serde_json::to_string_pretty(&r.json()).expect("json"));
    Ok(())
}

fn check(loaded: &LoadedScene, opts: CheckOptions) -> Result<()> {
    let r = report::check(loaded, &opts)?;
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    println!("scene {} is valid", loaded.path.display());
    println!("{}", serde_json::to_string_pretty(&r).expect("json"));
    Ok(())
}

fn bench_run(loaded: &LoadedScene, repeat: usize) -> Result<()> {
    let r = report::bench_run(loaded, repeat)?;
    println!(
        "scene {}: {} nodes, {} threads, whole run ({} steps, {} ns) x {} repetitions{}",
        loaded.path.display(),
        r.nodes,
        r.threads,
        r.steps,
        r.simulated_ns,
        r.repeat,
        if r.valid {
            ""
        } else {
            " (a run FAILED its checks)"
        }
    );
    println!(
        "run:              {:9.3} s   {:7.2} ns per node-step",
        r.wall_s,
        r.wall_s * 1e9 / (r.steps.max(1) as f64 * r.nodes.max(1) as f64)
    );
    for (name, t) in &r.phases {
        println!(
            "{:<17} {:9.3} s   {:5.1} %",
            format!("{name}:"),
            t,
            100.0 * t / r.wall_s
        );
    }
    Ok(())
}

fn bench(loaded: &LoadedScene, steps: u64, repeat: usize) -> Result<()> {
    let r = report::bench(loaded, steps, repeat)?;
    println!(
        "scene {}: {} nodes, {} bonds, effects {}, {} threads, {} steps x {} repetitions",
        loaded.path.display(),
        r.nodes,
        r.bonds,
        r.effects.join(", "),
        r.threads,
        r.steps,
        r.repeat
    );
    let per_node = |t: f64| t * 1e9 / r.nodes.max(1) as f64;
    println!(
        "full step:        {:9.3} ms/step  {:7.2} ns per node-step",
        r.step_s * 1e3,
        per_node(r.step_s)
    );
    for t in &r.timings {
        println!(
            "{:<17} {:9.3} ms/step  {:7.2} ns per node-step",
            format!("{} forces:", t.name),
            t.forces_s * 1e3,
            per_node(t.forces_s)
        );
        if let Some(rb) = t.rebuild_s {
            println!(
                "{:<17} {:9.3} ms each",
                format!("{} rebuild:", t.name),
                rb * 1e3
            );
        }
    }
    for (name, v) in &r.counters {
        println!("{name}: {v}");
    }
    Ok(())
}
