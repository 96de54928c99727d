//! The paper's studies S1–S6 and the vdW-strength × crosslink-spread map, each one command:
//! `perinet study NAME [--out DIR] [--quick]`. A study builds its scene family from the base
//! scenes under `scenes/` ([`scenes`]), runs each member into its own folder ([`run`]),
//! measures what the paper measured, draws the figures ([`plot`]) and writes a page
//! (`DIR/README.md`) that sets the paper's finding beside perinet's numbers, plus
//! `results.json` (the numbers) and `timing.json` (how long it took).
//!
//! `--quick` is the reduced version used by the tests: a network cut to l = 80 nm instead of
//! 200 and every time scaled so that the same time means the same strain.

pub mod accuracy;
pub mod biaxial;
pub mod map;
pub mod plot;
pub mod run;
pub mod s1;
pub mod s5;
pub mod s6;
pub mod scenes;
pub mod snapshots;
pub mod stats;

use crate::error::{Error, Result};
use crate::io::atomic;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum StudyName {
    S1,
    S2,
    S3,
    S4,
    S5,
    S6,
    Map,
    /// Accuracy versus cost (issue 5); not part of `all`.
    Accuracy,
    All,
}

impl StudyName {
    pub fn as_str(self) -> &'static str {
        match self {
            StudyName::S1 => "s1",
            StudyName::S2 => "s2",
            StudyName::S3 => "s3",
            StudyName::S4 => "s4",
            StudyName::S5 => "s5",
            StudyName::S6 => "s6",
            StudyName::Map => "map",
            StudyName::Accuracy => "accuracy",
            StudyName::All => "all",
        }
    }
    /// The studies `all` runs, in order.
    pub const EACH: [StudyName; 7] = [
        StudyName::S1,
        StudyName::S2,
        StudyName::S3,
        StudyName::S4,
        StudyName::S5,
        StudyName::S6,
        StudyName::Map,
    ];
}

#[derive(Debug, Clone)]
pub struct StudyOptions {
    /// Output folder of the study (for `all`: the parent of one folder per study).
    pub out: PathBuf,
    pub quick: bool,
    /// Worker threads of each run (0: one per core).
    pub threads: usize,
    /// Where `all` writes the page that collects every study (default `out/README.md`).
    pub index: Option<PathBuf>,
    /// For `all`: run nothing, only collect the pages of the studies already in `out`.
    pub collect: bool,
    /// Number of network seeds of S3, S6 and the map (None: the study's default).
    pub seeds: Option<usize>,
    /// Half-widths l of S2's sweep (None: 100, 150, 200, 250; quick 50, 65, 80).
    pub sizes: Option<Vec<f64>>,
    pub verbose: bool,
}

/// What a study measured and how long it took.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Outcome {
    pub study: String,
    pub title: String,
    pub quick: bool,
    /// Wall time of the whole study as run now (s); small when its runs were reused.
    pub wall_s: f64,
    /// Sum of the wall times of its runs when they ran (s), from their summaries.
    pub run_wall_s: f64,
    pub runs: usize,
    pub reused_runs: usize,
    /// The study's numbers (also in `results.json`).
    pub results: serde_json::Value,
}

/// Shared state of one study while it runs.
pub struct Ctx {
    pub dir: PathBuf,
    pub quick: bool,
    /// Seeds 1..=n of the seeded studies, when given on the command line.
    pub seeds: Option<usize>,
    /// S2's sweep, when given on the command line.
    pub sizes: Option<Vec<f64>>,
    pub runner: run::Runner,
    pub run_wall_s: f64,
    pub runs: usize,
    pub reused: usize,
}

impl Ctx {
    /// Seeds 1..=n: n from the command line, else `quick` or `full` by mode.
    pub fn seed_list(&self, quick: usize, full: usize) -> Vec<u64> {
        let n = self
            .seeds
            .unwrap_or(if self.quick { quick } else { full })
            .max(1);
        (1..=n as u64).collect()
    }

    /// Runs one scene into `dir/sub`.
    pub fn run(&mut self, scene: &crate::scene::Scene, sub: &str) -> Result<run::RunResult> {
        let r = self.runner.run(scene, &self.dir.join(sub), sub)?;
        self.run_wall_s += r.wall_s;
        self.runs += 1;
        self.reused += r.reused as usize;
        Ok(r)
    }
}

/// Where a run's VTK frames are: its folder, or the folder of the run it was copied from.
pub fn frames_dir(run_dir: &Path) -> PathBuf {
    if run_dir.join("run.pvd").exists() {
        return run_dir.to_path_buf();
    }
    let note = std::fs::read_to_string(run_dir.join("reused_from.txt")).unwrap_or_default();
    match (note.find("ran in "), note.find("; its")) {
        (Some(a), Some(b)) if b > a + 7 => PathBuf::from(&note[a + 7..b]),
        _ => run_dir.to_path_buf(),
    }
}

/// Renders snapshot panels (label, run folder, time) into `stem.png` and returns the
/// markdown that shows it, or a note saying why there is none.
pub fn snapshot_figure(
    dir: &Path,
    panels: &[(String, &Path, f64)],
    cols: usize,
    title: &str,
    stem: &str,
) -> String {
    let mut frames = Vec::new();
    for (label, run, t) in panels {
        match snapshots::frames_at(&frames_dir(run), &[*t]) {
            Ok(mut f) if !f.is_empty() => {
                let f = f.remove(0);
                frames.push((format!("{label}, t = {:.1} ns", f.time), f));
            }
            Ok(_) => return format!("*(no VTK frame near {t} ns in {})*\n", run.display()),
            Err(e) => return format!("*(snapshots unavailable: {e})*\n"),
        }
    }
    let refs: Vec<(String, &snapshots::Frame)> =
        frames.iter().map(|(l, f)| (l.clone(), f)).collect();
    match snapshots::render(&refs, cols, title, dir, stem) {
        Ok(()) => format!(
            "![{title}]({stem}.png)\n\n*Top view of every node, coloured by damage (blue intact, red ≥ half of its bonds broken).*\n"
        ),
        Err(e) => format!("*(snapshots unavailable: {e})*\n"),
    }
}

/// A study's page and numbers, before the framework adds timing.
pub struct Report {
    pub title: String,
    pub page: String,
    pub results: serde_json::Value,
}

/// Runs one study (or all of them) and writes its outputs.
pub fn run_study(name: StudyName, opts: &StudyOptions) -> Result<Vec<Outcome>> {
    if name == StudyName::All {
        return run_all(opts);
    }
    let started = Instant::now();
    std::fs::create_dir_all(&opts.out).map_err(|e| Error::io(&opts.out, e))?;
    let mut ctx = Ctx {
        dir: opts.out.clone(),
        quick: opts.quick,
        seeds: opts.seeds,
        sizes: opts.sizes.clone(),
        runner: run::Runner {
            threads: opts.threads,
            verbose: opts.verbose,
            share_roots: opts
                .out
                .parent()
                .map(Path::to_path_buf)
                .into_iter()
                .collect(),
        },
        run_wall_s: 0.0,
        runs: 0,
        reused: 0,
    };
    if opts.verbose {
        eprintln!(
            "study {}{} into {}",
            name.as_str(),
            if opts.quick { " (quick)" } else { "" },
            opts.out.display()
        );
    }
    let report = match name {
        StudyName::S1 => s1::run(&mut ctx)?,
        StudyName::S2 => biaxial::s2(&mut ctx)?,
        StudyName::S3 => biaxial::s3(&mut ctx)?,
        StudyName::S4 => biaxial::s4(&mut ctx)?,
        StudyName::S5 => s5::run(&mut ctx)?,
        StudyName::S6 => s6::run(&mut ctx)?,
        StudyName::Map => map::run(&mut ctx)?,
        StudyName::Accuracy => accuracy::report(&mut ctx)?,
        StudyName::All => unreachable!("handled above"),
    };
    let wall = started.elapsed().as_secs_f64();
    let outcome = Outcome {
        study: name.as_str().into(),
        title: report.title.clone(),
        quick: opts.quick,
        wall_s: wall,
        run_wall_s: ctx.run_wall_s,
        runs: ctx.runs,
        reused_runs: ctx.reused,
        results: report.results.clone(),
    };
    let timing = format!(
        "\n---\nRuns: {} ({} reused from an earlier identical run); their wall time when they ran: {}; this command: {}. {} threads per run, on this machine (2 cores shared).\n",
        ctx.runs,
        ctx.reused,
        human_time(ctx.run_wall_s),
        human_time(wall),
        if opts.threads == 0 { "all".to_string() } else { opts.threads.to_string() },
    );
    let mode = if opts.quick {
        "\n*Reduced run (`--quick`): a smaller network or fewer cases, as described below; network runs cut to l = 80 nm (the map: 60 nm) with times scaled to the same strains.*\n"
    } else {
        ""
    };
    let page = format!("# {}\n{mode}\n{}{timing}", report.title, report.page);
    atomic::write(&opts.out.join("README.md"), page.as_bytes())?;
    let json = |v: &serde_json::Value| serde_json::to_string_pretty(v).expect("json");
    atomic::write(
        &opts.out.join("results.json"),
        json(&report.results).as_bytes(),
    )?;
    let t = serde_json::json!({
        "study": name.as_str(), "quick": opts.quick, "wall_s": wall,
        "run_wall_s": ctx.run_wall_s, "runs": ctx.runs, "reused_runs": ctx.reused,
    });
    atomic::write(&opts.out.join("timing.json"), json(&t).as_bytes())?;
    Ok(vec![outcome])
}

fn run_all(opts: &StudyOptions) -> Result<Vec<Outcome>> {
    let mut out = Vec::new();
    for s in StudyName::EACH {
        let dir = opts.out.join(s.as_str());
        if opts.collect {
            if let Some(o) = read_outcome(&dir, s.as_str())? {
                out.push(o);
            }
            continue;
        }
        let o = StudyOptions {
            out: dir,
            ..opts.clone()
        };
        out.extend(run_study(s, &o)?);
    }
    // Extra study folders (e.g. a reduced S3 with more seeds) are collected after the seven.
    let mut extra: Vec<PathBuf> = std::fs::read_dir(&opts.out)
        .map(|rd| rd.flatten().map(|e| e.path()).collect())
        .unwrap_or_default();
    extra.sort();
    for dir in extra {
        let name = dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if dir.is_dir() && !StudyName::EACH.iter().any(|s| s.as_str() == name) {
            if let Some(o) = read_outcome(&dir, &name)? {
                out.push(o);
            }
        }
    }
    let index = opts
        .index
        .clone()
        .unwrap_or_else(|| opts.out.join("README.md"));
    write_index(&index, &opts.out, &out)?;
    Ok(out)
}

/// The outcome of a study that already ran into `dir`, from its files (None if absent).
fn read_outcome(dir: &Path, name: &str) -> Result<Option<Outcome>> {
    let read = |f: &str| -> Result<Option<serde_json::Value>> {
        let p = dir.join(f);
        match std::fs::read_to_string(&p) {
            Err(_) => Ok(None),
            Ok(t) => serde_json::from_str(&t)
                .map(Some)
                .map_err(|e| Error::Parse {
                    path: p,
                    message: e.to_string(),
                }),
        }
    };
    let (Some(t), Some(r)) = (read("timing.json")?, read("results.json")?) else {
        return Ok(None);
    };
    let page = std::fs::read_to_string(dir.join("README.md")).unwrap_or_default();
    let title = page
        .lines()
        .next()
        .unwrap_or("")
        .trim_start_matches('#')
        .trim()
        .to_string();
    Ok(Some(Outcome {
        study: name.into(),
        title,
        quick: t["quick"].as_bool().unwrap_or(false),
        wall_s: t["wall_s"].as_f64().unwrap_or(f64::NAN),
        run_wall_s: t["run_wall_s"].as_f64().unwrap_or(f64::NAN),
        runs: t["runs"].as_u64().unwrap_or(0) as usize,
        reused_runs: t["reused_runs"].as_u64().unwrap_or(0) as usize,
        results: r,
    }))
}

/// The page that collects every study: a timing table, then each study's page with its
/// links rewritten to point into its folder.
fn write_index(index: &Path, out: &Path, outcomes: &[Outcome]) -> Result<()> {
    let base = index.parent().unwrap_or(Path::new("."));
    let rel = relative(base, out);
    let mut md = String::from(
        "# perinet results: the studies of Bobaru (2007)\n\n\
         Regenerate everything with `scripts/results.sh` (that is, \
         `perinet study all --out docs/results --index docs/results.md`). Each study's \
         folder holds its run folders (exact `scene.toml`, `history.csv`, `summary.json`, \
         VTK frames), figures (PNG and SVG), `results.json` and its own `README.md`.\n\n\
         ## How long each study took on this machine\n\n\
         Compute time = the wall time of the study's runs when they ran (from their \
         `summary.json`; runs shared between studies count in each), or of the whole \
         command for S1, which has no time-stepping runs. 2 cores, shared with other work.\n\n\
         | study | runs | compute time | |\n|---|---|---|---|\n",
    );
    for o in outcomes {
        md.push_str(&format!(
            "| [{}](#{}) | {} | {} | {} |\n",
            o.study,
            anchor(&o.title),
            o.runs,
            human_time(if o.runs > 0 { o.run_wall_s } else { o.wall_s }),
            if o.quick { "quick" } else { "" }
        ));
    }
    md.push_str("\n## Findings, study by study\n\n");
    for o in outcomes {
        let page_path = out.join(&o.study).join("README.md");
        let page = std::fs::read_to_string(&page_path).unwrap_or_default();
        let finding = page
            .split("\n\n")
            .find(|p| {
                p.starts_with("**Finding.**") || p.starts_with("**Where the findings appear.**")
            })
            .unwrap_or("(see the page)");
        md.push_str(&format!(
            "- **[{}](#{})**: {}\n",
            o.study,
            anchor(&o.title),
            finding.replace('\n', " ")
        ));
    }
    md.push('\n');
    for o in outcomes {
        let page_path = out.join(&o.study).join("README.md");
        let page = std::fs::read_to_string(&page_path).map_err(|e| Error::io(&page_path, e))?;
        let prefix = if rel.is_empty() {
            o.study.clone()
        } else {
            format!("{rel}/{}", o.study)
        };
        md.push_str(&demote(&rewrite_links(&page, &prefix)));
        md.push('\n');
    }
    atomic::write(index, md.as_bytes())
}

/// GitHub-style heading anchor.
fn anchor(title: &str) -> String {
    title
        .to_lowercase()
        .chars()
        .filter_map(|c| {
            if c.is_alphanumeric() || c == '-' || c == '_' {
                Some(c)
            } else if c == ' ' {
                Some('-')
            } else {
                None
            }
        })
        .collect()
}

/// `to` relative to `from` as a '/' path, for folders under a common root.
fn relative(from: &Path, to: &Path) -> String {
    let canon = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let (f, t) = (canon(from), canon(to));
    let fc: Vec<_> = f.components().collect();
    let tc: Vec<_> = t.components().collect();
    let common = fc.iter().zip(&tc).take_while(|(a, b)| a == b).count();
    let mut parts: Vec<String> = vec!["..".into(); fc.len() - common];
    parts.extend(
        tc[common..]
            .iter()
            .map(|c| c.as_os_str().to_string_lossy().into_owned()),
    );
    parts.join("/")
}

/// Prefixes relative markdown links and images with `prefix/`.
pub fn rewrite_links(md: &str, prefix: &str) -> String {
    let mut out = String::with_capacity(md.len());
    let mut rest = md;
    while let Some(k) = rest.find("](") {
        out.push_str(&rest[..k + 2]);
        rest = &rest[k + 2..];
        let external = rest.starts_with("http") || rest.starts_with('#') || rest.starts_with('/');
        if !external {
            out.push_str(prefix);
            out.push('/');
        }
    }
    out.push_str(rest);
    out
}

/// One heading level down.
fn demote(md: &str) -> String {
    md.lines()
        .map(|l| {
            if l.starts_with('#') {
                format!("#{l}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

pub fn human_time(s: f64) -> String {
    if !s.is_finite() {
        "n/a".into()
    } else if s < 90.0 {
        format!("{s:.1} s")
    } else if s < 5400.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.2} h", s / 3600.0)
    }
}

/// A markdown table.
pub fn table(head: &[&str], rows: &[Vec<String>]) -> String {
    let mut s = format!("| {} |\n|{}\n", head.join(" | "), "---|".repeat(head.len()));
    for r in rows {
        s.push_str(&format!("| {} |\n", r.join(" | ")));
    }
    s
}

/// Force axis: pN, or nN when forces pass 2 nN. Returns (scale, unit).
pub fn force_unit(max_abs_pn: f64) -> (f64, &'static str) {
    if max_abs_pn > 2000.0 {
        (1e-3, "nN")
    } else {
        (1.0, "pN")
    }
}

/// Relative difference |a − b| / mean(|a|, |b|).
pub fn rel_diff(a: f64, b: f64) -> f64 {
    (a - b).abs() / (0.5 * (a.abs() + b.abs()))
}

pub fn pct(x: f64) -> String {
    if x.is_finite() {
        format!("{:.1} %", 100.0 * x)
    } else {
        "n/a".into()
    }
}

/// Engineering notation with 4 significant digits.
pub fn sci(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.4e}")
    } else {
        "n/a".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn links_are_prefixed_except_external() {
        let md = "![f](a.png) [x](http://e) [y](#h) [z](sub/b.csv)";
        assert_eq!(
            rewrite_links(md, "results/s1"),
            "![f](results/s1/a.png) [x](http://e) [y](#h) [z](results/s1/sub/b.csv)"
        );
    }
}
