//! The output files (interfaces.md sections 3-4): `<method>.csv`, `track.csv`,
//! `summary.json`, all written atomically.
//!
//! A run first renders every file into memory ([`OutputFile`]); [`write_all`] then writes each
//! to a temporary file in the output folder and renames it into place, so a failed run leaves
//! no half-written file (and an invalid scenario leaves nothing at all: no file is rendered).

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

/// The header of `<method>.csv`.
pub const PLAN_CSV_HEADER: &str = "k,t,x,y,z,vx,vy,vz,ax,ay,az,ux,uy,uz";

/// The header of `track.csv`.
pub const TRACK_CSV_HEADER: &str = "t,x_ref,y_ref,z_ref,x,y,z,roll,pitch,yaw,error";

/// One file to write: its name inside the output folder and its bytes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OutputFile {
    /// File name (no folder part).
    pub name: String,
    /// Contents.
    pub bytes: Vec<u8>,
}

impl OutputFile {
    /// A file from text.
    pub fn text(name: impl Into<String>, text: String) -> Self {
        OutputFile {
            name: name.into(),
            bytes: text.into_bytes(),
        }
    }
}

/// Why the output could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The output folder cannot be created.
    #[error("cannot create the output folder `{dir}`")]
    CreateDir {
        /// The folder.
        dir: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A file cannot be written or renamed into place.
    #[error("cannot write `{path}`")]
    Write {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
}

/// Writes one file atomically: a temporary file in the same folder, flushed and synced, then
/// renamed onto `path` (mode 0644 on Unix).
///
/// # Errors
/// [`OutputError::Write`] if any step fails (the temporary file is then removed).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let err = |source| OutputError::Write {
        path: path.to_path_buf(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut builder = tempfile::Builder::new();
    builder.prefix(".apfplan-").suffix(".tmp");
    // A temporary file is private (0600); the result is an ordinary file (0644).
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        builder.permissions(std::fs::Permissions::from_mode(0o644));
    }
    let mut tmp = builder.tempfile_in(dir).map_err(err)?;
    tmp.write_all(bytes).map_err(err)?;
    tmp.as_file().sync_all().map_err(err)?;
    tmp.persist(path).map_err(|e| err(e.error))?;
    Ok(())
}

/// Creates `dir` (and its parents) and writes every file into it atomically.
///
/// # Errors
/// [`OutputError`] for the first folder or file that cannot be written.
pub fn write_all(dir: &Path, files: &[OutputFile]) -> Result<Vec<PathBuf>, OutputError> {
    std::fs::create_dir_all(dir).map_err(|source| OutputError::CreateDir {
        dir: dir.to_path_buf(),
        source,
    })?;
    let mut written = Vec::with_capacity(files.len());
    for f in files {
        let path = dir.join(&f.name);
        write_atomic(&path, &f.bytes)?;
        written.push(path);
    }
    Ok(written)
}

/// `<method>.csv`: the header [`PLAN_CSV_HEADER`] and one row per sample of the plan
/// (`k = 0..=steps`, so `steps + 1` rows). Numbers in Rust's shortest round-trip form.
pub fn plan_csv(plan: &planner::Plan) -> String {
    let mut s = String::with_capacity(64 + plan.samples.len() * 160);
    s.push_str(PLAN_CSV_HEADER);
    s.push('\n');
    for x in &plan.samples {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            x.k,
            x.t,
            x.p.x,
            x.p.y,
            x.p.z,
            x.v.x,
            x.v.y,
            x.v.z,
            x.a.x,
            x.a.y,
            x.a.z,
            x.u.x,
            x.u.y,
            x.u.z
        );
    }
    s
}

/// One row of `track.csv`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackRow {
    /// Time, s.
    pub t: f64,
    /// Reference position, m.
    pub reference: [f64; 3],
    /// Flown position, m.
    pub position: [f64; 3],
    /// Roll, pitch, yaw, degrees.
    pub attitude_deg: [f64; 3],
    /// `|position - reference|`, m.
    pub error: f64,
}

/// `track.csv`: the header [`TRACK_CSV_HEADER`] and one row per output sample. Angles in
/// degrees.
pub fn track_csv(rows: &[TrackRow]) -> String {
    let mut s = String::with_capacity(64 + rows.len() * 160);
    s.push_str(TRACK_CSV_HEADER);
    s.push('\n');
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{}",
            r.t,
            r.reference[0],
            r.reference[1],
            r.reference[2],
            r.position[0],
            r.position[1],
            r.position[2],
            r.attitude_deg[0],
            r.attitude_deg[1],
            r.attitude_deg[2],
            r.error
        );
    }
    s
}

/// `summary.json` (interfaces.md section 3) with this project's additions: `description`,
/// per run `reason` and `iterations`, and the tracking figures beyond the two required.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// The scenario's name.
    pub scenario: String,
    /// One entry per method run, in the order run.
    pub runs: Vec<RunSummary>,
    /// Present after `track`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tracking: Option<TrackingSummary>,
}

/// One method's figures.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunSummary {
    /// `traditional`, `improved` or `guided`.
    pub method: String,
    /// `arrived`, `stuck`, `max_steps` or `collided`.
    pub status: String,
    /// Steps taken.
    pub steps: usize,
    /// s.
    pub flight_time_s: f64,
    /// m.
    pub path_length_m: f64,
    /// m.
    pub final_distance_m: f64,
    /// m; `null` when the scene has neither obstacles nor ground (the clearance is infinite).
    pub min_clearance_m: Option<f64>,
    /// m/s.
    pub max_speed_mps: f64,
    /// m/s^2.
    pub max_accel_mps2: f64,
    /// m/s^2.
    pub max_control_mps2: f64,
    /// J with its two parts.
    pub cost: CostSummary,
    /// Wall-clock planning time, ms.
    pub plan_time_ms: f64,
    /// Addition: why the run ended so, for a person.
    pub reason: String,
    /// Addition: the improved method's iteration statistics.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub iterations: Option<IterationSummary>,
}

/// `cost`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CostSummary {
    /// `distance + accel`.
    pub total: f64,
    /// `alpha/2 sum |p(k+1) - p(k)|^2`.
    pub distance: f64,
    /// `beta/2 sum |a(k)|^2`.
    pub accel: f64,
}

/// Addition: what the improved method's iteration did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IterationSummary {
    /// The horizon `n` of the plan.
    pub horizon: usize,
    /// Horizons tried.
    pub horizons_tried: usize,
    /// Initial trajectories tried.
    pub candidates_tried: usize,
    /// The initial trajectory the plan grew from.
    pub candidate: String,
    /// LQ problems solved.
    pub lq_solves: usize,
    /// Re-linearisations of the returned plan.
    pub relinearisations: usize,
    /// Field evaluations.
    pub field_evaluations: usize,
    /// ms in field evaluations.
    pub field_time_ms: f64,
    /// ms in LQ solves.
    pub lq_time_ms: f64,
    /// ms in rollouts.
    pub rollout_time_ms: f64,
    /// How the LQ solves ended.
    pub lq_outcomes: LqOutcomesSummary,
}

/// `iterations.lq_outcomes`: LQ solves per outcome (their sum is `lq_solves`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct LqOutcomesSummary {
    /// Solved to optimality.
    pub solved: usize,
    /// The paper's clipped rollout.
    pub clipped: usize,
    /// Proven infeasible.
    pub infeasible: usize,
    /// Out of interior-point iterations.
    pub max_iterations: usize,
    /// The interior point broke down.
    pub numerical_error: usize,
    /// Refused by the solver.
    pub error: usize,
}

/// `tracking`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TrackingSummary {
    /// Largest `|position - reference|`, m.
    pub max_error_m: f64,
    /// Root mean square of the error, m.
    pub rms_error_m: f64,
    /// Addition: largest tilt from the vertical, degrees.
    pub max_tilt_deg: f64,
    /// Addition: time with at least one rotor at its speed limit, s.
    pub saturated_time_s: f64,
}

fn finite_or_none(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

impl RunSummary {
    /// The summary of one plan.
    pub fn of(plan: &planner::Plan) -> Self {
        let m = &plan.metrics;
        RunSummary {
            method: plan.method.as_str().into(),
            status: plan.status.as_str().into(),
            steps: m.steps,
            flight_time_s: m.flight_time_s,
            path_length_m: m.path_length_m,
            final_distance_m: m.final_distance_m,
            min_clearance_m: finite_or_none(m.min_clearance_m),
            max_speed_mps: m.max_speed_mps,
            max_accel_mps2: m.max_accel_mps2,
            max_control_mps2: m.max_control_mps2,
            cost: CostSummary {
                total: m.cost.total(),
                distance: m.cost.distance,
                accel: m.cost.accel,
            },
            plan_time_ms: plan.plan_time_ms,
            reason: plan.reason.clone(),
            iterations: plan.iterations.as_ref().map(|it| IterationSummary {
                horizon: it.horizon,
                horizons_tried: it.horizons_tried,
                candidates_tried: it.candidates_tried,
                candidate: it.candidate.clone(),
                lq_solves: it.lq_solves,
                relinearisations: it.relinearisations,
                field_evaluations: it.field_evaluations,
                field_time_ms: it.field_time_ms,
                lq_time_ms: it.lq_time_ms,
                rollout_time_ms: it.rollout_time_ms,
                lq_outcomes: LqOutcomesSummary {
                    solved: it.lq_outcomes.solved,
                    clipped: it.lq_outcomes.clipped,
                    infeasible: it.lq_outcomes.infeasible,
                    max_iterations: it.lq_outcomes.max_iterations,
                    numerical_error: it.lq_outcomes.numerical_error,
                    error: it.lq_outcomes.error,
                },
            }),
        }
    }
}

impl Summary {
    /// Pretty JSON with a final newline.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).unwrap_or_else(|e| {
            // Serialising plain numbers and strings cannot fail; keep a valid document anyway.
            format!("{{\"error\": \"{e}\"}}")
        });
        s.push('\n');
        s
    }
}
