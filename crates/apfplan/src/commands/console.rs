//! What a subcommand shows a person on stderr (tables, progress) and prints on stdout (JSON).

use std::io::{IsTerminal as _, Write as _};
use std::path::Path;
use std::time::Duration;

use anyhow::{Context as _, Result};

use super::Common;

/// Progress shows on stderr only when it is a terminal and neither `--quiet` nor `--json` is
/// given.
fn shows_progress(common: Common) -> bool {
    !common.quiet && !common.json && std::io::stderr().is_terminal()
}

/// A spinner on stderr (see [`shows_progress`]).
pub fn spinner(common: Common, message: &str) -> indicatif::ProgressBar {
    if !shows_progress(common) {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new_spinner();
    if let Ok(style) = indicatif::ProgressStyle::with_template("{spinner} {msg} [{elapsed}]") {
        pb.set_style(style);
    }
    pb.set_message(message.to_owned());
    pb.enable_steady_tick(Duration::from_millis(100));
    pb
}

/// A progress bar (0..=1000) on stderr (see [`shows_progress`]).
pub fn bar(common: Common, message: &str) -> indicatif::ProgressBar {
    if !shows_progress(common) {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(1000);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {percent}% [{elapsed}]")
    {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_message(message.to_owned());
    pb
}

/// Human output on stderr unless `--quiet`.
pub fn say(common: Common, text: &str) {
    if !common.quiet {
        let _ = writeln!(std::io::stderr().lock(), "{text}");
    }
}

/// Each warning on stderr (`warning: ...`) unless `--quiet`.
pub fn warn(common: Common, warnings: &[String]) {
    for w in warnings {
        say(common, &format!("warning: {w}"));
    }
}

/// `json` alone on stdout.
pub fn emit_json(json: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(json.as_bytes())
        .and_then(|()| out.flush())
        .context("cannot write to stdout")
}

/// The end of a run that wrote `files` files into `dir`: says so, and prints its summary
/// `json` with `--json`.
pub fn wrote(common: Common, files: usize, dir: &Path, json: &str) -> Result<()> {
    say(
        common,
        &format!(
            "wrote {} to {}",
            crate::report::count(files, "file", "files"),
            dir.display()
        ),
    );
    if common.json {
        emit_json(json)?;
    }
    Ok(())
}
