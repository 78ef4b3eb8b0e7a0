//! `apfplan generate`: seeded scenario files of a scene family, each with its certificate
//! (docs/formats.md section 7.1).

use std::path::PathBuf;

use anyhow::{Context as _, Result};
use clap::Args;

use super::Common;
use super::console::{emit_json, say};
use crate::folder;

/// The flags of `apfplan generate`.
#[derive(Debug, Args)]
pub struct GenerateArgs {
    /// The family: city, forest, terrain, trap or mixed.
    family: scenes::Family,
    /// The seed: the same seed, the same files, byte for byte.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// How many scenes.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    count: u64,
    /// The index of the first scene (to extend a set: --first 100 --count 100 writes 100 to 199).
    #[arg(long, default_value_t = 0, value_parser = clap::value_parser!(u64).range(..=1_000_000_000))]
    first: u64,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "out/scenes")]
    out: PathBuf,
    #[command(flatten)]
    pub(super) common: Common,
}

/// One written file, printed with `--json`.
#[derive(serde::Serialize)]
struct Written {
    file: String,
    name: String,
    certificate_points: usize,
    certificate_length_m: f64,
    certificate_clearance_m: f64,
}

/// The file name of scene `index`: `<family>-s<seed>-<index, 3 digits at least>.toml`.
pub fn file_name(family: scenes::Family, seed: u64, index: u64) -> String {
    format!("{}-s{seed}-{index:03}.toml", family.name())
}

/// Writes the scenes, each file replaced atomically.
pub fn run(args: &GenerateArgs) -> Result<()> {
    let mut written = Vec::new();
    for index in args.first..args.first + args.count {
        let g = scenes::generate(args.family, args.seed, index);
        let path = args.out.join(file_name(args.family, args.seed, index));
        folder::write_file(&path, g.toml.as_bytes())?;
        written.push(Written {
            file: path.display().to_string(),
            name: g.name,
            certificate_points: g.certificate.points.len(),
            certificate_length_m: g.certificate.length(),
            certificate_clearance_m: g.certificate.clearance,
        });
    }
    say(
        args.common,
        &format!(
            "wrote {} to {}",
            crate::report::count(written.len(), "scenario file", "scenario files"),
            args.out.display()
        ),
    );
    if args.common.json {
        let mut s = serde_json::to_string_pretty(&written).context("cannot encode JSON")?;
        s.push('\n');
        emit_json(&s)?;
    }
    Ok(())
}
