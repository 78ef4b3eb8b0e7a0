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
    /// The family: city, forest, terrain, trap or mixed (static scenes with a certificate), or
    /// traffic-city, traffic-open, traffic-platoon (moving traffic for `apfplan fly`), or
    /// swarm-city, swarm-terrain (4 to 64 UAVs for `apfplan plan`).
    #[arg(value_parser = parse_kind)]
    family: Kind,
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

/// A static family or a kind of moving traffic.
#[derive(Debug, Clone, Copy)]
enum Kind {
    Static(scenes::Family),
    Traffic(scenes::traffic::Traffic),
    Swarm(scenes::swarm::SwarmKind),
}

fn parse_kind(s: &str) -> Result<Kind, String> {
    if let Some(t) = scenes::traffic::Traffic::ALL
        .into_iter()
        .find(|t| t.name() == s)
    {
        return Ok(Kind::Traffic(t));
    }
    if let Some(k) = scenes::swarm::SwarmKind::ALL
        .into_iter()
        .find(|k| k.name() == s)
    {
        return Ok(Kind::Swarm(k));
    }
    s.parse().map(Kind::Static).map_err(|_| {
        format!(
            "unknown family {s:?}: city, forest, terrain, trap, mixed, traffic-city, \
             traffic-open, traffic-platoon, swarm-city or swarm-terrain"
        )
    })
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Static(f) => f.name(),
            Kind::Traffic(t) => t.name(),
            Kind::Swarm(k) => k.name(),
        }
    }
}

/// One written file, printed with `--json`.
#[derive(serde::Serialize)]
struct Written {
    file: String,
    name: String,
    /// The certificate of a static scene (none for moving traffic, whose guarantee is its
    /// start and target kept clear of every mover's path).
    certificate_points: Option<usize>,
    certificate_length_m: Option<f64>,
    certificate_clearance_m: Option<f64>,
    /// The movers of a traffic scene.
    movers: Option<usize>,
    /// The UAVs of a swarm scene.
    uavs: Option<usize>,
}

/// The file name of scene `index`: `<family>-s<seed>-<index, 3 digits at least>.toml`.
fn file_name(family: Kind, seed: u64, index: u64) -> String {
    format!("{}-s{seed}-{index:03}.toml", family.name())
}

/// Writes the scenes, each file replaced atomically.
pub fn run(args: &GenerateArgs) -> Result<()> {
    let mut written = Vec::new();
    for index in args.first..args.first + args.count {
        let path = args.out.join(file_name(args.family, args.seed, index));
        let file = path.display().to_string();
        let w = match args.family {
            Kind::Static(family) => {
                let g = scenes::generate(family, args.seed, index);
                folder::write_file(&path, g.toml.as_bytes())?;
                Written {
                    file,
                    name: g.name,
                    certificate_points: Some(g.certificate.points.len()),
                    certificate_length_m: Some(g.certificate.length()),
                    certificate_clearance_m: Some(g.certificate.clearance),
                    movers: None,
                    uavs: None,
                }
            }
            Kind::Traffic(traffic) => {
                let g = scenes::traffic::generate(traffic, args.seed, index);
                folder::write_file(&path, g.toml.as_bytes())?;
                Written {
                    file,
                    name: g.name,
                    certificate_points: None,
                    certificate_length_m: None,
                    certificate_clearance_m: None,
                    movers: Some(g.movers),
                    uavs: None,
                }
            }
            Kind::Swarm(kind) => {
                let g = scenes::swarm::generate(kind, args.seed, index);
                folder::write_file(&path, g.toml.as_bytes())?;
                Written {
                    file,
                    name: g.name,
                    certificate_points: None,
                    certificate_length_m: None,
                    certificate_clearance_m: None,
                    movers: None,
                    uavs: Some(g.uavs),
                }
            }
        };
        written.push(w);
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
