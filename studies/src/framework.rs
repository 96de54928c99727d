//! What every study shares: its name and options, the context it runs in (runner, counts,
//! the discretisation error it carries), and the files it writes: `README.md` (the page),
//! `results.json` (its numbers), `outcome.json` (finding, timing, engine), and for `all` the
//! page that collects every study.

use crate::accuracy::Estimate;
use crate::run::{Origin, RunResult, Runner, StalePolicy};
use crate::scenes::QUICK_L;
use crate::text::human_time;
use perinet::io::atomic;
use perinet::scene::Scene;
use perinet::{Error, Result, ENGINE};
use serde::{Deserialize, Serialize};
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
    /// Accuracy versus cost; not part of `all` (its page is docs/accuracy.md).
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

#[derive(Debug, Clone, Default)]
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
    /// Half-widths l of S2's sweep (None: the study's default).
    pub sizes: Option<Vec<f64>>,
    /// The accuracy study's estimate of the default settings' discretisation error
    /// (`default_error.json`, or the folder holding it), carried into the tables.
    pub accuracy: Option<PathBuf>,
    /// What to do with cached runs of another engine.
    pub stale: StalePolicy,
    pub verbose: bool,
}

/// What a study found and how long it took (`outcome.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Outcome {
    pub study: String,
    pub title: String,
    pub quick: bool,
    pub engine: String,
    /// The page's finding paragraph, for the collecting page.
    pub finding: String,
    /// Wall time of the whole study as run now (s); small when its runs were reused.
    pub wall_s: f64,
    /// Sum of the wall times of its runs when they ran (s), from their summaries.
    pub run_wall_s: f64,
    pub runs: usize,
    pub reused_runs: usize,
    /// Runs rerun because their cached result came from another engine.
    pub rerun_stale: usize,
    pub invalid_runs: usize,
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
    pub runner: Runner,
    /// The default settings' discretisation error, when the accuracy study has run.
    pub accuracy: Option<Estimate>,
    pub run_wall_s: f64,
    pub runs: usize,
    pub reused: usize,
    pub rerun_stale: usize,
    pub invalid: usize,
}

impl Ctx {
    /// A context writing into `dir` with default options (for tests and library use).
    pub fn new(dir: &Path, quick: bool) -> Ctx {
        Ctx {
            dir: dir.to_path_buf(),
            quick,
            seeds: None,
            sizes: None,
            runner: Runner::default(),
            accuracy: None,
            run_wall_s: 0.0,
            runs: 0,
            reused: 0,
            rerun_stale: 0,
            invalid: 0,
        }
    }

    /// Seeds 1..=n: n from the command line, else `quick` or `full` by mode.
    pub fn seed_list(&self, quick: usize, full: usize) -> Vec<u64> {
        let n = self
            .seeds
            .unwrap_or(if self.quick { quick } else { full })
            .max(1);
        (1..=n as u64).collect()
    }

    /// Runs one scene into `dir/sub`.
    pub fn run(&mut self, scene: Scene, sub: &str) -> Result<RunResult> {
        let r = self.runner.run(&scene, &self.dir.join(sub), sub)?;
        self.run_wall_s += r.wall_s();
        self.runs += 1;
        self.reused += r.reused() as usize;
        self.rerun_stale += matches!(r.origin, Origin::Rerun(_)) as usize;
        self.invalid += !r.valid() as usize;
        Ok(r)
    }
}

/// A study's page and numbers, before the framework adds the header and the footer.
pub struct Report {
    pub title: String,
    /// The page body; it contains the finding paragraph.
    pub page: String,
    /// The finding paragraph alone, for the collecting page.
    pub finding: String,
    pub results: serde_json::Value,
}

/// The note at the top of a reduced page: what `--quick` changes.
fn quick_note(name: StudyName) -> String {
    if name == StudyName::Accuracy {
        return "\n*Reduced run (`--quick`): a smaller network and fewer settings, as described \
                below.*\n"
            .into();
    }
    format!(
        "\n*Reduced run (`--quick`): smaller networks or fewer cases, as described below \
         (network runs cut to l = {QUICK_L} nm, the map to l = {} nm, with times scaled to \
         the same strains).*\n",
        crate::map::Grid::for_mode(true).l
    )
}

/// Runs one study (or all of them) and writes its outputs.
pub fn run_study(name: StudyName, opts: &StudyOptions) -> Result<Vec<Outcome>> {
    if name == StudyName::All {
        return run_all(opts);
    }
    let started = Instant::now();
    std::fs::create_dir_all(&opts.out).map_err(|e| Error::io(&opts.out, e))?;
    let mut ctx = Ctx::new(&opts.out, opts.quick);
    ctx.seeds = opts.seeds;
    ctx.sizes = opts.sizes.clone();
    ctx.runner = Runner {
        threads: opts.threads,
        verbose: opts.verbose,
        share_roots: opts
            .out
            .parent()
            .map(Path::to_path_buf)
            .into_iter()
            .collect(),
        stale: opts.stale,
    };
    ctx.accuracy = match &opts.accuracy {
        Some(p) => Some(Estimate::read(p)?),
        None => None,
    };
    if opts.verbose {
        eprintln!(
            "study {}{} into {} ({ENGINE})",
            name.as_str(),
            if opts.quick { " (quick)" } else { "" },
            opts.out.display()
        );
    }
    let report = match name {
        StudyName::S1 => crate::s1::run(&mut ctx)?,
        StudyName::S2 => crate::s2::run(&mut ctx)?,
        StudyName::S3 => crate::s3::run(&mut ctx)?,
        StudyName::S4 => crate::s4::run(&mut ctx)?,
        StudyName::S5 => crate::s5::run(&mut ctx)?,
        StudyName::S6 => crate::s6::run(&mut ctx)?,
        StudyName::Map => crate::map::run(&mut ctx)?,
        StudyName::Accuracy => crate::accuracy::report(&mut ctx)?,
        StudyName::All => unreachable!("handled above"),
    };
    let wall = started.elapsed().as_secs_f64();
    let outcome = Outcome {
        study: name.as_str().into(),
        title: report.title.clone(),
        quick: opts.quick,
        engine: ENGINE.into(),
        finding: report.finding.clone(),
        wall_s: wall,
        run_wall_s: ctx.run_wall_s,
        runs: ctx.runs,
        reused_runs: ctx.reused,
        rerun_stale: ctx.rerun_stale,
        invalid_runs: ctx.invalid,
        results: report.results.clone(),
    };
    let footer = format!(
        "\n---\nRuns: {} ({} reused from an identical run of this engine, {} rerun because \
         their cached result came from another engine; {} failed their checks); their wall \
         time when they ran: {}; this command: {}. {} per run. Engine: `{ENGINE}`.\n",
        ctx.runs,
        ctx.reused,
        ctx.rerun_stale,
        ctx.invalid,
        human_time(ctx.run_wall_s),
        human_time(wall),
        match opts.threads {
            0 => "All threads".to_string(),
            1 => "1 thread".to_string(),
            n => format!("{n} threads"),
        },
    );
    let mode = if opts.quick {
        quick_note(name)
    } else {
        String::new()
    };
    let page = format!("# {}\n{mode}\n{}{footer}", report.title, report.page);
    atomic::write(&opts.out.join("README.md"), page.as_bytes())?;
    // Written by studies before outcome.json existed; its numbers would be stale.
    let _ = std::fs::remove_file(opts.out.join("timing.json"));
    atomic::write(
        &opts.out.join("results.json"),
        pretty(&report.results).as_bytes(),
    )?;
    atomic::write(&opts.out.join("outcome.json"), pretty(&outcome).as_bytes())?;
    Ok(vec![outcome])
}

/// Pretty JSON of a study's files.
fn pretty<T: Serialize>(v: &T) -> String {
    serde_json::to_string_pretty(v).expect("study results serialise")
}

fn run_all(opts: &StudyOptions) -> Result<Vec<Outcome>> {
    let mut out = Vec::new();
    for s in StudyName::EACH {
        let dir = opts.out.join(s.as_str());
        if opts.collect {
            if let Some(o) = read_outcome(&dir)? {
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
            if let Some(mut o) = read_outcome(&dir)? {
                // The page is found by its folder (e.g. s3_l80 holds an S3).
                o.study = name;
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

/// The outcome of a study that already ran into `dir` (None if it has not).
fn read_outcome(dir: &Path) -> Result<Option<Outcome>> {
    let p = dir.join("outcome.json");
    let Ok(text) = std::fs::read_to_string(&p) else {
        return Ok(None);
    };
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| Error::Parse {
            path: p,
            message: format!("not a study outcome (written by an older perinet-study?): {e}"),
        })
}

/// The page that collects every study: a table of runs and times, each study's finding,
/// then each study's page with its links rewritten to point into its folder.
fn write_index(index: &Path, out: &Path, outcomes: &[Outcome]) -> Result<()> {
    let base = index.parent().unwrap_or(Path::new("."));
    let rel = relative(base, out);
    let mut md = String::from(
        "# perinet results: the studies of Bobaru (2007)\n\n\
         Regenerate everything with `scripts/results.sh`. Each study's folder holds its run \
         folders (exact `scene.toml`, `history.csv`, `summary.json` with the engine and its \
         checks, VTK frames), figures (PNG and SVG), `results.json`, `outcome.json` and its \
         own `README.md`. Every finding below is generated from the measured values by \
         `perinet-study`; runs that fail their checks are marked invalid and left out of \
         the findings.\n\n\
         ## Runs and compute time\n\n\
         Compute time = the wall time of the study's runs when they ran (from their \
         summaries; runs shared between studies count in each), or of the whole command for \
         a study without time-stepping runs.\n\n",
    );
    let rows: Vec<Vec<String>> = outcomes
        .iter()
        .map(|o| {
            vec![
                format!("[{}](#{})", o.study, anchor(&o.title)),
                o.runs.to_string(),
                o.invalid_runs.to_string(),
                human_time(if o.runs > 0 { o.run_wall_s } else { o.wall_s }),
                if o.quick {
                    "quick".into()
                } else {
                    String::new()
                },
                format!("`{}`", o.engine),
            ]
        })
        .collect();
    md.push_str(&crate::text::table(
        &["study", "runs", "invalid", "compute time", "", "engine"],
        &rows,
    ));
    md.push_str("\n## Findings, study by study\n\n");
    for o in outcomes {
        md.push_str(&format!(
            "- **[{}](#{})**: {}\n",
            o.study,
            anchor(&o.title),
            o.finding.replace('\n', " ")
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
pub(crate) fn relative(from: &Path, to: &Path) -> String {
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

/// Renders snapshot panels (label, run folder, time) into `stem.png` and returns the
/// markdown that shows it, or a note saying why there is none.
pub fn snapshot_figure(
    dir: &Path,
    panels: &[(String, &Path, f64)],
    cols: usize,
    title: &str,
    stem: &str,
) -> String {
    use crate::snapshots;
    let mut frames = Vec::new();
    for (label, run, t) in panels {
        match snapshots::frames_at(&crate::run::frames_dir(run), &[*t]) {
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
            "![{title}]({stem}.png)\n\n*Top view of every node, coloured by damage (blue \
             intact, red ≥ half of its bonds broken).*\n"
        ),
        Err(e) => format!("*(snapshots unavailable: {e})*\n"),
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
