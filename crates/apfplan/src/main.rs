//! `apfplan`: plan, track, check, probe and export UAV paths over TOML scenarios, generate
//! seeded scenes and run batches of them (docs/formats.md section 1).
//!
//! Exit status: 0 the run completed (a stuck traditional plan is a result), 2 invalid input
//! (bad flags, an unreadable or invalid scenario, settings the planner rejects, a scenario
//! without `[geo]` given to `export`), 3 `export` found no mission to fly (the improved plan
//! did not arrive, it passes closer than `--margin` away from its start and target, or it
//! crosses a moving obstacle's swept box), 4 `batch` ran every row but some failed (a
//! scenario that did not load, a planner that failed: rows with status `error` in
//! `results.csv`, every file written), 1 any other failure. Human-readable tables and
//! progress go to stderr; `--json` puts the summary JSON
//! alone on stdout, or on failure an error object
//! (`{"error": {"kind", "exit_code", "message", "causes"}}`, [`ErrorClass::to_json`]).
//!
//! This file parses the command line and prints the error; the subcommands are the modules of
//! [`commands`], the class and exit status of an error is [`commands::ErrorClass`].

mod batch;
mod commands;
mod engine;
mod fly;
mod folder;
mod moving;
mod report;
mod summary;
mod swarm;

use std::io::Write as _;
use std::process::ExitCode;

use clap::Parser as _;

use commands::ErrorClass;

fn main() -> ExitCode {
    let cli = match commands::Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            if !e.use_stderr() {
                // --help and --version.
                return ExitCode::SUCCESS;
            }
            if json_requested(std::env::args_os().skip(1)) {
                let (message, causes) = clap_message(&e);
                print_json(&ErrorClass::InvalidInput.to_json(&message, &causes));
            }
            return ExitCode::from(ErrorClass::InvalidInput.code());
        }
    };
    let json = cli.json();
    match commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let mut err = std::io::stderr().lock();
            let _ = writeln!(err, "error: {e}");
            for cause in e.chain().skip(1) {
                let _ = writeln!(err, "  caused by: {cause}");
            }
            let class = ErrorClass::of(&e);
            if json {
                let causes: Vec<String> = e.chain().skip(1).map(ToString::to_string).collect();
                print_json(&class.to_json(&e.to_string(), &causes));
            }
            ExitCode::from(class.code())
        }
    }
}

/// `--json` is among the arguments (before a `--`), so a command line clap refuses still
/// gets its error object on stdout.
fn json_requested(args: impl Iterator<Item = std::ffi::OsString>) -> bool {
    args.take_while(|a| a != "--").any(|a| a == "--json")
}

/// A clap error's message (its first line without `error: `) and causes (the value parser's
/// own message, when there is one).
fn clap_message(e: &clap::Error) -> (String, Vec<String>) {
    let rendered = e.render().to_string();
    let first = rendered.lines().next().unwrap_or_default();
    let message = first.strip_prefix("error: ").unwrap_or(first).to_owned();
    let mut causes = Vec::new();
    let mut source = std::error::Error::source(e);
    while let Some(c) = source {
        causes.push(c.to_string());
        source = c.source();
    }
    (message, causes)
}

/// `json` on stdout; a failure to write is not reported (stderr already has the error).
fn print_json(json: &str) {
    let mut out = std::io::stdout().lock();
    let _ = out.write_all(json.as_bytes()).and_then(|()| out.flush());
}
