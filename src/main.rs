//! `perinet`: parses the command line, runs the library, and maps errors to exit codes.

use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = perinet::cli::Cli::parse();
    match perinet::cli::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            let mut msg = format!("error: {e}");
            let mut src = std::error::Error::source(&e);
            while let Some(s) = src {
                msg.push_str(&format!("\n  caused by: {s}"));
                src = s.source();
            }
            eprintln!("{msg}");
            // A run that failed its checks completed: its own status, apart from refusals.
            let code = match e {
                perinet::error::Error::ChecksFailed { .. } => 3,
                _ => 2,
            };
            std::process::ExitCode::from(code)
        }
    }
}
