//! `apfplan probe`: the field's terms at one point.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use nalgebra::Vector3;

use apfplan::scenario;

use super::console::{emit_json, say};
use super::{Common, InputError};

/// The flags of `apfplan probe`.
#[derive(Debug, Args)]
pub struct ProbeArgs {
    /// Scenario file (TOML).
    scenario: PathBuf,
    /// The position, m.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    at: Vec3Arg,
    /// The velocity (for the damping term), m/s.
    #[arg(long, value_name = "VX,VY,VZ", value_parser = parse_vec3, allow_hyphen_values = true, default_value = "0,0,0")]
    velocity: Vec3Arg,
    #[command(flatten)]
    pub(super) common: Common,
}

/// Three finite numbers from the command line.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Vec3Arg(Vector3<f64>);

fn parse_vec3(s: &str) -> Result<Vec3Arg, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!("expected three numbers X,Y,Z, got `{s}`"));
    }
    let mut v = Vector3::zeros();
    for (i, p) in parts.iter().enumerate() {
        let x: f64 = p.parse().map_err(|_| format!("`{p}` is not a number"))?;
        if !x.is_finite() {
            return Err(format!("`{p}` is not finite"));
        }
        v[i] = x;
    }
    Ok(Vec3Arg(v))
}

/// The largest magnitude of a probed coordinate (m) or velocity component (m/s): the
/// scenario loader's bound on coordinates, far inside the range where distances overflow.
const MAX_COORDINATE: f64 = 1e7;

/// Loads the scenario and reports the field at `--at` with `--velocity`.
pub fn run(args: &ProbeArgs) -> Result<()> {
    let sc = scenario::load(&args.scenario)?;
    let (p, s) = (args.at.0, sc.space);
    if p.iter()
        .chain(args.velocity.0.iter())
        .any(|x| x.abs() > MAX_COORDINATE)
    {
        return Err(InputError(format!(
            "--at/--velocity: every component must lie within +-{MAX_COORDINATE:e} (m, m/s), \
             the bound the scenario's own coordinates keep"
        ))
        .into());
    }
    if !s.contains(&p) && !args.common.quiet {
        eprintln!(
            "warning: --at ({}, {}, {}) lies outside [space] ({}, {}, {}) .. ({}, {}, {}), where \
             no plan goes",
            p.x, p.y, p.z, s.min.x, s.min.y, s.min.z, s.max.x, s.max.y, s.max.z
        );
    }
    let report = crate::report::probe_report(&sc, args.at.0, args.velocity.0)
        .map_err(|e| InputError(format!("--at/--velocity: {e}")))?;
    say(args.common, &report.to_text());
    if args.common.json {
        emit_json(&report.to_json())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vec3_arguments() {
        assert_eq!(
            parse_vec3("1,-2, 3.5").unwrap().0,
            Vector3::new(1.0, -2.0, 3.5)
        );
        assert!(parse_vec3("1,2").is_err());
        assert!(parse_vec3("1,2,nan").is_err());
        assert!(parse_vec3("1,2,x").is_err());
    }
}
