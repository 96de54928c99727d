//! The command line: argument parsing (clap) and the commands, each returning a Result that
//! `main` turns into an exit code.

use crate::error::{Error, Result};
use crate::integrate::driver::{self, RunOptions};
use crate::integrate::{with_threads, Simulation};
use crate::io::lammps::{self, DeckKind, ExportOptions};
use crate::io::{atomic, table};
use crate::model::Model;
use crate::scene::LoadedScene;
use clap::{Parser, Subcommand};
use nalgebra::Vector3;
use std::path::{Path, PathBuf};
use std::time::Instant;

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
    /// Run a scene: history.csv, summary.json and VTK frames in the output folder.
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
        scene: PathBuf,
        #[arg(long)]
        out: PathBuf,
    },
    /// Per-node forces at the reference state or at a uniform strain, without time stepping.
    Forces {
        scene: PathBuf,
        #[arg(long)]
        out: PathBuf,
        /// Uniform strain EXX,EYY applied about the origin.
        #[arg(long, value_parser = parse_strain)]
        strain: Option<(f64, f64)>,
    },
    /// Validate a scene and print its derived quantities without running it.
    Check { scene: PathBuf },
    /// Run one of the paper's studies (or all) and write its histories, figures, VTK frames
    /// and a page comparing the paper's finding with perinet's.
    Study {
        name: crate::studies::StudyName,
        /// Output folder (default: out/study-NAME).
        #[arg(long)]
        out: Option<PathBuf>,
        /// The reduced version (l = 80 nm, times scaled), as the tests run it.
        #[arg(long)]
        quick: bool,
        /// Worker threads per run (0: one per core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// For `all`: where to write the page that collects every study
        /// (default OUT/README.md).
        #[arg(long)]
        index: Option<PathBuf>,
        /// For `all`: run nothing, only collect the pages already written under OUT.
        #[arg(long)]
        collect: bool,
        /// Network seeds 1..=N of S3, S6 and the map (default 10, 5, 2; quick 3, 2, 1).
        #[arg(long)]
        seeds: Option<usize>,
        /// Half-widths l (nm) of S2's sweep, e.g. 100,150,200 (default 100,150,200,250).
        #[arg(long, value_delimiter = ',')]
        sizes: Option<Vec<f64>>,
    },
    /// Time the force kernels on a scene (default: the built-in S2 network).
    Bench {
        scene: Option<PathBuf>,
        /// Steps per repetition.
        #[arg(long, default_value_t = 200)]
        steps: u64,
        /// Repetitions; the median is reported.
        #[arg(long, default_value_t = 5)]
        repeat: usize,
        #[arg(long, default_value_t = 1)]
        threads: usize,
    },
    /// Export a scene to LAMMPS: data file, input deck and the equivalent perinet scene.
    ExportLammps {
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
        /// Effects to remove from the scene before exporting, e.g. `breakage,vdw`.
        #[arg(long, value_delimiter = ',', value_enum)]
        drop: Vec<DropArg>,
        /// Refuse breakage that needs more `fix bond/break` commands than this.
        #[arg(long, default_value_t = 4096)]
        max_break_types: usize,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DeckArg {
    Forces,
    Run,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DropArg {
    Vdw,
    Breakage,
    Contact,
    Crosslinks,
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
        } => {
            let ls = load(scene.as_deref())?;
            let s = driver::run(
                &ls,
                &RunOptions {
                    out: out.clone(),
                    threads,
                    quiet,
                    resume,
                },
            )?;
            println!(
                "{} steps of {:.4e} ns in {:.2} s ({:.0} steps/s, {:.1} ns per node-step, {} threads)",
                s.steps, s.dt_ns, s.wall_s, s.steps_per_s, s.ns_per_node_step, s.threads
            );
            println!(
                "peak F_x {:.2} pN at {:.2} ns, peak F_y {:.2} pN at {:.2} ns, work {:.4e} zJ, broken bonds {}",
                s.peak_force_x_pN, s.peak_force_x_time_ns, s.peak_force_y_pN, s.peak_force_y_time_ns, s.work_end_zJ, s.broken_bonds
            );
            println!(
                "wrote {}/history.csv, summary.json, run.pvd ({} VTK frames)",
                out.display(),
                s.vtk_frames
            );
            Ok(())
        }
        Command::Generate { scene, out } => generate(&scene, &out),
        Command::Forces { scene, out, strain } => forces(&scene, &out, strain),
        Command::Check { scene } => check(&scene),
        Command::Study {
            name,
            out,
            quick,
            threads,
            index,
            collect,
            seeds,
            sizes,
        } => {
            let out = out.unwrap_or_else(|| PathBuf::from(format!("out/study-{}", name.as_str())));
            let outcomes = crate::studies::run_study(
                name,
                &crate::studies::StudyOptions {
                    out: out.clone(),
                    quick,
                    threads,
                    index,
                    collect,
                    seeds,
                    sizes,
                    verbose: true,
                },
            )?;
            for o in outcomes {
                println!(
                    "{}: {} runs ({} reused), run time {}, wrote {}/{}/README.md",
                    o.study,
                    o.runs,
                    o.reused_runs,
                    crate::studies::human_time(o.run_wall_s),
                    out.display(),
                    if name == crate::studies::StudyName::All {
                        o.study.as_str()
                    } else {
                        "."
                    }
                );
            }
            Ok(())
        }
        Command::Bench {
            scene,
            steps,
            repeat,
            threads,
        } => {
            let ls = load(scene.as_deref())?;
            with_threads(threads, || bench(&ls, steps, repeat))?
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
            };
            export_lammps(&scene, &out, strain, &drop, opts)
        }
    }
}

fn export_lammps(
    scene: &Path,
    out: &Path,
    strain: Option<(f64, f64)>,
    drop: &[DropArg],
    mut opts: ExportOptions,
) -> Result<()> {
    let mut ls = LoadedScene::from_file(scene)?;
    let fx = &mut ls.scene.effects;
    for d in drop {
        match d {
            DropArg::Vdw => fx.vdw = None,
            DropArg::Breakage => fx.breakage = None,
            DropArg::Contact => fx.contact = None,
            DropArg::Crosslinks => fx.crosslinks = None,
        }
    }
    let (ls, warnings) = lammps::compatible_scene(&ls);
    let model = Model::build(&ls)?;
    if let Some((exx, eyy)) = strain {
        opts.positions = Some(
            model
                .net
                .x0
                .iter()
                .map(|p| Vector3::new(p.x * (1.0 + exx), p.y * (1.0 + eyy), p.z))
                .collect(),
        );
    }
    let mut e = lammps::export(&ls, &model, &opts)?;
    e.warnings.splice(0..0, warnings);
    e.write(out)?;
    for w in &e.warnings {
        eprintln!("warning: {w}");
    }
    let st = e.stats;
    println!(
        "{} atoms ({} types), {} bonds in {} bond types, {} fix bond/break",
        st.atoms, st.atom_types, st.bonds, st.bond_types, st.break_fixes
    );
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
    let ls = LoadedScene::from_file(scene)?;
    let net = crate::model::build_network(&ls)?;
    let crossovers = crate::model::find_crossovers(&ls, &net);
    let topo = crate::model::build_topology(&ls, &net);
    let ext = out.extension().and_then(|e| e.to_str()).unwrap_or("");
    match ext {
        "csv" => atomic::write(out, table::to_csv(&net).as_bytes())?,
        "vtp" => {
            let model = Model::from_network(&ls, net.clone())?;
            let sim = Simulation::new(model);
            driver::write_frame(&sim, out)?;
        }
        _ => {
            return Err(Error::Invalid {
                path: out.to_path_buf(),
                field: "--out".into(),
                value: format!("{:?}", out.display().to_string()),
                allowed: "a file ending in .vtp or .csv".into(),
            })
        }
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
        topo.len(),
        topo.len() - topo.crosslink_bonds(),
        topo.crosslink_bonds()
    );
    println!("crossovers: {}", crossovers.len());
    println!("bonded crossovers: {}", topo.bonded.len());
    println!("wrote {}", out.display());
    Ok(())
}

fn forces(scene: &Path, out: &Path, strain: Option<(f64, f64)>) -> Result<()> {
    let ls = LoadedScene::from_file(scene)?;
    let mut model = Model::build(&ls)?;
    let (exx, eyy) = strain.unwrap_or((0.0, 0.0));
    let x: Vec<Vector3<f64>> = model
        .net
        .x0
        .iter()
        .map(|p| Vector3::new(p.x * (1.0 + exx), p.y * (1.0 + eyy), p.z))
        .collect();
    let mut f = vec![Vector3::zeros(); x.len()];
    model.forces(&x, &mut f);
    let mut csv = String::from("node,fibre,fx_pN,fy_pN,fz_pN\n");
    for (i, fi) in f.iter().enumerate() {
        csv.push_str(&format!(
            "{},{},{:?},{:?},{:?}\n",
            i, model.net.fibre[i], fi.x, fi.y, fi.z
        ));
    }
    atomic::write(out, csv.as_bytes())?;
    let elastic = model.bonds.as_ref().map(|b| b.energy(&x));
    let vdw = model
        .vdw
        .as_ref()
        .map(|v| v.energy(&x, model.bonds.as_ref()));
    let cut = |plane: usize| -> [f64; 3] {
        let mut c = Vector3::zeros();
        if let Some(b) = &model.bonds {
            c += b.cut_force(&x, plane);
        }
        if let Some(v) = &model.vdw {
            c += v.cut_force(&x, model.bonds.as_ref(), plane);
        }
        [c.x, c.y, c.z]
    };
    let json = serde_json::json!({
        "elastic_zJ": elastic,
        "vdw_zJ": vdw,
        "total_zJ": elastic.unwrap_or(0.0) + vdw.unwrap_or(0.0),
        "cut_force_x0_pN": cut(0),
        "cut_force_y0_pN": cut(1),
        "broken_bonds": model.bonds.as_ref().map(|b| b.broken_counts().0),
        "nodes": x.len(),
    });
    println!("{}", serde_json::to_string_pretty(&json).expect("json"));
    Ok(())
}

fn check(scene: &Path) -> Result<()> {
    let ls = LoadedScene::from_file(scene)?;
    let model = Model::build(&ls)?;
    let d = &model.derived;
    println!("scene {} is valid", scene.display());
    println!("{}", serde_json::to_string_pretty(d).expect("json"));
    Ok(())
}

/// Median of a list of timings.
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn bench(ls: &LoadedScene, steps: u64, repeat: usize) -> Result<()> {
    let model = Model::build(ls)?;
    let n = model.net.nodes();
    let nb = model.bonds.as_ref().map_or(0, |b| b.len());
    println!(
        "scene {}: {} nodes, {} bonds, vdW {}, {} threads, {} steps x {} repetitions",
        ls.path.display(),
        n,
        nb,
        if model.vdw.is_some() { "on" } else { "off" },
        rayon::current_num_threads(),
        steps,
        repeat
    );
    let mut sim = Simulation::new(model);
    let (mut t_step, mut t_bond, mut t_vdw) = (Vec::new(), Vec::new(), Vec::new());
    let mut t_rebuild = Vec::new();
    let mut forces = vec![Vector3::zeros(); n];
    for _ in 0..repeat.max(1) {
        let t0 = Instant::now();
        for _ in 0..steps {
            sim.step().map_err(|e| {
                Error::Other(format!("bench run went non-finite at step {}", e.step))
            })?;
        }
        t_step.push(t0.elapsed().as_secs_f64() / steps as f64);
        let x = sim.state.x.clone();
        if let Some(b) = sim.model.bonds.as_mut() {
            let t0 = Instant::now();
            for _ in 0..steps {
                b.evaluate_into(&x, &mut forces);
            }
            t_bond.push(t0.elapsed().as_secs_f64() / steps as f64);
        }
        if let Some(v) = sim.model.vdw.as_mut() {
            let t0 = Instant::now();
            let before = v.rebuilds;
            while v.rebuilds < before + 3 {
                v.update_forced(&x, sim.model.bonds.as_ref());
            }
            t_rebuild.push(t0.elapsed().as_secs_f64() / 3.0);
        }
        if let Some(v) = sim.model.vdw.as_ref() {
            let t0 = Instant::now();
            for _ in 0..steps {
                v.add_forces(&x, sim.model.bonds.as_ref(), &mut forces);
            }
            t_vdw.push(t0.elapsed().as_secs_f64() / steps as f64);
        }
    }
    let per_node = |t: f64| t * 1e9 / n as f64;
    let step = median(t_step);
    println!(
        "full step:        {:9.3} ms/step  {:7.2} ns per node-step",
        step * 1e3,
        per_node(step)
    );
    if !t_bond.is_empty() {
        let b = median(t_bond);
        println!(
            "bonds:            {:9.3} ms/step  {:7.2} ns per node-step  {:5.2} ns per bond",
            b * 1e3,
            per_node(b),
            b * 1e9 / nb.max(1) as f64
        );
    }
    if !t_rebuild.is_empty() {
        let r = median(t_rebuild);
        println!("vdW list rebuild: {:9.3} ms each", r * 1e3);
    }
    if !t_vdw.is_empty() {
        let v = median(t_vdw);
        let pairs = sim.model.vdw.as_ref().map_or(0, |v| v.list_len());
        println!("vdW forces:       {:9.3} ms/step  {:7.2} ns per node-step  ({} listed pairs, both directions)", v * 1e3, per_node(v), pairs);
    }
    Ok(())
}
