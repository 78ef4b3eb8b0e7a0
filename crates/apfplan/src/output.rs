//! The output files of docs/formats.md section 4, `<method>.csv` and `track.csv`, rendered into
//! memory ([`OutputFile`], which the plots render into too); the `apfplan` binary writes them.
//! Every JSON document and report is [`pretty_json`].

use std::fmt::Write as _;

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

/// `value` as pretty JSON with a final newline: `summary.json`, the swarm's and the reports'
/// documents, and `--json` on stdout.
pub fn pretty_json(value: &impl serde::Serialize) -> String {
    let mut s = serde_json::to_string_pretty(value).unwrap_or_else(|e| {
        // Serialising plain numbers and strings cannot fail; keep a valid document anyway.
        format!("{{\"error\": \"{e}\"}}")
    });
    s.push('\n');
    s
}

/// `<method>.csv`: the header [`PLAN_CSV_HEADER`] and one row per sample of the plan
/// (`k = 0..=steps`, so `steps + 1` rows). Numbers in Rust's shortest round-trip form.
pub fn plan_csv(plan: &planner::Plan) -> String {
    samples_csv(&plan.samples)
}

/// Samples in the format of [`plan_csv`] (the first window of a flight, say).
pub fn samples_csv(samples: &[planner::Sample]) -> String {
    let mut s = String::with_capacity(64 + samples.len() * 160);
    s.push_str(PLAN_CSV_HEADER);
    s.push('\n');
    for x in samples {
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
