//! `perinet-study`: one of the paper's studies (or all, or the accuracy study), as
//! `perinet study ARGS` runs it. Parses the arguments, runs the library, maps errors to an
//! exit code.

use clap::Parser;
use perinet_studies::{run_study, StalePolicy, StudyName, StudyOptions};
use std::path::PathBuf;

/// Run one of the paper's studies (or all) and write its histories, figures, VTK frames and
/// a page setting the paper's finding beside perinet's, every sentence generated from the
/// measured values.
#[derive(Debug, Parser)]
#[command(name = "perinet-study", bin_name = "perinet study", version)]
pub struct Args {
    name: StudyName,
    /// Output folder (default: out/study-NAME).
    #[arg(long)]
    out: Option<PathBuf>,
    /// The reduced version (smaller networks, times scaled), as the tests run it.
    #[arg(long)]
    quick: bool,
    /// Worker threads per run (0: one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// For `all`: where to write the page that collects every study (default OUT/README.md).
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
    /// The accuracy study's folder (or its default_error.json): its estimate of the default
    /// settings' discretisation error is carried into every table.
    #[arg(long)]
    accuracy: Option<PathBuf>,
    /// A cached run from another engine: run it again, or stop with an error.
    #[arg(long, value_enum, default_value_t = StalePolicy::Rerun)]
    stale: StalePolicy,
}

fn main() -> std::process::ExitCode {
    let a = Args::parse();
    let out = a
        .out
        .unwrap_or_else(|| PathBuf::from(format!("out/study-{}", a.name.as_str())));
    let opts = StudyOptions {
        out: out.clone(),
        quick: a.quick,
        threads: a.threads,
        index: a.index,
        collect: a.collect,
        seeds: a.seeds,
        sizes: a.sizes,
        accuracy: a.accuracy,
        stale: a.stale,
        verbose: true,
    };
    match run_study(a.name, &opts) {
        Ok(outcomes) => {
            for o in outcomes {
                println!(
                    "{}: {} runs ({} reused, {} rerun from another engine, {} invalid), run \
                     time {}, wrote {}/{}README.md",
                    o.study,
                    o.runs,
                    o.reused_runs,
                    o.rerun_stale,
                    o.invalid_runs,
                    perinet_studies::text::human_time(o.run_wall_s),
                    out.display(),
                    if a.name == StudyName::All {
                        format!("{}/", o.study)
                    } else {
                        String::new()
                    }
                );
            }
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            let mut msg = format!("error: {e}");
            let mut src = std::error::Error::source(&e);
            while let Some(s) = src {
                msg.push_str(&format!("\n  caused by: {s}"));
                src = s.source();
            }
            eprintln!("{msg}");
            std::process::ExitCode::from(2)
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn cli_is_well_formed() {
        use clap::CommandFactory;
        super::Args::command().debug_assert();
    }
}
