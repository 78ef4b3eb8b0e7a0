//! `apfplan`: plan, track, check and probe UAV paths over TOML scenarios
//! (interfaces.md section 1).
//!
//! Exit status: 0 the run completed (a stuck traditional plan is a result), 2 invalid input
//! (bad flags, an unreadable or invalid scenario, settings the planner rejects, a scenario
//! without `[geo]` given to `export`), 3 `export` found no mission to fly (the improved plan
//! did not arrive, or it passes closer than `--margin` away from its start and target), 1 any
//! other failure. Human-readable tables and progress go to stderr; `--json` puts the summary JSON
//! alone on stdout.
//!
//! This file parses the command line and prints the error; the subcommands are the modules of
//! [`commands`], the exit status of an error is [`commands::exit_code`].

mod commands;
mod engine;
mod folder;
mod report;
mod summary;

use std::io::Write as _;
use std::process::ExitCode;

use clap::Parser as _;

fn main() -> ExitCode {
    let cli = match commands::Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    match commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let mut err = std::io::stderr().lock();
            let _ = writeln!(err, "error: {e}");
            for cause in e.chain().skip(1) {
                let _ = writeln!(err, "  caused by: {cause}");
            }
            commands::exit_code(&e)
        }
    }
}
