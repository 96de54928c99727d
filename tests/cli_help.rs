//! Every subcommand and every one of its arguments has help text (issue 13: `generate`,
//! `forces`, `export-lammps` and others showed nothing for SCENE and `--out`), and the
//! progress bar's rate reads as whole steps per second.

use clap::CommandFactory;

#[test]
fn every_argument_of_every_subcommand_has_help() {
    let cmd = perinet::cli::Cli::command();
    cmd.clone().debug_assert();
    let mut missing = Vec::new();
    for sub in cmd.get_subcommands() {
        if sub.get_about().is_none() {
            missing.push(format!("`{}` has no about", sub.get_name()));
        }
        for arg in sub.get_arguments() {
            if matches!(arg.get_id().as_str(), "help" | "version") {
                continue;
            }
            let help = arg.get_help().map(|h| h.to_string()).unwrap_or_default();
            if help.trim().is_empty() {
                missing.push(format!("`{} {}`", sub.get_name(), arg.get_id()));
            }
        }
    }
    assert!(missing.is_empty(), "no help: {}", missing.join(", "));
}

#[test]
fn the_progress_rate_is_whole_steps_per_second() {
    use perinet::integrate::driver::rate_text;
    assert_eq!(rate_text(1505.1321), "1505 steps/s");
    assert_eq!(rate_text(12.6), "13 steps/s");
    assert_eq!(rate_text(3.04), "3.0 steps/s");
    assert_eq!(rate_text(f64::INFINITY), "- steps/s");
}
