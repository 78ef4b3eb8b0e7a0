//! `apfplan generate`: seeded scenario files of a scene family, each with its certificate
//! (docs/formats.md section 7.1).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context as _, Result};
use clap::{Arg, ArgMatches, Args};
use scenes::options::{FAMILIES, Options, Spec};

use super::console::{emit_json, say};
use super::{Common, InputError};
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
    options: FamilyFlags,
    #[command(flatten)]
    pub(super) common: Common,
}

/// The family options given, `(name, text)`: one flag `--NAME V|LO..HI` for every option
/// name of any family (`scenes::options::FAMILIES`), checked against the chosen family when
/// the scenes are made.
#[derive(Debug, Default)]
struct FamilyFlags(Vec<(&'static str, String)>);

/// Every option name of any family, once, in the order of first appearance.
fn option_names() -> Vec<&'static str> {
    let mut names: Vec<&'static str> = Vec::new();
    for s in FAMILIES.iter().flat_map(|(_, specs)| specs.iter()) {
        if !names.contains(&s.name) {
            names.push(s.name);
        }
    }
    names
}

/// The short help of the flag `--name`: the families that have it with their default and
/// range.
fn flag_help(name: &str) -> String {
    let per: Vec<String> = FAMILIES
        .iter()
        .filter_map(|(family, specs)| {
            let s = specs.iter().find(|s| s.name == name)?;
            Some(format!(
                "{family} {} (within {})",
                s.default_text(),
                s.allowed_text()
            ))
        })
        .collect();
    // The sentence where every family means the same by the name, else a pointer to the
    // table of the long help.
    let mut helps = FAMILIES
        .iter()
        .flat_map(|(_, specs)| specs.iter())
        .filter(|s| s.name == name)
        .map(|s| s.help);
    let first = helps.next().unwrap_or_default();
    let what = if helps.all(|h| h == first) {
        first
    } else {
        "what it sets differs by family (--help)"
    };
    format!("{what}; default per family: {}", per.join(", "))
}

/// The long help's table: every family with every option, its default and its range.
fn options_table() -> String {
    let mut out = String::from(
        "Family options (V: that value for every scene; LO..HI: drawn in that range per \
         scene, a count among the integers). A value outside the range, or an option the \
         family does not have, is an error (exit 2), never clamped. The options set are \
         written into each file's comment and description.\n",
    );
    for (family, specs) in FAMILIES {
        let _ = write!(out, "\n  {family}:\n");
        for s in specs {
            let _ = writeln!(out, "    {}", option_line(s));
        }
    }
    out.push_str(
        "\nExamples:\n  apfplan generate trap --seed 2026 --count 100 --out scenes/traps\n  \
         apfplan generate city --seed 1 --count 50 --size 500..800 --buildings 100 --out scenes/city\n  \
         apfplan generate traffic-open --seed 3 --count 20 --movers 50 --speed 2..4 --out scenes/open\n  \
         apfplan generate swarm-terrain --seed 4 --count 10 --uavs 16 --out scenes/swarm",
    );
    out
}

/// One option's line: `--size 300..3000 (within 200..5000 m): side of the area`.
fn option_line(s: &Spec) -> String {
    let form = if s.range { "" } else { ", one value" };
    format!(
        "--{} {} (within {}{form}): {}",
        s.name,
        s.default_text(),
        s.allowed_text(),
        s.help
    )
}

impl clap::FromArgMatches for FamilyFlags {
    fn from_arg_matches(m: &ArgMatches) -> Result<Self, clap::Error> {
        Ok(FamilyFlags(
            option_names()
                .into_iter()
                .filter_map(|name| m.get_one::<String>(name).map(|v| (name, v.clone())))
                .collect(),
        ))
    }

    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
        *self = Self::from_arg_matches(m)?;
        Ok(())
    }
}

impl clap::Args for FamilyFlags {
    fn augment_args(cmd: clap::Command) -> clap::Command {
        option_names()
            .into_iter()
            .fold(cmd, |cmd, name| {
                cmd.arg(
                    Arg::new(name)
                        .long(name)
                        .value_name("V|LO..HI")
                        .help(flag_help(name))
                        .help_heading("Family options"),
                )
            })
            .after_long_help(options_table())
    }

    fn augment_args_for_update(cmd: clap::Command) -> clap::Command {
        Self::augment_args(cmd)
    }
}

impl FamilyFlags {
    /// The options of `family` with the flags given set.
    fn options(&self, family: Kind) -> Result<Options, InputError> {
        let mut o = Options::of(family.name());
        for (name, text) in &self.0 {
            o.set(name, text).map_err(|e| InputError(e.to_string()))?;
        }
        Ok(o)
    }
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
    /// The certificate: a static scene's polyline, a traffic scene's space-time path (its
    /// waypoints, its length in space; none for a swarm, whose certificate is one path per UAV).
    certificate_points: Option<usize>,
    certificate_length_m: Option<f64>,
    certificate_clearance_m: Option<f64>,
    /// The movers of a traffic scene.
    movers: Option<usize>,
    /// The UAVs of a swarm scene.
    uavs: Option<usize>,
    /// The family options set, as flags (none: every default).
    options: Option<String>,
}

/// The length in space of a space-time path `[t, x, y, z]`, m.
fn spacetime_length(path: &[[f64; 4]]) -> f64 {
    path.windows(2)
        .map(|w| {
            (1..4)
                .map(|k| (w[1][k] - w[0][k]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .sum()
}

/// The file name of scene `index`: `<family>-s<seed>-<index, 3 digits at least>.toml`.
fn file_name(family: Kind, seed: u64, index: u64) -> String {
    format!("{}-s{seed}-{index:03}.toml", family.name())
}

/// Writes the scenes, each file replaced atomically.
pub fn run(args: &GenerateArgs) -> Result<()> {
    let o = args.options.options(args.family)?;
    let flags = o.flags();
    let mut written = Vec::new();
    for index in args.first..args.first + args.count {
        let path = args.out.join(file_name(args.family, args.seed, index));
        let file = path.display().to_string();
        let w = match args.family {
            Kind::Static(family) => {
                let g = scenes::generate_with(family, args.seed, index, &o)
                    .map_err(|e| InputError(e.to_string()))?;
                folder::write_file(&path, g.toml.as_bytes())?;
                Written {
                    file,
                    name: g.name,
                    certificate_points: Some(g.certificate.points.len()),
                    certificate_length_m: Some(g.certificate.length()),
                    certificate_clearance_m: Some(g.certificate.clearance),
                    movers: None,
                    uavs: None,
                    options: flags.clone(),
                }
            }
            Kind::Traffic(traffic) => {
                let g = scenes::traffic::generate_with(traffic, args.seed, index, &o)
                    .map_err(|e| InputError(e.to_string()))?;
                folder::write_file(&path, g.toml.as_bytes())?;
                Written {
                    file,
                    name: g.name,
                    certificate_points: Some(g.certificate.len()),
                    certificate_length_m: Some(spacetime_length(&g.certificate)),
                    certificate_clearance_m: Some(scenes::STATED_CLEARANCE),
                    movers: Some(g.movers),
                    uavs: None,
                    options: flags.clone(),
                }
            }
            Kind::Swarm(kind) => {
                let g = scenes::swarm::generate_with(kind, args.seed, index, &o)
                    .map_err(|e| InputError(e.to_string()))?;
                folder::write_file(&path, g.toml.as_bytes())?;
                Written {
                    file,
                    name: g.name,
                    certificate_points: None,
                    certificate_length_m: None,
                    certificate_clearance_m: None,
                    movers: None,
                    uavs: Some(g.uavs),
                    options: flags.clone(),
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
